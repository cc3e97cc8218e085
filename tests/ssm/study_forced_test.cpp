// The study's forced response with the O(eps) part to order K (study.hpp, StudyForcing::nonautonomous_order) on
// SSMTool's 10-element cantilever at eps = 5e-4 (the fixture is that beam): the upper fold of the 2-D SSM's
// response against the full model's, located from converged periodic orbits (shooting) just below it. With the
// p^0 forcing alone (K = 0) the fold error stalls at ~2e-5 from O(5) on; with K = order - 1 it falls with the
// order, below K = 0's at O(5) and O(7). Bad values of the option name it.
#include <ssmkit/ssm/study.hpp>

#include <ssmkit/core/error.hpp>
#include <ssmkit/ssm/shooting.hpp>

#include "../cantilever.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <Eigen/LU>

#include <algorithm>
#include <cmath>
#include <optional>
#include <string>

namespace ssmkit::ssm {
namespace {

using ::testing::HasSubstr;

struct Beam {
  fem::FemModel model = fixtures::cantilever(10);
  StudySpectrum spectrum = [this] {
    SpectrumForOrderOptions so;
    so.order = 7;
    return spectrum_for_order(model.system, so);
  }();
  SsmStudy study = [this] {
    MechanicalSsmOptions mo;
    mo.order = 7;
    mo.threads = 1;
    return study_ssm(model.system, spectrum, mo);
  }();
  double eps = 5e-4;
  ReducedDynamicsOptions options(int K) const {
    ReducedDynamicsOptions ro;
    ro.orders = {3, 5, 7};
    ro.forcing = StudyForcing{model.system.actuators.col(0), "load", eps, 1, 0.97, 1.03};
    ro.forcing->interpolation_nodes = 9;  // the O(eps) part's Chebyshev tails at rounding on +-3 % (docs/BENCHMARKS.md)
    ro.forcing->nonautonomous_order = K;
    return ro;
  }
  ReducedDynamicsStudy reduced(int K) const { return study_reduced_dynamics(model.system, spectrum, study, options(K)); }
};

Beam& beam() {
  static Beam b;
  return b;
}

/// The upper (largest-Omega) fold of an order: a located fold (K > 0) or, for the level-set sweep (K = 0), its
/// stability change, bisected to two points ~1e-16 apart.
double upper_fold(const ReducedDynamicsStudy& r, int order) {
  double fold = 0;
  for (const auto& b : r.bifurcations)
    if (b.order == order && b.type == BifurcationType::fold) fold = std::max(fold, b.omega);
  for (std::size_t k = 0; k + 1 < r.frc.size(); ++k)
    if (r.frc[k].order == order && r.frc[k + 1].order == order && r.frc[k].branch == r.frc[k + 1].branch &&
        r.frc[k].stable != r.frc[k + 1].stable)
      fold = std::max(fold, 0.5 * (r.frc[k].omega + r.frc[k + 1].omega));
  return fold;
}

/// The largest fixed point of the top order's model at Omega, by Newton from the response's points near it.
Eigen::VectorXd upper_point(const ReducedDynamicsStudy& r, double omega) {
  const RotatingDynamics& f = r.forced_model->dynamics();
  const double eps = r.forced_model->eps();
  std::optional<Eigen::VectorXd> best;
  for (const auto& p : r.frc) {
    if (p.order != r.order || std::abs(p.omega - omega) > 2e-3 * omega) continue;
    Eigen::VectorXd x = p.state;
    for (int it = 0; it < 30; ++it) x -= f.jacobian(x, omega, eps).partialPivLu().solve(f.vector_field(x, omega, eps));
    if (f.vector_field(x, omega, eps).norm() < 1e-10 * omega * x.norm() && (!best || x.norm() > best->norm())) best = x;
  }
  EXPECT_TRUE(best) << "no ROM point at Omega = " << omega;
  return best.value_or(Eigen::VectorXd::Zero(2));
}

TEST(StudyForced, NonautonomousOrderMovesTheFoldToTheFullModels) {
  Beam& b = beam();
  const ReducedDynamicsStudy p0 = b.reduced(0), full_k = b.reduced(-1);
  ASSERT_TRUE(full_k.forced_model);
  ASSERT_TRUE(full_k.forced_cost);
  EXPECT_EQ(full_k.forced_cost->nonautonomous_orders, (std::vector<int>{2, 4, 6}));
  // One model at O(7), K = 6: 28 shifts Lambda_m + i Omega per node, one factorisation each.
  EXPECT_EQ(full_k.forced_cost->factorizations, 9 * 28);
  const double w1 = b.spectrum.spectrum.frequencies(0);

  // The full model's upper fold. Below it Omega(a) = Omega_f - c (a - a_f)^2 + d (a - a_f)^3 + ... along the upper
  // branch, over a scale of Omega set by the damping (zeta w1 = 1.9e-3 rad/s here). The polynomial of degree n - 1
  // through n converged orbits at Omega_f,ROM - (1, ..., n) delta has its local maximum at Omega_f up to the next
  // term; the fold is the quartic's through five orbits, and its difference from the cubic's through the first four
  // bounds its error. delta = 5e-6 w1 is 9 x the O(7) ROM's fold error (docs/BENCHMARKS.md: 5.7e-7 w1), so every
  // point lies on the upper branch; the orbits converge to a defect of 1e-10.
  const double fold_rom = upper_fold(full_k, 7);
  const FullModelShooting shooting(b.model.system, *full_k.load, [] {
    ShootingOptions o;
    o.solver = ShootingSolver::krylov;
    o.defect_tolerance = 1e-10;
    return o;
  }());
  const double delta = 5e-6 * w1;
  constexpr int n = 5;
  Eigen::VectorXd a(n), omega(n);
  for (int k = 0; k < n; ++k) {
    omega(k) = fold_rom - (k + 1) * delta;
    Eigen::VectorXd x0, v0;
    full_k.forced_model->full_state(*b.study.builder, upper_point(full_k, omega(k)), omega(k), x0, v0);
    const FullModelOrbit orbit = shooting.orbit(x0, v0, omega(k), 0);
    ASSERT_TRUE(orbit.converged) << orbit.message;
    a(k) = orbit.amplitude;
  }
  // Omega(s) through the first m points, s = (a - mean) / spread for conditioning; its maximum by Newton on Omega'(s)
  // from the top point.
  const Eigen::ArrayXd s = (a.array() - a.mean()) / (a.maxCoeff() - a.minCoeff());
  const auto maximum = [&](int m) {
    Eigen::MatrixXd V(m, m);
    for (int i = 0; i < m; ++i)
      for (int j = 0; j < m; ++j) V(i, j) = std::pow(s(i), j);
    const Eigen::VectorXd c = V.partialPivLu().solve(omega.head(m));
    const auto derivative = [&](double x, int order) {
      double sum = 0;
      for (int j = order; j < m; ++j) sum += c(j) * (order == 1 ? j * std::pow(x, j - 1) : j * (j - 1) * std::pow(x, j - 2));
      return sum;
    };
    double x = s(0);
    for (int it = 0; it < 50; ++it) x -= derivative(x, 1) / derivative(x, 2);
    double value = 0;
    for (int j = 0; j < m; ++j) value += c(j) * std::pow(x, j);
    return value;
  };
  const double fold_full = maximum(5), fit_error = std::abs(maximum(5) - maximum(4));
  ASSERT_LT(fit_error, 1e-6 * w1) << "the full model's fold is not resolved: " << fold_full << " +- " << fit_error;
  const auto error = [&](const ReducedDynamicsStudy& r, int order) { return std::abs(upper_fold(r, order) - fold_full); };
  for (int order : {3, 5, 7})
    RecordProperty("fold_error_o" + std::to_string(order), testing::PrintToString(std::pair{error(p0, order) / w1, error(full_k, order) / w1}));
  // K = order - 1: the error falls with the order (by more than the fit's error at each step: measured 1.6e-4,
  // 8.3e-6, 5.7e-7 of w1).
  EXPECT_GT(error(full_k, 3), error(full_k, 5) + fit_error);
  EXPECT_GT(error(full_k, 5), error(full_k, 7) + fit_error);
  // And below the p^0 model's at O(5) and O(7) (measured 2.1e-5 and 3.0e-5 of w1 there: the p^0 model stalls).
  EXPECT_LT(error(full_k, 5) + fit_error, error(p0, 5));
  EXPECT_LT(error(full_k, 7) + fit_error, error(p0, 7));
  EXPECT_LT(error(full_k, 7), 1e-5 * w1);
}

TEST(StudyForced, BadNonautonomousOrderNamesTheOption) {
  Beam& b = beam();
  for (const int K : {-2, 7}) {
    ReducedDynamicsOptions ro = b.options(K);
    ro.where = "case: ssm";
    try {
      (void)study_reduced_dynamics(b.model.system, b.spectrum, b.study, ro);
      ADD_FAILURE() << "nonautonomous_order " << K << " accepted";
    } catch (const Error& e) {
      EXPECT_THAT(e.what(), HasSubstr("case: ssm.forcing.nonautonomous_order"));
      EXPECT_THAT(e.what(), HasSubstr("0..6"));
    }
  }
}

}  // namespace
}  // namespace ssmkit::ssm
