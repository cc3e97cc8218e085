// The one symmetry test of ssmkit. Every routine that requires a symmetric matrix, or picks a
// symmetric method (CHOLMOD, Lanczos) when it gets one, asks is_symmetric() so that a matrix
// is symmetric for all of the library or for none of it.
//
//   relative_asymmetry(A) = ||A - A^T||_F / ||A||_F  (0 for the zero matrix)
//   is_symmetric(A)      <=> relative_asymmetry(A) <= symmetry_tolerance
//
// Why 1e-12 (~4500 eps): element matrices B^T D B summed by quadrature in different orders
// for (i, j) and (j, i) differ by a few tens of eps, far below it; and a Cholesky factor of
// the lower triangle of such a matrix solves a matrix off by at most 1e-12 relative, a
// backward error every solve measures (SparseFactorization::last_backward_error) and that
// stays below ShiftedSolverOptions::max_backward_error (1e-10).
#pragma once

#include <Eigen/SparseCore>

namespace ssmkit {

inline constexpr double symmetry_tolerance = 1e-12;

/// ||A - A^T||_F / ||A||_F; 0 for the zero (or empty) matrix; +inf for a non-square matrix.
double relative_asymmetry(const Eigen::SparseMatrix<double>& a);

/// relative_asymmetry(a) <= symmetry_tolerance.
bool is_symmetric(const Eigen::SparseMatrix<double>& a);

}  // namespace ssmkit
