// Factorisation of a sequence of sparse matrices of (nearly) one pattern, as CVODE's Newton
// setups produce: the pattern is the union of every pattern seen, analysed once and again
// only when it grows (a tangent whose zero entries come and go never forces a re-analysis).
// Symmetric matrices go to CHOLMOD first; the first matrix that is not symmetric
// (ssmkit::is_symmetric) or that CHOLMOD finds not positive definite switches the sequence to
// UMFPACK for good. Other backend errors propagate and change nothing (out of memory:
// detail::OutOfMemoryError, which callers treat as fatal).
#pragma once

#include <ssmkit/core/sparse_factorization.hpp>

#include <Eigen/Core>
#include <Eigen/SparseCore>

namespace ssmkit::detail {

class PatternReusingFactorization {
 public:
  /// try_cholesky: the matrices are expected symmetric positive definite.
  explicit PatternReusingFactorization(bool try_cholesky);

  /// Numeric factorisation of a (square); throws ssmkit::Error if the backend fails.
  void factorize(const Eigen::SparseMatrix<double>& a);
  /// The same, with the symmetry of a known to the caller (no symmetry test), and without the
  /// embedding copy when a is compressed with exactly the pattern last analysed: the cheap path
  /// for a caller that assembles every matrix on one fixed pattern.
  void factorize(const Eigen::SparseMatrix<double>& a, bool symmetric);
  [[nodiscard]] Eigen::VectorXd solve(const Eigen::Ref<const Eigen::VectorXd>& b) const;

  [[nodiscard]] long factorizations() const { return factorizations_; }
  [[nodiscard]] long symbolic_analyses() const { return analyses_; }
  /// cholmod while the sequence still tries Cholesky, umfpack after the switch.
  [[nodiscard]] FactorizationBackend backend() const {
    return cholesky_ ? FactorizationBackend::cholmod : FactorizationBackend::umfpack;
  }

 private:
  void analyze(const Eigen::SparseMatrix<double>& embedded);

  bool cholesky_;
  SparseFactorization<double> factorization_;
  Eigen::SparseMatrix<double> pattern_;  // union of all patterns, zero values
  long factorizations_ = 0, analyses_ = 0;
};

}  // namespace ssmkit::detail
