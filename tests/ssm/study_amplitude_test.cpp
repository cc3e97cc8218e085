// The study's response-vs-amplitude curves (study.hpp, StudyForcing::amplitude_curves): the forced response at a
// fixed Omega continued in eps from the linear response. What they must satisfy: at the study's eps the curve passes
// through every fixed point of the Omega-response at that Omega (three between its folds, with two folds in eps
// between them); on a Duffing oscillator at order 3 with the p^0 forcing alone the curve is the closed form
// eps(|w|) of the normal form's fixed-point equation, its folds the roots of a quadratic; on a 1:1 pair (2m-D) every
// point is a fixed point, the start is the series eps x1 + eps^3 x3 of the rotated field, stability changes only at
// located bifurcations and the Omega-response's three points at the study's eps lie on the curve; bad curves name
// their key.
#include <ssmkit/ssm/study.hpp>
#include <ssmkit/ssm/shooting.hpp>

#include "../one_to_one_masses.hpp"

#include <ssmkit/core/error.hpp>
#include <ssmkit/core/tensor_force.hpp>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <Eigen/QR>

#include <nlohmann/json.hpp>

#include <algorithm>
#include <cstdio>
#include <cmath>
#include <complex>
#include <optional>
#include <random>
#include <string>

namespace ssmkit::ssm {
namespace {

using ::testing::HasSubstr;
using cd = std::complex<double>;

// A Duffing oscillator x0'' + 0.02 x0' + x0 + x0^3 = eps cos(Omega t) inside four decoupled masses (M = I,
// K = diag(1, 2.3^2, 4.1^2, 6.2^2), C = 0.02 M): x1 = x2 = x3 = 0 is invariant, so the 2-D SSM of mode 1 is that
// plane and its reduced dynamics the oscillator's. At eps = 8e-3 the response is multivalued over ~1.03 < Omega < 1.06
// (backbone 1 + 3 a^2 / 8, linear peak a = eps / 0.02 = 0.4; the O(3) model's folds lie at 1.032 and 1.057).
MechanicalSystem duffing(const std::vector<double>& frequencies = {1.0, 2.3, 4.1, 6.2}) {
  const int n = static_cast<int>(frequencies.size());
  const Eigen::VectorXd w = Eigen::Map<const Eigen::VectorXd>(frequencies.data(), n);
  MechanicalSystem s;
  s.M = Eigen::MatrixXd::Identity(n, n).sparseView();
  s.K = Eigen::MatrixXd(w.cwiseAbs2().asDiagonal()).sparseView();
  s.C = 0.02 * s.M;
  s.rayleigh = RayleighDamping{0.02, 0};
  s.force = std::make_shared<TensorForce>(n, std::vector<QuadraticEntry>{}, std::vector<CubicEntry>{{0, 0, 0, 0, 1.0}});
  s.actuators = Eigen::VectorXd::Unit(n, 0);
  s.outputs.resize(1, n);
  s.outputs.insert(0, 0) = 1.0;
  s.output_names = {"x0"};
  s.amplitude_scale = 0.3;
  return s;
}

struct Study {
  MechanicalSystem system;
  StudySpectrum spectrum;
  SsmStudy study;
  Study(MechanicalSystem s, std::vector<int> masters, int order) : system(std::move(s)) {
    SpectrumForOrderOptions so;
    so.order = order;
    so.count = 3;
    so.master_modes = masters;
    spectrum = spectrum_for_order(system, so);
    MechanicalSsmOptions mo;
    mo.order = order;
    mo.threads = 1;
    study = study_ssm(system, spectrum, mo);
  }
};

Study& duffing_study() {
  static Study s(duffing(), {0}, 3);
  return s;
}

constexpr double kEps = 8e-3;

ReducedDynamicsOptions duffing_options(int K, double omega) {
  ReducedDynamicsOptions ro;
  ro.orders = {3};
  ro.forcing = StudyForcing{Eigen::VectorXd::Unit(4, 0), "load", kEps, 1, 0.95, 1.1};
  ro.forcing->nonautonomous_order = K;
  ro.forcing->amplitude_curves = {AmplitudeCurve{omega, 2.5 * kEps}};
  return ro;
}

/// The Omega-response's fixed points at Omega: Newton (analytic Jacobian, quadratic convergence) from the chord of
/// every segment of the order's points bracketing Omega, duplicates dropped.
template <class Points>
std::vector<Eigen::VectorXd> omega_response_at(const ForcedDynamics& model, const Points& points, int order, double omega) {
  const RotatingDynamics& f = model.dynamics();
  std::vector<Eigen::VectorXd> out;
  for (std::size_t k = 0; k + 1 < points.size(); ++k) {
    const auto &a = points[k], &b = points[k + 1];
    if (a.order != order || b.order != order || a.branch != b.branch || (a.omega - omega) * (b.omega - omega) > 0) continue;
    Eigen::VectorXd x = a.state + (omega - a.omega) / (b.omega - a.omega) * (b.state - a.state);
    for (int it = 0; it < 30; ++it) x -= f.jacobian(x, omega, model.eps()).partialPivLu().solve(f.vector_field(x, omega, model.eps()));
    if (!(f.vector_field(x, omega, model.eps()).norm() < 1e-12 * omega * x.norm())) continue;
    if (std::none_of(out.begin(), out.end(), [&](const Eigen::VectorXd& y) { return (y - x).norm() < 1e-8 * x.norm(); })) out.push_back(x);
  }
  return out;
}

/// Each of `expected` matched by one of `found` within rel * |x| (and as many of each).
void expect_same_points(const std::vector<Eigen::VectorXd>& expected, const std::vector<ReducedDynamicsStudy::AmplitudePoint>& found,
                        double rel) {
  ASSERT_EQ(found.size(), expected.size());
  for (const Eigen::VectorXd& x : expected) {
    double best = std::numeric_limits<double>::infinity();
    for (const auto& p : found) best = std::min(best, (p.state - x).norm() / x.norm());
    EXPECT_LT(best, rel) << "the Omega-response's fixed point |w| = " << x.norm() << " is not on the amplitude curve";
  }
}

TEST(StudyAmplitude, CurveAtTheStudysEpsPassesThroughEveryOmegaResponsePoint) {
  Study& s = duffing_study();
  const double ratio = 1.045;  // inside the Omega-response's multivalued range at kEps (its folds: 1.032 and 1.057 w1)
  const ReducedDynamicsStudy r = study_reduced_dynamics(s.system, s.spectrum, s.study, duffing_options(-1, ratio));
  ASSERT_TRUE(r.forced_model);
  ASSERT_EQ(r.amplitude_curves.size(), 1u);
  const auto& curve = r.amplitude_curves[0];
  const double omega = ratio * r.master_frequency;
  EXPECT_DOUBLE_EQ(curve.omega, omega);
  EXPECT_TRUE(curve.warnings.empty()) << curve.warnings.front();
  const ForcedDynamics& model = *r.forced_model;
  EXPECT_EQ(model.nonautonomous_order(), 2);  // the mixed O(eps) terms |q|^2 e^{i Omega t}, q^2 e^{-i Omega t} kept

  const std::vector<Eigen::VectorXd> frc = omega_response_at(model, r.frc, 3, omega);
  ASSERT_EQ(frc.size(), 3u) << "the Omega-response is not three-valued at Omega = " << ratio << " w1";
  // The same fixed points: both are Newton-converged roots of the same field at (Omega, eps) to ~1e-14, so they agree
  // to the conditioning of the roots (the middle, unstable one is the least well conditioned: 1e-10 is ample).
  expect_same_points(frc, curve.at_study_eps, 1e-10);
  // All three on the one branch from the linear response, which turns twice in eps: two located folds, one below
  // and one above the study's eps, and the three crossings stable, unstable, stable in the order of |w|.
  std::vector<double> folds;
  for (const auto& e : curve.bifurcations) {
    EXPECT_EQ(e.branch, 0);
    if (e.type == BifurcationType::fold) {
      EXPECT_TRUE(e.located);
      folds.push_back(e.eps);
    }
  }
  ASSERT_EQ(folds.size(), 2u);
  std::sort(folds.begin(), folds.end());
  EXPECT_LT(folds[0], kEps);
  EXPECT_GT(folds[1], kEps);
  std::vector<ReducedDynamicsStudy::AmplitudePoint> crossings = curve.at_study_eps;
  std::sort(crossings.begin(), crossings.end(), [](const auto& a, const auto& b) { return a.state.norm() < b.state.norm(); });
  for (const auto& p : crossings) EXPECT_EQ(p.branch, 0);
  EXPECT_TRUE(crossings[0].stable);
  EXPECT_FALSE(crossings[1].stable);
  EXPECT_TRUE(crossings[2].stable);
  // The curve starts at rest at eps = 0 and ends on eps_max; every point is a fixed point at its eps (the corrector's
  // 1e-10 relative residual).
  ASSERT_FALSE(curve.points.empty());
  EXPECT_EQ(curve.points.front().eps, 0.0);
  EXPECT_EQ(curve.points.front().state.norm(), 0.0);
  EXPECT_DOUBLE_EQ(curve.points.back().eps, 2.5 * kEps);
  const double U = model.with_eps(2.5 * kEps).linear_scale();
  for (const auto& p : curve.points)
    EXPECT_LT(model.dynamics().vector_field(p.state, omega, p.eps).norm(), 1e-9 * omega * U) << "at eps = " << p.eps;

  // results.json: the new keys.
  const nlohmann::json j = nlohmann::json::parse(r.to_json());
  ASSERT_EQ(j["amplitude_curves"].size(), 1u);
  EXPECT_EQ(j["amplitude_curves"][0]["points"].size(), curve.points.size());
  EXPECT_DOUBLE_EQ(j["amplitude_curves"][0]["omega_ratio"].get<double>(), ratio);
  EXPECT_EQ(j["amplitude_curves"][0]["at_study_eps"].size(), 3u);
  EXPECT_EQ(j["amplitude_curves"][0]["bifurcations"][0]["type"], "fold");
}

TEST(StudyAmplitude, CurveAgreesWithConvergedFullModelOrbits) {
  // The curve at 1.045 w1 to 2.5 kEps at O(3, 5, 7) (K = order - 1) against the full model's periodic orbits at two of
  // its large-amplitude points: the last (eps_max) and the upper of its three crossings of the study's eps (the
  // resonant branch, stable), each by shooting (dense Newton, periodic to 1e-10) from the O(7) model's state there.
  // The autonomous truncation error at order P is of relative size ~ (amplitude)^(P - 1) against the leading terms, so
  // there the errors must fall with the order, and the O(7) model lie within the O(3) model's error estimate
  // |A3 - A7| of the full model. (On the small response before the folds, |x0| = 0.043 at kEps / 2, the errors stall
  // at 2.4e-5 from O(5) on: an error the autonomous order does not reduce, the O(eps) truncation or the O(eps) part's
  // interpolation in Omega, not separated here; so that point checks nothing about the order.)
  // Six more decoupled masses, so that the spectrum covers the O(7) shifts (|Lambda_m| up to 7 w1).
  static Study s(duffing({1.0, 2.3, 4.1, 6.2, 7.5, 8.3, 9.1, 10.4, 11.2, 12.5}), {0}, 7);
  const double ratio = 1.045, eps_max = 2.5 * kEps;
  ReducedDynamicsOptions ro = duffing_options(-1, ratio);
  ro.orders = {3, 5, 7};
  ro.forcing->shape = Eigen::VectorXd::Unit(10, 0);
  const ReducedDynamicsStudy r = study_reduced_dynamics(s.system, s.spectrum, s.study, ro);
  ASSERT_TRUE(r.forced_model);
  ASSERT_EQ(r.amplitude_curves.size(), 3u);
  const double omega = ratio * r.master_frequency;
  // The curve of each order; its point on branch 0 nearest eps (the last point for eps_max).
  const auto curve_of = [&](int order) -> const ReducedDynamicsStudy::AmplitudeResponse& {
    for (const auto& c : r.amplitude_curves)
      if (c.order == order) return c;
    throw Error("no curve at order " + std::to_string(order));
  };
  const auto point_near = [](const ReducedDynamicsStudy::AmplitudeResponse& c, double eps) {
    const ReducedDynamicsStudy::AmplitudePoint* best = nullptr;
    for (const auto& p : c.points)
      if (p.branch == 0 && (!best || std::abs(p.eps - eps) < std::abs(best->eps - eps))) best = &p;
    return *best;
  };
  // Each order's fixed point at exactly (Omega, eps): Newton on its model (the study's, truncated from the O(7) one as
  // the study does) from that order's curve point nearest eps; its output amplitude and the O(7) state.
  const auto start = [&](int order, double eps) {
    if (eps != kEps) return point_near(curve_of(order), eps).state;
    const auto& crossings = curve_of(order).at_study_eps;
    return std::max_element(crossings.begin(), crossings.end(), [](const auto& a, const auto& b) {
             return a.state.norm() < b.state.norm();
           })->state;
  };
  const auto rom_at = [&](int order, double eps, Eigen::VectorXd* state) {
    const ForcedDynamics model = (order == 7 ? *r.forced_model : r.forced_model->truncated(order, order - 1)).with_eps(eps);
    Eigen::VectorXd x = start(order, eps);
    for (int it = 0; it < 30; ++it)
      x -= model.dynamics().jacobian(x, omega, eps).partialPivLu().solve(model.dynamics().vector_field(x, omega, eps));
    EXPECT_LT(model.dynamics().vector_field(x, omega, eps).norm(), 1e-12 * omega * x.norm()) << "order " << order;
    if (state) *state = x;
    return model.amplitudes(x, omega)(0);
  };
  ShootingOptions so;
  so.solver = ShootingSolver::dense;
  so.defect_tolerance = 1e-10;
  for (const double eps : {eps_max, kEps}) {
    Eigen::VectorXd x7;
    const double a7 = rom_at(7, eps, &x7);
    const FullModelShooting full(s.system, PeriodicLoad::cosine(s.system.actuators.col(0), eps), so);
    Eigen::VectorXd x0, v0;
    r.forced_model->with_eps(eps).full_state(*s.study.builder, x7, omega, x0, v0);
    const FullModelOrbit orbit = full.orbit(x0, v0, omega, 0);
    ASSERT_TRUE(orbit.converged) << orbit.message;
    EXPECT_LT(orbit.defect, 1e-9);
    EXPECT_TRUE(orbit.stable);
    const double a3 = rom_at(3, eps, nullptr), a5 = rom_at(5, eps, nullptr);
    const double e3 = std::abs(a3 - orbit.amplitude) / orbit.amplitude, e5 = std::abs(a5 - orbit.amplitude) / orbit.amplitude,
                 e7 = std::abs(a7 - orbit.amplitude) / orbit.amplitude;
    std::printf("Duffing curve at %.4f w1, eps %.4g: full model |x0| %.6f (defect %.1e); relative errors O(3) %.2e, O(5) %.2e, O(7) %.2e\n",
                ratio, eps, orbit.amplitude, orbit.defect, e3, e5, e7);
    EXPECT_LT(e5, e3) << "eps " << eps;
    EXPECT_LT(e7, e5) << "eps " << eps;
    EXPECT_LT(e7, std::abs(a3 - a7) / orbit.amplitude) << "eps " << eps;
  }
}

TEST(StudyAmplitude, DuffingCurveIsTheNormalFormsClosedForm) {
  // With the O(eps) part to p^1 at order 3 R1 keeps the load's p^0 term alone (no degree-1 term is resonant), and
  // the rotated field of the 2-D normal form is w' = (lambda - i Omega) w + gamma |w|^2 w + eps f(Omega): at a fixed
  // point eps |f| = |w| |mu + gamma s| with mu = lambda - i Omega, s = |w|^2. So along the curve
  //   eps(s) = sqrt(s) |mu + gamma s| / |f|,
  // and its folds are the stationary points of eps^2 |f|^2 = s |mu + gamma s|^2, the roots s of
  //   3 |gamma|^2 s^2 + 4 Re(mu conj(gamma)) s + |mu|^2 = 0.
  Study& s = duffing_study();
  const double ratio = 1.03;
  const ReducedDynamicsStudy r = study_reduced_dynamics(s.system, s.spectrum, s.study, duffing_options(1, ratio));
  ASSERT_TRUE(r.forced_model);
  const ForcedDynamics& model = *r.forced_model;
  const double omega = ratio * r.master_frequency;
  // The coefficients as the code's normal form has them.
  cd lambda = 0, gamma = 0, force = 0;
  int others = 0;
  for (const ResonantMonomial& t : model.form().monomials) {
    if (t.exponents == std::vector<int>{1, 0}) lambda += t.coefficient;
    else if (t.exponents == std::vector<int>{2, 1}) gamma += t.coefficient;
    else ++others;
  }
  for (const ForcingMonomial& t : model.form().forcing) {
    if (t.exponents == std::vector<int>{0, 0} && t.harmonic == 1) force += t.coefficient.value(omega);
    else ++others;
  }
  ASSERT_EQ(others, 0) << "the order-3 normal form has terms beyond lambda q, gamma |q|^2 q and the p^0 forcing";
  ASSERT_GT(std::abs(gamma), 0);
  const cd mu = lambda - cd(0, omega);
  const auto eps_of = [&](double s2) { return std::sqrt(s2) * std::abs(mu + gamma * s2) / std::abs(force); };

  ASSERT_EQ(r.amplitude_curves.size(), 1u);
  const auto& curve = r.amplitude_curves[0];
  // Each point: the continuation's corrector leaves ||F|| <= 1e-10 Omega_ref U (its scaled residual tolerance), which
  // moves eps by <= 1e-10 Omega_ref U / |f|; relative to eps that is <= 1e-8 wherever |w| >= 1e-2 U (below, the first
  // points near eps = 0, the bound is checked absolutely).
  const double U = model.with_eps(2.5 * kEps).linear_scale(), reference = model.omega_reference();
  for (const auto& p : curve.points) {
    const double s2 = p.state.squaredNorm();
    EXPECT_LE(std::abs(eps_of(s2) - p.eps), std::max(1e-8 * p.eps, 2e-10 * reference * U / std::abs(force))) << "at eps = " << p.eps;
  }
  // The folds: the quadratic's two positive roots. The bisection stops within 1e-10 in arclength of (w / U, eps /
  // eps_max), so |w| is within 1e-10 U of the fold and s within 2 |w| 1e-10 U; eps is stationary there, so its error is
  // second order (the corrector's residual bounds it as above).
  const double qa = 3 * std::norm(gamma), qb = 4 * (mu * std::conj(gamma)).real(), qc = std::norm(mu);
  const double disc = qb * qb - 4 * qa * qc;
  ASSERT_GT(disc, 0) << "no folds in eps at Omega = " << ratio << " w1";
  std::vector<double> roots{(-qb - std::sqrt(disc)) / (2 * qa), (-qb + std::sqrt(disc)) / (2 * qa)};
  ASSERT_GT(roots[0], 0);
  std::vector<const ReducedDynamicsStudy::AmplitudeBifurcation*> folds;
  for (const auto& e : curve.bifurcations)
    if (e.type == BifurcationType::fold) folds.push_back(&e);
  ASSERT_EQ(folds.size(), 2u);
  std::sort(folds.begin(), folds.end(), [](auto* a, auto* b) { return a->state.norm() < b->state.norm(); });
  for (std::size_t k = 0; k < 2; ++k) {
    const double s2 = folds[k]->state.squaredNorm();
    EXPECT_LE(std::abs(s2 - roots[k]), 2 * std::sqrt(roots[k]) * 1e-10 * U + 1e-12 * roots[k]) << "fold " << k;
    EXPECT_LE(std::abs(folds[k]->eps - eps_of(roots[k])), 1e-8 * folds[k]->eps) << "fold " << k;
  }
  // The upper fold in |w| is at the lower eps (the jump up), the lower at the higher eps (the jump down).
  EXPECT_LT(folds[1]->eps, folds[0]->eps);
}


TEST(StudyAmplitude, OneToOnePairCurveHoldsTheOmegaResponsesPoints) {
  MechanicalSystem one_to_one = fixtures::one_to_one_masses();
  one_to_one.amplitude_scale = 0.1;
  Study s(std::move(one_to_one), {0, 1}, 3);
  const double eps = 0.05, ratio = 0.99691;
  ReducedDynamicsOptions ro;
  ro.orders = {3};
  ro.forcing = StudyForcing{s.system.actuators.col(0), "load", eps, 1, 0.95, 1.06};
  ro.forcing->amplitude_curves = {AmplitudeCurve{ratio, 3 * eps}};
  const ReducedDynamicsStudy r = study_reduced_dynamics(s.system, s.spectrum, s.study, ro);
  ASSERT_TRUE(r.multimode);
  ASSERT_TRUE(r.forced_model);
  ASSERT_EQ(r.amplitude_curves.size(), 1u);
  const auto& curve = r.amplitude_curves[0];
  const ForcedDynamics& model = *r.forced_model;
  const double omega = ratio * r.master_frequency;
  for (const std::string& w : curve.warnings) ADD_FAILURE() << w;
  ASSERT_FALSE(curve.points.empty());
  // Every point a fixed point at its eps (the corrector's 1e-10 relative residual), with both pairs' amplitudes.
  const double U = model.with_eps(3 * eps).linear_scale();
  for (const auto& p : curve.points) {
    EXPECT_LT(model.dynamics().vector_field(p.state, omega, p.eps).norm(), 1e-9 * omega * U) << "at eps = " << p.eps;
    EXPECT_EQ(p.masters.size(), 2);
    EXPECT_EQ(p.outputs.size(), 2);
  }
  // Near eps = 0 the curve is the series x = eps x1 + eps^3 x3 + O(eps^5): the order-3 normal form of a 1:1 pair has
  // linear and cubic terms N3 only (no quadratic one is resonant), and its O(eps) part terms of degree 0 and 2 (F0, F2;
  // none of degree 1 is resonant with a load of harmonic 1), so
  //   J0 x1 = -F0,   J0 x3 = -(N3(x1) + F2(x1)),   N3(x) = F(x, 0) - J0 x,   F2(x) = dF/deps(x) - F0.
  // Where the cubic term is small (|eps^3 x3| <= 1e-2 |eps x1|) the next one is ~1e-2 of it; 0.1 |eps^3 x3| leaves a
  // factor 10 for its coefficient, and |eps^3 x3| >= 1e-6 |x| keeps the corrector's 1e-10 U far below it.
  const RotatingDynamics& f = model.dynamics();
  const Eigen::VectorXd zero = Eigen::VectorXd::Zero(4);
  const auto J0 = f.jacobian(zero, omega, 0).partialPivLu();
  const Eigen::VectorXd F0 = f.d_epsilon(zero, omega);
  const Eigen::VectorXd x1 = -J0.solve(F0);
  const Eigen::VectorXd x3 = -J0.solve(Eigen::VectorXd(f.vector_field(x1, omega, 0) - f.jacobian(zero, omega, 0) * x1 + f.d_epsilon(x1, omega) - F0));
  int series = 0;
  double previous = -1;
  for (const auto& p : curve.points) {
    if (p.branch != 0 || p.eps < previous) break;  // the start of branch 0, up to its first fold in eps
    previous = p.eps;
    const double e = p.eps, cubic = std::pow(e, 3) * x3.norm();
    if (e <= 0 || cubic > 1e-2 * e * x1.norm() || cubic < 1e-6 * p.state.norm()) continue;
    EXPECT_LT((p.state - e * x1 - std::pow(e, 3) * x3).norm(), 0.1 * cubic) << "at eps = " << e;
    ++series;
  }
  EXPECT_GT(series, 0);
  // Stability changes only across a located bifurcation of the same branch, in that segment.
  for (std::size_t k = 0, in_branch = 0; k + 1 < curve.points.size(); ++k, ++in_branch) {
    const auto &a = curve.points[k], &b = curve.points[k + 1];
    if (a.branch != b.branch) {
      in_branch = static_cast<std::size_t>(-1);
      continue;
    }
    if (a.stable == b.stable) continue;
    bool located = false;
    for (const auto& e : curve.bifurcations) located |= e.branch == a.branch && e.segment == static_cast<int>(in_branch);
    EXPECT_TRUE(located) << "stability changes between eps = " << a.eps << " and " << b.eps << " without a bifurcation";
  }
  // At the study's eps the curve holds every fixed point of the Omega-response at this Omega: three here, between the
  // Omega-response's two folds (0.99688 and 0.99694 w1, the 1:1 pair's softening peak), all on the branch from the
  // linear response, which folds twice in eps around the study's eps.
  const std::vector<Eigen::VectorXd> frc = omega_response_at(model, r.multi_frc, 3, omega);
  ASSERT_EQ(frc.size(), 3u);
  expect_same_points(frc, curve.at_study_eps, 1e-8);
  for (const auto& p : curve.at_study_eps) EXPECT_EQ(p.branch, 0);
  std::vector<double> folds;
  for (const auto& e : curve.bifurcations)
    if (e.type == BifurcationType::fold && e.branch == 0) folds.push_back(e.eps);
  ASSERT_EQ(folds.size(), 2u);
  EXPECT_LT(std::min(folds[0], folds[1]), eps);
  EXPECT_GT(std::max(folds[0], folds[1]), eps);
}

TEST(StudyAmplitude, BadCurvesNameTheKey) {
  Study& s = duffing_study();
  const auto expect_error = [&](AmplitudeCurve c, int K, const std::string& key, const std::string& expected) {
    ReducedDynamicsOptions ro = duffing_options(K, 1.0);
    ro.forcing->amplitude_curves = {AmplitudeCurve{1.0, kEps}, c};
    ro.where = "case: ssm";
    try {
      (void)study_reduced_dynamics(s.system, s.spectrum, s.study, ro);
      ADD_FAILURE() << key << " accepted";
    } catch (const Error& e) {
      EXPECT_THAT(e.what(), HasSubstr("case: ssm.forcing." + key));
      EXPECT_THAT(e.what(), HasSubstr(expected));
    }
  };
  expect_error({1.2, kEps}, -1, "amplitude_curves[1].omega", "omega_range [0.95, 1.1]");
  expect_error({0.9, kEps}, -1, "amplitude_curves[1].omega", "omega_range");
  expect_error({std::nan(""), kEps}, -1, "amplitude_curves[1].omega", "omega_range");
  expect_error({1.0, 0}, -1, "amplitude_curves[1].eps_max", "> 0");
  expect_error({1.0, -1}, -1, "amplitude_curves[1].eps_max", "> 0");
  expect_error({1.0, INFINITY}, -1, "amplitude_curves[1].eps_max", "finite");
  expect_error({1.0, kEps, 0}, -1, "amplitude_curves[1].max_step", "> 0");
  expect_error({1.0, kEps, 0.01, 0}, -1, "amplitude_curves[1].max_points", ">= 1");
  // The level-set sweep of a 2-D SSM at nonautonomous order 0 builds no rotated model to continue.
  expect_error({1.0, kEps}, 0, "amplitude_curves", "nonautonomous_order > 0");
  // Nor the superharmonic study, which builds another model.
  ReducedDynamicsOptions ro = duffing_options(-1, 1.0);
  ro.forcing->superharmonic = 3;
  ro.where = "case: ssm";
  try {
    (void)study_reduced_dynamics(s.system, s.spectrum, s.study, ro);
    ADD_FAILURE() << "amplitude curves with superharmonic accepted";
  } catch (const Error& e) {
    EXPECT_THAT(e.what(), HasSubstr("case: ssm.forcing.amplitude_curves = 1 curve(s): none with superharmonic"));
  }
}

}  // namespace
}  // namespace ssmkit::ssm
