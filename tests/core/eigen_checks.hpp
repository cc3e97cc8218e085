// Checks of symmetric_eigenpairs' results the eigen solver tests share.
#pragma once

#include "test_matrices.hpp"

#include <ssmkit/core/eigen_solver.hpp>

#include <gtest/gtest.h>

namespace ssmkit::test {

/// r converged with the `count` lowest eigenvalues of (laplacian_1d(n), lumped_mass_1d(n)), each
/// to relative `tolerance`. Call it under ASSERT_NO_FATAL_FAILURE: a result that did not converge
/// or holds another count is not compared.
inline void expect_lumped_laplacian_eigenvalues(const SymmetricEigenResult& r, int n, int count, double tolerance) {
  ASSERT_TRUE(r.summary.converged) << r.summary.message;
  ASSERT_EQ(r.eigenvalues.size(), count);
  for (int k = 0; k < count; ++k) {
    const double exact = laplacian_1d_lumped_eigenvalue(n, k + 1);
    EXPECT_NEAR(r.eigenvalues(k), exact, tolerance * exact) << "k = " << k + 1;
  }
}

/// phi^T M phi = I to 1e-9 (Frobenius norm).
inline void expect_m_orthonormal(const Eigen::MatrixXd& phi, const Eigen::SparseMatrix<double>& M) {
  const Eigen::MatrixXd gram = phi.transpose() * (M * phi);
  EXPECT_LT((gram - Eigen::MatrixXd::Identity(gram.rows(), gram.cols())).norm(), 1e-9);
}

}  // namespace ssmkit::test
