// Backbone and forced response of a 2-D normal form in polar coordinates (ssm/polar_dynamics.hpp),
// checked against closed forms (Duffing's exact period, the linear frequency response, the
// averaged Duffing cubic), against the Cartesian form of the same dynamics (equation residuals,
// Jacobian eigenvalues) and against independently computed polynomial roots (isolas, folds).
#include <ssmkit/ssm/polar_dynamics.hpp>

#include <ssmkit/core/error.hpp>

#include <Eigen/Eigenvalues>
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <vector>

namespace {

using cd = std::complex<double>;
using ssmkit::ssm::FixedPoint;
using ssmkit::ssm::PolarNormalForm;
constexpr double kEps = std::numeric_limits<double>::epsilon();
constexpr double kPi = std::numbers::pi;

// x'' + 2 zeta w x' + w^2 x + kappa x^3 = eps cos(Omega t) on its complex pair, with the mode
// v = s (1, lambda) normalised as the large-scale path does (docs/ARCHITECTURE.md, Systems): v^T B v = 1 for
// B = [[C, M], [M, 0]], i.e. s^2 (c + 2 lambda m) = 1, s^2 = 1 / (2 i w_d) (m = 1, c = 2 zeta w).
// The left vector is v itself, so q' = lambda q + s (-kappa x^3 + eps cos Omega t) with x = s q + conj(s q).
// Order 3 has no quadratic terms to compose, so the resonant q^2 conj(q) coefficient is exactly the
// projection: gamma_1 = -3 kappa s^2 |s|^2 = 3 i kappa / (4 w_d^2), and the e^{i Omega t} half of
// the cosine gives f = s / 2. The displacement amplitude at leading order is |x| = 2 |s| rho =
// rho sqrt(2 / w_d), so b(rho) = w_d + 3 kappa |x|^2 / (8 w_d): the classical Duffing backbone.
struct Duffing {
  double w = 1.3, zeta = 0.01, kappa = 0.4;
  [[nodiscard]] double wd() const { return w * std::sqrt(1 - zeta * zeta); }
  [[nodiscard]] cd lambda() const { return {-zeta * w, wd()}; }
  [[nodiscard]] cd s() const { return 1.0 / std::sqrt(cd(0, 2 * wd())); }
  [[nodiscard]] double amplitude(double rho) const { return 2 * std::abs(s()) * rho; }
  [[nodiscard]] PolarNormalForm form(bool nonlinear = true) const {
    PolarNormalForm f;
    f.lambda = lambda();
    const cd s2 = s() * s();
    if (nonlinear) f.gamma = {-3.0 * kappa * s2 * std::norm(s())};
    f.forcing = s() / 2.0;
    return f;
  }
  /// Weak forcing, eps = 1e-3, over +-10 % of w (rho_max left to the test).
  [[nodiscard]] ssmkit::ssm::ForcedResponseOptions weakly_forced() const {
    ssmkit::ssm::ForcedResponseOptions o;
    o.epsilon = 1e-3;
    o.omega_min = 0.9 * w;
    o.omega_max = 1.1 * w;
    return o;
  }
};

// Real roots > 0 of sum_k c[k] x^k (c.back() != 0) via the companion matrix.
std::vector<double> positive_real_roots(const std::vector<double>& c) {
  const int n = static_cast<int>(c.size()) - 1;
  Eigen::MatrixXd C = Eigen::MatrixXd::Zero(n, n);
  for (int i = 1; i < n; ++i) C(i, i - 1) = 1;
  for (int i = 0; i < n; ++i) C(i, n - 1) = -c[static_cast<std::size_t>(i)] / c.back();
  const Eigen::VectorXcd ev = Eigen::EigenSolver<Eigen::MatrixXd>(C).eigenvalues();
  std::vector<double> out;
  for (const cd z : ev)
    if (std::abs(z.imag()) <= 1e-9 * std::abs(z) && z.real() > 0) out.push_back(z.real());
  std::sort(out.begin(), out.end());
  return out;
}

// Residual of the Cartesian equation of a periodic orbit q = rho e^{i(h Omega t + psi)}:
// i h Omega q = lambda q + sum gamma_k |q|^{2k} q + eps f e^{i h Omega t}, divided by e^{i h Omega t}.
double cartesian_residual(const PolarNormalForm& form, double eps, const FixedPoint& p, double& scale) {
  const cd u = std::polar(p.rho, p.psi);
  cd rhs = form.lambda * u;
  scale = std::abs(form.lambda) * p.rho + form.harmonic * p.omega * p.rho + eps * std::abs(form.forcing);
  double r2k = 1;
  for (const cd g : form.gamma) {
    r2k *= p.rho * p.rho;
    rhs += g * r2k * u;
    scale += std::abs(g) * r2k * p.rho;
  }
  rhs += eps * form.forcing;
  return std::abs(cd(0, form.harmonic * p.omega) * u - rhs);
}

// Trace and determinant of the real Jacobian of the same dynamics in the rotating frame
// u = q e^{-i h Omega t}: u' = (lambda - i h Omega) u + sum gamma_k |u|^{2k} u + eps f. With
// A = du'/du, B = du'/d conj(u): J = [[Re(A+B), -Im(A-B)], [Im(A+B), Re(A-B)]] in (Re u, Im u).
std::pair<double, double> cartesian_trace_det(const PolarNormalForm& form, const FixedPoint& p) {
  const cd u = std::polar(p.rho, p.psi);
  cd A = form.lambda - cd(0, form.harmonic * p.omega), B = 0;
  const double r2 = p.rho * p.rho;
  for (std::size_t j = 0; j < form.gamma.size(); ++j) {
    const double k = static_cast<double>(j + 1);
    A += form.gamma[j] * (k + 1) * std::pow(r2, k);
    B += form.gamma[j] * k * std::pow(r2, k - 1) * u * u;
  }
  const double j11 = (A + B).real(), j12 = -(A - B).imag(), j21 = (A + B).imag(), j22 = (A - B).real();
  return {j11 + j22, j11 * j22 - j12 * j21};
}

PolarNormalForm generic_form() {
  // Hardening with nonlinear damping of both signs and a forcing with a phase: nothing special.
  PolarNormalForm f;
  f.lambda = {-0.02, 2.0};
  f.gamma = {{-0.01, 0.3}, {0.002, -0.05}};
  f.forcing = {0.3, -0.4};
  return f;
}

// generic_form's response over its resonance (omega = 2): eps = 0.02, rho up to 2.
ssmkit::ssm::ForcedResponseOptions generic_options() {
  ssmkit::ssm::ForcedResponseOptions o;
  o.epsilon = 0.02;
  o.omega_min = 1.9;
  o.omega_max = 2.4;
  o.rho_max = 2.0;
  return o;
}

}  // namespace

