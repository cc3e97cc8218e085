// Numerics that check themselves: every test names the fault it guards, and each failed before
// the fix it accompanies.
#include <ssmkit/core/eigen_solver.hpp>
#include <ssmkit/core/mechanical_system.hpp>
#include <ssmkit/core/ode.hpp>
#include <ssmkit/core/shifted_solver.hpp>
#include <ssmkit/core/sparse_factorization.hpp>
#include <ssmkit/core/symmetry.hpp>

#include "../../core/src/factorization_impl.hpp"
#include "../../core/src/pattern_reusing_factorization.hpp"
#include "test_matrices.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <complex>
#include <limits>
#include <random>

namespace {

using cd = std::complex<double>;
using Sparse = Eigen::SparseMatrix<double>;
using ssmkit::ShiftedSolver;
using ssmkit::ShiftedSolverOptions;
using testing::HasSubstr;
constexpr double eps = std::numeric_limits<double>::epsilon();

/// Resets the process-wide fault injection when a test ends, whatever happens.
struct InjectionGuard {
  ~InjectionGuard() { ssmkit::detail::fault_injection() = {}; }
};

/// The backward error ||b - A x||_inf / (||A||_inf ||x||_inf + ||b||_inf) of x, with the
/// residual accumulated in long double: the true value for this x, not one contaminated by
/// the rounding of its own computation (which is of the same order, ~ nnz_row eps).
template <class Scalar>
double true_backward_error(const Eigen::SparseMatrix<Scalar>& a, const Eigen::Matrix<Scalar, -1, -1>& x,
                           const Eigen::Matrix<Scalar, -1, -1>& b) {
  using L = std::complex<long double>;
  double worst = 0;
  Eigen::VectorXd row_sums = Eigen::VectorXd::Zero(a.rows());
  for (int j = 0; j < a.outerSize(); ++j)
    for (typename Eigen::SparseMatrix<Scalar>::InnerIterator it(a, j); it; ++it) row_sums(it.row()) += std::abs(it.value());
  const double norm_a = row_sums.maxCoeff();
  for (Eigen::Index c = 0; c < x.cols(); ++c) {
    std::vector<L> r(static_cast<std::size_t>(a.rows()));
    for (Eigen::Index i = 0; i < a.rows(); ++i) r[i] = L(b(i, c));
    for (int j = 0; j < a.outerSize(); ++j)
      for (typename Eigen::SparseMatrix<Scalar>::InnerIterator it(a, j); it; ++it)
        r[it.row()] -= L(it.value()) * L(x(j, c));
    long double rmax = 0;
    for (const L& v : r) rmax = std::max(rmax, std::abs(v));
    const double den = norm_a * x.col(c).cwiseAbs().maxCoeff() + b.col(c).cwiseAbs().maxCoeff();
    worst = std::max(worst, static_cast<double>(rmax / den));
  }
  return worst;
}

/// D L D with L the 1-D Neumann Laplacian (singular, null vector 1) and D a random diagonal:
/// singular in exact arithmetic (null vector D^{-1} 1), regular only by rounding.
Sparse numerically_singular(int n) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(1.0, 2.0);
  Eigen::VectorXd d(n);
  for (auto& v : d) v = u(rng);
  std::vector<Eigen::Triplet<double>> t;
  for (int i = 0; i < n; ++i) {
    const double degree = (i > 0) + (i + 1 < n);
    t.emplace_back(i, i, degree * d(i) * d(i));
    if (i + 1 < n) {
      t.emplace_back(i, i + 1, -d(i) * d(i + 1));
      t.emplace_back(i + 1, i, -d(i) * d(i + 1));
    }
  }
  Sparse k(n, n);
  k.setFromTriplets(t.begin(), t.end());
  return k;
}

Eigen::MatrixXd random_block(Eigen::Index n, Eigen::Index k, unsigned seed) {
  std::mt19937 rng(seed);
  std::normal_distribution<double> g;
  Eigen::MatrixXd b(n, k);
  for (Eigen::Index i = 0; i < b.size(); ++i) b.data()[i] = g(rng);
  return b;
}

// ---- UMFPACK / SparseFactorization ------------------------------------------------------------

