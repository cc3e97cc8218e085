// CHOLMOD backend: Cholesky A = L L^T of a real SPD matrix (supernodal or simplicial, CHOLMOD_AUTO). The symbolic factor
// (ordering + supernodal structure) is computed once by cholmod_analyze and shared; each
// numeric factor is a copy of it filled by cholmod_factorize.
#include "factorization_impl.hpp"

#include <cholmod.h>

#include <limits>
#include <string>

namespace ssmkit::detail {
namespace {

/// Every CHOLMOD status in one place; `minor` is L->minor for CHOLMOD_NOT_POSDEF.
void from_cholmod(int status, const char* call, long minor = -1) {
  switch (status) {
    case CHOLMOD_OK:
    case CHOLMOD_DSMALL:  // tiny but nonzero diagonal of L: a valid (ill-conditioned) factor
      return;
    case CHOLMOD_NOT_POSDEF:
      throw NotPositiveDefiniteError(std::string("CHOLMOD ") + call + ": matrix is not positive definite (the leading minor of order " +
                  std::to_string(minor + 1) + " fails, at column " + std::to_string(minor) +
                  "); use an LU backend (umfpack) for indefinite or singular matrices");
    case CHOLMOD_OUT_OF_MEMORY:
      throw OutOfMemoryError(std::string("CHOLMOD ") + call + ": out of memory");
    case CHOLMOD_TOO_LARGE:
      throw Error(std::string("CHOLMOD ") + call + ": problem too large (integer overflow)");
    case CHOLMOD_INVALID:
      throw Error(std::string("CHOLMOD ") + call + ": invalid matrix or argument");
    case CHOLMOD_NOT_INSTALLED:
      throw Error(std::string("CHOLMOD ") + call + ": method not installed");
    default:
      throw Error(std::string("CHOLMOD ") + call + ": failed with status " + std::to_string(status));
  }
}

/// Owns a cholmod_common (cholmod_start / cholmod_finish); printing silenced.
class CholmodCommon {
 public:
  CholmodCommon() {
    cholmod_start(&common_);
    common_.print = 0;
    common_.error_handler = nullptr;
    // CHOLMOD_AUTO: simplicial when the supernodes would be tiny (banded beam matrices: 8x
    // faster factorisation and 2.5x faster solves at 10^4 DOF than supernodal), supernodal
    // otherwise (2-D and 3-D meshes, where its dense kernels pay).
    common_.supernodal = CHOLMOD_AUTO;
    common_.final_ll = 1;       // keep L L^T (no conversion to LDL^T)
    common_.quick_return_if_not_posdef = 1;
  }
  ~CholmodCommon() { cholmod_finish(&common_); }
  CholmodCommon(const CholmodCommon&) = delete;
  CholmodCommon& operator=(const CholmodCommon&) = delete;
  cholmod_common* get() { return &common_; }

 private:
  cholmod_common common_{};
};

/// Owns a cholmod_factor; move-only.
class CholmodFactor {
 public:
  CholmodFactor() = default;
  CholmodFactor(cholmod_factor* f, std::shared_ptr<CholmodCommon> common) : f_(f), common_(std::move(common)) {}
  ~CholmodFactor() { reset(); }
  CholmodFactor(CholmodFactor&& o) noexcept : f_(o.f_), common_(std::move(o.common_)) { o.f_ = nullptr; }
  CholmodFactor& operator=(CholmodFactor&& o) noexcept {
    if (this != &o) {
      reset();
      f_ = o.f_;
      common_ = std::move(o.common_);
      o.f_ = nullptr;
    }
    return *this;
  }
  void reset() {
    if (f_) cholmod_free_factor(&f_, common_->get());
    f_ = nullptr;
  }
  cholmod_factor* get() const { return f_; }
  explicit operator bool() const { return f_ != nullptr; }

 private:
  cholmod_factor* f_ = nullptr;
  std::shared_ptr<CholmodCommon> common_;
};

/// A non-owning cholmod_sparse view of a compressed Eigen matrix, lower triangle used.
cholmod_sparse view(const Eigen::SparseMatrix<double>& a) {
  cholmod_sparse s{};
  s.nrow = static_cast<size_t>(a.rows());
  s.ncol = static_cast<size_t>(a.cols());
  s.nzmax = static_cast<size_t>(a.nonZeros());
  s.p = const_cast<int*>(a.outerIndexPtr());
  s.i = const_cast<int*>(a.innerIndexPtr());
  s.x = const_cast<double*>(a.valuePtr());
  s.stype = -1;  // symmetric, lower triangle stored (upper entries are ignored)
  s.itype = CHOLMOD_INT;
  s.xtype = CHOLMOD_REAL;
  s.dtype = CHOLMOD_DOUBLE;
  s.sorted = 1;
  s.packed = 1;
  return s;
}

struct SharedAnalysis {
  std::shared_ptr<CholmodCommon> common;
  CholmodFactor symbolic;
  FactorizationOrdering used = FactorizationOrdering::automatic;
};

class CholmodFactorization final : public FactorizationImpl<double> {
 public:
  CholmodFactorization() = default;
  explicit CholmodFactorization(std::shared_ptr<SharedAnalysis> analysis) : analysis_(std::move(analysis)) {}

