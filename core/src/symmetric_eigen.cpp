// symmetric_eigenpairs: shift-invert Lanczos (Spectra::SymGEigsShiftSolver, GEigsMode::ShiftInvert)
// on K phi = lambda M phi, as the exactly scaled pencil (K, s M) (lanczos_scale: the units of a
// model must not decide whether Spectra's convergence test is relative). Spectra iterates on
// nu = 1/(lambda - sigma) with the operator
// (K - sigma M)^{-1} M, which our ShiftInvertOperator applies through a ShiftedSolver
// (CHOLMOD when K - sigma M is positive definite, real UMFPACK otherwise). Spectra's own
// SymShiftInvert would factorise with Eigen's SparseLU, much slower at 10^5 DOF.
// symmetric_eigenpairs_strain_form runs the same driver on (B^T B)^{-1} M with K = B^T B applied
// through a Q-less sparse QR of B (strain_form_qr.hpp).
#include <ssmkit/core/eigen_solver.hpp>
#include <ssmkit/core/shifted_solver.hpp>
#include <ssmkit/core/symmetry.hpp>
#include <ssmkit/core/timing.hpp>

#include "factorization_impl.hpp"
#include "krylov_sizes.hpp"
#include "strain_form_qr.hpp"

#include <Spectra/SymGEigsShiftSolver.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>
#include <optional>

namespace ssmkit {
namespace {

std::string size_text(const Eigen::SparseMatrix<double>& a) { return std::to_string(a.rows()) + "x" + std::to_string(a.cols()); }

/// Throws unless `ok`, naming `who: name size` with the matrix's actual size.
void require_size(bool ok, const std::string& who, const char* name, const Eigen::SparseMatrix<double>& a,
                  const std::string& expected) {
  if (!ok) throw Error(who + ": " + name + " size", size_text(a), expected);
}

/// y = (K - sigma M)^{-1} x, the operator concept of Spectra's shift-invert modes.
class ShiftInvertOperator {
 public:
  using Scalar = double;
  ShiftInvertOperator(const Eigen::SparseMatrix<double>& K, const Eigen::SparseMatrix<double>& M,
                      FactorizationBackend backend, double min_rcond)
      : solver_(K, -M, Eigen::SparseMatrix<double>(), options(backend, min_rcond)) {}
  Eigen::Index rows() const { return solver_.size(); }
  Eigen::Index cols() const { return solver_.size(); }
  /// Spectra's shift is in the scaled pencil's units (lanczos_scale): sigma = scale * that.
  void set_shift(double scaled_sigma) {
    sigma_ = scaled_sigma * scale_;
    solver_.factor(sigma_);  // K + sigma (-M)
  }
  void set_scale(double scale) { scale_ = scale; }
  void perform_op(const double* x_in, double* y_out) {
    const Eigen::Map<const Eigen::VectorXd> x(x_in, rows());
    Eigen::Map<Eigen::VectorXd>(y_out, rows()) = solver_.solve(sigma_, x);
  }
  const ShiftedSolverStats& stats() const { return solver_.stats(); }

 private:
  static ShiftedSolverOptions options(FactorizationBackend backend, double min_rcond) {
    ShiftedSolverOptions o{backend, 1e12};
    o.min_rcond = min_rcond;
    return o;
  }
  ShiftedSolver solver_;
  double sigma_ = 0, scale_ = 1;
};

/// y = s M x: the mass of the scaled pencil (K, s M) Spectra iterates on (lanczos_scale).
class MassOperator {
 public:
  using Scalar = double;
  MassOperator(const Eigen::SparseMatrix<double>& M, double scale) : m_(M), scale_(scale) {}
  Eigen::Index rows() const { return m_.rows(); }
  Eigen::Index cols() const { return m_.cols(); }
  void perform_op(const double* x_in, double* y_out) const {
    Eigen::Map<Eigen::VectorXd> y(y_out, rows());
    y.noalias() = m_ * Eigen::Map<const Eigen::VectorXd>(x_in, cols());
    y *= scale_;
  }