TEST(PolarNormalForm, RatesAndDerivativesMatchTheirDefinitions) {
  const PolarNormalForm f = generic_form();
  for (const double rho : {0.0, 0.3, 1.1}) {
    const double r2 = rho * rho;
    const double a = f.lambda.real() * rho + f.gamma[0].real() * rho * r2 + f.gamma[1].real() * rho * r2 * r2;
    const double b = f.lambda.imag() + f.gamma[0].imag() * r2 + f.gamma[1].imag() * r2 * r2;
    const double da = f.lambda.real() + 3 * f.gamma[0].real() * r2 + 5 * f.gamma[1].real() * r2 * r2;
    const double db = 2 * f.gamma[0].imag() * rho + 4 * f.gamma[1].imag() * rho * r2;
    EXPECT_NEAR(f.a(rho), a, 4 * kEps);
    EXPECT_NEAR(f.b(rho), b, 4 * kEps * std::abs(b));
    EXPECT_NEAR(f.da(rho), da, 4 * kEps);
    EXPECT_NEAR(f.db(rho), db, 4 * kEps);
    if (rho > 0) {
      EXPECT_NEAR(f.a_over_rho(rho), a / rho, 4 * kEps);
    }
  }
}

TEST(PolarNormalForm, ValidateNamesEveryViolation) {
  PolarNormalForm f;
  f.lambda = {-0.1, -1.0};
  f.gamma = {{std::nan(""), 0.0}};
  f.harmonic = 0;
  try {
    f.validate();
    FAIL() << "expected ssmkit::Error";
  } catch (const ssmkit::Error& e) {
    EXPECT_THAT(e.what(), ::testing::HasSubstr("PolarNormalForm.lambda"));
    EXPECT_THAT(e.what(), ::testing::HasSubstr("Im lambda > 0"));
    EXPECT_THAT(e.what(), ::testing::HasSubstr("PolarNormalForm.gamma[0]"));
    EXPECT_THAT(e.what(), ::testing::HasSubstr("PolarNormalForm.harmonic"));
  }
  ssmkit::ssm::ForcedResponseOptions o;
  o.omega_min = 2;
  o.omega_max = 1;
  o.rho_max = 1;
  EXPECT_THROW(o.validate(), ssmkit::Error);
  PolarNormalForm unforced = generic_form();
  unforced.forcing = 0;
  o.omega_min = 1.9;
  o.omega_max = 2.1;
  try {
    (void)ssmkit::ssm::forced_response(unforced, o);
    FAIL() << "expected ssmkit::Error";
  } catch (const ssmkit::Error& e) {
    EXPECT_THAT(e.what(), ::testing::HasSubstr("PolarNormalForm.forcing"));
  }
}

