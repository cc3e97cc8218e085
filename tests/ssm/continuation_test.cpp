// Pseudo-arclength continuation (ssm/continuation.hpp) on cases with closed-form answers:
//  - the averaged (slow-flow) forced response of a Duffing oscillator: its amplitude-frequency relation,
//    its two folds, the stability of its three branches (trace and determinant of the Jacobian);
//  - two Duffing oscillators in 1:1 resonance with symmetric cubic coupling: the in-phase and the
//    single-mode branches (each a Duffing relation) and their pitchforks, and the branch born there;
//  - two Duffing oscillators in 1:3 resonance through a coupling potential x1^3 x2: the two scalar
//    relations its fixed points satisfy, its two Hopf points (the critical pair on the imaginary axis
//    to the bracket), and its uncoupled limit (Duffing's relation and folds);
//  - the Brusselator's Hopf point, and a neutral saddle that must not be reported as one;
//  - an isola (a circle) found by seeding, next to a known branch, with its folds;
//  - a start that does not converge and a leg that cannot go on: outcomes in the summary, not throws;
//  - bad input.
//
// The slow flows. An oscillator x'' + 2 zeta w x' + w^2 x + N(x, ...) = F cos(r Omega t) answers at
// r Omega: x = Re(z e^{i r Omega t}). Van der Pol's averaging over the period (x' = Re(i r Omega z e^{i r Omega t}),
// z' slow) gives, with g the e^{i r Omega t} coefficient of what is left of the equation,
//   z' = -(i / (2 r Omega)) g,   g = ((r Omega)^2 - w^2 - 2 i zeta w r Omega) z - N_r(z) + F,
// N_r the e^{i r Omega t} coefficient of N(Re(z_1 e^{i r_1 Omega t}), ...) (as Re(N_r e^{i r Omega t})):
// x^3 gives (3/4)|z|^2 z at r; x1 x2^2 (both at r) gives (1/4)(2 |z2|^2 z1 + z2^2 conj z1); at r_1 = 1,
// r_2 = 3, x1^2 x2 gives (1/4) conj(z1)^2 z2 at 1 and x1^3 gives (1/4) z1^3 at 3. The unknowns are
// u = (Re z_1, Im z_1, ...), the parameter mu = Omega.
#include <ssmkit/ssm/continuation.hpp>

#include <ssmkit/core/error.hpp>

#include "../error_message.hpp"
#include "averaged_duffing.hpp"

#include <Eigen/Eigenvalues>
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <complex>
#include <functional>
#include <numbers>
#include <vector>

namespace {

using cd = std::complex<double>;
using Eigen::MatrixXd;
using Eigen::VectorXcd;
using Eigen::VectorXd;
using ssmkit::ssm::BifurcationType;
using ssmkit::ssm::ContinuationBranch;
using ssmkit::ssm::ContinuationOptions;
using ssmkit::ssm::ContinuationProblem;
using ssmkit::ssm::ContinuationStop;
using ssmkit::testing::error_of;
using ::testing::HasSubstr;

// The nonlinear part of a slow flow: N_r(z) per row, and its Wirtinger derivatives dN_j/dz_k, dN_j/dconj(z_k).
struct Nonlinearity {
  VectorXcd value;
  Eigen::MatrixXcd dz, dzbar;
};

// z_j' = -(i / (2 r_j Omega)) g_j(z, Omega) in real coordinates, with its analytic Jacobian.
struct SlowFlow {
  std::vector<int> ratio;         // r_j
  std::vector<double> w, zeta;    // w_j, zeta_j
  std::vector<cd> force;          // F_j
  std::function<Nonlinearity(const VectorXcd&)> nonlinearity;

  [[nodiscard]] int modes() const { return static_cast<int>(ratio.size()); }

  static VectorXcd complex_of(const VectorXd& u) {
    VectorXcd z(u.size() / 2);
    for (Eigen::Index j = 0; j < z.size(); ++j) z(j) = {u(2 * j), u(2 * j + 1)};
    return z;
  }

  [[nodiscard]] cd linear(int j, double omega) const {
    const double ro = ratio[j] * omega;
    return {ro * ro - w[j] * w[j], -2 * zeta[j] * w[j] * ro};
  }

  [[nodiscard]] VectorXcd g(const VectorXcd& z, double omega) const {
    const Nonlinearity nl = nonlinearity(z);
    VectorXcd out(modes());
    for (int j = 0; j < modes(); ++j) out(j) = linear(j, omega) * z(j) - nl.value(j) + force[j];
    return out;
  }

  [[nodiscard]] VectorXd residual(const VectorXd& u, double omega) const {
    const VectorXcd gz = g(complex_of(u), omega);
    VectorXd f(u.size());
    for (int j = 0; j < modes(); ++j) {
      const cd fj = cd(0, -1) / (2.0 * ratio[j] * omega) * gz(j);
      f(2 * j) = fj.real();
      f(2 * j + 1) = fj.imag();
    }
    return f;
  }

  [[nodiscard]] MatrixXd jacobian(const VectorXd& u, double omega) const {
    const VectorXcd z = complex_of(u);
    const Nonlinearity nl = nonlinearity(z);
    const VectorXcd gz = g(z, omega);
    const int m = modes();
    MatrixXd jac = MatrixXd::Zero(2 * m, 2 * m + 1);
    for (int j = 0; j < m; ++j) {
      const cd scale = cd(0, -1) / (2.0 * ratio[j] * omega);
      for (int k = 0; k < m; ++k) {
        const cd dz = scale * ((j == k ? linear(j, omega) : cd(0)) - nl.dz(j, k));
        const cd dzbar = scale * (-nl.dzbar(j, k));
        const cd dx = dz + dzbar, dy = cd(0, 1) * (dz - dzbar);  // z_k = x + i y
        jac(2 * j, 2 * k) = dx.real();
        jac(2 * j + 1, 2 * k) = dx.imag();
        jac(2 * j, 2 * k + 1) = dy.real();
        jac(2 * j + 1, 2 * k + 1) = dy.imag();
      }
      const double r = ratio[j];
      const cd dg = cd(2 * r * r * omega, -2 * zeta[j] * w[j] * r) * z(j);
      const cd df = -scale / omega * gz(j) + scale * dg;
      jac(2 * j, 2 * m) = df.real();
      jac(2 * j + 1, 2 * m) = df.imag();
    }
    return jac;
  }

