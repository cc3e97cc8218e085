// The complex Krylov-Schur iteration (krylov_schur.hpp) on the shift-invert operator of a damped
// first-order pencil, (A - sigma B)^{-1} B, against a dense complex eigen solver: its Ritz values
// nu give the eigenvalues lambda = sigma + 1/nu nearest the shift (the way mechanical_spectrum
// uses it on the quadratic pencil).
#include <ssmkit/core/error.hpp>
#include <ssmkit/core/krylov_schur.hpp>

#include "test_matrices.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <Eigen/Eigenvalues>

#include <algorithm>
#include <limits>
#include <vector>

namespace {

using cd = std::complex<double>;
using ssmkit::krylov_schur_largest;
using ssmkit::KrylovSchurOptions;
using testing::HasSubstr;

/// A chain of N unit masses with unit springs, fixed at both ends, one dashpot at the first mass
/// and light stiffness-proportional damping (non-proportional overall), in first-order form:
/// B z' = A z with B = [[C, M], [M, 0]], A = [[-K, 0], [0, M]].
struct DampedChain {
  Eigen::MatrixXd A, B;
  explicit DampedChain(int N) {
    const Eigen::MatrixXd K = Eigen::MatrixXd(ssmkit::test::laplacian_1d(N)) * (1.0 / (N + 1));  // tridiag(-1, 2, -1)
    const Eigen::MatrixXd M = Eigen::MatrixXd::Identity(N, N);
    Eigen::MatrixXd C = 0.002 * K;
    C(0, 0) += 0.3;
    A = Eigen::MatrixXd::Zero(2 * N, 2 * N);
    B = Eigen::MatrixXd::Zero(2 * N, 2 * N);
    A.topLeftCorner(N, N) = -K;
    A.bottomRightCorner(N, N) = M;
    B.topLeftCorner(N, N) = C;
    B.topRightCorner(N, N) = M;
    B.bottomLeftCorner(N, N) = M;
  }
  [[nodiscard]] Eigen::Index size() const { return A.rows(); }
};

/// x -> (A - sigma B)^{-1} B x by a dense complex LU (exact to rounding at these sizes).
struct ShiftInvert {
  Eigen::PartialPivLU<Eigen::MatrixXcd> lu;
  Eigen::MatrixXcd B;
  long applications = 0;
  ShiftInvert(const DampedChain& chain, cd sigma)
      : lu(chain.A.cast<cd>() - sigma * chain.B.cast<cd>()), B(chain.B.cast<cd>()) {}
  Eigen::VectorXcd operator()(const Eigen::VectorXcd& x) {
    ++applications;
    return lu.solve(B * x);
  }
};

/// The `count` eigenvalues of the pencil nearest sigma (reference: eig(B^{-1} A), B invertible).
std::vector<cd> dense_nearest(const DampedChain& chain, cd sigma, int count) {
  const Eigen::MatrixXd binv_a = chain.B.partialPivLu().solve(chain.A);
  Eigen::ComplexEigenSolver<Eigen::MatrixXcd> solver(binv_a.cast<cd>(), false);
  std::vector<cd> values(solver.eigenvalues().data(), solver.eigenvalues().data() + solver.eigenvalues().size());
  std::sort(values.begin(), values.end(), [&](cd a, cd b) { return std::abs(a - sigma) < std::abs(b - sigma); });
  values.resize(static_cast<std::size_t>(count));
  return values;
}

/// The distance of `value` to the nearest eigenvalue sigma + 1/nu of the result.
double distance_to_result(const ssmkit::KrylovSchurResult& r, cd sigma, cd value) {
  double best = std::numeric_limits<double>::infinity();
  for (Eigen::Index k = 0; k < r.values.size(); ++k) best = std::min(best, std::abs(sigma + 1.0 / r.values(k) - value));
  return best;
}

// Tolerances: the Ritz residual tolerance 1e-10 bounds each residual relative to |nu|; the damped
// chain's eigenvalues are simple and well separated (condition numbers O(1..10)), so lambda is
// accurate to below 1e-8 relative; the dense reference to ~1e-13.
constexpr double kEigenvalueTolerance = 1e-8;

TEST(KrylovSchur, ShiftInvertOfADampedChainGivesTheEigenvaluesNearestTheShift) {
  const DampedChain chain(40);
  const cd sigma(-0.01, 0.8);
  ShiftInvert op(chain, sigma);
  KrylovSchurOptions options;
  options.count = 6;
  const auto r = krylov_schur_largest([&](const Eigen::VectorXcd& x) { return op(x); }, chain.size(), options);
  ASSERT_TRUE(r.converged) << r.failure;
  ASSERT_GE(r.values.size(), 6);
  EXPECT_EQ(r.applications, op.applications);
  for (const cd& ref : dense_nearest(chain, sigma, 6)) EXPECT_LT(distance_to_result(r, sigma, ref), kEigenvalueTolerance * std::abs(ref)) << ref;
  // |nu| descending, and each Ritz vector is an eigenvector of the operator on its own: the
  // residual ||Op v - nu v|| meets the tolerance relative to |nu| (unit vectors).
  for (Eigen::Index k = 0; k < r.values.size(); ++k) {
    if (k > 0) EXPECT_GE(std::abs(r.values(k - 1)), std::abs(r.values(k)));
    const Eigen::VectorXcd v = r.vectors.col(k);
    EXPECT_NEAR(v.norm(), 1.0, 1e-12);
    EXPECT_LT((op(v) - r.values(k) * v).norm(), 10 * options.tolerance * std::abs(r.values(k))) << k;
  }
}

TEST(KrylovSchur, RealOperatorWithARealStartGivesConjugatePairs) {
  const DampedChain chain(30);
  const cd sigma(-0.05, 0.0);  // a real shift: the nearest eigenvalues are lambda and conj(lambda)
  ShiftInvert op(chain, sigma);
  KrylovSchurOptions options;
  options.count = 4;
  options.real_start = true;
  const auto r = krylov_schur_largest([&](const Eigen::VectorXcd& x) { return op(x); }, chain.size(), options);
  ASSERT_TRUE(r.converged) << r.failure;
  for (const cd& ref : dense_nearest(chain, sigma, 4)) {
    EXPECT_LT(distance_to_result(r, sigma, ref), kEigenvalueTolerance * std::abs(ref)) << ref;
    EXPECT_LT(distance_to_result(r, sigma, std::conj(ref)), kEigenvalueTolerance * std::abs(ref)) << ref;
  }
}

TEST(KrylovSchur, KrylovSpaceOfFullDimensionIsExact) {
  const DampedChain chain(4);  // n = 8: the automatic Krylov dimension is n
  const cd sigma(0, 1);
  ShiftInvert op(chain, sigma);
  KrylovSchurOptions options;
  options.count = 3;
  const auto r = krylov_schur_largest([&](const Eigen::VectorXcd& x) { return op(x); }, chain.size(), options);
  ASSERT_TRUE(r.converged) << r.failure;
  EXPECT_EQ(r.ncv, 8);
  for (const cd& ref : dense_nearest(chain, sigma, 3)) EXPECT_LT(distance_to_result(r, sigma, ref), kEigenvalueTolerance * std::abs(ref)) << ref;
}

TEST(KrylovSchur, NonConvergenceIsReportedNotThrown) {
  const DampedChain chain(60);
  ShiftInvert op(chain, cd(0, 1));
  KrylovSchurOptions options;
  options.count = 10;
  options.krylov_dimension = 11;
  options.max_iterations = 1;
  options.tolerance = 1e-14;
  const auto r = krylov_schur_largest([&](const Eigen::VectorXcd& x) { return op(x); }, chain.size(), options);
  EXPECT_FALSE(r.converged);
  EXPECT_FALSE(r.failure.empty());
  EXPECT_LE(r.values.size(), r.nev);
}

TEST(KrylovSchur, BadOptionsAreAnError) {
  const auto identity = [](const Eigen::VectorXcd& x) { return x; };
  KrylovSchurOptions options;
  options.count = 9;  // n - 1 with n = 10
  EXPECT_THAT([&] { krylov_schur_largest(identity, 10, options); }, testing::ThrowsMessage<ssmkit::Error>(HasSubstr("count = 9")));
  options.count = 2;
  options.tolerance = 0;
  EXPECT_THROW(krylov_schur_largest(identity, 10, options), ssmkit::Error);
  options.tolerance = 1e-10;
  options.krylov_dimension = 2;  // not above count
  EXPECT_THROW(krylov_schur_largest(identity, 10, options), ssmkit::Error);
  options.krylov_dimension = 0;
  options.max_iterations = 0;
  EXPECT_THROW(krylov_schur_largest(identity, 10, options), ssmkit::Error);
}

}  // namespace