// The undamped Duffing oscillator's exact frequency at displacement amplitude A is 2 pi / T with
// T = int_0^{2 pi} dphi / sqrt(w^2 + kappa A^2 (1 + sin^2 phi) / 2) (x = A sin phi in the energy
// integral; a smooth periodic integrand, so the trapezoid rule converges geometrically). Against it
// the O(3) backbone w + 3 kappa A^2 / (8 w) errs by the next Lindstedt term in A = max x:
// +21/256 kappa^2 A^4 / w^3 (15/256 from the frequency, 6/256 from A = a + kappa a^3 / (32 w^2),
// a the first harmonic), up to a relative O(kappa A^2 / w^2).
TEST(PolarBackbone, DuffingBackboneMatchesTheExactPeriodToTheNextLindstedtTerm) {
  Duffing d;
  d.zeta = 0;
  const PolarNormalForm form = d.form();
  for (const double A : {0.4, 0.2, 0.1}) {
    const int n = 512;
    double T = 0;
    for (int j = 0; j < n; ++j) {
      const double phi = 2 * kPi * j / n;
      T += 2 * kPi / n / std::sqrt(d.w * d.w + 0.5 * d.kappa * A * A * (1 + std::sin(phi) * std::sin(phi)));
    }
    const double exact = 2 * kPi / T;
    const double rho = A / d.amplitude(1.0);
    const auto bb = ssmkit::ssm::backbone(form, {rho, 2});
    ASSERT_EQ(bb.size(), 2u);
    EXPECT_NEAR(bb.back().rho, rho, 4 * kEps * rho);
    const double strength = d.kappa * A * A / (d.w * d.w);
    const double next = 21.0 / 256 * d.kappa * d.kappa * std::pow(A, 4) / std::pow(d.w, 3);
    EXPECT_NEAR(bb.back().frequency - exact, next, strength * next) << "A = " << A;
    EXPECT_NEAR(bb.back().frequency, d.w + 3 * d.kappa * A * A / (8 * d.w), 8 * kEps * d.w);
    EXPECT_EQ(bb.back().damping, 0.0);
  }
}

TEST(PolarBackbone, DampingIsDecayRateOverFrequency) {
  Duffing d;
  PolarNormalForm form = d.form();
  form.gamma[0] += cd(0.05, 0);  // amplitude-dependent damping: a/rho = -zeta w + 0.05 rho^2
  const auto bb = ssmkit::ssm::backbone(form, {0.5, 11});
  ASSERT_EQ(bb.size(), 11u);
  // rho = 0: the linear limit -Re lambda / Im lambda = zeta / sqrt(1 - zeta^2).
  EXPECT_NEAR(bb.front().damping, d.zeta / std::sqrt(1 - d.zeta * d.zeta), 4 * kEps);
  EXPECT_NEAR(bb.front().frequency, d.wd(), 4 * kEps * d.w);
  for (const auto& p : bb) {
    const double rate = d.zeta * d.w - 0.05 * p.rho * p.rho;
    EXPECT_NEAR(p.decay_rate, rate, 8 * kEps);
    EXPECT_NEAR(p.damping, rate / (d.wd() + 3 * d.kappa * p.rho * p.rho / (4 * d.wd() * d.wd())), 8 * kEps);
  }
}