  [[nodiscard]] ContinuationProblem problem() const {
    return {[this](const VectorXd& u, double mu) { return residual(u, mu); },
            [this](const VectorXd& u, double mu) { return jacobian(u, mu); }};
  }
};

// The Jacobian of a fixture against central differences: the closed-form checks of eigenvalues below rest on it.
double jacobian_defect(const ContinuationProblem& p, const VectorXd& u, double mu) {
  const MatrixXd j = p.jacobian(u, mu);
  MatrixXd fd(j.rows(), j.cols());
  const double h = 1e-6;
  for (Eigen::Index k = 0; k <= u.size(); ++k) {
    VectorXd up = u, um = u;
    double mp = mu, mm = mu;
    if (k < u.size()) {
      up(k) += h;
      um(k) -= h;
    } else {
      mp += h;
      mm -= h;
    }
    fd.col(k) = (p.residual(up, mp) - p.residual(um, mm)) / (2 * h);
  }
  return (fd - j).lpNorm<Eigen::Infinity>() / j.lpNorm<Eigen::Infinity>();
}

// The Duffing oscillator's slow flow (N_1 = c |z|^2 z) and its closed form (averaged_duffing.hpp).
using Duffing = ssmkit::testing::AveragedDuffing;
using ssmkit::testing::roots_along;

SlowFlow duffing_flow(const Duffing& d) {
  SlowFlow f;
  f.ratio = {1};
  f.w = {d.w};
  f.zeta = {d.zeta};
  f.force = {d.force};
  const double c = d.c;
  f.nonlinearity = [c](const VectorXcd& z) {
    Nonlinearity nl{VectorXcd(1), Eigen::MatrixXcd(1, 1), Eigen::MatrixXcd(1, 1)};
    nl.value(0) = c * std::norm(z(0)) * z(0);
    nl.dz(0, 0) = 2 * c * std::norm(z(0));
    nl.dzbar(0, 0) = c * z(0) * z(0);
    return nl;
  };
  return f;
}

ContinuationOptions duffing_options() {
  ContinuationOptions o;
  o.mu_min = 0.8;
  o.mu_max = 1.3;
  o.initial_step = 1e-3;
  o.max_step = 2e-2;
  o.residual_tolerance = 1e-13;
  o.step_tolerance = 1e-11;
  o.event_tolerance = 1e-10;
  return o;
}

// Every point against G = 0 and its stability against trace and determinant. Newton stops at
// ||F||_inf <= 1e-13 after an update of <= 1e-11 (its error then ~1e-22 by quadratic convergence), so
// each point is a fixed point to ~1e-13 / |J| ~ 1e-12 in (u, Omega): G / F^2 then holds to ~1e-9 (its
// gradient in (a, X) times 1e-12, over F^2 = 4e-4), and the eigenvalues to rounding (~1e-15 of |J|).
void check_duffing_points(const Duffing& d, const ContinuationBranch& branch, double& worst_relation,
                          double& worst_trace, double& worst_det) {
  for (const auto& p : branch.points) {
    const double a = p.u.squaredNorm(), x = p.mu * p.mu;
    worst_relation = std::max(worst_relation, std::abs(d.G(a, x)) / (d.force * d.force));
    const cd sum = p.eigenvalues.sum(), product = p.eigenvalues.prod();
    worst_trace = std::max(worst_trace, std::abs(sum - cd(-2 * d.zeta * d.w)) / (2 * d.zeta * d.w));
    const double det = d.G_a(a, x) / (4 * x);
    worst_det = std::max(worst_det, std::abs(product - det) / (2 * d.zeta * d.w * 2 * d.zeta * d.w));
    EXPECT_EQ(p.stable, d.G_a(a, x) > 0) << "Omega = " << p.mu << ", G_a = " << d.G_a(a, x);
  }
}

TEST(Continuation, DuffingForcedResponseMatchesTheAveragedClosedForm) {
  const Duffing d;
  const SlowFlow flow = duffing_flow(d);
  const ContinuationProblem problem = flow.problem();
  EXPECT_LT(jacobian_defect(problem, VectorXd::Constant(2, 0.3), 1.05), 1e-8);  // central differences: O(h^2)

  const auto expected = d.folds(1e-4, 1.0);  // closed form, largest amplitude first
  ASSERT_EQ(expected.size(), 2U);

  // From the linear response at the low end of the range, forward to its high end.
  ContinuationOptions o = duffing_options();
  o.direction = ssmkit::ssm::ContinuationDirection::forward;
  const cd z0 = -d.force / flow.linear(0, o.mu_min);
  const ContinuationBranch up = ssmkit::ssm::continue_branch(problem, VectorXd{{z0.real(), z0.imag()}}, o.mu_min, o);
  ASSERT_TRUE(up.summary.start_converged) << up.summary.message;
  EXPECT_EQ(up.summary.forward.stop, ContinuationStop::parameter_bound) << up.summary.message;
  EXPECT_EQ(up.summary.backward.stop, ContinuationStop::not_run);
  EXPECT_EQ(up.points.back().mu, o.mu_max);
  double relation = 0, trace = 0, det = 0;
  check_duffing_points(d, up, relation, trace, det);
  EXPECT_LT(relation, 1e-9);
  EXPECT_LT(trace, 1e-12);
  EXPECT_LT(det, 1e-12);
  std::printf("duffing forward: %zu points, max |G|/F^2 = %.2e, trace error %.2e, det error %.2e\n",
              up.points.size(), relation, trace, det);

  // Both folds, each within event_tolerance (arclength, w = 1) of the closed form in Omega and in amplitude.
  std::vector<double> fold_omegas;
  for (const auto& b : up.bifurcations) {
    EXPECT_EQ(b.type, BifurcationType::fold);
    EXPECT_TRUE(b.located);
    EXPECT_LE(b.bracket, o.event_tolerance);
    fold_omegas.push_back(b.mu);
  }
  ASSERT_EQ(up.bifurcations.size(), 2U);
  // Hardening: the upper fold (larger amplitude, larger Omega) comes first along the branch.
  for (int k = 0; k < 2; ++k) {
    const auto& b = up.bifurcations[static_cast<std::size_t>(k)];
    const double omega_err = std::abs(b.mu - std::sqrt(expected[k][1]));
    const double amp_err = std::abs(b.u.norm() - std::sqrt(expected[k][0]));
    std::printf("fold %d: Omega = %.15f (closed form %.15f, error %.2e), amplitude error %.2e, bracket %.2e\n", k,
                b.mu, std::sqrt(expected[k][1]), omega_err, amp_err, b.bracket);
    EXPECT_LE(omega_err, o.event_tolerance);
    EXPECT_LE(amp_err, o.event_tolerance);
  }
  // Between the folds (along the branch) every point is unstable, elsewhere stable: the middle branch.
  for (std::size_t k = 0; k < up.points.size(); ++k) {
    const bool middle = static_cast<int>(k) > up.bifurcations[0].segment && static_cast<int>(k) <= up.bifurcations[1].segment;
    EXPECT_EQ(up.points[k].stable, !middle) << k;
  }

  // From a point of the middle branch, both directions: the legs reach both ends through one fold each.
  const double a_mid = 0.5 * (expected[0][0] + expected[1][0]);
  const std::array<double, 2> roots = d.X_of(a_mid);
  // The middle branch is the root of G = 0 with G_a < 0.
  const double x_mid = d.G_a(a_mid, roots[0]) < 0 ? roots[0] : roots[1];
  ASSERT_LT(d.G_a(a_mid, x_mid), 0);
  const double omega_mid = std::sqrt(x_mid);
  const cd z_mid = -d.force / (flow.linear(0, omega_mid) - d.c * a_mid);  // g = 0 solved for z at |z|^2 = a_mid
  ContinuationOptions both = duffing_options();
  const ContinuationBranch mid = ssmkit::ssm::continue_branch(problem, VectorXd{{z_mid.real(), z_mid.imag()}}, omega_mid, both);
  ASSERT_TRUE(mid.summary.start_converged) << mid.summary.message;
  EXPECT_FALSE(mid.points[static_cast<std::size_t>(mid.start_index)].stable);
  EXPECT_EQ(mid.summary.forward.stop, ContinuationStop::parameter_bound);
  EXPECT_EQ(mid.summary.backward.stop, ContinuationStop::parameter_bound);
  // On the middle branch the amplitude grows with Omega: the forward leg meets the upper fold and returns
  // along the large-amplitude branch to the low end; the backward leg meets the lower fold and leaves along
  // the small-amplitude branch to the high end.
  EXPECT_EQ(mid.points.back().mu, both.mu_min);
  EXPECT_EQ(mid.points.front().mu, both.mu_max);
  EXPECT_GT(mid.points.back().u.norm(), mid.points.front().u.norm());
  relation = trace = det = 0;
  check_duffing_points(d, mid, relation, trace, det);
  EXPECT_LT(relation, 1e-9);
  ASSERT_EQ(mid.bifurcations.size(), 2U);
  for (const auto& b : mid.bifurcations) {
    const double e = std::min(std::abs(b.mu - std::sqrt(expected[0][1])), std::abs(b.mu - std::sqrt(expected[1][1])));
    EXPECT_LE(e, both.event_tolerance) << b.mu;
  }
  // Arclength increases along the assembled branch, and tangents point along it.
  for (std::size_t k = 1; k < mid.points.size(); ++k) {
    EXPECT_GT(mid.points[k].arclength, mid.points[k - 1].arclength);
    VectorXd chord(3);
    chord << mid.points[k].u - mid.points[k - 1].u, mid.points[k].mu - mid.points[k - 1].mu;
    EXPECT_GT(chord.dot(mid.points[k].tangent), 0);
  }
}

// Two identical Duffing oscillators in 1:1 resonance with the coupling potential (beta / 2) x1^2 x2^2:
//   x1'' + 2 zeta w x1' + w^2 x1 + gamma x1^3 + beta x1 x2^2 = F1 cos(Omega t), and 1 <-> 2,
// N_1 = c_g |z1|^2 z1 + (beta / 4)(2 |z2|^2 z1 + z2^2 conj z1), c_g = 3 gamma / 4.
struct CoupledOneToOne {
  double w = 1, zeta = 0.02, gamma = 1, beta = 0.5;
  cd f1 = 0.02, f2 = 0.02;