// Fault: UMFPACK solves were never checked (no refinement, no residual). Guard: every solve
// reports its backward error, and the value is the true one of the returned x to within the
// rounding of a residual (~ nnz per row eps; 3 here, 64 eps allowed).
TEST(SelfCheckingNumerics, EverySolveReportsItsTrueBackwardError) {
  const Sparse k = ssmkit::test::laplacian_2d(20);
  Sparse a = k;
  for (int j = 0; j + 1 < a.cols(); ++j) a.coeffRef(j, j + 1) += 0.3;  // not symmetric: UMFPACK
  ssmkit::SparseFactorization<double> real(ssmkit::FactorizationBackend::umfpack);
  real.factorize(a);
  const Eigen::MatrixXd b = random_block(a.rows(), 5, 1);
  const Eigen::MatrixXd x = real.solve(b);
  const double reported = real.last_backward_error();
  EXPECT_TRUE(std::isfinite(reported));
  EXPECT_NEAR(reported, true_backward_error(a, x, b), 64 * eps);
  EXPECT_LE(reported, 64 * eps);  // LU with partial pivoting on a matrix of cond ~ 1e3
  EXPECT_TRUE(std::isfinite(real.rcond()) && real.rcond() > 0 && real.rcond() <= 1);

  const Eigen::SparseMatrix<cd> ac = a.cast<cd>() + cd(0, 0.7) * k.cast<cd>();
  ssmkit::SparseFactorization<cd> complex(ssmkit::FactorizationBackend::umfpack);
  complex.factorize(ac);
  const Eigen::MatrixXcd bc = random_block(a.rows(), 3, 2).cast<cd>() * cd(1, -2);
  const Eigen::MatrixXcd xc = complex.solve(bc);
  EXPECT_NEAR(complex.last_backward_error(), true_backward_error(ac, xc, bc), 64 * eps);
}

// Fault: a shifted matrix singular to working precision (not an exact zero pivot) was solved
// silently. Guard: the rcond floor rejects it, naming the shift, real and complex alike.
TEST(SelfCheckingNumerics, NumericallySingularShiftIsAnErrorNamingTheShift) {
  const Sparse k = numerically_singular(200);
  Sparse m(200, 200);
  m.setIdentity();
  ShiftedSolverOptions options;
  options.backend = ssmkit::FactorizationBackend::umfpack;
  ShiftedSolver solver(k, Sparse(), m, options);
  const Eigen::MatrixXd b = random_block(200, 1, 3);
  try {
    solver.solve(0.0, b);
    ADD_FAILURE() << "a numerically singular K was solved";
  } catch (const ssmkit::Error& e) {
    EXPECT_THAT(e.what(), HasSubstr("s = 0"));
    EXPECT_THAT(e.what(), HasSubstr("min_rcond"));
  }
  ASSERT_NE(solver.accuracy(0.0), nullptr);
  EXPECT_LT(solver.accuracy(0.0)->rcond, options.min_rcond);
  EXPECT_LT(solver.stats().smallest_rcond, options.min_rcond);
  // s = 1e-20 i: K + s^2 M = K - 1e-40 I, the same matrix to working precision.
  EXPECT_THAT([&] { solver.solve(cd(0, 1e-20), b.cast<cd>()); },
              testing::ThrowsMessage<ssmkit::Error>(testing::AllOf(HasSubstr("s = 0 + 9.99"), HasSubstr("min_rcond"))));
}