// Linear oscillator (gamma = 0): the reduced dynamics keep the resonant half of the modal
// response, q = eps f e^{i Omega t} / (i Omega - lambda), so the displacement amplitude is
// eps |H(i Omega)| |i Omega - conj(lambda)| / |lambda - conj(lambda)|, H = 1 / (w^2 - Omega^2 + 2 i zeta w Omega):
// near resonance |H| itself to relative |Omega - w_d| / (2 w_d) + zeta^2 (the non-resonant half sits in W1).
TEST(PolarForcedResponse, LinearOscillatorIsTheResonantPartOfTheFrequencyResponse) {
  const Duffing d;
  const PolarNormalForm form = d.form(false);
  ssmkit::ssm::ForcedResponseOptions o = d.weakly_forced();
  o.rho_max = 1.0;
  const auto frc = ssmkit::ssm::forced_response(form, o);
  EXPECT_TRUE(frc.summary.message.empty()) << frc.summary.message;
  ASSERT_EQ(frc.branches.size(), 1u);
  const auto& pts = frc.branches[0].points;
  EXPECT_GT(pts.size(), 100u);
  EXPECT_NEAR(pts.front().omega, o.omega_min, 1e-12 * d.w);
  EXPECT_NEAR(pts.back().omega, o.omega_max, 1e-12 * d.w);
  EXPECT_EQ(frc.summary.folds, 0);
  double peak = 0;
  for (const auto& p : pts) {
    const double W = p.omega;
    const cd H = 1.0 / cd(d.w * d.w - W * W, 2 * d.zeta * d.w * W);
    const cd resonant_part = std::abs(cd(0, W) - std::conj(d.lambda())) / std::abs(2.0 * d.lambda().imag());
    EXPECT_NEAR(d.amplitude(p.rho), o.epsilon * std::abs(H) * std::abs(resonant_part), 1e-11 * d.amplitude(p.rho));
    EXPECT_LE(std::abs(d.amplitude(p.rho) / (o.epsilon * std::abs(H)) - 1),
              std::abs(W - d.wd()) / (2 * d.wd()) + d.zeta * d.zeta);
    // phase: q = rho e^{i (Omega t + psi)} is the particular solution itself
    const cd q0 = o.epsilon * form.forcing / (cd(0, W) - form.lambda);
    EXPECT_NEAR(std::abs(ssmkit::ssm::master_coordinate(form, p, 0.0) - q0), 0.0, 1e-12 * std::abs(q0));
    EXPECT_NEAR(std::abs(ssmkit::ssm::master_coordinate(form, p, 0.7) - q0 * std::exp(cd(0, 0.7 * W))), 0.0,
                1e-12 * std::abs(q0));
    EXPECT_TRUE(p.stable);
    peak = std::max(peak, p.rho);
  }
  const double exact_peak = o.epsilon * std::abs(form.forcing) / (d.zeta * d.w);
  EXPECT_LE(peak, exact_peak * (1 + 1e-12));
  EXPECT_GE(peak, exact_peak * (1 - o.tolerance));  // the turning point is a node of the curve
}