  [[nodiscard]] double c_g() const { return 0.75 * gamma; }
  [[nodiscard]] double c_s() const { return 0.75 * (gamma + beta); }  // in-phase z1 = z2: N = c_s |z|^2 z
  [[nodiscard]] double c_a() const { return 0.25 * (3 * gamma - beta); }  // antisymmetric perturbation's cubic

  [[nodiscard]] SlowFlow flow() const {
    SlowFlow f;
    f.ratio = {1, 1};
    f.w = {w, w};
    f.zeta = {zeta, zeta};
    f.force = {f1, f2};
    const double cg = c_g(), b4 = 0.25 * beta;
    f.nonlinearity = [cg, b4](const VectorXcd& z) {
      Nonlinearity nl{VectorXcd(2), Eigen::MatrixXcd(2, 2), Eigen::MatrixXcd(2, 2)};
      for (int j = 0; j < 2; ++j) {
        const int k = 1 - j;
        const cd a = z(j), b = z(k);
        nl.value(j) = cg * std::norm(a) * a + b4 * (2.0 * std::norm(b) * a + b * b * std::conj(a));
        nl.dz(j, j) = 2 * cg * std::norm(a) + 2 * b4 * std::norm(b);
        nl.dzbar(j, j) = cg * a * a + b4 * b * b;
        nl.dz(j, k) = 2 * b4 * (std::conj(b) * a + b * std::conj(a));
        nl.dzbar(j, k) = 2 * b4 * b * a;
      }
      return nl;
    };
    return f;
  }
};

// Stability changes along a branch only across a segment holding a fold, branch point or Hopf point:
// otherwise a bifurcation went undetected.
// from_branch_point: the start is a branch point (an eigenvalue 0: its flag is rounding's), so the segments
// touching it are not checked.
void check_stability_changes(const ContinuationBranch& branch, bool from_branch_point = false) {
  for (std::size_t k = 1; k < branch.points.size(); ++k) {
    if (branch.points[k].stable == branch.points[k - 1].stable) continue;
    const auto start = static_cast<std::size_t>(branch.start_index);
    if (from_branch_point && (k == start || k - 1 == start)) continue;
    const bool explained = std::any_of(branch.bifurcations.begin(), branch.bifurcations.end(),
                                       [&](const auto& b) { return b.segment == static_cast<int>(k) - 1; });
    EXPECT_TRUE(explained) << "stability changes between points " << k - 1 << " and " << k << " (Omega = "
                           << branch.points[k].mu << ") with no bifurcation between them";
  }
}

// A perturbation w of a fixed point z (|z|^2 = a) obeying w' = -(i / (2 Omega)) (p w + q conj w) with
// p = Omega^2 - w^2 - 2 i zeta w Omega - k_p a and |q| = k_q a: its 2x2 block has trace -2 zeta w and
// determinant H / (4 Omega^2), H = |p|^2 - |q|^2 = (X - w^2 - k_p a)^2 + 4 zeta^2 w^2 X - k_q^2 a^2;
// H = 0 is where the perturbation's eigenvalue crosses 0 (a branch point), quadratic in X.
struct Perturbation {
  double w = 1, zeta = 0.02, kp = 0, kq = 0;
  [[nodiscard]] double H(double a, double x) const {
    const double d = x - w * w - kp * a;
    return d * d + 4 * zeta * zeta * w * w * x - kq * kq * a * a;
  }
  [[nodiscard]] std::array<double, 2> X_of(double a) const {
    const double p = w * w + kp * a, q = 2 * zeta * zeta * w * w;
    const double disc = (p - q) * (p - q) - p * p + kq * kq * a * a;
    if (disc < 0) return {NAN, NAN};
    return {p - q - std::sqrt(disc), p - q + std::sqrt(disc)};
  }
};

// Fixed points of an invariant Duffing-like subspace of a coupled system (mode amplitude^2 a, Omega^2 = X)
// against the closed form, with the eigenvalues of the in-subspace block (G) and the transverse block (H):
// 4 eigenvalues summing to -4 zeta w with product G_a H / (16 X^2), stable iff G_a > 0 and H > 0.
// Tolerances as in check_duffing_points.
void check_subspace_points(const Duffing& d, const Perturbation& t, const ContinuationBranch& branch,
                           const std::function<double(const VectorXd&)>& amplitude2, double& worst_relation,
                           double& worst_product) {
  for (const auto& p : branch.points) {
    const double a = amplitude2(p.u), x = p.mu * p.mu;
    worst_relation = std::max(worst_relation, std::abs(d.G(a, x)) / (d.force * d.force));
    // Rounding moves each eigenvalue by ~eps |J| (times the eigenvector condition): the product by ~4 eps max|lambda|^4.
    const double scale = std::pow(p.eigenvalues.cwiseAbs().maxCoeff(), 4);
    worst_product = std::max(worst_product, std::abs(p.eigenvalues.prod() - cd(d.G_a(a, x) * t.H(a, x) / (16 * x * x))) / scale);
    EXPECT_NEAR(p.eigenvalues.sum().real(), -4 * d.zeta * d.w, 1e-13);
    EXPECT_EQ(p.stable, d.G_a(a, x) > 0 && t.H(a, x) > 0) << "Omega = " << p.mu;
  }
}

// The solutions (a, X) of G = 0 with H = 0 for a in (a_lo, a_hi), ascending in Omega.
std::vector<std::array<double, 2>> branch_points_of(const Duffing& d, const Perturbation& t, double a_hi) {
  auto bps = roots_along([&](double a, double x) { return d.G(a, x); }, [&](double a) { return t.X_of(a); }, 1e-4, a_hi);
  std::sort(bps.begin(), bps.end(), [](const auto& p, const auto& q) { return p[1] < q[1]; });
  return bps;
}

TEST(Continuation, OneToOneInPhaseBranchItsPitchforksAndTheBranchBetweenThem) {
  // F1 = F2: z1 = z2 = z is invariant and is Duffing's slow flow with c_s = 3 (gamma + beta) / 4. An
  // antisymmetric perturbation (z1, z2) = (z + w, z - w) linearises N_1 - N_2 to c_a (2 |z|^2 w + z^2 conj w),
  // c_a = (3 gamma - beta) / 4: k_p = 2 c_a, k_q = c_a above. Where H = 0 on the in-phase branch the exchange
  // symmetry breaks in a pitchfork.
  const CoupledOneToOne sys;
  const SlowFlow flow = sys.flow();
  const ContinuationProblem problem = flow.problem();
  EXPECT_LT(jacobian_defect(problem, VectorXd{{0.3, -0.1, 0.2, 0.25}}, 1.05), 1e-8);
  const Duffing in_phase_form{sys.w, sys.zeta, sys.c_s(), sys.f1.real()};
  const Perturbation antisymmetric{sys.w, sys.zeta, 2 * sys.c_a(), sys.c_a()};
  const auto expected_bps = branch_points_of(in_phase_form, antisymmetric, 1.0);
  ASSERT_EQ(expected_bps.size(), 2U);

  ContinuationOptions o = duffing_options();
  o.mu_min = 0.8;
  o.mu_max = 1.4;
  const cd z0 = -sys.f1 / flow.linear(0, o.mu_min);
  const ContinuationBranch in_phase =
      ssmkit::ssm::continue_branch(problem, VectorXd{{z0.real(), z0.imag(), z0.real(), z0.imag()}}, o.mu_min, o);
  ASSERT_TRUE(in_phase.summary.start_converged);
  EXPECT_EQ(in_phase.summary.forward.stop, ContinuationStop::parameter_bound) << in_phase.summary.message;
  double relation = 0, product = 0, asymmetry = 0;
  check_subspace_points(in_phase_form, antisymmetric, in_phase, [](const VectorXd& u) { return u.head(2).squaredNorm(); },
                        relation, product);
  for (const auto& p : in_phase.points) asymmetry = std::max(asymmetry, (p.u.head(2) - p.u.tail(2)).norm());
  std::printf("in-phase: %zu points, max |G|/F^2 = %.2e, eigenvalue product error %.2e, max |z1 - z2| = %.2e\n",
              in_phase.points.size(), relation, product, asymmetry);
  EXPECT_LT(relation, 1e-9);
  EXPECT_LT(product, 1e-12);
  EXPECT_LT(asymmetry, 1e-12);  // the Newton updates keep the symmetric subspace to rounding

  // Two folds (Duffing's, with c_s) and two branch points, in closed form.
  std::vector<double> bp_omegas;
  int folds = 0;
  for (const auto& b : in_phase.bifurcations) {
    EXPECT_TRUE(b.located);
    if (b.type == BifurcationType::fold) {
      ++folds;
      EXPECT_LT(std::abs(in_phase_form.G_a(b.u.head(2).squaredNorm(), b.mu * b.mu)), 1e-8);
    } else {
      ASSERT_EQ(b.type, BifurcationType::branch_point);
      bp_omegas.push_back(b.mu);
    }
  }
  EXPECT_EQ(folds, 2);
  ASSERT_EQ(bp_omegas.size(), 2U);
  std::sort(bp_omegas.begin(), bp_omegas.end());
  for (int k = 0; k < 2; ++k) {
    const double err = std::abs(bp_omegas[static_cast<std::size_t>(k)] - std::sqrt(expected_bps[static_cast<std::size_t>(k)][1]));
    std::printf("branch point %d: Omega = %.15f, closed form %.15f, error %.2e\n", k, bp_omegas[static_cast<std::size_t>(k)],
                std::sqrt(expected_bps[static_cast<std::size_t>(k)][1]), err);
    EXPECT_LE(err, o.event_tolerance);
  }

  check_stability_changes(in_phase);

  // Off each branch point, the symmetry-breaking branch: asymmetric, one closed curve through both branch
  // points (it crosses the in-phase branch at the other one), mirror symmetric (z1 <-> z2).
  for (const auto& b : in_phase.bifurcations) {
    if (b.type != BifurcationType::branch_point) continue;
    const ContinuationBranch other = ssmkit::ssm::continue_from_branch_point(problem, b, o);
    ASSERT_TRUE(other.closed) << other.summary.message;
    EXPECT_EQ(other.summary.forward.stop, ContinuationStop::closed_loop);
    double max_asymmetry = 0;
    for (const auto& p : other.points) {
      max_asymmetry = std::max(max_asymmetry, std::abs(p.u.head(2).norm() - p.u.tail(2).norm()));
      EXPECT_LE(p.residual_norm, o.residual_tolerance);
    }
    EXPECT_GT(max_asymmetry, 0.3);
    check_stability_changes(other, true);
    // Its bifurcations: the other branch point (found as the branch's turning point in Omega there: to
    // event_tolerance) and two folds mirror images of each other.
    std::vector<double> fold_mus;
    std::vector<VectorXd> fold_us;
    int bps = 0;
    for (const auto& e : other.bifurcations) {
      if (e.type == BifurcationType::branch_point) {
        ++bps;
        const double other_bp = std::abs(b.mu - bp_omegas[0]) < std::abs(b.mu - bp_omegas[1]) ? bp_omegas[1] : bp_omegas[0];
        const std::size_t k = other_bp == bp_omegas[0] ? 0 : 1;
        const double err = std::abs(e.mu - std::sqrt(expected_bps[k][1]));
        std::printf("  from the branch point at %.12f: the other one at %.15f, error %.2e; %zu points\n", b.mu, e.mu, err,
                    other.points.size());
        EXPECT_LE(err, 2 * o.event_tolerance);
      } else {
        EXPECT_EQ(e.type, BifurcationType::fold);
        fold_mus.push_back(e.mu);
        fold_us.push_back(e.u);
      }
    }
    EXPECT_EQ(bps, 1);
    ASSERT_EQ(fold_mus.size(), 2U);
    EXPECT_LE(std::abs(fold_mus[0] - fold_mus[1]), 2 * o.event_tolerance);
    EXPECT_LE(std::abs(fold_us[0].head(2).norm() - fold_us[1].tail(2).norm()), 2 * o.event_tolerance);
  }
}

TEST(Continuation, OneToOneSingleModeBranchAndItsBranchPoints) {
  // F2 = 0: z2 = 0 is invariant and carries Duffing's slow flow with c_g = 3 gamma / 4. A perturbation
  // w of z2 obeys N_2 ~ (beta / 4)(2 |z1|^2 w + z1^2 conj w): k_p = beta / 2, k_q = beta / 4. Where H = 0
  // mode 2 is excited through the coupling (z2 -> -z2 symmetry: pitchforks again).
  CoupledOneToOne sys;
  sys.beta = 2;
  sys.f1 = 0.03;
  sys.f2 = 0;
  const SlowFlow flow = sys.flow();
  const ContinuationProblem problem = flow.problem();
  const Duffing single{sys.w, sys.zeta, sys.c_g(), sys.f1.real()};
  const Perturbation transverse{sys.w, sys.zeta, 0.5 * sys.beta, 0.25 * sys.beta};
  const auto expected_bps = branch_points_of(single, transverse, 2.0);
  ASSERT_EQ(expected_bps.size(), 2U);
  ContinuationOptions o = duffing_options();
  o.mu_min = 0.8;
  o.mu_max = 1.6;
  const cd z0 = -sys.f1 / flow.linear(0, o.mu_min);
  const ContinuationBranch branch =
      ssmkit::ssm::continue_branch(problem, VectorXd{{z0.real(), z0.imag(), 0, 0}}, o.mu_min, o);
  ASSERT_TRUE(branch.summary.start_converged);
  EXPECT_EQ(branch.summary.forward.stop, ContinuationStop::parameter_bound) << branch.summary.message;
  double relation = 0, product = 0, mode2 = 0;
  check_subspace_points(single, transverse, branch, [](const VectorXd& u) { return u.head(2).squaredNorm(); }, relation, product);
  for (const auto& p : branch.points) mode2 = std::max(mode2, p.u.tail(2).norm());
  std::printf("single-mode: %zu points, max |G|/F^2 = %.2e, eigenvalue product error %.2e, max |z2| = %.1e\n",
              branch.points.size(), relation, product, mode2);
  EXPECT_LT(relation, 1e-9);
  EXPECT_LT(product, 1e-12);
  EXPECT_LT(mode2, 1e-20);  // F_2 = 0 and every term of row 2 vanishes at z2 = 0: only rounding of the solves leaves it
  check_stability_changes(branch);

  std::vector<const ssmkit::ssm::Bifurcation*> bps;
  int folds = 0;
  for (const auto& b : branch.bifurcations) {
    EXPECT_TRUE(b.located);
    if (b.type == BifurcationType::branch_point) {
      bps.push_back(&b);
    } else {
      ASSERT_EQ(b.type, BifurcationType::fold);
      ++folds;
      EXPECT_LT(std::abs(single.G_a(b.u.head(2).squaredNorm(), b.mu * b.mu)), 1e-8);
    }
  }
  EXPECT_EQ(folds, 2);
  ASSERT_EQ(bps.size(), 2U);
  std::sort(bps.begin(), bps.end(), [](const auto* x, const auto* y) { return x->mu < y->mu; });
  for (std::size_t k = 0; k < 2; ++k) {
    const double err = std::abs(bps[k]->mu - std::sqrt(expected_bps[k][1]));
    const double amp_err = std::abs(bps[k]->u.head(2).squaredNorm() - expected_bps[k][0]);
    std::printf("branch point %zu: Omega = %.15f, closed form %.15f, error %.2e, |z1|^2 error %.2e\n", k, bps[k]->mu,
                std::sqrt(expected_bps[k][1]), err, amp_err);
    EXPECT_LE(err, o.event_tolerance);
    EXPECT_LE(amp_err, 2 * o.event_tolerance);  // |z1|^2 moves by 2 |z1| <= 2 per unit arclength
  }
  // The coupled branch born at each: z2 != 0, closed through the other branch point, its folds in mirror
  // pairs (z2 -> -z2 leaves |z2| and Omega alone).
  for (std::size_t k = 0; k < 2; ++k) {
    const ContinuationBranch coupled = ssmkit::ssm::continue_from_branch_point(problem, *bps[k], o);
    ASSERT_TRUE(coupled.closed) << coupled.summary.message;
    check_stability_changes(coupled, true);
    double max_z2 = 0;
    for (const auto& p : coupled.points) max_z2 = std::max(max_z2, p.u.tail(2).norm());
    EXPECT_GT(max_z2, 0.3);
    std::vector<double> fold_mus;
    int found = 0;
    for (const auto& e : coupled.bifurcations) {
      if (e.type == BifurcationType::branch_point) {
        ++found;
        const double err = std::abs(e.mu - std::sqrt(expected_bps[1 - k][1]));
        std::printf("  coupled branch from branch point %zu: meets the other at error %.2e; %zu points, %zu bifurcations\n", k,
                    err, coupled.points.size(), coupled.bifurcations.size());
        EXPECT_LE(err, 2 * o.event_tolerance);
      } else {
        fold_mus.push_back(e.mu);
      }
    }
    EXPECT_EQ(found, 1);
    ASSERT_EQ(fold_mus.size() % 2, 0U);
    std::sort(fold_mus.begin(), fold_mus.end());
    for (std::size_t f = 0; f + 1 < fold_mus.size(); f += 2) EXPECT_LE(fold_mus[f + 1] - fold_mus[f], 2 * o.event_tolerance);
  }
}

// Two oscillators in 1:3 resonance (w2 ~ 3 w1) coupled through the potential alpha x1^3 x2:
//   x1'' + 2 zeta1 w1 x1' + w1^2 x1 + gamma1 x1^3 + 3 alpha x1^2 x2 = F cos(Omega t),
//   x2'' + 2 zeta2 w2 x2' + w2^2 x2 + gamma2 x2^3 + alpha x1^3 = 0,
// x1 at Omega (r1 = 1), x2 at 3 Omega (r2 = 3):
//   N_1 = c1 |z1|^2 z1 + (3 alpha / 4) conj(z1)^2 z2,   N_2 = c2 |z2|^2 z2 + (alpha / 4) z1^3,   c_j = 3 gamma_j / 4.
// Fixed points: g_2 = 0 gives E2 z2 = (alpha / 4) z1^3 with E2 = 9 X - w2^2 - 6 i zeta2 w2 Omega - c2 |z2|^2, so
//   A2^2 |E2|^2 = alpha^2 A1^6 / 16                                                      (1)
// and g_1 = 0, with conj(z1)^2 z1^3 = A1^4 z1, gives z1 (X - w1^2 - 2 i zeta1 w1 Omega - c1 A1^2 - 3 alpha^2 A1^4 / (16 E2)) = -F:
//   A1^2 |X - w1^2 - 2 i zeta1 w1 Omega - c1 A1^2 - 3 alpha^2 A1^4 / (16 E2)|^2 = F^2      (2)
// (alpha = 0: (2) is Duffing's relation and A2 = 0.)
struct OneToThree {
  double w1 = 1, w2 = 3, zeta1 = 0.01, zeta2 = 0.01, gamma1 = 1, gamma2 = 0.5, alpha = 1, force = 0.02;