// Fault: a check too strict would break near-resonant shifts, which callers handle themselves.
// Guard: a shift within 1e-7 (relative) of an eigenvalue -- rcond ~1e-7 of a normal shift --
// solves without error, with a small backward error, and its rcond is in the record.
TEST(SelfCheckingNumerics, NearResonantShiftSolvesAndReportsItsRcond) {
  const int n = 150;
  const Sparse k = ssmkit::test::laplacian_1d(n), m = ssmkit::test::lumped_mass_1d(n);
  const double lambda1 = ssmkit::test::laplacian_1d_lumped_eigenvalue(n, 1);
  ShiftedSolverOptions options;
  options.backend = ssmkit::FactorizationBackend::umfpack;
  ShiftedSolver solver(k, Sparse(), m, options);
  const cd near(0, std::sqrt(lambda1) * (1 + 1e-7));  // s^2 = -lambda1 (1 + 2e-7)
  const cd normal(0, std::sqrt(lambda1) * 0.5);
  const Eigen::MatrixXcd b = random_block(n, 4, 4).cast<cd>();
  const Eigen::MatrixXcd x = solver.solve(near, b);
  solver.solve(normal, b);
  const ssmkit::ShiftAccuracy* at_near = solver.accuracy(near);
  const ssmkit::ShiftAccuracy* at_normal = solver.accuracy(normal);
  ASSERT_NE(at_near, nullptr);
  ASSERT_NE(at_normal, nullptr);
  EXPECT_LT(at_near->rcond, 1e-5 * at_normal->rcond);
  EXPECT_GT(at_near->rcond, options.min_rcond);
  EXPECT_LE(at_near->worst_backward_error, 64 * eps);
  const Eigen::SparseMatrix<cd> a = k.cast<cd>() + (near * near) * m.cast<cd>();
  EXPECT_NEAR(at_near->worst_backward_error, true_backward_error(a, x, b), 64 * eps);
  EXPECT_EQ(at_near->rhs_columns, 4);
  EXPECT_EQ(solver.accuracy(std::conj(near)), at_near);  // the conjugate shares the record
  EXPECT_EQ(solver.accuracies().size(), 2u);
  EXPECT_DOUBLE_EQ(solver.stats().worst_backward_error,
                   std::max(at_near->worst_backward_error, at_normal->worst_backward_error));
}

// Fault: an inaccurate solve never raised an error. Guard: a backward error above
// max_backward_error throws naming the shift. An inaccurate factor is hard to make on demand
// (LU is backward stable), so a tolerance no solve meets forces the check: it runs on every
// solve and names the shift and what it measured.
TEST(SelfCheckingNumerics, BackwardErrorAboveTheToleranceIsAnErrorNamingTheShift) {
  const Sparse k = ssmkit::test::laplacian_1d(50);
  ShiftedSolverOptions options;
  options.max_backward_error = 1e-300;
  ShiftedSolver solver(k, Sparse(), k, options);
  const Eigen::MatrixXd b = random_block(50, 2, 5);
  EXPECT_THAT([&] { solver.solve(0.25, b); },
              testing::ThrowsMessage<ssmkit::Error>(
                  testing::AllOf(HasSubstr("s = 0.25"), HasSubstr("backward error"), HasSubstr("max_backward_error"))));
  EXPECT_GT(solver.stats().worst_backward_error, 0);
}

// Guard: a block of k right-hand sides equals k separate solves (one backend call for the
// block, the refinement column by column).
TEST(SelfCheckingNumerics, BlockSolveEqualsColumnSolves) {
  const Sparse k = ssmkit::test::laplacian_2d(15);
  Sparse m(225, 225);
  m.setIdentity();
  ShiftedSolver solver(k, 0.01 * k, m);
  const cd s(-0.1, 1.3);
  const Eigen::MatrixXcd b = random_block(225, 6, 6).cast<cd>() * cd(0.5, 1);
  const Eigen::MatrixXcd x = solver.solve(s, b);
  for (int j = 0; j < 6; ++j) EXPECT_LE((solver.solve(s, b.col(j)) - x.col(j)).norm(), 1e-14 * x.col(j).norm());
  EXPECT_EQ(solver.accuracy(s)->rhs_columns, 12);
}

// ---- ShiftedSolver ------------------------------------------------------------------------------

