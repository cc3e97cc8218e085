// symmetric_eigenpairs_strain_form: K = B^T B given by B, factorised by a QR of B. Checked against
// closed forms, against the assembled-K (Cholesky) path, and for bad input.
#include <ssmkit/core/eigen_solver.hpp>
#include <ssmkit/core/error.hpp>

#include "eigen_checks.hpp"
#include "test_matrices.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <random>

namespace {

using ssmkit::SymmetricEigenOptions;
using ssmkit::symmetric_eigenpairs_strain_form;
using testing::HasSubstr;

/// The strain operator of laplacian_1d: n + 1 element strains (x_i - x_{i-1}) / h scaled by
/// sqrt(h) (Dirichlet ends x_{-1} = x_n = 0), so B^T B = (1/h) tridiag(-1, 2, -1).
Eigen::SparseMatrix<double> laplacian_1d_strain(int n) {
  const double h = 1.0 / (n + 1), c = 1.0 / std::sqrt(h);
  std::vector<Eigen::Triplet<double>> t;
  for (int i = 0; i <= n; ++i) {
    if (i < n) t.emplace_back(i, i, c);
    if (i > 0) t.emplace_back(i, i - 1, -c);
  }
  Eigen::SparseMatrix<double> b(n + 1, n);
  b.setFromTriplets(t.begin(), t.end());
  return b;
}

// The Lanczos tolerance 1e-10 bounds the relative Ritz residual; eigenvalue errors are of its
// square plus the QR's eps cond(B) ~ 1e-16 x 400 here, so 1e-9 relative has a wide margin.
constexpr double kEigenvalueTolerance = 1e-9;

TEST(SymmetricEigenpairsStrainForm, LaplacianMatchesClosedFormAndTheOperatorIsNeverAssembled) {
  const int n = 300;
  const auto B = laplacian_1d_strain(n), M = ssmkit::test::lumped_mass_1d(n);
  ASSERT_LT((Eigen::SparseMatrix<double>(B.transpose() * B) - ssmkit::test::laplacian_1d(n)).norm(), 1e-12 * n);
  SymmetricEigenOptions options;
  options.count = 6;
  const auto r = symmetric_eigenpairs_strain_form(B, M, options);
  ASSERT_NO_FATAL_FAILURE(ssmkit::test::expect_lumped_laplacian_eigenvalues(r, n, 6, kEigenvalueTolerance));
  EXPECT_LT(r.summary.max_relative_residual, 1e-8);
  EXPECT_THAT(r.summary.message, HasSubstr("SuiteSparseQR"));
  ssmkit::test::expect_m_orthonormal(r.vectors, M);
}

TEST(SymmetricEigenpairsStrainForm, AgreesWithTheCholeskyPathOnARectangularWeightedOperator) {
  // A chain with random spring weights plus random grounding springs (2n - 1 rows x n columns)
  // and a consistent mass: K = B^T B is well conditioned (cond ~ 1e5), so both paths are
  // accurate to the Lanczos tolerance and must agree to it.
  const int n = 400;
  const Eigen::SparseMatrix<double> B = ssmkit::test::weighted_chain_strain(n, 7);
  const Eigen::SparseMatrix<double> K = B.transpose() * B, M = ssmkit::test::consistent_mass_1d(n);
  SymmetricEigenOptions options;
  options.count = 8;
  const auto strain = symmetric_eigenpairs_strain_form(B, M, options);
  const auto cholesky = ssmkit::symmetric_eigenpairs(K, M, options);
  ASSERT_TRUE(strain.summary.converged) << strain.summary.message;
  ASSERT_TRUE(cholesky.summary.converged) << cholesky.summary.message;
  ASSERT_EQ(strain.eigenvalues.size(), 8);
  for (int k = 0; k < 8; ++k) {
    EXPECT_NEAR(strain.eigenvalues(k), cholesky.eigenvalues(k), kEigenvalueTolerance * cholesky.eigenvalues(k)) << k;
    // Same M-normalised vector up to sign (simple eigenvalues: random weights split them).
    EXPECT_NEAR(std::abs(strain.vectors.col(k).dot(M * cholesky.vectors.col(k))), 1.0, 1e-8) << k;
    // And an independent residual with the assembled K (fine at this conditioning).
    const Eigen::VectorXd phi = strain.vectors.col(k);
    const Eigen::VectorXd res = K * phi - strain.eigenvalues(k) * (M * phi);
    EXPECT_LT(res.norm() / (strain.eigenvalues(k) * (M * phi).norm()), 1e-8) << k;
  }
}

TEST(SymmetricEigenpairsStrainForm, BadInputNamesTheFieldAndTheExpectation) {
  const int n = 20;
  const auto B = laplacian_1d_strain(n), M = ssmkit::test::lumped_mass_1d(n);
  const auto message = [&](const Eigen::SparseMatrix<double>& b, const Eigen::SparseMatrix<double>& m,
                           const SymmetricEigenOptions& o) -> std::string {
    try {
      symmetric_eigenpairs_strain_form(b, m, o);
    } catch (const ssmkit::Error& e) {
      return e.what();
    }
    return "no error";
  };
  SymmetricEigenOptions shifted;
  shifted.shift = 1.0;
  EXPECT_THAT(message(B, M, shifted), HasSubstr("shift"));
  EXPECT_THAT(message(B, ssmkit::test::lumped_mass_1d(n + 1), {}), HasSubstr("M size"));
  const Eigen::SparseMatrix<double> wide = B.topRows(n / 2);
  EXPECT_THAT(message(wide, M, {}), HasSubstr("B size"));
  // Column 0 duplicated into column 1: B has rank n - 1, K = B^T B is singular (a mechanism).
  Eigen::MatrixXd dense(B);
  dense.col(1) = dense.col(0);
  const Eigen::SparseMatrix<double> deficient = dense.sparseView();
  EXPECT_THAT(message(deficient, M, {}), HasSubstr("rank deficient"));
  SymmetricEigenOptions too_many;
  too_many.count = n;
  EXPECT_THAT(message(B, M, too_many), HasSubstr("count"));
}

}  // namespace
