// Pseudo-arclength continuation (ssm/continuation.hpp) on cases with closed-form answers:
//  - the averaged (slow-flow) forced response of a Duffing oscillator: its amplitude-frequency relation,
//    its two folds, the stability of its three branches (trace and determinant of the Jacobian);
//  - two Duffing oscillators in 1:1 resonance with symmetric cubic coupling: the in-phase and the
//    single-mode branches (each a Duffing relation) and their pitchforks, and the branch born there;
//  - two Duffing oscillators in 1:3 resonance through a coupling potential x1^3 x2: the two scalar
//    relations its fixed points satisfy;
//  - the Brusselator's Hopf point, and a neutral saddle that must not be reported as one;
//  - an isola (a circle) found by seeding, next to a known branch;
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

// The Duffing oscillator x'' + 2 zeta w x' + w^2 x + gamma x^3 = F cos(Omega t), N_1 = c |z|^2 z, c = 3 gamma / 4.
// With a = |z|^2 and X = Omega^2 its fixed points satisfy
//   G(a, X) = a [(w^2 + c a - X)^2 + 4 zeta^2 w^2 X] - F^2 = 0,
// and the Jacobian of the slow flow has trace -2 zeta w and determinant G_a / (4 X), where
//   G_a = dG/da = (w^2 + c a - X)^2 + 4 zeta^2 w^2 X + 2 c a (w^2 + c a - X):
// a fixed point is stable iff G_a > 0, and G_a = 0 is a fold in Omega (dOmega/da = 0 on G = 0).
struct Duffing {
  double w = 1, zeta = 0.02, c = 0.75, force = 0.02;

  [[nodiscard]] SlowFlow flow() const {
    SlowFlow f;
    f.ratio = {1};
    f.w = {w};
    f.zeta = {zeta};
    f.force = {force};
    const double cc = c;
    f.nonlinearity = [cc](const VectorXcd& z) {
      Nonlinearity nl{VectorXcd(1), Eigen::MatrixXcd(1, 1), Eigen::MatrixXcd(1, 1)};
      nl.value(0) = cc * std::norm(z(0)) * z(0);
      nl.dz(0, 0) = 2 * cc * std::norm(z(0));
      nl.dzbar(0, 0) = cc * z(0) * z(0);
      return nl;
    };
    return f;
  }
  [[nodiscard]] double G(double a, double x) const {
    const double d = w * w + c * a - x;
    return a * (d * d + 4 * zeta * zeta * w * w * x) - force * force;
  }
  [[nodiscard]] double G_a(double a, double x) const {
    const double d = w * w + c * a - x;
    return d * d + 4 * zeta * zeta * w * w * x + 2 * c * a * d;
  }
  // Omega^2 on G = 0 at amplitude^2 a: both roots of the quadratic in X (NaN when none).
  [[nodiscard]] std::array<double, 2> X_of(double a) const {
    const double p = w * w + c * a, q = 2 * zeta * zeta * w * w;
    const double disc = (p - q) * (p - q) - p * p + force * force / a;
    if (disc < 0) return {NAN, NAN};
    return {p - q - std::sqrt(disc), p - q + std::sqrt(disc)};
  }
};

// Roots a in (a_lo, a_hi) of h(a, X(a)) for both branches X(a) of a quadratic in X: bracketed on a
// fine grid, bisected to the last bit. Each root (a, X) is returned.
std::vector<std::array<double, 2>> roots_along(const std::function<double(double, double)>& h,
                                                const std::function<std::array<double, 2>(double)>& X_of,
                                                double a_lo, double a_hi) {
  std::vector<std::array<double, 2>> out;
  const int grid = 20000;
  for (int branch = 0; branch < 2; ++branch) {
    auto value = [&](double a) {
      const double x = X_of(a)[branch];
      return std::isnan(x) ? NAN : h(a, x);
    };
    double a0 = a_lo, v0 = value(a0);
    for (int i = 1; i <= grid; ++i) {
      const double a1 = a_lo + (a_hi - a_lo) * i / grid, v1 = value(a1);
      if (!std::isnan(v0) && !std::isnan(v1) && (v0 > 0) != (v1 > 0)) {
        double lo = a0, hi = a1;
        const bool lo_pos = v0 > 0;
        while (true) {
          const double mid = 0.5 * (lo + hi);
          if (mid <= lo || mid >= hi) break;
          ((value(mid) > 0) == lo_pos ? lo : hi) = mid;
        }
        out.push_back({lo, X_of(lo)[branch]});
      }
      a0 = a1;
      v0 = v1;
    }
  }
  return out;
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
  const SlowFlow flow = d.flow();
  const ContinuationProblem problem = flow.problem();
  EXPECT_LT(jacobian_defect(problem, VectorXd::Constant(2, 0.3), 1.05), 1e-8);  // central differences: O(h^2)

  // The folds in closed form: G = 0 and G_a = 0, G_a quadratic in X.
  auto X_fold = [&](double a) {
    const double p = d.w * d.w + d.c * a, q = 4 * d.zeta * d.zeta * d.w * d.w;
    const double b = 2 * p + 2 * d.c * a - q, cc = p * p + 2 * d.c * a * p, disc = b * b - 4 * cc;
    if (disc < 0) return std::array<double, 2>{NAN, NAN};
    return std::array<double, 2>{(b - std::sqrt(disc)) / 2, (b + std::sqrt(disc)) / 2};
  };
  const auto folds = roots_along([&](double a, double x) { return d.G(a, x); }, X_fold, 1e-4, 1.0);
  ASSERT_EQ(folds.size(), 2U);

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
  std::vector<std::array<double, 2>> expected = folds;
  std::sort(expected.begin(), expected.end(), [](const auto& p, const auto& q) { return p[0] > q[0]; });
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
  // Middle-branch start: the forward leg (Omega increasing) meets the lower fold first, then turns to
  // the low end... whichever way, both ends of the range are reached.
  const double mu_first = mid.points.front().mu, mu_last = mid.points.back().mu;
  EXPECT_EQ(std::min(mu_first, mu_last), both.mu_min);
  EXPECT_EQ(std::max(mu_first, mu_last), both.mu_max);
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

}  // namespace