TEST(PolarForcedResponse, FixedPointsSolveTheCartesianEquationAndShareItsJacobian) {
  const PolarNormalForm form = generic_form();
  ssmkit::ssm::ForcedResponseOptions o = generic_options();
  const auto frc = ssmkit::ssm::forced_response(form, o);
  ASSERT_FALSE(frc.branches.empty());
  int checked = 0, unstable = 0;
  for (const auto& br : frc.branches)
    for (const auto& p : br.points) {
      EXPECT_GE(p.omega, o.omega_min);
      EXPECT_LE(p.omega, o.omega_max);
      EXPECT_GT(p.rho, 0);
      EXPECT_LE(p.rho, o.rho_max);
      double scale = 0;
      const double residual = cartesian_residual(form, o.epsilon, p, scale);
      // Omega = b +- sqrt(D)/rho loses about b / (b - Omega) digits: a few hundred eps of the scale.
      EXPECT_LE(residual, 256 * kEps * scale);
      const auto field = ssmkit::ssm::polar_vector_field(form, o.epsilon, p.omega, p.rho, p.psi);
      EXPECT_LE(std::abs(field[0]), 256 * kEps * scale);
      EXPECT_LE(std::abs(field[1]) * p.rho, 256 * kEps * scale);
      // Similar Jacobians (the polar map is a diffeomorphism at rho > 0): same trace and determinant.
      const auto [tr, det] = cartesian_trace_det(form, p);
      const double jscale = std::abs(form.lambda) + form.harmonic * p.omega + 1;
      EXPECT_NEAR((p.eigenvalues[0] + p.eigenvalues[1]).real(), tr, 1e-9 * jscale);
      EXPECT_NEAR((p.eigenvalues[0] * p.eigenvalues[1]).real(), det, 1e-9 * jscale * jscale);
      // (the bisected fold points have det = 0 to rounding: there either answer is right)
      if (std::abs(det) > 1e-9 * jscale * jscale && std::abs(tr) > 1e-9 * jscale) {
        EXPECT_EQ(p.stable, tr < 0 && det > 0);
      }
      unstable += p.stable ? 0 : 1;
      ++checked;
    }
  EXPECT_GT(checked, 200);
  EXPECT_GT(unstable, 0);  // this forcing bends the curve past its folds
}

