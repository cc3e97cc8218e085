#include "pattern_reusing_factorization.hpp"

#include "factorization_impl.hpp"

#include <ssmkit/core/symmetry.hpp>

#include <algorithm>

namespace ssmkit::detail {

PatternReusingFactorization::PatternReusingFactorization(bool try_cholesky)
    : cholesky_(try_cholesky),
      factorization_(try_cholesky ? FactorizationBackend::cholmod : FactorizationBackend::umfpack, try_cholesky) {}

void PatternReusingFactorization::analyze(const Eigen::SparseMatrix<double>& embedded) {
  pattern_ = embedded;
  pattern_.coeffs().setZero();
  factorization_.analyze(embedded);
  ++analyses_;
}

void PatternReusingFactorization::factorize(const Eigen::SparseMatrix<double>& a) {
  if (pattern_.rows() != a.rows() || pattern_.cols() != a.cols()) pattern_ = Eigen::SparseMatrix<double>(a.rows(), a.cols());
  // The sum keeps every entry of the union, zeros included.
  Eigen::SparseMatrix<double> embedded = a + pattern_;
  embedded.makeCompressed();
  if (cholesky_ && !is_symmetric(embedded)) {
    cholesky_ = false;
    factorization_ = SparseFactorization<double>(FactorizationBackend::umfpack);
    pattern_.resize(0, 0);
  }
  if (!factorization_.analyzed() || embedded.nonZeros() != pattern_.nonZeros()) analyze(embedded);
  try {
    factorization_.factorize(embedded);
  } catch (const NotPositiveDefiniteError&) {
    if (!cholesky_) throw;
    // Not positive definite (e.g. a softening tangent at a large step): LU from now on. Any
    // other CHOLMOD error (out of memory, invalid input) propagates and CHOLMOD stays chosen.
    cholesky_ = false;
    factorization_ = SparseFactorization<double>(FactorizationBackend::umfpack);
    analyze(embedded);
    factorization_.factorize(embedded);
  }
  ++factorizations_;
}

void PatternReusingFactorization::factorize(const Eigen::SparseMatrix<double>& a, bool symmetric) {
  const bool same_pattern = a.isCompressed() && factorization_.analyzed() && pattern_.rows() == a.rows() &&
                            pattern_.cols() == a.cols() && pattern_.nonZeros() == a.nonZeros() &&
                            std::equal(a.outerIndexPtr(), a.outerIndexPtr() + a.cols() + 1, pattern_.outerIndexPtr()) &&
                            std::equal(a.innerIndexPtr(), a.innerIndexPtr() + a.nonZeros(), pattern_.innerIndexPtr());
  if (!same_pattern || (cholesky_ && !symmetric)) {
    factorize(a);
    return;
  }
  try {
    factorization_.factorize(a);
  } catch (const NotPositiveDefiniteError&) {
    if (!cholesky_) throw;
    cholesky_ = false;
    factorization_ = SparseFactorization<double>(FactorizationBackend::umfpack);
    analyze(a);
    factorization_.factorize(a);
  }
  ++factorizations_;
}

Eigen::VectorXd PatternReusingFactorization::solve(const Eigen::Ref<const Eigen::VectorXd>& b) const {
  return factorization_.solve(b);
}

}  // namespace ssmkit::detail