  void set_ordering(FactorizationOrdering ordering) override { ordering_ = ordering; }
  FactorizationOrdering ordering_used() const override {
    return analysis_ ? analysis_->used : FactorizationOrdering::automatic;
  }

  void analyze(const Sparse& a) override {
    auto analysis = std::make_shared<SharedAnalysis>();
    analysis->common = std::make_shared<CholmodCommon>();
    cholmod_common* c = analysis->common->get();
    if (ordering_ != FactorizationOrdering::automatic) {  // one method only, no trial of others
      c->nmethods = 1;
      c->method[0].ordering = ordering_ == FactorizationOrdering::metis ? CHOLMOD_METIS : CHOLMOD_AMD;
      c->postorder = 1;
    }
    cholmod_sparse A = view(a);
    cholmod_factor* f = cholmod_analyze(&A, c);
    if (!f) from_cholmod(c->status == CHOLMOD_OK ? CHOLMOD_INVALID : c->status, "cholmod_analyze");
    analysis->symbolic = CholmodFactor(f, analysis->common);
    from_cholmod(c->status, "cholmod_analyze");
    analysis->used = f->ordering == CHOLMOD_METIS || f->ordering == CHOLMOD_NESDIS ? FactorizationOrdering::metis
                     : f->ordering == CHOLMOD_AMD                                  ? FactorizationOrdering::amd
                                                                                  : FactorizationOrdering::automatic;
    numeric_ = CholmodFactor();
    analysis_ = std::move(analysis);
  }

  void factorize(const Sparse& a) override {
    cholmod_common* c = analysis_->common->get();
    if (!numeric_) {
      cholmod_factor* f = cholmod_copy_factor(analysis_->symbolic.get(), c);
      if (!f) from_cholmod(c->status, "cholmod_copy_factor");
      numeric_ = CholmodFactor(f, analysis_->common);
    }
    cholmod_sparse A = view(a);
    const int ok = cholmod_factorize(&A, numeric_.get(), c);
    const int status = c->status;
    const long minor = static_cast<long>(numeric_.get()->minor);
    if (!ok || status != CHOLMOD_OK) {
      if (status == CHOLMOD_DSMALL && ok) return;
      numeric_ = CholmodFactor();  // a partial factor is useless
      from_cholmod(ok ? status : (status == CHOLMOD_OK ? CHOLMOD_INVALID : status), "cholmod_factorize", minor);
    }
  }

  void solve(const double* b, double* x, Eigen::Index columns) const override {
    cholmod_common* c = analysis_->common->get();
    const cholmod_factor* L = numeric_.get();
    cholmod_dense B{};
    B.nrow = L->n;
    B.ncol = static_cast<size_t>(columns);
    B.nzmax = B.nrow * B.ncol;
    B.d = B.nrow;
    B.x = const_cast<double*>(b);
    B.xtype = CHOLMOD_REAL;
    B.dtype = CHOLMOD_DOUBLE;
    cholmod_dense* X = cholmod_solve(CHOLMOD_A, const_cast<cholmod_factor*>(L), &B, c);
    if (!X) from_cholmod(c->status == CHOLMOD_OK ? CHOLMOD_INVALID : c->status, "cholmod_solve");
    const double* xs = static_cast<const double*>(X->x);
    std::copy(xs, xs + B.nzmax, x);
    cholmod_free_dense(&X, c);
  }

  std::unique_ptr<FactorizationImpl> share_analysis() const override {
    return std::make_unique<CholmodFactorization>(analysis_);
  }
  bool analyzed() const override { return analysis_ != nullptr; }
  bool factorized() const override { return static_cast<bool>(numeric_); }
  long factor_nonzeros() const override {
    if (!numeric_) return 0;
    const cholmod_factor* L = numeric_.get();
    return static_cast<long>(L->is_super ? L->xsize : L->nzmax);
  }
  double factor_megabytes() const override {
    if (!numeric_) return 0;
    const cholmod_factor* L = numeric_.get();
    // Supernodal values plus row-index structure (ssize); simplicial: values + row indices.
    const double bytes = L->is_super ? L->xsize * sizeof(double) + L->ssize * sizeof(int)
                                     : L->nzmax * (sizeof(double) + sizeof(int));
    return bytes / (1024.0 * 1024.0);
  }
  FactorizationBackend backend() const override { return FactorizationBackend::cholmod; }
  /// (min L_ii / max L_ii)^2 (cholmod_rcond).
  double rcond() const override {
    if (!numeric_) return std::numeric_limits<double>::quiet_NaN();
    return cholmod_rcond(numeric_.get(), analysis_->common->get());
  }

 private:
  std::shared_ptr<SharedAnalysis> analysis_;
  FactorizationOrdering ordering_ = FactorizationOrdering::automatic;
  CholmodFactor numeric_;
};

}  // namespace

std::unique_ptr<FactorizationImpl<double>> make_cholmod_factorization() {
  return std::make_unique<CholmodFactorization>();
}

}  // namespace ssmkit::detail