// Fault: a failed symbolic analysis left an unanalysed prototype behind, and every later shift
// failed with "call analyze() first". Guard: the failure names its cause; the next shift works.
TEST(SelfCheckingNumerics, FailedSymbolicAnalysisLeavesTheSolverUsable) {
  InjectionGuard guard;
  const Sparse k = ssmkit::test::laplacian_2d(10);
  Sparse m(100, 100);
  m.setIdentity();
  // UMFPACK by name: the automatic backend would hand an LU that runs out of memory to MUMPS
  // (mumps_backend_test.cpp, UmfpackOutOfMemoryFallsBackToMumps) instead of failing.
  ssmkit::ShiftedSolverOptions options;
  options.backend = ssmkit::FactorizationBackend::umfpack;
  ShiftedSolver solver(k, Sparse(), m, options);
  auto& f = ssmkit::detail::fault_injection();
  f.analyze_failures = 1;
  f.kind = ssmkit::detail::InjectedFault::out_of_memory;
  const cd s(0.2, 0.9);
  EXPECT_THAT([&] { solver.factor(s); }, testing::ThrowsMessage<ssmkit::Error>(HasSubstr("out of memory")));
  const Eigen::MatrixXcd b = random_block(100, 2, 8).cast<cd>();
  Eigen::MatrixXcd x;
  ASSERT_NO_THROW(x = solver.solve(s, b));
  const Eigen::SparseMatrix<cd> a = k.cast<cd>() + (s * s) * m.cast<cd>();
  EXPECT_LE((a * x - b).norm(), 1e-12 * b.norm());  // cond(K + s^2 I) ~ 1e2
}

// Fault: symmetry was tested with 1e-14 (ShiftedSolver), 1e-13 (ODE), 1e-12 (eigen solver,
// MechanicalSystem): a matrix could be symmetric for one and not for another. Guard: a matrix
// with relative asymmetry 1e-13 is symmetric for all of them (CHOLMOD in ShiftedSolver), one with
// 1e-11 for none.
TEST(SelfCheckingNumerics, OneSymmetryToleranceForTheWholeLibrary) {
  const int n = 30;
  const Sparse m = ssmkit::test::lumped_mass_1d(n);
  for (const double asymmetry : {1e-13, 1e-11}) {
    Sparse k = ssmkit::test::laplacian_1d(n);
    const double base = k.norm();
    k.coeffRef(0, 1) += asymmetry * base / std::sqrt(2.0);  // ||K - K^T||_F = sqrt(2) x that
    k.makeCompressed();
    ASSERT_NEAR(ssmkit::relative_asymmetry(k), asymmetry, 0.01 * asymmetry);
    const bool symmetric = asymmetry < ssmkit::symmetry_tolerance;
    EXPECT_EQ(ssmkit::is_symmetric(k), symmetric);

    ShiftedSolver solver(k, Sparse(), m);
    const Eigen::MatrixXd b = random_block(n, 1, 9);
    const Eigen::MatrixXd x = solver.solve(-1.0, b);
    EXPECT_EQ(solver.stats().cholmod_factors, symmetric ? 1 : 0) << "asymmetry " << asymmetry;
    // CHOLMOD solves the symmetrised lower triangle; refinement against the full K repairs it.
    EXPECT_LE(solver.stats().worst_backward_error, 64 * eps);
    EXPECT_LE((k * x + m * x - b).norm(), 1e-12 * b.norm());  // K + s^2 M at s = -1; cond ~ 4e2

    ssmkit::SymmetricEigenOptions eig;
    eig.count = 2;
    ssmkit::MechanicalSystem system;
    system.M = m;
    system.K = k;
    if (symmetric) {
      EXPECT_NO_THROW(ssmkit::symmetric_eigenpairs(k, m, eig));
      EXPECT_NO_THROW(system.validate());
    } else {
      EXPECT_THROW(ssmkit::symmetric_eigenpairs(k, m, eig), ssmkit::Error);
      EXPECT_THROW(system.validate(), ssmkit::Error);
    }
  }
}

