// The eps-part of a periodic load to order k in p (MechanicalSsmBuilder::forced with the
// autonomous SSM, ForcedExpansion): at k = 0 the p^0 forced part, and for k >= 0 a solution of the
// non-autonomous invariance equation on the full model up to p^k.
#include "../cantilever.hpp"
#include "cantilever_ssm.hpp"
#include "eps_part_residual.hpp"

#include <ssmkit/ssm/mechanical_spectrum.hpp>
#include <ssmkit/ssm/mechanical_ssm.hpp>

#include <ssmkit/fem/model.hpp>

#include <gtest/gtest.h>

#include <Eigen/SparseLU>

#include <cmath>
#include <complex>
#include <string>
#include <vector>

namespace ssmkit::ssm {
namespace {

using cd = std::complex<double>;

struct LoadCase : test::CantileverSsm {
  // Nearby shifts by GMRES at this size too (NearbyShiftsSolveWhatTheirOwnFactorisationsSolve).
  LoadCase()
      : CantileverSsm(ssmkit::fixtures::cantilever(8), [](MechanicalSsmOptions& o) {
          o.nearby_shift_min_size = 0;
          o.nearby_shift_iterations = 30;
        }) {}
  int n = static_cast<int>(model.system.dof());
  int tip = ssmkit::fixtures::first_output_dof(model);
  double omega_1 = std::abs(spectrum.eigenvalues(0).imag());
  double omega = 1.02 * omega_1;
  // A static part, a complex first harmonic (cos and sin of two shapes) and a second harmonic:
  // every kind of coefficient a load has.
  PeriodicLoad load = [this] {
    const Eigen::VectorXd b = model.system.actuators.col(0);
    Eigen::VectorXd tip_load = Eigen::VectorXd::Zero(n);
    tip_load(tip) = 0.3;
    PeriodicLoad l;
    l.harmonics = {1, 0, 2};
    l.coefficients.resize(n, 3);
    l.coefficients.col(0) = 0.5 * b.cast<cd>() + cd(0, -0.5) * tip_load.cast<cd>();
    l.coefficients.col(1) = 0.2 * b.cast<cd>();
    l.coefficients.col(2) = cd(0.1, 0.05) * b.cast<cd>();
    l.eps = 1;
    return l;
  }();
};

LoadCase& shared_case() {
  static LoadCase c;
  return c;
}

TEST(ForcedExpansion, OrderZeroIsTheLeadingForcedPart) {
  // Both solve the same bordered systems (shift i k Omega, the same kept set) to a backward error
  // below 1e-10; forced() with the complex c_k in one solve, the expansion with its real and
  // imaginary parts apart. They agree to the solves' forward error, cond x 1e-10 (measured 7e-14 here:
  // the bordered system is well conditioned with the resonant direction in R1); 1e-9 bounds it.
  LoadCase& c = shared_case();
  const ForcedPart p0 = c.builder.forced(c.load, c.omega, c.omega_1);
  const ForcedExpansion e0 = c.builder.forced(c.ssm, c.load, c.omega, 0, c.omega_1);
  ASSERT_EQ(e0.columns, 1);
  ASSERT_EQ(e0.responses.size(), 3u);
  for (std::size_t h = 0; h < 3; ++h) {
    const auto k = static_cast<Eigen::Index>(h);
    const ParametricResponse& r = e0.responses[h];
    EXPECT_LT((r.w.col(0) - p0.w.col(k)).norm(), 1e-9 * p0.w.col(k).norm()) << "harmonic " << c.load.harmonics[h];
    // (<=: the static part has u = 0 and R = 0 in both)
    EXPECT_LE((r.u.col(0) - p0.u.col(k)).norm(), 1e-9 * p0.u.col(k).norm()) << "harmonic " << c.load.harmonics[h];
    EXPECT_LE((r.R.col(0) - p0.R.col(k)).norm(), 1e-9 * p0.R.col(k).norm()) << "harmonic " << c.load.harmonics[h];
  }
  // The first harmonic is near-resonant with the master (kept in R1), the others are not.
  EXPECT_NE(e0.responses[0].R(0, 0), cd(0));
  EXPECT_EQ(e0.responses[1].R.col(0).norm(), 0.0);
  EXPECT_EQ(e0.responses[2].R.col(0).norm(), 0.0);
}

// The full model's residual at (p, phi) for W = W0 + eps W1, R = R0 + eps R1 (the load's eps-part
// with the conjugate harmonics): the kinematic residual DW R + Omega W_phi - V and the force
// residual M (DV R + Omega V_phi) + C V + K W + f(W) - eps g(phi), the latter as the static
// displacement K^{-1} r it causes.
using test::Residual;

Residual load_residual(const LoadCase& c, const ForcedExpansion& part, const Eigen::VectorXcd& p, double phi, double eps,
                       Eigen::SparseLU<Eigen::SparseMatrix<double>>& K) {
  const MechanicalSsm& e = c.ssm;
  const int d = e.dimension();
  const std::vector<int>& conj = e.conjugate_coordinate();
  const Eigen::VectorXcd mono = e.monomials(p);
  const Eigen::Index S1 = part.columns;
  // p' = R0 + eps sum_k (S_k e^{ik phi} + conj), the conjugate's row j being conj of row conj(j).
  Eigen::VectorXcd R = e.reduced() * mono;
  for (std::size_t h = 0; h < part.harmonics.size(); ++h) {
    const int k = part.harmonics[h];
    const Eigen::VectorXcd S = part.responses[h].R * mono.head(S1) * std::polar(1.0, k * phi);
    for (int j = 0; j < d; ++j) R(j) += eps * (k == 0 ? S(j) : S(j) + std::conj(S(conj[static_cast<std::size_t>(j)])));
  }
  const Eigen::VectorXcd rate = test::monomial_rate(e, mono, R);
  Eigen::VectorXd x = (e.displacement() * mono).real(), v = (e.velocity() * mono).real();
  Eigen::VectorXd xdot = (e.displacement() * rate).real(), vdot = (e.velocity() * rate).real();
  Eigen::VectorXd g = Eigen::VectorXd::Zero(c.n);
  for (std::size_t h = 0; h < part.harmonics.size(); ++h) {
    const int k = part.harmonics[h];
    const double twice = k == 0 ? 1.0 : 2.0;  // X e^{ik phi} + its conjugate = 2 Re on real points
    const cd turn = std::polar(1.0, k * phi);
    const ParametricResponse& X = part.responses[h];
    const Eigen::VectorXcd time_rate = rate.head(S1) + cd(0, k * part.omega) * mono.head(S1);
    x += eps * twice * (turn * (X.w * mono.head(S1))).real();
    v += eps * twice * (turn * (X.u * mono.head(S1))).real();
    xdot += eps * twice * (turn * (X.w * time_rate)).real();
    vdot += eps * twice * (turn * (X.u * time_rate)).real();
    g += eps * twice * (turn * c.load.coefficients.col(static_cast<Eigen::Index>(h))).real();
  }
  const auto& sys = c.model.system;
  Eigen::VectorXd f = Eigen::VectorXd::Zero(c.n);
  sys.force->evaluate(x, f);
  const Eigen::VectorXd r = sys.M * vdot + sys.C * v + sys.K * x + f - g;
  return {xdot - v, K.solve(r)};
}

TEST(ForcedExpansion, SolvesTheNonautonomousInvarianceToItsTaylorOrder) {
  // d/deps of the full model's residual at eps = 0 is the eps-part's own residual: zero at p = 0
  // (the p^0 part is exact) and O(|p|^(k + 1)) elsewhere, since everything up to p^k is solved
  // (the autonomous W0, R0 to order 5 >= k + 1 enter the mixed terms exactly). The residual is a
  // cubic polynomial in eps (W, V, R affine in eps, f cubic), so the five-point difference is its
  // exact derivative at eps = 0, up to rounding.
  LoadCase& c = shared_case();
  Eigen::SparseLU<Eigen::SparseMatrix<double>> K(c.model.system.K);
  const std::vector<double> amplitudes = {5e-4, 2.5e-4};  // tip displacement (m); the SSM's radius is ~1e-2
  std::vector<double> force_at_order;
  for (int order = 0; order <= 4; ++order) {
    const ForcedExpansion part = c.builder.forced(c.ssm, c.load, c.omega, order, c.omega_1);
    EXPECT_LT(part.statistics.max_backward_error, 1e-10);
    const auto derivative = [&](const Eigen::VectorXcd& p, double phi) {
      return test::derivative_at_zero([&](double s) { return load_residual(c, part, p, phi, s, K); });
    };
    const test::RelativeResiduals r = test::relative_residuals(c.ssm, c.tip, part, derivative, amplitudes);
    // p = 0: the p^0 part solves its equation to the solves' backward error.
    EXPECT_LT(r.force_at_origin, 1e-11);
    EXPECT_LT(r.kinematic_at_origin, 1e-11);
    const std::vector<double>& force = r.force;
    const std::vector<double>& kinematic = r.kinematic;
    // Halving the amplitude divides the residual by 2^(k + 1): a slope of k + 1 in log-log, with
    // half an order of slack for the next term's share at these amplitudes.
    const double force_slope = std::log2(force[0] / force[1]), kinematic_slope = std::log2(kinematic[0] / kinematic[1]);
    EXPECT_GT(force_slope, order + 0.5) << "order " << order << ", force residuals " << force[0] << " -> " << force[1];
    EXPECT_GT(kinematic_slope, order + 0.5) << "order " << order << ", kinematic residuals " << kinematic[0] << " -> " << kinematic[1];
    force_at_order.push_back(force[1]);
    // Each Omega costs the shifts Lambda_m + i k Omega of every (m, k): at most one factorisation
    // per (multi-index up to order k) x (harmonic), fewer for the static part (conjugate pairs).
    EXPECT_LE(part.statistics.factorizations, part.columns * 3);
  }
  // And each order is better than the one before at the same amplitude.
  for (std::size_t i = 0; i + 1 < force_at_order.size(); ++i) EXPECT_LT(force_at_order[i + 1], force_at_order[i]) << "order " << i + 1;
}

/// A builder of the shared case's system that factorises every shift (no nearby solves), with its SSM.
struct DirectBuilder {
  explicit DirectBuilder(const LoadCase& c)
      : builder(c.model.system, c.spectrum, {0, 1}, [] {
          MechanicalSsmOptions o;
          o.order = 5;
          o.threads = 1;
          o.nearby_shift_iterations = 0;
          return o;
        }()),
        ssm(builder.compute()) {}
  MechanicalSsmBuilder builder;
  MechanicalSsm ssm;
};

/// a's responses against b's (every shift factorised): w, u and R to 1e-9 of b's largest coefficient of each.
void expect_same_responses(const ForcedExpansion& a, const ForcedExpansion& b, const std::string& where) {
  ASSERT_EQ(a.responses.size(), b.responses.size()) << where;
  for (std::size_t h = 0; h < a.responses.size(); ++h) {
    const ParametricResponse &x = a.responses[h], &y = b.responses[h];
    EXPECT_LT((x.w - y.w).cwiseAbs().maxCoeff(), 1e-9 * y.w.cwiseAbs().maxCoeff()) << where << ", harmonic " << h;
    EXPECT_LT((x.u - y.u).cwiseAbs().maxCoeff(), 1e-9 * y.u.cwiseAbs().maxCoeff()) << where << ", harmonic " << h;
    EXPECT_LT((x.R - y.R).cwiseAbs().maxCoeff(), 1e-9 * y.R.cwiseAbs().maxCoeff()) << where << ", harmonic " << h;
  }
}

TEST(ForcedExpansion, NearbyShiftsSolveWhatTheirOwnFactorisationsSolve) {
  // The Omega nodes of a sweep solve families of nearby shifts Lambda_m + i k Omega; with nearby shifts on
  // most are solved by GMRES against an earlier shift's factor (MechanicalSsmOptions.nearby_shift_iterations),
  // to the backward error the direct solve meets (0.01 x solve_tolerance = 1e-12). Against a builder
  // that factorises every shift: the same coefficients, to that backward error times the bordered
  // systems' conditioning (a few hundred here: the nearest non-kept eigenvalues are the second mode's,
  // |lambda_2| / |lambda_1| ~ 6 away), so 1e-9 of each response's largest coefficient; and fewer
  // factorisations for the same shifts.
  LoadCase& c = shared_case();
  DirectBuilder direct(c);
  long nearby = 0, factorised = 0, factorised_direct = 0;
  for (const double ratio : {0.97, 1.0, 1.03}) {
    const double omega = ratio * c.omega_1;
    const ForcedExpansion a = c.builder.forced(c.ssm, c.load, omega, 4, c.omega_1);
    const ForcedExpansion b = direct.builder.forced(direct.ssm, c.load, omega, 4, c.omega_1);
    expect_same_responses(a, b, "Omega/omega_1 " + std::to_string(ratio));
    EXPECT_LT(a.statistics.max_backward_error, 1e-10);
    EXPECT_EQ(b.statistics.nearby_solves, 0);
    nearby += a.statistics.nearby_solves;
    factorised += a.statistics.factorizations;
    factorised_direct += b.statistics.factorizations;
  }
  c.builder.release_factors();
  EXPECT_GT(nearby, 0);
  EXPECT_LT(factorised, factorised_direct);
}

TEST(ForcedExpansion, SeveralFrequenciesInOneRecursionSolveWhatOneCallEachSolves) {
  // forced() over Omega nodes solves every node's shifts of an order together: an anchor's factor serves
  // its members at the other nodes while one lane holds it (one factor a lane). Against a builder that
  // factorises every shift, one call per Omega: the same coefficients to the bound of the test above
  // (the backward error 1e-12 times the systems' conditioning, a few hundred), in the nodes' order, with
  // shifts solved by GMRES and fewer factorisations than the direct builder's.
  LoadCase& c = shared_case();
  DirectBuilder direct(c);
  const std::vector<double> omegas = {0.97 * c.omega_1, 1.0 * c.omega_1, 1.03 * c.omega_1};
  c.builder.release_factors();
  const ForcedExpansions all = c.builder.forced(c.ssm, c.load, omegas, 4, c.omega_1);
  ASSERT_EQ(all.at.size(), omegas.size());
  long factorised_direct = 0;
  for (std::size_t w = 0; w < omegas.size(); ++w) {
    const ForcedExpansion& a = all.at[w];
    const ForcedExpansion b = direct.builder.forced(direct.ssm, c.load, omegas[w], 4, c.omega_1);
    EXPECT_EQ(a.omega, omegas[w]);
    expect_same_responses(a, b, "node " + std::to_string(w));
    factorised_direct += b.statistics.factorizations;
  }
  c.builder.release_factors();
  EXPECT_LT(all.statistics.max_backward_error, 1e-10);
  EXPECT_GT(all.statistics.nearby_solves, 0);
  EXPECT_LT(all.statistics.factorizations, factorised_direct);
  EXPECT_THROW((void)c.builder.forced(c.ssm, c.load, std::vector<double>{}, 4, c.omega_1), ssmkit::Error);
  EXPECT_THROW((void)c.builder.forced(c.ssm, c.load, std::vector<double>{c.omega_1, -1.0}, 4, c.omega_1), ssmkit::Error);
  EXPECT_THROW((void)c.builder.forced(c.ssm, c.load, omegas, 4, 0.0), ssmkit::Error);
}

}  // namespace
}  // namespace ssmkit::ssm