 private:
  const Eigen::SparseMatrix<double>& m_;
  double scale_;
};

/// The power of two s at or below max(max_i K_ii / M_ii, |sigma|) (K_ii / M_ii is a Rayleigh
/// quotient of K, M: between the pencil's smallest and largest eigenvalue). Spectra iterates on nu = 1 / (lambda~ - sigma~) of the
/// pencil (K, s M), lambda~ = lambda / s, and its convergence test is relative only where
/// |nu| > eps^(2/3) (absolute below: a threshold of tolerance * eps^(2/3) stops it early and
/// misses eigenvalues). The units of a model set lambda's scale (a MEMS part in SI: lambda ~ 1e13,
/// nu ~ 1e-13); with s the wanted nu are >= 1 whatever the units, and as a power of two the
/// scaling is exact (the same pencil to the last bit; lambda = s lambda~ exactly).
double lanczos_scale(const Eigen::VectorXd& k_diagonal, const Eigen::SparseMatrix<double>& M, double shift) {
  double ratio = std::isfinite(shift) ? std::abs(shift) : 0.0;
  const Eigen::VectorXd m_diagonal = M.diagonal();
  for (Eigen::Index i = 0; i < k_diagonal.size(); ++i)
    if (m_diagonal(i) > 0 && std::isfinite(k_diagonal(i) / m_diagonal(i))) ratio = std::max(ratio, k_diagonal(i) / m_diagonal(i));
  if (!(ratio > 0) || !std::isfinite(ratio)) return 1.0;
  return std::ldexp(1.0, std::ilogb(ratio));
}

void require_symmetric(const Eigen::SparseMatrix<double>& a, const char* name) {
  if (!is_symmetric(a))
    throw Error(std::string("symmetric_eigenpairs: ") + name + " asymmetry ||A - A^T||_F / ||A||_F",
                to_display(relative_asymmetry(a)),
                "a symmetric matrix (at most ssmkit::symmetry_tolerance = " + to_display(symmetry_tolerance) + ")");
}

/// Throws unless M is positive definite: proven cheaply when M has a positive diagonal and is
/// diagonally dominant (Gershgorin; lumped masses), otherwise by a CHOLMOD factorisation.
void require_positive_definite(const Eigen::SparseMatrix<double>& M) {
  Eigen::VectorXd diagonal = Eigen::VectorXd::Zero(M.rows()), off = Eigen::VectorXd::Zero(M.rows());
  for (Eigen::Index j = 0; j < M.outerSize(); ++j)
    for (Eigen::SparseMatrix<double>::InnerIterator it(M, j); it; ++it)
      (it.row() == j ? diagonal(j) : off(it.row())) += it.row() == j ? it.value() : std::abs(it.value());
  for (Eigen::Index i = 0; i < diagonal.size(); ++i)
    if (!(diagonal(i) > 0))
      throw Error("symmetric_eigenpairs: M(" + std::to_string(i) + ", " + std::to_string(i) + ")",
                  to_display(diagonal(i)), "positive (M must be positive definite)");
  if ((diagonal.array() > off.array()).all()) return;
  SparseFactorization<double> f(FactorizationBackend::cholmod, true);
  try {
    f.factorize(M);
  } catch (const detail::NotPositiveDefiniteError& e) {
    throw Error(std::string("symmetric_eigenpairs: M is not positive definite: ") + e.what());
  }
}

}  // namespace

void SymmetricEigenOptions::validate(Eigen::Index n) const {
  Violations v;
  v.require(count >= 1 && count <= n - 1, "count", count, "1..n-1 with n = " + std::to_string(n));
  v.require(std::isfinite(shift), "shift", shift, "a finite number");
  v.require(tolerance > 0 && tolerance < 1, "tolerance", tolerance, "in (0, 1)");
  v.require(max_iterations >= 1, "max_iterations", max_iterations, ">= 1");
  v.require(krylov_dimension == 0 || (krylov_dimension > count && krylov_dimension <= n), "krylov_dimension",
            krylov_dimension, "0 (automatic) or count < krylov_dimension <= n = " + std::to_string(n));
  v.require(min_rcond >= 0 && min_rcond <= 1e-6, "min_rcond", min_rcond, "in [0, 1e-6]");
  v.throw_if_any("SymmetricEigenOptions");
}

namespace {

/// What the shared Lanczos driver needs from an entry point.
struct LanczosOutcome {
  Eigen::Index nconv = 0;
  int nev = 0;
  bool ritz_converged = false;  // Spectra's verdict, before the residual check
};

/// ||K phi - lambda M phi|| / (|| |K| |phi| || + |lambda| || |M| |phi| ||), given K phi and |K| |phi|.
double backward_error(const Eigen::VectorXd& kphi, const Eigen::VectorXd& abs_k_abs_phi, const Eigen::SparseMatrix<double>& M,
                      const Eigen::VectorXd& phi, double lambda) {
  const Eigen::VectorXd abs_phi = phi.cwiseAbs();
  const double den = abs_k_abs_phi.norm() + std::abs(lambda) * (M.cwiseAbs() * abs_phi).norm();
  const double num = (kphi - lambda * (M * phi)).norm();
  return den > 0 ? num / den : (num > 0 ? std::numeric_limits<double>::infinity() : 0.0);
}

/// Shared by both entry points: Spectra's shift-invert Lanczos on `op` (applies (K - sigma M)^{-1},
/// factorises in set_shift), keeping the `count` converged pairs nearest the shift (the guard
/// pairs dropped), ascending, M-normalised. `refine(phi, lambda)` may replace lambda by a more
/// accurate Rayleigh quotient; `residual(phi, lambda)` is the relative residual reported in the
/// summary, `backward(phi, lambda)` the backward error converged is tested on. `scale`
/// (lanczos_scale) is handed to op here. Fills result and summary except message and total_seconds.
template <class Op, class Refine, class Residual, class Backward>
LanczosOutcome shift_invert_lanczos(Op& op, const Eigen::SparseMatrix<double>& M, double scale, const SymmetricEigenOptions& options,
                                    SymmetricEigenResult& result, std::string& failure, Refine refine, Residual residual,
                                    Backward backward) {
  EigenSummary& summary = result.summary;
  summary.requested = options.count;
  const Eigen::Index n = M.rows();
  const auto t_factor = Clock::now();
  if (options.check_mass_positive_definite) require_positive_definite(M);
  op.set_scale(scale);
  MassOperator bop(M, scale);
  const auto [nev, ncv] = detail::krylov_sizes(options.count, options.krylov_dimension, n);
  std::optional<Spectra::SymGEigsShiftSolver<Op, MassOperator, Spectra::GEigsMode::ShiftInvert>> eigs;
  try {
    eigs.emplace(op, bop, nev, ncv, options.shift / scale);  // factorises K - sigma M
  } catch (const Error& e) {
    throw Error(std::string("symmetric_eigenpairs: shift = ") + to_display(options.shift) +
                " is unusable (an eigenvalue, or K - shift M singular; for free structures use a small negative shift): " +
                e.what());
  }
  summary.factor_seconds = seconds_since(t_factor);
  summary.krylov_dimension = ncv;
  summary.computed_count = nev;

  eigs->init();
  LanczosOutcome outcome;
  outcome.nev = nev;
  try {
    outcome.nconv = eigs->compute(Spectra::SortRule::LargestMagn, options.max_iterations, options.tolerance,
                                  Spectra::SortRule::LargestMagn);
  } catch (const Error&) {
    throw;
  } catch (const std::exception& e) {  // Spectra's own numerical failures are outcomes, not misuse
    failure = e.what();
  }
  summary.iterations = static_cast<int>(eigs->num_iterations());
  summary.converged = failure.empty() && eigs->info() == Spectra::CompInfo::Successful;

  if (outcome.nconv > 0 && failure.empty()) {
    const Eigen::VectorXd values = scale * eigs->eigenvalues();  // of (K, M)
    const Eigen::MatrixXd vectors = eigs->eigenvectors();
    // The `count` converged pairs nearest the shift (dropping the guard pairs), ascending.
    std::vector<Eigen::Index> order(values.size());
    std::iota(order.begin(), order.end(), 0);
    std::sort(order.begin(), order.end(), [&](auto a, auto b) {
      return std::abs(values(a) - options.shift) < std::abs(values(b) - options.shift);
    });
    order.resize(std::min<std::size_t>(order.size(), options.count));
    std::vector<std::pair<double, Eigen::VectorXd>> pairs;
    for (const Eigen::Index k : order) {
      Eigen::VectorXd phi = vectors.col(k);
      phi /= std::sqrt(phi.dot(M * phi));  // M-normalise (Spectra's are s M-normalised)
      pairs.emplace_back(refine(phi, values(k)), std::move(phi));
    }
    std::sort(pairs.begin(), pairs.end(), [](const auto& a, const auto& b) { return a.first < b.first; });
    result.eigenvalues.resize(static_cast<Eigen::Index>(pairs.size()));
    result.vectors.resize(n, static_cast<Eigen::Index>(pairs.size()));
    for (std::size_t j = 0; j < pairs.size(); ++j) {
      result.eigenvalues(j) = pairs[j].first;
      result.vectors.col(j) = pairs[j].second;
      summary.max_relative_residual = std::max(summary.max_relative_residual, residual(pairs[j].second, pairs[j].first));
      const double eta = backward(pairs[j].second, pairs[j].first);
      if (!(eta <= summary.max_backward_error)) summary.max_backward_error = eta;  // NaN-safe max
    }
  }
  summary.converged_count = static_cast<int>(result.eigenvalues.size());
  // The Ritz estimates are Spectra's word; the recomputed residual is ours.
  outcome.ritz_converged = summary.converged;
  summary.converged = summary.converged && summary.converged_count == options.count &&
                      summary.max_backward_error <= options.tolerance;
  return outcome;
}

std::string lanczos_message(const EigenSummary& summary, const LanczosOutcome& outcome, int count, double tolerance,
                            const std::string& factor, const std::string& failure) {
  const std::string residual_check = "max_backward_error = " + to_display(summary.max_backward_error) +
                                     (summary.max_backward_error <= tolerance ? " <= " : " > ") + "tolerance " +
                                     to_display(tolerance);
  std::string verdict;
  if (summary.converged)
    verdict = "converged: " + std::to_string(outcome.nconv) + " eigenpairs (" + std::to_string(outcome.nev - count) +
              " guard pairs beyond count), " + residual_check;
  else if (outcome.ritz_converged)
    verdict = "not converged: the Ritz estimates met the tolerance but the recomputed residuals do not (" +
              residual_check + ", " + std::to_string(summary.converged_count) + " of " + std::to_string(count) +
              " pairs returned; a tolerance below the rounding floor of a residual (a few eps) cannot be met, otherwise suspect the factorisation or the shift)";
  else
    verdict = "not converged: " + std::to_string(outcome.nconv) + " of " + std::to_string(outcome.nev) +
              " eigenpairs after " + std::to_string(summary.iterations) +
              " restarts (raise max_iterations or krylov_dimension), " + residual_check;
  return verdict +
         "; " + factor + ", ncv = " + std::to_string(summary.krylov_dimension) +
         (failure.empty() ? "" : "; Spectra failed: " + failure);
}

/// y = (B^T B)^{-1} x through a Q-less sparse QR of B; shift 0 only (validated by the caller).
class StrainFormOperator {
 public:
  using Scalar = double;
  explicit StrainFormOperator(const detail::StrainFormQR& qr) : qr_(qr) {}
  Eigen::Index rows() const { return qr_.size(); }
  Eigen::Index cols() const { return qr_.size(); }
  void set_shift(double) {}  // K = B^T B was factorised once, at sigma = 0
  void set_scale(double) {}  // its shift is 0 in any units
  void perform_op(const double* x_in, double* y_out) {
    Eigen::Map<Eigen::VectorXd>(y_out, rows()) = qr_.solve(Eigen::Map<const Eigen::VectorXd>(x_in, rows()));
    ++solves_;
  }
  long solves() const { return solves_; }