// Guard for the refinement itself: CHOLMOD factorises the lower triangle, so for a K with
// relative asymmetry 5e-13 (symmetric by the library's tolerance) it solves a matrix off by
// ~5e-13. Measured against the full K that backward error is far above 64 eps without
// refinement (refinement_steps = 0: checked, reported, not repaired) and at rounding level with
// it (each step contracts the error by ~ asymmetry x cond(K) ~ 1e-10).
TEST(SelfCheckingNumerics, RefinementRepairsTheSolveOfANearbyFactor) {
  const int n = 40;
  Sparse k = ssmkit::test::laplacian_1d(n);
  k.coeffRef(3, 4) += 5e-13 * k.norm() / std::sqrt(2.0);
  k.makeCompressed();
  const Sparse m = ssmkit::test::lumped_mass_1d(n);
  const Eigen::MatrixXd b = random_block(n, 3, 10);
  ShiftedSolverOptions plain;
  plain.refinement_steps = 0;
  ShiftedSolver unrefined(k, Sparse(), m, plain), refined(k, Sparse(), m);
  const Eigen::MatrixXd x0 = unrefined.solve(0.5, b), x1 = refined.solve(0.5, b);
  ASSERT_EQ(unrefined.stats().cholmod_factors, 1);
  ASSERT_EQ(refined.stats().cholmod_factors, 1);
  const Sparse a = k + 0.25 * m;
  EXPECT_GT(true_backward_error(a, x0, b), 1e3 * eps);
  EXPECT_NEAR(unrefined.stats().worst_backward_error, true_backward_error(a, x0, b), 64 * eps);
  EXPECT_EQ(unrefined.stats().refinement_steps, 0);
  EXPECT_LE(true_backward_error(a, x1, b), 64 * eps);
  EXPECT_GT(refined.stats().refined_columns, 0);
}

// ---- Eigen solvers ------------------------------------------------------------------------------

/// ||K phi - lambda M phi|| / (|| |K| |phi| || + |lambda| || |M| |phi| ||), recomputed here.
template <class Vector, class Scalar>
double pair_backward_error(const Sparse& k, const Sparse& m, const Vector& phi, Scalar lambda) {
  using V = Eigen::Matrix<Scalar, -1, 1>;
  const V kphi = k.cast<Scalar>() * phi, mphi = m.cast<Scalar>() * phi;
  const Eigen::VectorXd a = phi.cwiseAbs();
  return (kphi - lambda * mphi).norm() / ((k.cwiseAbs() * a).norm() + std::abs(lambda) * (m.cwiseAbs() * a).norm());
}

// Fault: converged was Spectra's Ritz estimate alone. Guard: the summary's max_backward_error is
// the recomputed residual of the returned pairs, and converged holds it to the tolerance. Two
// computations of one residual differ by its rounding, <= (nonzeros per row + 2) eps of the
// denominator: 5 eps for these tridiagonal matrices, 16 eps allowed.
TEST(SelfCheckingNumerics, SymmetricEigenResidualIsRecomputedAndTested) {
  const int n = 200;
  const Sparse k = ssmkit::test::laplacian_1d(n), m = ssmkit::test::consistent_mass_1d(n);
  ssmkit::SymmetricEigenOptions options;
  options.count = 4;
  const auto r = ssmkit::symmetric_eigenpairs(k, m, options);
  ASSERT_TRUE(r.summary.converged) << r.summary.message;
  double worst = 0;
  for (int j = 0; j < r.eigenvalues.size(); ++j)
    worst = std::max(worst, pair_backward_error(k, m, Eigen::VectorXd(r.vectors.col(j)), r.eigenvalues(j)));
  EXPECT_NEAR(r.summary.max_backward_error, worst, 16 * eps);
  EXPECT_LE(r.summary.max_backward_error, options.tolerance);
  EXPECT_THAT(r.summary.message, HasSubstr("max_backward_error"));
}

/// symmetric_eigenpairs of the 1-D Laplacian with consistent mass on n nodes, expected not to
/// converge under `options` and to say so; returned for the case's own checks.
ssmkit::SymmetricEigenResult unconverged_laplacian_pairs(int n, const ssmkit::SymmetricEigenOptions& options) {
  const Sparse k = ssmkit::test::laplacian_1d(n), m = ssmkit::test::consistent_mass_1d(n);
  auto r = ssmkit::symmetric_eigenpairs(k, m, options);
  EXPECT_FALSE(r.summary.converged);
  EXPECT_THAT(r.summary.message, HasSubstr("not converged"));
  return r;
}

// Guard: one restart with a small Krylov space cannot converge 6 pairs: converged = false, a
// message that says so, and the residual of what came back is still reported.
TEST(SelfCheckingNumerics, SymmetricEigenTooFewIterationsIsNotConverged) {
  ssmkit::SymmetricEigenOptions options;
  options.count = 6;
  options.max_iterations = 1;
  options.krylov_dimension = 8;
  (void)unconverged_laplacian_pairs(400, options);
}

