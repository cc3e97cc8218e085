#include <ssmkit/core/eigen_solver.hpp>

#include "eigen_checks.hpp"
#include "test_matrices.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>
#include <unsupported/Eigen/KroneckerProduct>

#include <algorithm>
#include <limits>

namespace {

using ssmkit::SymmetricEigenOptions;
using ssmkit::symmetric_eigenpairs;
using testing::HasSubstr;

// Tolerances: the Lanczos tolerance 1e-10 bounds the relative Ritz residual of nu = 1/(lambda -
// sigma); for a symmetric pencil the eigenvalue error is of the order of the squared residual
// (times the inverse gap), far below 1e-9, and the computed residual of each pair is ~1e-10.
constexpr double kEigenvalueTolerance = 1e-9;
constexpr double kResidualTolerance = 1e-8;

using ssmkit::test::expect_m_orthonormal;

TEST(SymmetricEigenpairs, OneDimensionalLaplacianWithLumpedMassMatchesClosedForm) {
  const int n = 300;
  const auto K = ssmkit::test::laplacian_1d(n), M = ssmkit::test::lumped_mass_1d(n);
  SymmetricEigenOptions options;
  options.count = 6;
  const auto r = symmetric_eigenpairs(K, M, options);
  ASSERT_NO_FATAL_FAILURE(ssmkit::test::expect_lumped_laplacian_eigenvalues(r, n, 6, kEigenvalueTolerance));
  EXPECT_LT(r.summary.max_relative_residual, kResidualTolerance);
  EXPECT_GT(r.summary.solves, 6);
  EXPECT_THAT(r.summary.message, HasSubstr("CHOLMOD"));  // K - 0 M is SPD
  expect_m_orthonormal(r.vectors, M);
}

TEST(SymmetricEigenpairs, OneDimensionalConsistentMassMatchesClosedForm) {
  const int n = 200;
  const auto K = ssmkit::test::laplacian_1d(n), M = ssmkit::test::consistent_mass_1d(n);
  SymmetricEigenOptions options;
  options.count = 5;
  const auto r = symmetric_eigenpairs(K, M, options);  // consistent M: CHOLMOD proves it SPD
  ASSERT_TRUE(r.summary.converged) << r.summary.message;
  for (int k = 0; k < 5; ++k) {
    const double exact = ssmkit::test::laplacian_1d_consistent_eigenvalue(n, k + 1);
    EXPECT_NEAR(r.eigenvalues(k), exact, kEigenvalueTolerance * exact) << "k = " << k + 1;
  }
  // Independent residual check of every returned pair.
  for (int k = 0; k < 5; ++k) {
    const Eigen::VectorXd phi = r.vectors.col(k);
    const Eigen::VectorXd kp = K * phi, mp = M * phi;
    EXPECT_LT((kp - r.eigenvalues(k) * mp).norm() / (kp.norm() + r.eigenvalues(k) * mp.norm()), kResidualTolerance);
  }
  expect_m_orthonormal(r.vectors, M);
}

TEST(SymmetricEigenpairs, BilinearPlatePairMatchesSumsOfOneDimensionalEigenvalues) {
  // K = K1 (x) M1 + M1 (x) K1, M = M1 (x) M1 (Q1 stiffness and consistent mass on a 30 x 20
  // grid): the generalised eigenvalues are lambda_p(30) + lambda_q(20) of the 1-D pairs.
  const int nx = 30, ny = 20;
  const auto kx = ssmkit::test::laplacian_1d(nx), mx = ssmkit::test::consistent_mass_1d(nx);
  const auto ky = ssmkit::test::laplacian_1d(ny), my = ssmkit::test::consistent_mass_1d(ny);
  const Eigen::SparseMatrix<double> K = Eigen::kroneckerProduct(ky, mx).eval() + Eigen::kroneckerProduct(my, kx).eval();
  const Eigen::SparseMatrix<double> M = Eigen::kroneckerProduct(my, mx).eval();
  SymmetricEigenOptions options;
  options.count = 8;
  const auto r = symmetric_eigenpairs(K, M, options);
  ASSERT_TRUE(r.summary.converged) << r.summary.message;
  std::vector<double> exact;
  for (int p = 1; p <= 9; ++p)
    for (int q = 1; q <= 9; ++q)
      exact.push_back(ssmkit::test::laplacian_1d_consistent_eigenvalue(nx, p) +
                      ssmkit::test::laplacian_1d_consistent_eigenvalue(ny, q));
  std::sort(exact.begin(), exact.end());
  for (int k = 0; k < 8; ++k) EXPECT_NEAR(r.eigenvalues(k), exact[k], kEigenvalueTolerance * exact[k]) << k;
  EXPECT_LT(r.summary.max_relative_residual, kResidualTolerance);
  expect_m_orthonormal(r.vectors, M);
}

TEST(SymmetricEigenpairs, SquareLaplacianResolvesDoubleEigenvalues) {
  const int n = 30;
  const auto K = ssmkit::test::laplacian_2d(n);
  Eigen::SparseMatrix<double> M(n * n, n * n);
  M.setIdentity();
  SymmetricEigenOptions options;
  options.count = 6;  // (1,1), (1,2)x2, (2,2), (1,3)x2
  const auto r = symmetric_eigenpairs(K, M, options);
  ASSERT_TRUE(r.summary.converged) << r.summary.message;
  std::vector<double> exact;
  for (int p = 1; p <= 4; ++p)
    for (int q = 1; q <= 4; ++q) exact.push_back(ssmkit::test::laplacian_2d_eigenvalue(n, p, q));
  std::sort(exact.begin(), exact.end());
  for (int k = 0; k < 6; ++k) EXPECT_NEAR(r.eigenvalues(k), exact[k], kEigenvalueTolerance * exact[k]) << k;
  expect_m_orthonormal(r.vectors, M);  // the two vectors of each double eigenvalue are independent
}

// The units of a model set the eigenvalues' scale (a MEMS part in SI has lambda = w^2 ~ 1e13, a
// slow structure in kg, mm, ms ~ 1e-6): the same pencil scaled by 1e-20 .. 1e20 gives the same
// eigenvalues, scaled, to the Lanczos tolerance, and none is missed (double eigenvalues included).
TEST(SymmetricEigenpairs, TheEigenvaluesScaleDoesNotMatter) {
  const int n = 30;
  const auto K = ssmkit::test::laplacian_2d(n);
  Eigen::SparseMatrix<double> M(n * n, n * n);
  M.setIdentity();
  std::vector<double> exact;
  for (int p = 1; p <= 4; ++p)
    for (int q = 1; q <= 4; ++q) exact.push_back(ssmkit::test::laplacian_2d_eigenvalue(n, p, q));
  std::sort(exact.begin(), exact.end());
  for (const double scale : {1e-20, 1e-8, 1.0, 1e8, 1e13, 1e20}) {
    SymmetricEigenOptions options;
    options.count = 6;
    options.shift = 0.0;
    const Eigen::SparseMatrix<double> Ks = scale * K;
    const auto r = symmetric_eigenpairs(Ks, M, options);
    ASSERT_TRUE(r.summary.converged) << "scale " << scale << ": " << r.summary.message;
    for (int k = 0; k < 6; ++k)
      EXPECT_NEAR(r.eigenvalues(k), scale * exact[k], kEigenvalueTolerance * scale * exact[k]) << "scale " << scale << ", " << k;
    expect_m_orthonormal(r.vectors, M);
    // An interior shift scales with them.
    options.count = 3;
    options.shift = scale * (0.6 * exact[3] + 0.4 * exact[4]);  // nearest: exact[3], then the double exact[4] = exact[5]
    const auto interior = symmetric_eigenpairs(Ks, M, options);
    ASSERT_TRUE(interior.summary.converged) << "scale " << scale << ": " << interior.summary.message;
    EXPECT_NEAR(interior.eigenvalues(0), scale * exact[3], kEigenvalueTolerance * scale * exact[3]) << "scale " << scale;
  }
}

TEST(SymmetricEigenpairs, InteriorShiftAgreesWithDenseGeneralizedSolver) {
  // A 2-D Kronecker pair with consistent mass; the shift sits inside the spectrum, so K - sigma M
  // is indefinite and the operator falls back from CHOLMOD to UMFPACK.
  const auto k1 = ssmkit::test::laplacian_1d(12), m1 = ssmkit::test::consistent_mass_1d(12);
  const Eigen::SparseMatrix<double> K = Eigen::kroneckerProduct(k1, m1).eval() + Eigen::kroneckerProduct(m1, k1).eval();
  const Eigen::SparseMatrix<double> M = Eigen::kroneckerProduct(m1, m1).eval();
  const Eigen::MatrixXd Kd(K), Md(M);
  Eigen::GeneralizedSelfAdjointEigenSolver<Eigen::MatrixXd> dense(Kd, Md);
  const Eigen::VectorXd all = dense.eigenvalues();
  const double sigma = 0.5 * (all(20) + all(21)) + 1.0;  // not an eigenvalue
  SymmetricEigenOptions options;
  options.count = 5;
  options.shift = sigma;
  const auto r = symmetric_eigenpairs(K, M, options);
  ASSERT_TRUE(r.summary.converged) << r.summary.message;
  EXPECT_THAT(r.summary.message, HasSubstr("UMFPACK"));  // K - sigma M is indefinite
  std::vector<double> nearest(all.data(), all.data() + all.size());
  std::sort(nearest.begin(), nearest.end(),
            [&](double a, double b) { return std::abs(a - sigma) < std::abs(b - sigma); });
  nearest.resize(5);
  std::sort(nearest.begin(), nearest.end());
  for (int k = 0; k < 5; ++k) EXPECT_NEAR(r.eigenvalues(k), nearest[k], kEigenvalueTolerance * nearest[k]) << k;
  EXPECT_LT(r.summary.max_relative_residual, kResidualTolerance);
  expect_m_orthonormal(r.vectors, M);
}

TEST(SymmetricEigenpairs, AllButOnePairOfATinyPencil) {
  const int n = 5;  // count = n - 1: the Krylov space is the whole space
  const auto K = ssmkit::test::laplacian_1d(n), M = ssmkit::test::consistent_mass_1d(n);
  SymmetricEigenOptions options;
  options.count = n - 1;
  const auto r = symmetric_eigenpairs(K, M, options);
  ASSERT_TRUE(r.summary.converged) << r.summary.message;
  for (int k = 0; k < n - 1; ++k) {
    const double exact = ssmkit::test::laplacian_1d_consistent_eigenvalue(n, k + 1);
    EXPECT_NEAR(r.eigenvalues(k), exact, kEigenvalueTolerance * exact) << k;
  }
}

TEST(SymmetricEigenpairs, NonConvergenceIsReportedNotThrown) {
  const auto K = ssmkit::test::laplacian_1d(400), M = ssmkit::test::lumped_mass_1d(400);
  SymmetricEigenOptions options;
  options.count = 8;
  options.krylov_dimension = 9;
  options.max_iterations = 1;
  options.tolerance = 1e-14;
  const auto r = symmetric_eigenpairs(K, M, options);
  EXPECT_FALSE(r.summary.converged);
  EXPECT_LT(r.summary.converged_count, 8);
  EXPECT_EQ(r.eigenvalues.size(), r.summary.converged_count);
  EXPECT_THAT(r.summary.message, HasSubstr("not converged"));
}

// A pencil whose fastest eigenvalues are 1e16 times its slowest (the stiff modes of a slender solid
// give its K such a spread): K's factor has rcond ~1e-16, below the default min_rcond (1e-14), so
// shift 0 is refused; min_rcond = 0 lets the same factor serve, and the slow eigenvalues are then
// exact to the Lanczos tolerance (K, M diagonal: closed form; the stiff ones only shrink the
// shift-inverted operator's spectrum towards 0, far from the wanted 1/lambda).
TEST(SymmetricEigenpairs, MinRcondDecidesWhetherAnIllConditionedShiftServes) {
  const int n = 40;
  Eigen::SparseMatrix<double> K(n, n), M(n, n);
  for (int i = 0; i < n; ++i) {
    K.insert(i, i) = i < n - 5 ? 1.0 + i : 1e16;
    M.insert(i, i) = 1.0;
  }
  SymmetricEigenOptions options;
  options.count = 3;
  try {
    symmetric_eigenpairs(K, M, options);
    FAIL() << "expected the default min_rcond to refuse shift 0";
  } catch (const ssmkit::Error& e) {
    EXPECT_THAT(e.what(), HasSubstr("min_rcond"));
  }
  options.min_rcond = 0;
  const auto r = symmetric_eigenpairs(K, M, options);
  ASSERT_TRUE(r.summary.converged) << r.summary.message;
  for (int k = 0; k < 3; ++k) EXPECT_NEAR(r.eigenvalues(k), 1.0 + k, kEigenvalueTolerance * (1.0 + k)) << k;
  options.min_rcond = 2e-6;  // outside [0, 1e-6]
  EXPECT_THROW(symmetric_eigenpairs(K, M, options), ssmkit::Error);
}

TEST(SymmetricEigenpairs, BadInputIsAnError) {
  const auto K = ssmkit::test::laplacian_1d(10), M = ssmkit::test::lumped_mass_1d(10);
  EXPECT_THROW(symmetric_eigenpairs(Eigen::SparseMatrix<double>(10, 9), M), ssmkit::Error);
  EXPECT_THROW(symmetric_eigenpairs(K, ssmkit::test::lumped_mass_1d(9)), ssmkit::Error);

  Eigen::SparseMatrix<double> nan_k = K;
  nan_k.coeffRef(4, 4) = std::numeric_limits<double>::quiet_NaN();
  EXPECT_THROW(symmetric_eigenpairs(nan_k, M), ssmkit::Error);

  SymmetricEigenOptions options;
  for (int count : {0, 10}) {
    options.count = count;
    try {
      symmetric_eigenpairs(K, M, options);
      FAIL() << "expected ssmkit::Error for count " << count;
    } catch (const ssmkit::Error& e) {
      EXPECT_THAT(e.what(), HasSubstr("count = " + std::to_string(count)));
    }
  }
  options.count = 3;
  options.krylov_dimension = 3;  // must exceed count
  EXPECT_THROW(symmetric_eigenpairs(K, M, options), ssmkit::Error);
  options.krylov_dimension = 0;
  options.tolerance = 0;
  EXPECT_THROW(symmetric_eigenpairs(K, M, options), ssmkit::Error);
  options.tolerance = 1e-10;

  Eigen::SparseMatrix<double> asymmetric = K;
  asymmetric.coeffRef(0, 1) = -2 * (10 + 1);
  EXPECT_THROW(symmetric_eigenpairs(asymmetric, M), ssmkit::Error);

  // M not positive definite: diagonal (checked entrywise) and non-diagonal (CHOLMOD).
  Eigen::SparseMatrix<double> bad_lumped = M;
  bad_lumped.coeffRef(7, 7) = -1;
  try {
    symmetric_eigenpairs(K, bad_lumped, options);
    FAIL() << "expected ssmkit::Error";
  } catch (const ssmkit::Error& e) {
    EXPECT_THAT(e.what(), HasSubstr("M(7, 7)"));
  }
  Eigen::SparseMatrix<double> indefinite = ssmkit::test::consistent_mass_1d(10);
  indefinite.coeffRef(4, 5) = indefinite.coeffRef(5, 4) = 1;  // positive diagonal, but a 2x2 minor < 0
  try {
    symmetric_eigenpairs(K, indefinite, options);
    FAIL() << "expected ssmkit::Error";
  } catch (const ssmkit::Error& e) {
    EXPECT_THAT(e.what(), HasSubstr("M is not positive definite"));
  }

  // A shift at an exact eigenvalue: K - sigma M singular.
  Eigen::SparseMatrix<double> diag(6, 6), identity(6, 6);
  for (int i = 0; i < 6; ++i) diag.insert(i, i) = i + 1.0;
  identity.setIdentity();
  options.count = 2;
  options.shift = 3.0;
  try {
    symmetric_eigenpairs(diag, identity, options);
    FAIL() << "expected ssmkit::Error";
  } catch (const ssmkit::Error& e) {
    EXPECT_THAT(e.what(), HasSubstr("shift = 3"));
    EXPECT_THAT(e.what(), HasSubstr("singular"));
  }
}

}  // namespace