// x'' + 2 zeta w x' + w^2 x + kappa x^3 = eps cos: with R = rho^2 the level set at a fixed Omega is
// the averaged-Duffing cubic c^2 R^3 + 2 c (w_d - Omega) R^2 + ((zeta w)^2 + (w_d - Omega)^2) R - (eps|f|)^2 = 0,
// c = Im gamma_1. Between the folds it has three positive roots, the middle one a saddle; the folds
// are where its discriminant vanishes, and there the stability of the FRC flips.
TEST(PolarForcedResponse, DuffingFoldsBoundTheUnstableMiddleBranch) {
  const Duffing d;
  const PolarNormalForm form = d.form();
  const double c = form.gamma[0].imag();
  // forcing that bends the peak 8 half-power widths to the right: c rho_peak^2 = 8 zeta w
  const double rho_peak = std::sqrt(8 * d.zeta * d.w / c);
  ssmkit::ssm::ForcedResponseOptions o;
  o.epsilon = d.zeta * d.w * rho_peak / std::abs(form.forcing);
  o.omega_min = 0.95 * d.w;
  o.omega_max = 1.15 * d.w;
  o.rho_max = 3 * rho_peak;
  o.tolerance = 5e-4;
  const double F = o.epsilon * std::abs(form.forcing);
  const auto cubic = [&](double W) {
    const double s = d.wd() - W;
    return std::vector<double>{-F * F, d.zeta * d.zeta * d.w * d.w + s * s, 2 * c * s, c * c};
  };
  const auto discriminant = [&](double W) {
    const auto k = cubic(W);
    const double a = k[3], b = k[2], cc = k[1], dd = k[0];
    return 18 * a * b * cc * dd - 4 * b * b * b * dd + b * b * cc * cc - 4 * a * cc * cc * cc - 27 * a * a * dd * dd;
  };
  // Folds: sign changes of the discriminant, bisected.
  std::vector<double> folds;
  const int n = 4000;
  for (int i = 0; i < n; ++i) {
    double lo = o.omega_min + (o.omega_max - o.omega_min) * i / n, hi = lo + (o.omega_max - o.omega_min) / n;
    if ((discriminant(lo) > 0) == (discriminant(hi) > 0)) continue;
    const bool lo_pos = discriminant(lo) > 0;
    for (int it = 0; it < 100; ++it) {
      const double mid = 0.5 * (lo + hi);
      ((discriminant(mid) > 0) == lo_pos ? lo : hi) = mid;
    }
    folds.push_back(0.5 * (lo + hi));
  }
  ASSERT_EQ(folds.size(), 2u);

  const auto frc = ssmkit::ssm::forced_response(form, o);
  ASSERT_EQ(frc.branches.size(), 1u) << frc.summary.message;
  EXPECT_EQ(frc.summary.folds, 2);
  EXPECT_EQ(frc.summary.isolas, 0);
  const auto& pts = frc.branches[0].points;
  std::vector<double> flips;
  for (std::size_t i = 1; i < pts.size(); ++i)
    if (pts[i].stable != pts[i - 1].stable) {
      flips.push_back(0.5 * (pts[i].omega + pts[i - 1].omega));
      // a saddle-node: Omega turns back along the curve right there
      ASSERT_GE(i, 2u);
      ASSERT_LT(i + 1, pts.size());
      EXPECT_LT((pts[i + 1].omega - pts[i].omega) * (pts[i - 1].omega - pts[i - 2].omega), 0.0);
    }
  ASSERT_EQ(flips.size(), 2u);
  std::sort(flips.begin(), flips.end());
  // The flips are bisected along the curve, and Omega is stationary at a fold: the discriminant's
  // root to rounding (its bisection is exact to ~1e-16; the determinant's zero carries ~1e-9 of Omega).
  EXPECT_NEAR(flips[0], folds[0], 1e-9 * d.w);
  EXPECT_NEAR(flips[1], folds[1], 1e-9 * d.w);
  for (const auto& p : pts)
    if (!p.stable) {
      EXPECT_GE(p.omega, folds[0] - 1e-9);
      EXPECT_LE(p.omega, folds[1] + 1e-9);
    }

  // Between the folds: three fixed points, the cubic's roots, stable-unstable-stable.
  const double mid = 0.5 * (folds[0] + folds[1]);
  const auto fps = ssmkit::ssm::fixed_points_at(form, o.epsilon, mid, o.rho_max);
  const auto roots = positive_real_roots(cubic(mid));
  ASSERT_EQ(fps.size(), 3u);
  ASSERT_EQ(roots.size(), 3u);
  for (int j = 0; j < 3; ++j) EXPECT_NEAR(fps[j].rho, std::sqrt(roots[j]), 1e-10 * rho_peak);
  EXPECT_TRUE(fps[0].stable);
  EXPECT_FALSE(fps[1].stable);
  EXPECT_TRUE(fps[2].stable);
  EXPECT_EQ(ssmkit::ssm::fixed_points_at(form, o.epsilon, 0.5 * (o.omega_min + folds[0]), o.rho_max).size(), 1u);
}