// Fault: converged trusted the Ritz estimates, which here (tolerance 1e-17, below eps) claim
// convergence that no residual in double precision can have (measured: Spectra reports success,
// the recomputed residual is ~1e-16). Guard: converged = false, and the message says why.
TEST(SelfCheckingNumerics, SymmetricEigenTooTightToleranceIsNotConverged) {
  ssmkit::SymmetricEigenOptions options;
  options.count = 2;
  options.tolerance = 1e-17;
  const auto r = unconverged_laplacian_pairs(100, options);
  EXPECT_THAT(r.summary.message, HasSubstr("max_backward_error"));
  EXPECT_GT(r.summary.max_backward_error, options.tolerance);
}

// ---- Mechanical CVODE path ----------------------------------------------------------------------

/// A 3-DOF chain M x'' + C x' + K x + f(x) = g(t) with a cubic spring force.
ssmkit::MechanicalOde chain() {
  ssmkit::MechanicalOde ode;
  Eigen::MatrixXd k(3, 3);
  k << 2, -1, 0, -1, 2, -1, 0, -1, 2;
  ode.K = k.sparseView();
  ode.M = Sparse(Eigen::MatrixXd::Identity(3, 3).sparseView());
  ode.C = 0.05 * ode.K;
  ode.force_tangent = [](const Eigen::Ref<const Eigen::VectorXd>& x) {
    return Sparse((3 * x.array().square()).matrix().asDiagonal());
  };
  return ode;
}

// Fault: the force and external-force buffers were reused without zeroing, so a callback that
// adds into its output (f += ...) summed every earlier call. Guard: adding and assigning
// callbacks give the same trajectory, bit for bit (0 + v = v exactly).
TEST(SelfCheckingNumerics, ForceBuffersAreZeroedBeforeEveryCallback) {
  ssmkit::MechanicalOde assign = chain(), add = chain();
  assign.force = [](const Eigen::Ref<const Eigen::VectorXd>& x, Eigen::Ref<Eigen::VectorXd> f) { f = x.array().cube().matrix(); };
  add.force = [](const Eigen::Ref<const Eigen::VectorXd>& x, Eigen::Ref<Eigen::VectorXd> f) { f += x.array().cube().matrix(); };
  assign.external = [](double t, const Eigen::Ref<const Eigen::VectorXd>&, const Eigen::Ref<const Eigen::VectorXd>&,
                       Eigen::Ref<Eigen::VectorXd> g) { g = Eigen::Vector3d(std::sin(t), 0, 0); };
  add.external = [](double t, const Eigen::Ref<const Eigen::VectorXd>&, const Eigen::Ref<const Eigen::VectorXd>&,
                    Eigen::Ref<Eigen::VectorXd> g) { g(0) += std::sin(t); };
  const Eigen::VectorXd x0 = Eigen::Vector3d(0.3, -0.1, 0.2), v0 = Eigen::Vector3d::Zero();
  const Eigen::VectorXd times = Eigen::VectorXd::LinSpaced(6, 0, 5);
  const auto a = ssmkit::integrate(assign, x0, v0, times);
  const auto b = ssmkit::integrate(add, x0, v0, times);
  ASSERT_TRUE(a.summary.success) << a.summary.message;
  ASSERT_TRUE(b.summary.success) << b.summary.message;
  EXPECT_EQ((a.states - b.states).cwiseAbs().maxCoeff(), 0.0);
}

