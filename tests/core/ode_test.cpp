#include <ssmkit/core/error.hpp>
#include <ssmkit/core/ode.hpp>

#include <Eigen/LU>
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <numbers>
#include <vector>

namespace {

using ssmkit::FirstOrderOde;
using ssmkit::MechanicalOde;
using ssmkit::OdeOptions;
using ssmkit::Trajectory;
using Sparse = Eigen::SparseMatrix<double>;
using Eigen::MatrixXd;
using Eigen::VectorXd;

// m x'' + c x' + k x = 0 with m = 2, k = 8 (omega = 2), zeta = 0.05.
struct Oscillator {
  double m = 2.0, k = 8.0, zeta = 0.05;
  double omega() const { return std::sqrt(k / m); }
  double c() const { return 2 * zeta * omega() * m; }
  double x0 = 1.0, v0 = 0.5;
  /// Closed form [x(t); v(t)].
  Eigen::Vector2d exact(double t) const {
    const double w = omega(), wd = w * std::sqrt(1 - zeta * zeta), s = zeta * w;
    const double a = x0, b = (v0 + s * x0) / wd;
    const double e = std::exp(-s * t), cs = std::cos(wd * t), sn = std::sin(wd * t);
    return {e * (a * cs + b * sn), e * (-s * (a * cs + b * sn) + (-a * wd * sn + b * wd * cs))};
  }
  /// z' = f(z), z = [x; v], B = identity.
  FirstOrderOde first_order() const {
    FirstOrderOde ode;
    ode.rhs = [this](double, const Eigen::Ref<const VectorXd>& z, Eigen::Ref<VectorXd> f) {
      f(0) = z(1);
      f(1) = (-k * z(0) - c() * z(1)) / m;
    };
    return ode;
  }
  Eigen::Matrix2d jacobian() const {
    Eigen::Matrix2d j;
    j << 0, 1, -k / m, -c() / m;
    return j;
  }
  /// The same oscillator as M x'' + C x' + K x = 0, 1 x 1 matrices.
  MechanicalOde mechanical() const {
    MechanicalOde ode;
    ode.M = Sparse(MatrixXd::Constant(1, 1, m).sparseView());
    ode.C = Sparse(MatrixXd::Constant(1, 1, c()).sparseView());
    ode.K = Sparse(MatrixXd::Constant(1, 1, k).sparseView());
    return ode;
  }
  /// 41 output times over five undamped periods.
  VectorXd five_periods() const { return VectorXd::LinSpaced(41, 0, 5 * 2 * std::numbers::pi / omega()); }
};

VectorXd linspace(double a, double b, int n) { return VectorXd::LinSpaced(n, a, b); }

/// Largest |state - closed form| over the output times.
double max_error(const Trajectory& tr, const Oscillator& osc) {
  double e = 0;
  for (Eigen::Index k = 0; k < tr.times.size(); ++k) e = std::max(e, (tr.states.col(k) - osc.exact(tr.times(k))).cwiseAbs().maxCoeff());
  return e;
}

// CVODE controls the local error per step to rtol |z| + atol; over the five periods here the
// global error of the damped oscillator stays within a few hundred local tolerances (measured
// ~1e-8 at rtol 1e-10). 2e-7 = 2000 x rtol allows for that accumulation, and is still five
// orders of magnitude below the solution's size, so a wrong Newton matrix or mass handling
// (which changes the dynamics at O(1)) cannot pass.
constexpr double kTolerance = 1e-10;
constexpr double kAgreement = 2e-7;
OdeOptions tight() {
  OdeOptions o;
  o.relative_tolerance = kTolerance;
  o.absolute_tolerance = kTolerance * 1e-2;
  return o;
}

TEST(Ode, FirstOrderPathsMatchTheDampedOscillator) {
  const Oscillator osc;
  const VectorXd times = osc.five_periods();
  const VectorXd z0 = Eigen::Vector2d(osc.x0, osc.v0);

  FirstOrderOde difference_quotients = osc.first_order();
  FirstOrderOde dense = osc.first_order();
  dense.dense_jacobian = [&](double, const Eigen::Ref<const VectorXd>&, Eigen::Ref<MatrixXd> j) { j = osc.jacobian(); };
  FirstOrderOde sparse = osc.first_order();
  sparse.sparse_jacobian = [&](double, const Eigen::Ref<const VectorXd>&) { return Sparse(osc.jacobian().sparseView()); };
  // The same system as B z' = f with B = diag(1, m): f = [v; -k x - c v].
  FirstOrderOde with_mass;
  with_mass.rhs = [&](double, const Eigen::Ref<const VectorXd>& z, Eigen::Ref<VectorXd> f) {
    f(0) = z(1);
    f(1) = -osc.k * z(0) - osc.c() * z(1);
  };
  with_mass.mass = Sparse(Eigen::Vector2d(1.0, osc.m).asDiagonal().toDenseMatrix().sparseView());
  FirstOrderOde with_mass_sparse = with_mass;
  with_mass_sparse.sparse_jacobian = [&](double, const Eigen::Ref<const VectorXd>&) {
    Eigen::Matrix2d j;
    j << 0, 1, -osc.k, -osc.c();
    return Sparse(j.sparseView());
  };
  FirstOrderOde with_mass_dense = with_mass;
  with_mass_dense.dense_jacobian = [&](double, const Eigen::Ref<const VectorXd>&, Eigen::Ref<MatrixXd> j) {
    j << 0, 1, -osc.k, -osc.c();
  };

  for (const auto* ode : {&difference_quotients, &dense, &sparse, &with_mass, &with_mass_sparse, &with_mass_dense}) {
    const Trajectory tr = ssmkit::integrate(*ode, z0, times, tight());
    ASSERT_TRUE(tr.summary.success) << tr.summary.message;
    EXPECT_EQ(tr.times.size(), times.size());
    EXPECT_LT(max_error(tr, osc), kAgreement) << "path " << (ode - &difference_quotients);
    EXPECT_GT(tr.summary.steps, 0);
  }
  const Trajectory tr = ssmkit::integrate(sparse, z0, times, tight());
  EXPECT_EQ(tr.summary.symbolic_analyses, 1);  // constant pattern: analysed once
  EXPECT_EQ(tr.summary.factorizations, tr.summary.linear_setups);
}

TEST(Ode, MechanicalPathMatchesTheDampedOscillator) {
  const Oscillator osc;
  MechanicalOde ode = osc.mechanical();
  const VectorXd times = osc.five_periods();
  const Trajectory tr = ssmkit::integrate(ode, VectorXd::Constant(1, osc.x0), VectorXd::Constant(1, osc.v0), times, tight());
  ASSERT_TRUE(tr.summary.success) << tr.summary.message;
  EXPECT_EQ(tr.states.rows(), 2);
  EXPECT_LT(max_error(tr, osc), kAgreement);
  EXPECT_EQ(tr.summary.symbolic_analyses, 1);
  EXPECT_EQ(tr.summary.factorizations, tr.summary.linear_setups);
}

TEST(Ode, MechanicalOutputObserverStoresOnlyTheRequestedRows) {
  // output = [x; v] -> (x - 2 v, v): the same run as the full-state one, rows combined per time
  // (one integrator, same steps: equal to rounding), and o rows instead of 2N.
  const Oscillator osc;
  MechanicalOde ode = osc.mechanical();
  const VectorXd times = osc.five_periods();
  const VectorXd x0 = VectorXd::Constant(1, osc.x0), v0 = VectorXd::Constant(1, osc.v0);
  const Trajectory full = ssmkit::integrate(ode, x0, v0, times, tight());
  MatrixXd out(2, 2);
  out << 1.0, -2.0, 0.0, 1.0;
  ode.output = out.sparseView();
  const Trajectory observed = ssmkit::integrate(ode, x0, v0, times, tight());
  ASSERT_TRUE(observed.summary.success) << observed.summary.message;
  ASSERT_EQ(observed.states.rows(), 2);
  ASSERT_EQ(observed.states.cols(), times.size());
  EXPECT_LT((observed.states - out * full.states).cwiseAbs().maxCoeff(), 1e-12);
  ode.output = Sparse(MatrixXd::Identity(1, 3).sparseView());  // not o x 2N
  EXPECT_THAT([&] { (void)ssmkit::integrate(ode, x0, v0, times); },
              ::testing::ThrowsMessage<ssmkit::Error>(::testing::HasSubstr("MechanicalOde.output.size = 1x3")));
}

TEST(Ode, FeedbackTangentEntersTheNewtonMatrix) {
  // m x'' + c0 x' + k x = g = -c_fb v, a stiff feedback damper: the closed loop is overdamped
  // with eigenvalues lambda_slow ~ -k / c and lambda_fast ~ -c / m (c = c0 + c_fb), ratio 2.5e3.
  // Without dg/dv in the Newton matrix the iteration diverges for steps h >> m / c_fb and CVODE
  // has to resolve the fast mode; with it, BDF steps over it.
  const double m = 2.0, k = 8.0, c0 = 0.4, c_fb = 200.0, c = c0 + c_fb, x0 = 1.0, v0 = 0.5;
  const double disc = std::sqrt(c * c - 4 * m * k);
  const double l1 = (-c + disc) / (2 * m), l2 = (-c - disc) / (2 * m);
  const double b = (v0 - l1 * x0) / (l2 - l1), a = x0 - b;  // x = a e^{l1 t} + b e^{l2 t}
  MechanicalOde ode;
  ode.M = Sparse(MatrixXd::Constant(1, 1, m).sparseView());
  ode.C = Sparse(MatrixXd::Constant(1, 1, c0).sparseView());
  ode.K = Sparse(MatrixXd::Constant(1, 1, k).sparseView());
  ode.external = [&](double, const Eigen::Ref<const VectorXd>&, const Eigen::Ref<const VectorXd>& v, Eigen::Ref<VectorXd> g) {
    g(0) = -c_fb * v(0);
  };
  const VectorXd times = linspace(0, 0.5 / std::abs(l1), 11);  // half a slow time constant
  const auto error = [&](const Trajectory& tr) {
    double e = 0;
    for (Eigen::Index i = 0; i < tr.times.size(); ++i) {
      const double t = tr.times(i);
      e = std::max(e, std::abs(tr.states(0, i) - (a * std::exp(l1 * t) + b * std::exp(l2 * t))));
      e = std::max(e, std::abs(tr.states(1, i) - (a * l1 * std::exp(l1 * t) + b * l2 * std::exp(l2 * t))));
    }
    return e;
  };
  // A moderate tolerance, so that stability of the Newton iteration, not accuracy, limits
  // the steps; errors stay within the 2000 x rtol of kAgreement.
  OdeOptions loose;
  loose.relative_tolerance = 1e-6;
  loose.absolute_tolerance = 1e-8;
  const Trajectory modified = ssmkit::integrate(ode, VectorXd::Constant(1, x0), VectorXd::Constant(1, v0), times, loose);
  ode.external_tangent = [&](double, const Eigen::Ref<const VectorXd>&, const Eigen::Ref<const VectorXd>&) {
    return std::pair{Sparse(), Sparse(MatrixXd::Constant(1, 1, -c_fb).sparseView())};
  };
  const Trajectory full = ssmkit::integrate(ode, VectorXd::Constant(1, x0), VectorXd::Constant(1, v0), times, loose);
  ASSERT_TRUE(modified.summary.success) << modified.summary.message;
  ASSERT_TRUE(full.summary.success) << full.summary.message;
  EXPECT_LT(error(modified), 2000 * loose.relative_tolerance);
  EXPECT_LT(error(full), 2000 * loose.relative_tolerance);
  EXPECT_LT(10 * full.summary.steps, modified.summary.steps)  // measured: 162 vs 3268
      << full.summary.steps << " steps with the feedback tangent, " << modified.summary.steps << " without";
}

TEST(Ode, ErrorShrinksInProportionToTheTolerance) {
  // With tolerance-proportional error control the global error scales like the tolerance
  // (CVODE's design goal). Over 4 decades we require at least 2.5 decades of improvement and
  // that the error never exceeds 1000 x rtol.
  const Oscillator osc;
  FirstOrderOde ode = osc.first_order();
  ode.dense_jacobian = [&](double, const Eigen::Ref<const VectorXd>&, Eigen::Ref<MatrixXd> j) { j = osc.jacobian(); };
  const VectorXd times = linspace(0, 2 * 2 * std::numbers::pi / osc.omega(), 21);
  std::vector<double> errors;
  for (double rtol : {1e-6, 1e-8, 1e-10}) {
    OdeOptions o;
    o.relative_tolerance = rtol;
    o.absolute_tolerance = rtol * 1e-2;
    const Trajectory tr = ssmkit::integrate(ode, Eigen::Vector2d(osc.x0, osc.v0), times, o);
    ASSERT_TRUE(tr.summary.success) << tr.summary.message;
    errors.push_back(max_error(tr, osc));
    EXPECT_LT(errors.back(), 1000 * rtol) << "rtol " << rtol;
  }
  EXPECT_GT(errors[0] / errors[2], std::pow(10.0, 2.5));
  EXPECT_GT(errors[0], errors[1]);
  EXPECT_GT(errors[1], errors[2]);
}

TEST(Ode, StiffSparseSystemMatchesModalSolution) {
  // z' = A z, A = -s * (1D Laplacian, Dirichlet), N = 100: eigenvalues from -s*4 sin^2(k pi / 2(N+1)),
  // stiffness ratio ~ 4e3. Closed form through the sine modes.
  const int n = 100;
  const double s = 50.0;
  Sparse a(n, n);
  std::vector<Eigen::Triplet<double>> t;
  for (int i = 0; i < n; ++i) {
    t.emplace_back(i, i, -2 * s);
    if (i > 0) t.emplace_back(i, i - 1, s);
    if (i + 1 < n) t.emplace_back(i, i + 1, s);
  }
  a.setFromTriplets(t.begin(), t.end());
  MatrixXd phi(n, n);
  VectorXd lambda(n);
  for (int k = 1; k <= n; ++k) {
    lambda(k - 1) = -4 * s * std::pow(std::sin(k * std::numbers::pi / (2.0 * (n + 1))), 2);
    for (int i = 1; i <= n; ++i) phi(i - 1, k - 1) = std::sqrt(2.0 / (n + 1)) * std::sin(i * k * std::numbers::pi / (n + 1));
  }
  VectorXd z0(n);
  for (int i = 0; i < n; ++i) z0(i) = (i < n / 2) ? 1.0 : -0.5;  // excites all modes
  FirstOrderOde ode;
  ode.rhs = [&](double, const Eigen::Ref<const VectorXd>& z, Eigen::Ref<VectorXd> f) { f = a * z; };
  ode.sparse_jacobian = [&](double, const Eigen::Ref<const VectorXd>&) { return a; };
  const VectorXd times = linspace(0, 2.0, 5);
  OdeOptions o;
  o.relative_tolerance = 1e-9;
  o.absolute_tolerance = 1e-11;
  const Trajectory tr = ssmkit::integrate(ode, z0, times, o);
  ASSERT_TRUE(tr.summary.success) << tr.summary.message;
  const VectorXd modal0 = phi.transpose() * z0;
  for (Eigen::Index k = 0; k < times.size(); ++k) {
    const VectorXd exact = phi * (modal0.array() * (lambda.array() * times(k)).exp()).matrix();
    // rtol 1e-9 on a decaying solution: global error within ~1e3 local tolerances.
    EXPECT_LT((tr.states.col(k) - exact).cwiseAbs().maxCoeff(), 1e-6) << "t = " << times(k);
  }
  // An implicit method: far fewer steps than an explicit one would need (|lambda_max| * T / 2 ~ 2e4).
  EXPECT_LT(tr.summary.steps, 2000);
}

/// tridiag(off, diag, off), n x n.
Sparse tridiagonal(int n, double diag, double off) {
  std::vector<Eigen::Triplet<double>> t;
  for (int i = 0; i < n; ++i) {
    t.emplace_back(i, i, diag);
    if (i > 0) t.emplace_back(i, i - 1, off);
    if (i + 1 < n) t.emplace_back(i, i + 1, off);
  }
  Sparse a(n, n);
  a.setFromTriplets(t.begin(), t.end());
  return a;
}

// A chain of n masses between fixed walls, linear springs k plus cubic springs kappa (u^3 in
// each element elongation u), consistent (non-diagonal) mass matrix, Rayleigh damping.
struct DuffingChain {
  int n = 6;
  double m = 1.0, k = 10.0, kappa = 40.0, alpha = 0.02, beta = 0.002;
  Sparse M() const { return tridiagonal(n, 4 * m / 6, m / 6); }
  Sparse K() const { return tridiagonal(n, 2 * k, -k); }
  Sparse C() const { return alpha * M() + beta * K(); }
  /// Elongation of element e (e = 0..n, walls at both ends).
  double elongation(const Eigen::Ref<const VectorXd>& x, int e) const {
    const double right = e < n ? x(e) : 0.0, left = e > 0 ? x(e - 1) : 0.0;
    return right - left;
  }
  void force(const Eigen::Ref<const VectorXd>& x, Eigen::Ref<VectorXd> f) const {
    f.setZero();
    for (int e = 0; e <= n; ++e) {
      const double s = kappa * std::pow(elongation(x, e), 3);
      if (e < n) f(e) += s;
      if (e > 0) f(e - 1) -= s;
    }
  }
  Sparse tangent(const Eigen::Ref<const VectorXd>& x) const {
    std::vector<Eigen::Triplet<double>> t;
    for (int e = 0; e <= n; ++e) {
      const double d = 3 * kappa * std::pow(elongation(x, e), 2);
      if (e < n) t.emplace_back(e, e, d);
      if (e > 0) t.emplace_back(e - 1, e - 1, d);
      if (e > 0 && e < n) {
        t.emplace_back(e, e - 1, -d);
        t.emplace_back(e - 1, e, -d);
      }
    }
    Sparse a(n, n);
    a.setFromTriplets(t.begin(), t.end());
    return a.pruned();  // zero entries come and go: exercises the pattern union
  }
  double external(double t) const { return 0.8 * std::sin(1.3 * t); }  // on the first mass
};

TEST(Ode, MechanicalDuffingChainAgreesWithFirstOrderPaths) {
  const DuffingChain chain;
  const int n = chain.n;
  const Sparse M = chain.M(), C = chain.C(), K = chain.K();
  const MatrixXd M_inverse = MatrixXd(M).inverse();
  MechanicalOde mech;
  mech.M = M;
  mech.C = C;
  mech.K = K;
  mech.force = [&](const Eigen::Ref<const VectorXd>& x, Eigen::Ref<VectorXd> f) { chain.force(x, f); };
  mech.force_tangent = [&](const Eigen::Ref<const VectorXd>& x) { return chain.tangent(x); };
  mech.external = [&](double t, const Eigen::Ref<const VectorXd>&, const Eigen::Ref<const VectorXd>&, Eigen::Ref<VectorXd> g) {
    g.setZero();
    g(0) = chain.external(t);
  };
  // r(t, z) = g - C v - K x - f(x): M v' = r.
  const auto residual_force = [&](double t, const Eigen::Ref<const VectorXd>& z) {
    VectorXd f(n);
    chain.force(z.head(n), f);
    VectorXd r = -(C * z.tail(n)) - K * z.head(n) - f;
    r(0) += chain.external(t);
    return r;
  };
  // 1. Explicit first-order form z' = [v; M^{-1} r] with a dense Jacobian.
  FirstOrderOde dense;
  dense.rhs = [&](double t, const Eigen::Ref<const VectorXd>& z, Eigen::Ref<VectorXd> dz) {
    dz.head(n) = z.tail(n);
    dz.tail(n) = M_inverse * residual_force(t, z);
  };
  dense.dense_jacobian = [&](double, const Eigen::Ref<const VectorXd>& z, Eigen::Ref<MatrixXd> j) {
    j.setZero();
    j.topRightCorner(n, n).setIdentity();
    j.bottomLeftCorner(n, n) = -M_inverse * MatrixXd(K + chain.tangent(z.head(n)));
    j.bottomRightCorner(n, n) = -M_inverse * MatrixXd(C);
  };
  // 2. B z' = [v; r] with B = [I 0; 0 M] and a sparse Jacobian [0 I; -K_t -C].
  FirstOrderOde with_mass;
  MatrixXd b = MatrixXd::Identity(2 * n, 2 * n);
  b.bottomRightCorner(n, n) = MatrixXd(M);
  with_mass.mass = b.sparseView();
  with_mass.rhs = [&](double t, const Eigen::Ref<const VectorXd>& z, Eigen::Ref<VectorXd> f) {
    f.head(n) = z.tail(n);
    f.tail(n) = residual_force(t, z);
  };
  with_mass.sparse_jacobian = [&](double, const Eigen::Ref<const VectorXd>& z) {
    MatrixXd j = MatrixXd::Zero(2 * n, 2 * n);
    j.topRightCorner(n, n).setIdentity();
    j.bottomLeftCorner(n, n) = -MatrixXd(K + chain.tangent(z.head(n)));
    j.bottomRightCorner(n, n) = -MatrixXd(C);
    return Sparse(j.sparseView());
  };
  VectorXd x0 = VectorXd::Zero(n), v0 = VectorXd::Zero(n);
  x0(2) = 0.6;  // large enough that the cubic springs matter (kappa u^3 ~ k u at u = 0.5)
  v0(4) = -1.0;
  VectorXd z0(2 * n);
  z0 << x0, v0;
  const VectorXd times = linspace(0, 10.0, 51);
  const Trajectory a = ssmkit::integrate(mech, x0, v0, times, tight());
  const Trajectory b1 = ssmkit::integrate(dense, z0, times, tight());
  const Trajectory b2 = ssmkit::integrate(with_mass, z0, times, tight());
  for (const auto* tr : {&a, &b1, &b2}) ASSERT_TRUE(tr->summary.success) << tr->summary.message;
  // Three integrations of the same ODE at rtol 1e-10: each is within ~1e-7 of the truth (see
  // kAgreement), so they agree to that as well.
  EXPECT_LT((a.states - b1.states).cwiseAbs().maxCoeff(), kAgreement);
  EXPECT_LT((a.states - b2.states).cwiseAbs().maxCoeff(), kAgreement);
  // The nonlinearity is active: the linear chain differs at O(0.01) or more.
  MechanicalOde linear = mech;
  linear.force = nullptr;
  linear.force_tangent = nullptr;
  const Trajectory c = ssmkit::integrate(linear, x0, v0, times, tight());
  EXPECT_GT((a.states - c.states).cwiseAbs().maxCoeff(), 1e-2);
  EXPECT_GE(a.summary.jacobian_evaluations, 1);
  EXPECT_LE(a.summary.symbolic_analyses, n + 2);  // the pattern only grows, at most once per element
}

TEST(Ode, BlowUpIsReportedInTheSummary) {
  // z' = z^2, z(0) = 1: z = 1 / (1 - t) blows up at t = 1.
  FirstOrderOde ode;
  ode.rhs = [](double, const Eigen::Ref<const VectorXd>& z, Eigen::Ref<VectorXd> f) { f(0) = z(0) * z(0); };
  const Trajectory tr = ssmkit::integrate(ode, VectorXd::Ones(1), linspace(0, 2, 5), tight());
  EXPECT_FALSE(tr.summary.success);
  EXPECT_FALSE(tr.summary.message.empty());
  EXPECT_LT(tr.summary.reached_time, 1.0 + 1e-6);
  EXPECT_GT(tr.summary.reached_time, 0.9);
  EXPECT_EQ(tr.times.size(), 2);  // t = 0 and t = 0.5 were reached
  EXPECT_NEAR(tr.states(0, 1), 2.0, kAgreement);  // z(0.5) = 2, reached before the trouble
}

TEST(Ode, StepBudgetIsReportedInTheSummary) {
  const Oscillator osc;
  OdeOptions o = tight();
  o.max_steps = 20;
  const Trajectory tr = ssmkit::integrate(osc.first_order(), Eigen::Vector2d(1, 0), linspace(0, 50, 11), o);
  EXPECT_FALSE(tr.summary.success);
  EXPECT_NE(tr.summary.message.find("max_steps"), std::string::npos) << tr.summary.message;
  EXPECT_LE(tr.summary.steps, 20);
}

TEST(Ode, MaxStepBoundsTheStepCount) {
  const Oscillator osc;
  OdeOptions o;
  o.max_step = 0.01;
  const Trajectory tr = ssmkit::integrate(osc.first_order(), Eigen::Vector2d(1, 0), linspace(0, 1, 3), o);
  ASSERT_TRUE(tr.summary.success);
  EXPECT_GE(tr.summary.steps, 100);  // T / max_step
}

TEST(Ode, CallbackExceptionsPropagate) {
  FirstOrderOde ode;
  ode.rhs = [](double t, const Eigen::Ref<const VectorXd>&, Eigen::Ref<VectorXd> f) {
    if (t > 0.5) throw ssmkit::Error("test.rhs", "t > 0.5", "t <= 0.5");
    f.setZero();
  };
  EXPECT_THROW((void)ssmkit::integrate(ode, VectorXd::Ones(1), linspace(0, 1, 3), {}), ssmkit::Error);
}

TEST(Ode, BadInputThrows) {
  const Oscillator osc;
  const FirstOrderOde ode = osc.first_order();
  const VectorXd times = linspace(0, 1, 3);
  const double nan = std::numeric_limits<double>::quiet_NaN();
  EXPECT_THROW((void)ssmkit::integrate(ode, Eigen::Vector2d(nan, 0), times), ssmkit::Error);
  EXPECT_THROW((void)ssmkit::integrate(ode, Eigen::Vector2d(1, 0), Eigen::Vector3d(0, 1, 1)), ssmkit::Error);
  EXPECT_THROW((void)ssmkit::integrate(ode, Eigen::Vector2d(1, 0), Eigen::Vector3d(0, 1, 0.5)), ssmkit::Error);
  EXPECT_THROW((void)ssmkit::integrate(ode, Eigen::Vector2d(1, 0), VectorXd()), ssmkit::Error);
  EXPECT_THROW((void)ssmkit::integrate(ode, Eigen::Vector2d(1, 0), Eigen::Vector2d(0, nan)), ssmkit::Error);
  FirstOrderOde empty;
  EXPECT_THROW((void)ssmkit::integrate(empty, Eigen::Vector2d(1, 0), times), ssmkit::Error);
  FirstOrderOde wrong_mass = ode;
  wrong_mass.mass = Sparse(3, 3);
  wrong_mass.mass.setIdentity();
  EXPECT_THROW((void)ssmkit::integrate(wrong_mass, Eigen::Vector2d(1, 0), times), ssmkit::Error);
  FirstOrderOde singular_mass = ode;
  singular_mass.mass = Sparse(Eigen::Vector2d(1.0, 0.0).asDiagonal().toDenseMatrix().sparseView());
  singular_mass.mass.coeffRef(1, 1) = 0.0;  // stored but zero
  EXPECT_THROW((void)ssmkit::integrate(singular_mass, Eigen::Vector2d(1, 0), times), ssmkit::Error);

  OdeOptions bad;
  bad.relative_tolerance = 0;
  bad.max_steps = 0;
  try {
    (void)ssmkit::integrate(ode, Eigen::Vector2d(1, 0), times, bad);
    FAIL() << "expected ssmkit::Error";
  } catch (const ssmkit::Error& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("relative_tolerance"), std::string::npos) << what;
    EXPECT_NE(what.find("max_steps"), std::string::npos) << what;
  }

