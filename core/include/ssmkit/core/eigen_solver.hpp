// Eigenpairs of large sparse pencils by shift-invert Krylov methods (docs/ARCHITECTURE.md, Spectrum).
//  - symmetric_eigenpairs: K phi = lambda M phi, K and M symmetric, M positive definite, by
//    shift-invert Lanczos (Spectra::SymGEigsShiftSolver) on an operator that applies
//    (K - sigma M)^{-1} through a SparseFactorization (CHOLMOD when K - sigma M is positive
//    definite, real UMFPACK otherwise).
//  - symmetric_eigenpairs_strain_form: the same pencil with K given as K = B^T B by its strain
//    operator B (sqrt-weighted strains at the quadrature points, see fem::Element::strain_operator),
//    shift 0 only. K is never formed: a Q-less sparse QR of B (SuiteSparseQR) gives K = E R^T R E^T,
//    accurate to eps cond(B) = eps sqrt(cond K) where a Cholesky of K loses eps cond(K) -- the
//    difference between 1e-9 and garbage for the slowest modes of a 10^5-DOF Hermite beam.
// Non-convergence is reported in EigenSummary (converged = false), not thrown; bad input throws
// ssmkit::Error. converged is never the Krylov iteration's word alone: every returned pair's
// residual is recomputed from the input matrices (max_backward_error) and must meet the
// tolerance too.
#pragma once

#include <ssmkit/core/sparse_factorization.hpp>

#include <Eigen/Core>
#include <Eigen/SparseCore>

#include <complex>
#include <string>

namespace ssmkit {

struct EigenSummary {
  bool converged = false;
  int requested = 0, converged_count = 0, iterations = 0;  ///< iterations: Krylov restarts
  long solves = 0;                                         ///< applications of the shift-invert operator
  /// max over returned pairs of ||A v - lambda B v|| / (||A v|| + |lambda| ||B v||); strain form:
  /// ||v - lambda K^{-1} M v||_M with ||v||_M = 1 (bounds the relative eigenvalue error, see the .cpp)
  double max_relative_residual = 0;
  /// max over returned pairs of ||A v - lambda B v||_2 / (|| |A| |v| ||_2 + |lambda| || |B| |v| ||_2),
  /// recomputed from the input matrices (strain form: |A| |v| = |B|^T (|B| |v|) with the strain
  /// operator B). Its rounding floor is a few eps whatever cond(A) (the denominator holds the
  /// magnitudes that cancel in A v), so converged requires it <= tolerance.
  double max_backward_error = 0;
  double factor_seconds = 0, total_seconds = 0;
  std::string message;
  int krylov_dimension = 0;  ///< ncv actually used (automatic resolved)
  int computed_count = 0;    ///< Ritz pairs iterated: requested + guard pairs (dropped from the result)
};

struct SymmetricEigenOptions {
  int count = 6;               ///< number of eigenpairs, 1..n-1
  double shift = 0.0;          ///< sigma: the pairs nearest it are computed; must not be an eigenvalue (finite)
  double tolerance = 1e-10;    ///< Ritz-value tolerance of the Lanczos iteration and bound on max_backward_error, in (0, 1)
  int max_iterations = 1000;   ///< Lanczos restarts, >= 1
  int krylov_dimension = 0;    ///< ncv; 0: automatic (max(2 count + 1, count + 20), at most n); else count < ncv <= n
  FactorizationBackend backend = FactorizationBackend::automatic;  ///< for K - sigma M
  /// In [0, 1e-6]: ShiftedSolverOptions.min_rcond of the K - sigma M factorisation (below it the
  /// shift is refused as numerically singular; 0 disables the test). MUMPS's rcond is a condition
  /// estimate, far below UMFPACK's or CHOLMOD's pivot ratio of the same matrix: a slender solid
  /// can need a smaller value there.
  double min_rcond = 1e-14;
  bool check_mass_positive_definite = true;  ///< factorise M with CHOLMOD to prove it SPD (diagonal M: checked directly)
  void validate(Eigen::Index n) const;
};

struct SymmetricEigenResult {
  Eigen::VectorXd eigenvalues;  ///< ascending, w^2 for K phi = w^2 M phi
  Eigen::MatrixXd vectors;      ///< M-orthonormal columns
  EigenSummary summary;
};

/// The `count` eigenpairs of K phi = lambda M phi nearest `shift` (shift 0: the slowest), K, M symmetric, M positive definite.
SymmetricEigenResult symmetric_eigenpairs(const Eigen::SparseMatrix<double>& K, const Eigen::SparseMatrix<double>& M,
                                          const SymmetricEigenOptions& options = {});

/// The `count` slowest eigenpairs of K phi = lambda M phi with K = B^T B given by its strain
/// operator B (rows >= n, full column rank), M symmetric positive definite; options.shift must be
/// 0 and options.backend is unused. Eigenvalues are the Rayleigh quotients ||B phi||^2.
/// Throws ssmkit::Error for bad sizes, a non-zero shift, or a rank-deficient B (a mechanism).
SymmetricEigenResult symmetric_eigenpairs_strain_form(const Eigen::SparseMatrix<double>& B,
                                                      const Eigen::SparseMatrix<double>& M,
                                                      const SymmetricEigenOptions& options = {});

}  // namespace ssmkit