  [[nodiscard]] SlowFlow flow() const {
    SlowFlow f;
    f.ratio = {1, 3};
    f.w = {w1, w2};
    f.zeta = {zeta1, zeta2};
    f.force = {force, 0};
    const double c1 = 0.75 * gamma1, c2 = 0.75 * gamma2, a = alpha;
    f.nonlinearity = [c1, c2, a](const VectorXcd& z) {
      Nonlinearity nl{VectorXcd(2), Eigen::MatrixXcd::Zero(2, 2), Eigen::MatrixXcd::Zero(2, 2)};
      const cd z1 = z(0), z2 = z(1), b1 = std::conj(z1);
      nl.value(0) = c1 * std::norm(z1) * z1 + 0.75 * a * b1 * b1 * z2;
      nl.value(1) = c2 * std::norm(z2) * z2 + 0.25 * a * z1 * z1 * z1;
      nl.dz(0, 0) = 2 * c1 * std::norm(z1);
      nl.dzbar(0, 0) = c1 * z1 * z1 + 1.5 * a * b1 * z2;
      nl.dz(0, 1) = 0.75 * a * b1 * b1;
      nl.dz(1, 0) = 0.75 * a * z1 * z1;
      nl.dz(1, 1) = 2 * c2 * std::norm(z2);
      nl.dzbar(1, 1) = c2 * z2 * z2;
      return nl;
    };
    return f;
  }
  // Relations (1) and (2), relative to their right-hand sides.
  [[nodiscard]] std::array<double, 2> relations(const VectorXd& u, double omega) const {
    const double a1 = u.head(2).squaredNorm(), a2 = u.tail(2).squaredNorm(), x = omega * omega;
    const cd e2(9 * x - w2 * w2 - 0.75 * gamma2 * a2, -6 * zeta2 * w2 * omega);
    const double r1 = a2 * std::norm(e2) - alpha * alpha * a1 * a1 * a1 / 16;
    const cd m1 = cd(x - w1 * w1 - 0.75 * gamma1 * a1, -2 * zeta1 * w1 * omega) - 3 * alpha * alpha * a1 * a1 / (16.0 * e2);
    const double r2 = a1 * std::norm(m1) - force * force;
    return {std::abs(r1) / (alpha * alpha * a1 * a1 * a1 / 16), std::abs(r2) / (force * force)};
  }
};

// The critical pair of a located Hopf point: on the axis to the bracket times the rate at which its real
// part moves along the segment (the event lies within `bracket` of the reported point).
void check_hopf(const ContinuationBranch& branch, const ssmkit::ssm::Bifurcation& h, double& re_over_bound) {
  auto critical = [&](const Eigen::VectorXcd& ev) {
    Eigen::Index best = 0;
    for (Eigen::Index i = 1; i < ev.size(); ++i)
      if (ev(i).imag() > 0 && (ev(best).imag() <= 0 || std::abs(ev(i).real()) < std::abs(ev(best).real()))) best = i;
    return ev(best);
  };
  const auto& a = branch.points[static_cast<std::size_t>(h.segment)];
  const auto& b = branch.points[static_cast<std::size_t>(h.segment) + 1];
  const cd la = critical(a.eigenvalues), lb = critical(b.eigenvalues), lh = critical(h.eigenvalues);
  const double rate = std::abs(la.real() - lb.real()) / std::abs(b.arclength - a.arclength);
  EXPECT_GT(lh.imag(), 0);
  EXPECT_EQ(h.frequency, lh.imag());
  EXPECT_LT(la.real() * lb.real(), 0);  // the pair crosses the axis within the segment
  // 2x: the rate is the segment's mean, the bound the bracket; rounding adds eps |J|.
  const double bound = 2 * rate * h.bracket + 1e-14 * std::abs(lh);
  re_over_bound = std::max(re_over_bound, std::abs(lh.real()) / bound);
  EXPECT_LE(std::abs(lh.real()), bound) << "Hopf at Omega = " << h.mu;
}

TEST(Continuation, OneToThreeResonanceSatisfiesItsReducedRelationsAndHasTwoHopfPoints) {
  OneToThree sys;
  sys.alpha = 3;
  const SlowFlow flow = sys.flow();
  const ContinuationProblem problem = flow.problem();
  EXPECT_LT(jacobian_defect(problem, VectorXd{{0.3, -0.1, 0.02, 0.05}}, 1.02), 1e-8);
  ContinuationOptions o = duffing_options();
  o.mu_min = 0.9;
  o.mu_max = 1.3;
  o.max_step = 1e-2;
  const cd z0 = -sys.force / flow.linear(0, o.mu_min);
  const ContinuationBranch branch =
      ssmkit::ssm::continue_branch(problem, VectorXd{{z0.real(), z0.imag(), 0, 0}}, o.mu_min, o);
  ASSERT_TRUE(branch.summary.start_converged);
  EXPECT_EQ(branch.summary.forward.stop, ContinuationStop::parameter_bound) << branch.summary.message;
  // (1) and (2) at every point: Newton's ||F||_inf <= 1e-13 with |J^-1| ~ 1 / zeta moves the point by
  // ~1e-11, and (1) over its right-hand side (~A1^6, A1 down to ~0.2) by ~1e-11 / A1 ~ 1e-10.
  double r1 = 0, r2 = 0, a2max = 0;
  for (const auto& p : branch.points) {
    const auto r = sys.relations(p.u, p.mu);
    r1 = std::max(r1, r[0]);
    r2 = std::max(r2, r[1]);
    a2max = std::max(a2max, p.u.tail(2).norm());
  }
  std::printf("1:3: %zu points, max relative residual of (1) %.2e, of (2) %.2e, max |z2| = %.3f\n", branch.points.size(), r1,
              r2, a2max);
  EXPECT_LT(r1, 1e-9);
  EXPECT_LT(r2, 1e-9);
  EXPECT_GT(a2max, 0.01);  // mode 2 takes part
  check_stability_changes(branch);
  int hopfs = 0, folds = 0;
  double re_over_bound = 0;
  for (const auto& e : branch.bifurcations) {
    EXPECT_TRUE(e.located);
    EXPECT_LE(e.bracket, o.event_tolerance);
    if (e.type == BifurcationType::hopf) {
      ++hopfs;
      check_hopf(branch, e, re_over_bound);
      std::printf("  hopf at Omega = %.12f, frequency %.6f, Re of the pair %.1e\n", e.mu, e.frequency,
                  e.eigenvalues.real().cwiseAbs().minCoeff());
    } else {
      EXPECT_EQ(e.type, BifurcationType::fold);
      ++folds;
    }
  }
  EXPECT_EQ(hopfs, 2);
  EXPECT_EQ(folds, 2);
  std::printf("  max |Re lambda| / (its bound) at the Hopf points: %.2f\n", re_over_bound);

  // The uncoupled limit alpha = 0: Duffing's branch in mode 1 (its folds in closed form), mode 2 at rest.
  sys.alpha = 0;
  const SlowFlow uncoupled = sys.flow();
  const ContinuationBranch duffing =
      ssmkit::ssm::continue_branch(uncoupled.problem(), VectorXd{{z0.real(), z0.imag(), 0, 0}}, o.mu_min, o);
  const Duffing d{sys.w1, sys.zeta1, 0.75 * sys.gamma1, sys.force};
  double relation = 0;
  for (const auto& p : duffing.points) {
    relation = std::max(relation, std::abs(d.G(p.u.head(2).squaredNorm(), p.mu * p.mu)) / (d.force * d.force));
    EXPECT_LT(p.u.tail(2).norm(), 1e-20);
  }
  EXPECT_LT(relation, 1e-9);
  ASSERT_EQ(duffing.bifurcations.size(), 2U);
  for (const auto& b : duffing.bifurcations) {
    EXPECT_EQ(b.type, BifurcationType::fold);
    EXPECT_LT(std::abs(d.G_a(b.u.head(2).squaredNorm(), b.mu * b.mu)), 1e-8);
  }
}

// The Brusselator x' = a - (b + 1) x + x^2 y, y' = b x - x^2 y, mu = b: fixed point (a, b / a), Jacobian
// [[b - 1, a^2], [-b, -a^2]] with trace b - 1 - a^2 and determinant a^2: a Hopf point at b = 1 + a^2 with
// frequency a. Beside it, decoupled, v' = (2 v - 1, 1 - b w): eigenvalues 2 and -b, a saddle whose pair sums
// to zero at b = 2 (a neutral saddle: the bialternate test changes sign, no Hopf point there).
TEST(Continuation, BrusselatorHopfPointIsLocatedAndANeutralSaddleIsNot) {
  const double a = 1.5;
  ContinuationProblem problem;
  problem.residual = [a](const VectorXd& u, double b) {
    return VectorXd{{a - (b + 1) * u(0) + u(0) * u(0) * u(1), b * u(0) - u(0) * u(0) * u(1), 2 * u(2) - 1, 1 - b * u(3)}};
  };
  problem.jacobian = [](const VectorXd& u, double b) {
    MatrixXd j = MatrixXd::Zero(4, 5);
    j(0, 0) = -(b + 1) + 2 * u(0) * u(1);
    j(0, 1) = u(0) * u(0);
    j(0, 4) = -u(0);
    j(1, 0) = b - 2 * u(0) * u(1);
    j(1, 1) = -u(0) * u(0);
    j(1, 4) = u(0);
    j(2, 2) = 2;
    j(3, 3) = -b;
    j(3, 4) = -u(3);
    return j;
  };
  EXPECT_LT(jacobian_defect(problem, VectorXd{{1.2, 0.7, 0.4, 0.3}}, 2.5), 1e-8);
  ContinuationOptions o;
  o.mu_min = 1.5;
  o.mu_max = 4;
  o.max_step = 0.05;
  o.residual_tolerance = 1e-13;
  const ContinuationBranch branch = ssmkit::ssm::continue_branch(problem, VectorXd{{1.4, 1.1, 0.6, 0.6}}, o.mu_min, o);
  ASSERT_TRUE(branch.summary.start_converged) << branch.summary.message;
  EXPECT_EQ(branch.summary.forward.stop, ContinuationStop::parameter_bound);
  EXPECT_EQ(branch.summary.neutral_saddles, 1);
  ASSERT_EQ(branch.bifurcations.size(), 1U);
  const auto& h = branch.bifurcations[0];
  EXPECT_EQ(h.type, BifurcationType::hopf);
  ASSERT_TRUE(h.located);
  // The branch is u = (a, b / a, 1/2, 1/b): arclength s and b move together at ds/db = sqrt(1 + 1/a^2 + 1/b^4)
  // >= 1, so the bracket bounds the error in b; the frequency sqrt(det - (trace/2)^2) moves at d/db (trace/2)
  // ~ trace / (4 a) -> 0 at the Hopf point: second order.
  const double b_err = std::abs(h.mu - (1 + a * a)), f_err = std::abs(h.frequency - a);
  std::printf("Brusselator Hopf: b = %.15f (closed form %.15f, error %.2e, bracket %.2e), frequency error %.2e\n", h.mu,
              1 + a * a, b_err, h.bracket, f_err);
  EXPECT_LE(b_err, h.bracket);
  EXPECT_LE(f_err, 1e-12);
  EXPECT_NEAR(h.u(0), a, 1e-12);
  // Stable nowhere (the saddle), whatever the Brusselator does.
  for (const auto& p : branch.points) EXPECT_FALSE(p.stable);
}

TEST(Continuation, BrusselatorStabilityChangesAtItsHopfPoint) {
  const double a = 1.5;
  ContinuationProblem problem;
  problem.residual = [a](const VectorXd& u, double b) {
    return VectorXd{{a - (b + 1) * u(0) + u(0) * u(0) * u(1), b * u(0) - u(0) * u(0) * u(1)}};
  };
  problem.jacobian = [](const VectorXd& u, double b) {
    return MatrixXd{{-(b + 1) + 2 * u(0) * u(1), u(0) * u(0), -u(0)}, {b - 2 * u(0) * u(1), -u(0) * u(0), u(0)}};
  };
  ContinuationOptions o;
  o.mu_min = 2;
  o.mu_max = 4;
  // Backward from the high end: unstable, then stable past b = 1 + a^2.
  o.direction = ssmkit::ssm::ContinuationDirection::backward;
  const ContinuationBranch branch = ssmkit::ssm::continue_branch(problem, VectorXd{{a, 4 / a}}, o.mu_max, o);
  EXPECT_EQ(branch.summary.backward.stop, ContinuationStop::parameter_bound);
  EXPECT_EQ(branch.summary.forward.stop, ContinuationStop::not_run);
  EXPECT_EQ(branch.points.front().mu, o.mu_min);
  EXPECT_EQ(branch.start_index, static_cast<int>(branch.points.size()) - 1);
  ASSERT_EQ(branch.bifurcations.size(), 1U);
  EXPECT_LE(std::abs(branch.bifurcations[0].mu - (1 + a * a)), o.event_tolerance);
  for (const auto& p : branch.points) EXPECT_EQ(p.stable, p.mu < 1 + a * a) << p.mu;
  check_stability_changes(branch);
}

// F = ((u1^2 + mu^2 - 1)(u1 - 3), u2 - u1 mu): the line u1 = 3 (all mu) and, apart from it, the circle
// u1^2 + mu^2 = 1, an isola with folds at mu = +-1 (u1 = 0). Continuing from the line never meets the circle;
// seeding does, once, however many seeds land on it.
TEST(Continuation, SeedingFindsTheIsolaOnceAndItsFolds) {
  ContinuationProblem problem;
  problem.residual = [](const VectorXd& u, double mu) {
    return VectorXd{{(u(0) * u(0) + mu * mu - 1) * (u(0) - 3), u(1) - u(0) * mu}};
  };
  problem.jacobian = [](const VectorXd& u, double mu) {
    const double c = u(0) * u(0) + mu * mu - 1;
    return MatrixXd{{2 * u(0) * (u(0) - 3) + c, 0, 2 * mu * (u(0) - 3)}, {-mu, 1, -u(0)}};
  };
  EXPECT_LT(jacobian_defect(problem, VectorXd{{0.3, 0.2}}, 0.4), 1e-8);
  ContinuationOptions o;
  o.mu_min = -2;
  o.mu_max = 2;
  o.max_step = 0.05;
  o.residual_tolerance = 1e-13;
  const ContinuationBranch line = ssmkit::ssm::continue_branch(problem, VectorXd{{2.9, 0}}, 0, o);
  ASSERT_TRUE(line.summary.start_converged);
  EXPECT_EQ(line.points.front().mu, o.mu_min);
  EXPECT_EQ(line.points.back().mu, o.mu_max);
  for (const auto& p : line.points) EXPECT_NEAR(p.u(0), 3, 1e-12);

  ssmkit::ssm::SeedOptions seeds;
  seeds.parameters = {-0.5, 0, 0.5};
  seeds.guesses = ssmkit::ssm::grid_guesses(VectorXd{{-2, -1}}, VectorXd{{4, 1}}, Eigen::VectorXi{{7, 3}});
  ASSERT_EQ(seeds.guesses.size(), 21U);
  const ssmkit::ssm::SeededBranches found = ssmkit::ssm::seed_branches(problem, o, seeds, {line});
  std::printf("seeding: tried %d, converged %d, duplicates %d, new branches %d\n", found.summary.tried,
              found.summary.converged, found.summary.duplicates, found.summary.branches);
  EXPECT_EQ(found.summary.tried, 63);
  ASSERT_EQ(found.summary.branches, 1);
  EXPECT_EQ(found.summary.converged - found.summary.duplicates, 1);
  EXPECT_GT(found.summary.duplicates, 3);  // seeds on the line and more seeds on the circle
  const ContinuationBranch& circle = found.branches[0];
  EXPECT_TRUE(circle.closed);
  EXPECT_EQ(circle.summary.forward.stop, ContinuationStop::closed_loop) << circle.summary.message;
  EXPECT_EQ(circle.summary.backward.stop, ContinuationStop::not_run);
  double worst = 0, turned = 0;
  for (const auto& p : circle.points) {
    worst = std::max(worst, std::abs(p.u(0) * p.u(0) + p.mu * p.mu - 1));
    turned = std::max(turned, std::abs(p.mu));
  }
  EXPECT_LT(worst, 1e-12);  // residual 1e-13 over |dF1/du1| >= ... ~2 |u1 - 3| >= 4 near the circle
  // Two folds at mu = +-1: u1 is within the bracket of 0, so |mu| = sqrt(1 - u1^2) within bracket^2 / 2 of 1.
  ASSERT_EQ(circle.bifurcations.size(), 2U);
  for (const auto& b : circle.bifurcations) {
    EXPECT_EQ(b.type, BifurcationType::fold);
    EXPECT_LE(std::abs(b.u(0)), b.bracket);
    EXPECT_LE(std::abs(std::abs(b.mu) - 1), 1e-15);
    std::printf("  isola fold at mu = %.17f, u1 = %.2e\n", b.mu, b.u(0));
  }
  EXPECT_LT(circle.bifurcations[0].mu * circle.bifurcations[1].mu, 0);
  // Seeding again with the circle known finds nothing new.
  const ssmkit::ssm::SeededBranches again = ssmkit::ssm::seed_branches(problem, o, seeds, {line, circle});
  EXPECT_EQ(again.summary.branches, 0);
  EXPECT_EQ(again.summary.duplicates, again.summary.converged);
}

TEST(Continuation, StartThatDoesNotConvergeIsReportedNotThrown) {
  ContinuationProblem problem;
  problem.residual = [](const VectorXd& u, double mu) { return VectorXd{{u(0) * u(0) + 1 + mu}}; };  // no real root for mu > -1
  problem.jacobian = [](const VectorXd& u, double) { return MatrixXd{{2 * u(0), 1.0}}; };
  ContinuationOptions o;
  const ContinuationBranch branch = ssmkit::ssm::continue_branch(problem, VectorXd{{0.5}}, 0.5, o);
  EXPECT_FALSE(branch.summary.start_converged);
  EXPECT_TRUE(branch.points.empty());
  EXPECT_THAT(branch.summary.message, HasSubstr("did not converge"));
}

TEST(Continuation, StepTooSmallEndsALegWithAMessage) {
  // u^2 = mu has no solution for mu < 0: from mu = 1 backward the branch folds at mu = 0 and comes back;
  // cut the residual off (NaN) for u < 0.5, so the leg cannot pass it.
  ContinuationProblem problem;
  problem.residual = [](const VectorXd& u, double mu) { return VectorXd{{u(0) < 0.5 ? NAN : u(0) * u(0) - mu}}; };
  problem.jacobian = [](const VectorXd& u, double) { return MatrixXd{{2 * u(0), -1.0}}; };
  ContinuationOptions o;
  o.mu_min = -1;
  o.mu_max = 2;
  o.min_step = 1e-6;
  const ContinuationBranch branch = ssmkit::ssm::continue_branch(problem, VectorXd{{1.0}}, 1, o);
  EXPECT_EQ(branch.summary.forward.stop, ContinuationStop::parameter_bound);
  EXPECT_EQ(branch.summary.backward.stop, ContinuationStop::step_too_small);
  EXPECT_THAT(branch.summary.backward.message, HasSubstr("not finite"));
  EXPECT_GT(branch.points.front().u(0), 0.5);
  EXPECT_LT(branch.points.front().u(0), 0.5 + 1e-5);
  for (const auto& p : branch.points) EXPECT_TRUE(std::isfinite(p.mu) && p.u.allFinite());
}

TEST(Continuation, MaxPointsEndsALegAndDetectionCanBeSwitchedOff) {
  // u = mu^2 on [0, 10]: the leg from mu = 0 runs out of points before the far end.
  ContinuationProblem problem;
  problem.residual = [](const VectorXd& u, double mu) { return VectorXd{{u(0) - mu * mu}}; };
  problem.jacobian = [](const VectorXd&, double mu) { return MatrixXd{{1.0, -2 * mu}}; };
  ContinuationOptions o;
  o.mu_min = 0;
  o.mu_max = 10;
  o.max_points = 5;
  o.direction = ssmkit::ssm::ContinuationDirection::forward;
  const ContinuationBranch branch = ssmkit::ssm::continue_branch(problem, VectorXd{{0.0}}, 0, o);
  EXPECT_EQ(branch.summary.forward.stop, ContinuationStop::max_points);
  EXPECT_EQ(branch.summary.forward.points, 5);
  EXPECT_EQ(branch.points.size(), 6U);
  EXPECT_THAT(branch.summary.forward.message, HasSubstr("max_points = 5"));
  // Each point on the parabola (Newton's tolerance), arclength growing by at most max_step.
  for (std::size_t k = 0; k < branch.points.size(); ++k) {
    EXPECT_NEAR(branch.points[k].u(0), branch.points[k].mu * branch.points[k].mu, o.residual_tolerance);
    if (k) EXPECT_LE(branch.points[k].arclength - branch.points[k - 1].arclength, o.max_step * (1 + 1e-12));
  }
  // The Duffing folds are not looked for when switched off.
  const Duffing d;
  const SlowFlow flow = duffing_flow(d);
  ContinuationOptions quiet = duffing_options();
  quiet.detect_folds = false;
  const cd z0 = -d.force / flow.linear(0, quiet.mu_min);
  const ContinuationBranch plain = ssmkit::ssm::continue_branch(flow.problem(), VectorXd{{z0.real(), z0.imag()}}, quiet.mu_min, quiet);
  EXPECT_TRUE(plain.bifurcations.empty());
  EXPECT_EQ(plain.points.back().mu, quiet.mu_max);
}

TEST(Continuation, BadOptionsNameEveryField) {
  ContinuationOptions o;
  o.mu_min = 2;
  o.mu_max = 1;
  o.parameter_weight = 0;
  o.initial_step = 10;
  o.min_step = -1;
  o.max_step = NAN;
  o.step_growth = 1;
  o.easy_iterations = 0;
  o.max_newton_iterations = 0;
  o.residual_tolerance = 0;
  o.step_tolerance = -1;
  o.max_turn_angle = 2;
  o.max_points = 0;
  o.event_tolerance = 0;
  const std::string message = error_of([&] { o.validate(); });
  for (const char* field : {"mu_max", "parameter_weight", "initial_step", "min_step", "max_step", "step_growth",
                            "easy_iterations", "max_newton_iterations", "residual_tolerance", "step_tolerance",
                            "max_turn_angle", "max_points", "event_tolerance"})
    EXPECT_THAT(message, HasSubstr(std::string("ContinuationOptions.") + field)) << message;
  EXPECT_THAT(message, HasSubstr("13 problems"));
  ContinuationOptions nan_range;
  nan_range.mu_min = NAN;
  EXPECT_THAT(error_of([&] { nan_range.validate(); }), HasSubstr("ContinuationOptions.mu_min = nan: finite"));

  ssmkit::ssm::SeedOptions seeds;
  seeds.max_newton_iterations = 0;
  seeds.duplicate_tolerance = 1;
  const std::string seed_message = error_of([&] { seeds.validate(); });
  for (const char* field : {"parameters", "guesses", "max_newton_iterations", "duplicate_tolerance"})
    EXPECT_THAT(seed_message, HasSubstr(std::string("SeedOptions.") + field)) << seed_message;
}

TEST(Continuation, BadProblemsAndStartsAreErrors) {
  const ContinuationOptions o;
  ContinuationProblem empty;
  EXPECT_THAT(error_of([&] { ssmkit::ssm::continue_branch(empty, VectorXd{{0.0}}, 0.5, o); }),
              HasSubstr("ContinuationProblem.residual = empty"));
  EXPECT_THAT(error_of([&] { ssmkit::ssm::continue_branch(empty, VectorXd{{0.0}}, 0.5, o); }),
              HasSubstr("ContinuationProblem.jacobian = empty"));
  ContinuationProblem p;
  p.residual = [](const VectorXd& u, double mu) { return VectorXd{{u(0) - mu}}; };
  p.jacobian = [](const VectorXd&, double) { return MatrixXd{{1.0, -1.0}}; };
  EXPECT_THAT(error_of([&] { ssmkit::ssm::continue_branch(p, VectorXd{{0.0}}, 1.5, o); }),
              HasSubstr("mu0 = 1.5: in [mu_min, mu_max] = [0, 1]"));
  EXPECT_THAT(error_of([&] { ssmkit::ssm::continue_branch(p, VectorXd{{NAN}}, 0.5, o); }), HasSubstr("u0 = non-finite"));
  EXPECT_THAT(error_of([&] { ssmkit::ssm::continue_branch(p, VectorXd(0), 0.5, o); }), HasSubstr("u0 = a vector of size 0"));
  ContinuationProblem wrong_size = p;
  wrong_size.residual = [](const VectorXd& u, double mu) { return VectorXd{{u(0) - mu, 0.0}}; };
  EXPECT_THAT(error_of([&] { ssmkit::ssm::continue_branch(wrong_size, VectorXd{{0.0}}, 0.5, o); }),
              HasSubstr("ContinuationProblem.residual = a vector of size 2: size n = 1"));
  ContinuationProblem wrong_jacobian = p;
  wrong_jacobian.jacobian = [](const VectorXd&, double) { return MatrixXd{{1.0}}; };
  EXPECT_THAT(error_of([&] { ssmkit::ssm::continue_branch(wrong_jacobian, VectorXd{{0.0}}, 0.5, o); }),
              HasSubstr("ContinuationProblem.jacobian = a 1 x 1 matrix: 1 x 2"));
  ssmkit::ssm::Bifurcation fold;
  fold.type = BifurcationType::fold;
  fold.u = VectorXd{{0.5}};
  fold.mu = 0.5;
  fold.tangent = VectorXd{{1.0, 0.0}};
  EXPECT_THAT(error_of([&] { ssmkit::ssm::continue_from_branch_point(p, fold, o); }),
              HasSubstr("point.type = fold: branch_point"));
  ssmkit::ssm::SeedOptions seeds;
  seeds.parameters = {0.5, 3};
  seeds.guesses = {VectorXd{{0.0}}, VectorXd{{0.0, 1.0}}};
  const std::string seed_message = error_of([&] { ssmkit::ssm::seed_branches(p, o, seeds); });
  EXPECT_THAT(seed_message, HasSubstr("SeedOptions.guesses[1] = size 2: size 1"));
  EXPECT_THAT(seed_message, HasSubstr("SeedOptions.parameters[1] = 3: in [mu_min, mu_max]"));
  EXPECT_THAT(error_of([&] { ssmkit::ssm::grid_guesses(VectorXd{{0.0}}, VectorXd{{1.0, 2.0}}, Eigen::VectorXi{{0}}); }),
              AllOf(HasSubstr("grid_guesses: upper = size 2"), HasSubstr("counts(0) = 0: >= 1")));
}

}  // namespace