  MechanicalOde mech;
  mech.M = Sparse(MatrixXd::Identity(2, 2).sparseView());
  EXPECT_THROW((void)ssmkit::integrate(mech, VectorXd::Zero(3), VectorXd::Zero(2), times), ssmkit::Error);
  EXPECT_THROW((void)ssmkit::integrate(mech, VectorXd::Zero(2), VectorXd::Zero(1), times), ssmkit::Error);
  MechanicalOde wrong_c = mech;
  wrong_c.C = Sparse(MatrixXd::Identity(3, 3).sparseView());
  EXPECT_THROW((void)ssmkit::integrate(wrong_c, VectorXd::Zero(2), VectorXd::Zero(2), times), ssmkit::Error);
  MechanicalOde no_tangent = mech;
  no_tangent.force = [](const Eigen::Ref<const VectorXd>&, Eigen::Ref<VectorXd> f) { f.setZero(); };
  EXPECT_THROW((void)ssmkit::integrate(no_tangent, VectorXd::Zero(2), VectorXd::Zero(2), times), ssmkit::Error);
  MechanicalOde indefinite = mech;
  indefinite.M.coeffRef(1, 1) = -1.0;
  EXPECT_THROW((void)ssmkit::integrate(indefinite, VectorXd::Zero(2), VectorXd::Zero(2), times), ssmkit::Error);
  MechanicalOde empty_m;
  EXPECT_THROW((void)ssmkit::integrate(empty_m, VectorXd::Zero(0), VectorXd::Zero(0), times), ssmkit::Error);
  EXPECT_THROW((void)ssmkit::integrate(mech, Eigen::Vector2d(nan, 0), VectorXd::Zero(2), times), ssmkit::Error);
}

}  // namespace