// Fault: a Newton factorisation that failed for lack of memory was a step-size cut, so CVODE
// retried (and here, the fault passing, went on as if nothing happened). Guard: it stops the
// integration, unrecoverably, and says why.
TEST(SelfCheckingNumerics, OutOfMemoryInTheNewtonFactorisationStopsTheIntegration) {
  InjectionGuard guard;
  ssmkit::MechanicalOde ode = chain();
  ode.K.coeffRef(0, 2) = 0.5;  // a follower-type stiffness: not symmetric, so the Newton matrix goes to UMFPACK
  ode.force = [](const Eigen::Ref<const Eigen::VectorXd>& x, Eigen::Ref<Eigen::VectorXd> f) { f = x.array().cube().matrix(); };
  auto& f = ssmkit::detail::fault_injection();
  f.factorize_failures = 1;
  f.kind = ssmkit::detail::InjectedFault::out_of_memory;
  f.backend = ssmkit::FactorizationBackend::umfpack;  // not the mass matrix (CHOLMOD)
  const auto r = ssmkit::integrate(ode, Eigen::Vector3d(0.3, -0.1, 0.2), Eigen::Vector3d::Zero(),
                                   Eigen::VectorXd::LinSpaced(3, 0, 2));
  EXPECT_EQ(f.factorize_failures, 0);  // the fault was met
  EXPECT_FALSE(r.summary.success);
  EXPECT_THAT(r.summary.message, HasSubstr("out of memory"));
  EXPECT_THAT(r.summary.message, HasSubstr("unrecoverabl"));
}

// Fault: any CHOLMOD error switched the Newton factorisation to LU for good. Guard: only
// "not positive definite" does; another error propagates and CHOLMOD stays chosen.
TEST(SelfCheckingNumerics, OnlyIndefinitenessSwitchesCholmodToLu) {
  InjectionGuard guard;
  const Sparse a = ssmkit::test::laplacian_2d(8);
  ssmkit::detail::PatternReusingFactorization solver(/*try_cholesky=*/true);
  auto& f = ssmkit::detail::fault_injection();
  f.factorize_failures = 1;
  f.kind = ssmkit::detail::InjectedFault::backend_error;
  f.backend = ssmkit::FactorizationBackend::cholmod;
  EXPECT_THROW(solver.factorize(a), ssmkit::Error);
  EXPECT_EQ(solver.backend(), ssmkit::FactorizationBackend::cholmod);
  ASSERT_NO_THROW(solver.factorize(a));
  EXPECT_EQ(solver.backend(), ssmkit::FactorizationBackend::cholmod);
  const Eigen::VectorXd b = Eigen::VectorXd::Ones(a.rows());
  EXPECT_LE((a * solver.solve(b) - b).norm(), 1e-12 * b.norm());  // cond(a) ~ 30

  f.factorize_failures = 1;
  f.kind = ssmkit::detail::InjectedFault::not_positive_definite;
  ASSERT_NO_THROW(solver.factorize(a));  // indefinite: LU from now on
  EXPECT_EQ(solver.backend(), ssmkit::FactorizationBackend::umfpack);
  EXPECT_LE((a * solver.solve(b) - b).norm(), 1e-12 * b.norm());
}

// Fault: a FirstOrderOde without a sparse Jacobian ran CVODE's dense difference quotients at any
// size (N right-hand sides a Jacobian, N^2 memory). Guard: above OdeOptions.max_dense_size it is
// an error that says what to give instead; at the limit it runs.
TEST(SelfCheckingNumerics, DenseJacobianIsRefusedAboveTheSizeLimit) {
  ssmkit::FirstOrderOde ode;
  ode.rhs = [](double, const Eigen::Ref<const Eigen::VectorXd>& z, Eigen::Ref<Eigen::VectorXd> f) { f = -z; };
  ssmkit::OdeOptions options;
  const Eigen::VectorXd times = Eigen::VectorXd::LinSpaced(2, 0, 1);
  const auto n = options.max_dense_size + 1;
  EXPECT_THAT([&] { ssmkit::integrate(ode, Eigen::VectorXd::Ones(n), times, options); },
              testing::ThrowsMessage<ssmkit::Error>(
                  testing::AllOf(HasSubstr("max_dense_size"), HasSubstr("sparse_jacobian"))));
  options.max_dense_size = 4;
  const auto r = ssmkit::integrate(ode, Eigen::VectorXd::Ones(4), times, options);
  ASSERT_TRUE(r.summary.success) << r.summary.message;
  EXPECT_NEAR(r.states(0, 1), std::exp(-1.0), 1e-5);  // rtol 1e-8 over one time constant
}

}  // namespace