// a(rho) = rho (Re lambda + Re gamma_1 rho^2 + Re gamma_2 rho^4) = -d rho (rho^2 - r1^2)(rho^2 - r2^2):
// a limit cycle pair at r1 (unstable) and r2 (stable). A forcing weaker than max |a| between them
// leaves the level set eps|f| >= |a| in three rho intervals: the main branch from rho -> 0 and one
// isola around each limit cycle, which continuation in Omega from either end never reaches.
TEST(PolarForcedResponse, IsolasAroundLimitCyclesAreFoundClosedAndApart) {
  const double r1 = 0.3, r2 = 0.5, damping = 0.01;
  const double dd = damping / (r1 * r1 * r2 * r2);
  PolarNormalForm form;
  form.lambda = {-damping, 1.0};
  form.gamma = {{dd * (r1 * r1 + r2 * r2), 0.05}, {-dd, 0.0}};
  form.forcing = {0.0, 1.0};
  ssmkit::ssm::ForcedResponseOptions o;
  o.epsilon = 2e-4;
  o.omega_min = 0.98;
  o.omega_max = 1.03;
  o.rho_max = 0.8;
  const auto frc = ssmkit::ssm::forced_response(form, o);
  EXPECT_EQ(frc.summary.level_set_intervals, 3);
  EXPECT_EQ(frc.summary.isolas, 2);
  EXPECT_FALSE(frc.summary.reaches_rho_max);
  ASSERT_EQ(frc.branches.size(), 3u) << frc.summary.message;

  // Turning points independently: positive roots of a(rho) -+ eps|f| (degree-5 polynomials).
  const double F = o.epsilon * std::abs(form.forcing);
  std::vector<double> turning;
  for (const double sign : {-1.0, 1.0}) {
    const auto r = positive_real_roots({sign * F, form.lambda.real(), 0, form.gamma[0].real(), 0, form.gamma[1].real()});
    turning.insert(turning.end(), r.begin(), r.end());
  }
  std::sort(turning.begin(), turning.end());
  ASSERT_EQ(turning.size(), 5u);  // main-branch peak, then two per isola

  const auto& main = frc.branches[0];
  EXPECT_FALSE(main.closed);
  EXPECT_EQ(main.interval, 0);
  EXPECT_NEAR(main.points.front().omega, o.omega_min, 1e-12);
  EXPECT_NEAR(main.points.back().omega, o.omega_max, 1e-12);
  for (int k = 1; k <= 2; ++k) {
    const auto& isola = frc.branches[static_cast<std::size_t>(k)];
    EXPECT_TRUE(isola.closed);
    EXPECT_EQ(isola.interval, k);
    EXPECT_EQ(isola.points.front().rho, isola.points.back().rho);
    EXPECT_EQ(isola.points.front().omega, isola.points.back().omega);
    double lo = 1e300, hi = 0;
    for (const auto& p : isola.points) {
      lo = std::min(lo, p.rho);
      hi = std::max(hi, p.rho);
    }
    // its rho extent is exactly between the turning points (the ends are bisected, and nodes)
    EXPECT_NEAR(lo, turning[static_cast<std::size_t>(2 * k - 1)], 1e-12);
    EXPECT_NEAR(hi, turning[static_cast<std::size_t>(2 * k)], 1e-12);
    for (const auto& p : main.points) EXPECT_LT(p.rho, lo);
  }
  // Near r1 the trace a' + a/rho is positive: the whole isola repels. Around r2 both kinds meet,
  // at two saddle-nodes (Omega = b at the turning points where a = +eps|f| > 0 with a' < 0: det < 0).
  for (const auto& p : frc.branches[1].points) EXPECT_FALSE(p.stable);
  int stable = 0, flips = 0;
  const auto& outer = frc.branches[2].points;
  for (std::size_t i = 0; i < outer.size(); ++i) {
    stable += outer[i].stable ? 1 : 0;
    if (i && outer[i].stable != outer[i - 1].stable) ++flips;
  }
  EXPECT_GT(stable, 0);
  EXPECT_LT(stable, static_cast<int>(outer.size()));
  EXPECT_EQ(flips, 2);

  // A range end through the inner isola's centre Omega = b(r1): one open piece, from omega_max
  // round the far side back to omega_max (the walk starts outside, so no split at the parameter's
  // origin), ordered with no step longer than the tolerance; the outer isola is out of range.
  o.omega_max = form.b(r1);
  const auto cut = ssmkit::ssm::forced_response(form, o);
  EXPECT_EQ(cut.summary.isolas, 1);
  ASSERT_EQ(cut.branches.size(), 2u);
  const auto& piece = cut.branches[1];
  EXPECT_FALSE(piece.closed);
  EXPECT_EQ(piece.interval, 1);
  EXPECT_NEAR(piece.points.front().omega, o.omega_max, 1e-13);
  EXPECT_NEAR(piece.points.back().omega, o.omega_max, 1e-13);
  EXPECT_LT(piece.points.front().rho, r1);  // Omega_- half first, round through the lower turning point ...
  EXPECT_GT(piece.points.back().rho, r1);   // ... and back on the upper side
  const double rho_extent = turning[2] - turning[1];
  for (std::size_t i = 1; i < piece.points.size(); ++i)
    EXPECT_LE(std::hypot((piece.points[i].omega - piece.points[i - 1].omega) / (o.omega_max - o.omega_min),
                         (piece.points[i].rho - piece.points[i - 1].rho) / rho_extent),
              o.tolerance * (1 + 1e-9));
}