 private:
  const detail::StrainFormQR& qr_;
  long solves_ = 0;
};

}  // namespace

SymmetricEigenResult symmetric_eigenpairs(const Eigen::SparseMatrix<double>& K, const Eigen::SparseMatrix<double>& M,
                                          const SymmetricEigenOptions& options) {
  const auto t_start = Clock::now();
  const Eigen::Index n = K.rows();
  require_size(n >= 2 && K.cols() == n, "symmetric_eigenpairs", "K", K, "a square matrix of size >= 2");
  require_size(M.rows() == n && M.cols() == n, "symmetric_eigenpairs", "M", M, "the size of K, " + size_text(K));
  options.validate(n);
  require_finite(K, "symmetric_eigenpairs: K");
  require_finite(M, "symmetric_eigenpairs: M");
  require_symmetric(K, "K");
  require_symmetric(M, "M");

  SymmetricEigenResult result;
  ShiftInvertOperator op(K, M, options.backend, options.min_rcond);
  std::string failure;
  const auto keep = [](const Eigen::VectorXd&, double lambda) { return lambda; };
  const auto residual = [&](const Eigen::VectorXd& phi, double lambda) {
    const Eigen::VectorXd kphi = K * phi, mphi = M * phi;
    return (kphi - lambda * mphi).norm() / (kphi.norm() + std::abs(lambda) * mphi.norm());
  };
  const Eigen::SparseMatrix<double> abs_k = K.cwiseAbs();
  const auto backward = [&](const Eigen::VectorXd& phi, double lambda) {
    return backward_error(K * phi, abs_k * phi.cwiseAbs(), M, phi, lambda);
  };
  const LanczosOutcome outcome =
      shift_invert_lanczos(op, M, lanczos_scale(K.diagonal(), M, options.shift), options, result, failure, keep, residual, backward);
  result.summary.solves = op.stats().solves;
  const std::string backend = op.stats().cholmod_factors > 0                  ? "CHOLMOD"
                              : options.backend == FactorizationBackend::mumps ? "MUMPS"
                                                                                : "UMFPACK";
  result.summary.message = lanczos_message(result.summary, outcome, options.count, options.tolerance,
                                           "K - shift M factorised by " + backend, failure);
  result.summary.total_seconds = seconds_since(t_start);
  return result;
}

SymmetricEigenResult symmetric_eigenpairs_strain_form(const Eigen::SparseMatrix<double>& B,
                                                      const Eigen::SparseMatrix<double>& M,
                                                      const SymmetricEigenOptions& options) {
  const auto t_start = Clock::now();
  const Eigen::Index n = B.cols();
  const std::string who = "symmetric_eigenpairs_strain_form";
  require_size(n >= 2 && B.rows() >= n, who, "B", B, "rows >= columns >= 2 (K = B^T B must be positive definite)");
  require_size(M.rows() == n && M.cols() == n, who, "M", M,
               "B.cols() x B.cols() = " + std::to_string(n) + "x" + std::to_string(n));
  options.validate(n);
  require(options.shift == 0.0, "symmetric_eigenpairs_strain_form: SymmetricEigenOptions.shift", options.shift,
          "0 (the strain form factorises K = B^T B itself; use symmetric_eigenpairs for other shifts)");
  require_finite(B, "symmetric_eigenpairs_strain_form: B");
  require_finite(M, "symmetric_eigenpairs_strain_form: M");
  require_symmetric(M, "M");

  SymmetricEigenResult result;
  const auto t_factor = Clock::now();
  std::optional<detail::StrainFormQR> qr;
  try {
    qr.emplace(B);
  } catch (const Error& e) {
    throw Error(std::string("symmetric_eigenpairs_strain_form: ") + e.what());
  }
  const double qr_seconds = seconds_since(t_factor);
  StrainFormOperator op(*qr);
  std::string failure;
  // lambda = ||B phi||^2 for M-normalised phi: the Rayleigh quotient, accurate to rounding in
  // B phi (relative ~ eps cond(B)) plus the square of the eigenvector error; never via K phi,
  // whose rounding is ~ eps lambda_max ||phi||.
  const auto rayleigh = [&](const Eigen::VectorXd& phi, double) { return (B * phi).squaredNorm(); };
  // Residual of the operator Lanczos iterates on, in the M-norm: ||phi - lambda K^{-1} M phi||_M
  // (||phi||_M = 1). It bounds the relative distance of lambda to an eigenvalue of the factored
  // pencil (K^{-1} M is M-self-adjoint), and unlike ||B^T (B phi) - lambda M phi|| it is
  // computable in double precision: B^T (B phi) carries rounding ~ eps lambda_max ||phi||, which
  // exceeds lambda_1 ||M phi|| once cond(K) > 1/eps (the 10,000-element Hermite beam already).
  const auto residual = [&](const Eigen::VectorXd& phi, double lambda) {
    const Eigen::VectorXd r = phi - lambda * qr->solve(M * phi);
    return std::sqrt(std::max(r.dot(M * r), 0.0));
  };
  // K phi = B^T (B phi) and |K| |phi| <= |B|^T (|B| |phi|): the magnitudes that cancel in K phi.
  const Eigen::SparseMatrix<double> abs_b = B.cwiseAbs();
  const auto backward = [&](const Eigen::VectorXd& phi, double lambda) {
    return backward_error(B.transpose() * (B * phi), abs_b.transpose() * (abs_b * phi.cwiseAbs()), M, phi, lambda);
  };
  Eigen::VectorXd k_diagonal(n);  // K_jj = ||B e_j||^2
  for (Eigen::Index j = 0; j < n; ++j) k_diagonal(j) = B.col(j).squaredNorm();
  const LanczosOutcome outcome =
      shift_invert_lanczos(op, M, lanczos_scale(k_diagonal, M, 0.0), options, result, failure, rayleigh, residual, backward);
  result.summary.factor_seconds += qr_seconds;
  result.summary.solves = op.solves();
  result.summary.message = lanczos_message(result.summary, outcome, options.count, options.tolerance,
                                           "K = B^T B factorised in strain form by SuiteSparseQR (nnz(R) = " +
                                               std::to_string(qr->factor_nonzeros()) + ")",
                                           failure);
  result.summary.total_seconds = seconds_since(t_start);
  return result;
}

}  // namespace ssmkit