TEST(PolarForcedResponse, RangeEndsAndRhoMaxSplitTheCurveAndAreReported) {
  const Duffing d;
  const PolarNormalForm form = d.form(false);
  ssmkit::ssm::ForcedResponseOptions o = d.weakly_forced();
  const double peak = o.epsilon * std::abs(form.forcing) / (d.zeta * d.w);
  o.rho_max = 0.5 * peak;
  const auto cut = ssmkit::ssm::forced_response(form, o);
  EXPECT_TRUE(cut.summary.reaches_rho_max);
  EXPECT_THAT(cut.summary.message, ::testing::HasSubstr("rho_max"));
  ASSERT_EQ(cut.branches.size(), 2u);
  EXPECT_TRUE(cut.branches[0].reaches_rho_max && cut.branches[1].reaches_rho_max);
  EXPECT_DOUBLE_EQ(cut.branches[0].points.back().rho, o.rho_max);
  EXPECT_DOUBLE_EQ(cut.branches[1].points.front().rho, o.rho_max);
  // |H| at rho_max: (eps|f| / rho_max)^2 = (zeta w)^2 + (Omega - w_d)^2 on both sides
  const double detune = std::sqrt(std::pow(o.epsilon * std::abs(form.forcing) / o.rho_max, 2) -
                                  std::pow(d.zeta * d.w, 2));
  EXPECT_NEAR(cut.branches[0].points.back().omega, d.wd() - detune, 1e-12 * d.w);
  EXPECT_NEAR(cut.branches[1].points.front().omega, d.wd() + detune, 1e-12 * d.w);

  // A range far from the backbone holds only the tail Omega ~ b + eps|f|/rho at tiny rho: flagged,
  // and the message says where the backbone is.
  o.rho_max = 2 * peak;
  o.omega_min = 3 * d.w;
  o.omega_max = 3.1 * d.w;
  const auto far = ssmkit::ssm::forced_response(form, o);
  EXPECT_TRUE(far.summary.range_misses_backbone);
  EXPECT_THAT(far.summary.message, ::testing::HasSubstr("backbone spans"));
  for (const auto& br : far.branches)
    for (const auto& p : br.points) EXPECT_LT(p.rho, o.epsilon * std::abs(form.forcing) / (1.9 * d.w));
  // A range with nothing at all: the level set's Omega_- tail is below any positive range when
  // rho_max stops the curve before it comes up.
  o.omega_min = 0.5 * d.w;
  o.omega_max = 0.55 * d.w;
  o.rho_max = 0.01 * peak;  // |Omega - b| = sqrt(eps^2|f|^2 - a^2)/rho >= 0.5 w needs rho < 2 eps|f| / w
  const auto none = ssmkit::ssm::forced_response(form, o);
  EXPECT_EQ(none.branches.size(), 0u);
  EXPECT_THAT(none.summary.message, ::testing::HasSubstr("no fixed point"));
}

// A superharmonic resonance h Omega ~ Im lambda is the primary one in the variable h Omega.
TEST(PolarForcedResponse, HarmonicScalesTheFrequencyAxis) {
  PolarNormalForm primary = generic_form();
  PolarNormalForm third = primary;
  third.harmonic = 3;
  ssmkit::ssm::ForcedResponseOptions o = generic_options();
  const auto p1 = ssmkit::ssm::forced_response(primary, o);
  o.omega_min /= 3;
  o.omega_max /= 3;
  const auto p3 = ssmkit::ssm::forced_response(third, o);
  ASSERT_EQ(p1.branches.size(), p3.branches.size());
  for (std::size_t k = 0; k < p1.branches.size(); ++k) {
    ASSERT_EQ(p1.branches[k].points.size(), p3.branches[k].points.size());
    for (std::size_t i = 0; i < p1.branches[k].points.size(); ++i) {
      const auto &a = p1.branches[k].points[i], &b = p3.branches[k].points[i];
      EXPECT_NEAR(3 * b.omega, a.omega, 1e-12 * a.omega);
      EXPECT_NEAR(b.rho, a.rho, 1e-12 * a.rho);
      EXPECT_EQ(b.stable, a.stable);
      EXPECT_NEAR(ssmkit::ssm::orbit_phase(third, b, 0.3), ssmkit::ssm::orbit_phase(primary, a, 0.3), 1e-9);
    }
  }
}
