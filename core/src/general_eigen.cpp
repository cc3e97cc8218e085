// general_eigenpairs: A v = lambda B v nearest a complex shift sigma by a complex Krylov-Schur
// iteration (Stewart 2001) on the shift-invert operator Op = (A - sigma B)^{-1} B, whose
// eigenvalues nu = 1/(lambda - sigma) are largest in modulus for the lambda nearest sigma.
// Spectra's Arnoldi solvers work on real operators only (GenEigsComplexShiftSolver uses the
// real part of a complex resolvent, which mixes the pairs at sigma and conj(sigma)), so the
// complex iteration is written here; (A - sigma B) is factorised once through a ShiftedSolver
// (complex UMFPACK for complex sigma, a real factorisation for real sigma).
#include <ssmkit/core/eigen_solver.hpp>
#include <ssmkit/core/shifted_solver.hpp>

#include "krylov_sizes.hpp"

#include <Eigen/Eigenvalues>

#include <algorithm>
#include <chrono>
#include <limits>
#include <numeric>
#include <random>

namespace ssmkit {
namespace {

using Clock = std::chrono::steady_clock;
using cd = std::complex<double>;
double seconds_since(Clock::time_point t0) { return std::chrono::duration<double>(Clock::now() - t0).count(); }

/// Swaps the adjacent diagonal entries p, p+1 of the upper triangular T (T = Q^* H Q kept).
void swap_schur(Eigen::MatrixXcd& T, Eigen::MatrixXcd& Q, Eigen::Index p) {
  const cd t11 = T(p, p), t22 = T(p + 1, p + 1), t12 = T(p, p + 1);
  if (t11 == t22) return;
  // First column of Z: the eigenvector of the 2x2 block for t22.
  cd c = t12, s = t22 - t11;
  const double r = std::hypot(std::abs(c), std::abs(s));
  c /= r;
  s /= r;
  Eigen::Matrix2cd Z;
  Z << c, -std::conj(s), s, std::conj(c);
  T.middleCols(p, 2) = T.middleCols(p, 2) * Z;
  T.middleRows(p, 2) = Z.adjoint() * T.middleRows(p, 2);
  Q.middleCols(p, 2) = Q.middleCols(p, 2) * Z;
  T(p + 1, p) = 0;
}

/// Eigenvector of the upper triangular T(0:i, 0:i) for the eigenvalue T(i, i), with y(i) = 1.
Eigen::VectorXcd triangular_eigenvector(const Eigen::MatrixXcd& T, Eigen::Index i) {
  Eigen::VectorXcd y = Eigen::VectorXcd::Zero(i + 1);
  y(i) = 1;
  const double tiny = std::numeric_limits<double>::epsilon() * std::max(1.0, std::abs(T(i, i)));
  for (Eigen::Index r = i - 1; r >= 0; --r) {
    cd sum = 0;
    for (Eigen::Index k = r + 1; k <= i; ++k) sum += T(r, k) * y(k);
    cd d = T(r, r) - T(i, i);
    if (std::abs(d) < tiny) d = tiny;  // (near) multiple eigenvalue: perturb, as LAPACK's ztrevc does
    y(r) = -sum / d;
  }
  return y;
}

}  // namespace

void GeneralEigenOptions::validate(Eigen::Index n) const {
  Violations v;
  v.require(count >= 1 && count <= n - 2, "count", count, "1..n-2 with n = " + std::to_string(n));
  v.require(std::isfinite(shift.real()) && std::isfinite(shift.imag()), "shift", shift, "a finite complex number");
  v.require(tolerance > 0 && tolerance < 1, "tolerance", tolerance, "in (0, 1)");
  v.require(max_iterations >= 1, "max_iterations", max_iterations, ">= 1");
  v.require(krylov_dimension == 0 || (krylov_dimension > count && krylov_dimension <= n), "krylov_dimension",
            krylov_dimension, "0 (automatic) or count < krylov_dimension <= n = " + std::to_string(n));
  v.throw_if_any("GeneralEigenOptions");
}

GeneralEigenResult general_eigenpairs(const Eigen::SparseMatrix<double>& A, const Eigen::SparseMatrix<double>& B,
                                      const GeneralEigenOptions& options) {
  const auto t_start = Clock::now();
  const Eigen::Index n = A.rows();
  if (n < 3 || A.cols() != n)
    throw Error("general_eigenpairs: A size", std::to_string(A.rows()) + "x" + std::to_string(A.cols()),
                "a square matrix of size >= 3");
  if (B.rows() != n || B.cols() != n)
    throw Error("general_eigenpairs: B size", std::to_string(B.rows()) + "x" + std::to_string(B.cols()),
                "the size of A, " + std::to_string(n) + "x" + std::to_string(n));
  options.validate(n);
  require_finite(A, "general_eigenpairs: A");
  require_finite(B, "general_eigenpairs: B");

  GeneralEigenResult result;
  EigenSummary& summary = result.summary;
  summary.requested = options.count;
  const cd sigma = options.shift;

  // A - sigma B = K + s C + s^2 M with K = A, C = -B, s = sigma.
  ShiftedSolver solver(A, -B, Eigen::SparseMatrix<double>(), ShiftedSolverOptions{FactorizationBackend::umfpack, 1e12});
  const auto t_factor = Clock::now();
  try {
    solver.factor(sigma);
  } catch (const Error& e) {
    throw Error(std::string("general_eigenpairs: shift is unusable (an eigenvalue, or A - shift B singular): ") + e.what());
  }
  summary.factor_seconds = seconds_since(t_factor);
  const Eigen::SparseMatrix<cd> Bc = B.cast<cd>();
  const auto apply = [&](const Eigen::VectorXcd& x) -> Eigen::VectorXcd {
    const Eigen::VectorXcd bx = Bc * x;
    return solver.solve(sigma, bx);
  };

  const auto [nev, m] = detail::krylov_sizes(options.count, options.krylov_dimension, n);
  summary.krylov_dimension = m;
  summary.computed_count = nev;
  Eigen::MatrixXcd V = Eigen::MatrixXcd::Zero(n, m + 1);
  Eigen::MatrixXcd H = Eigen::MatrixXcd::Zero(m + 1, m);
  std::mt19937 rng(12345);
  std::normal_distribution<double> normal;
  const auto random_vector = [&] {
    Eigen::VectorXcd v(n);
    for (Eigen::Index i = 0; i < n; ++i) v(i) = cd(normal(rng), normal(rng));
    return v;
  };
  // Start in the range of Op so components along infinite eigenvalues (B singular) are filtered.
  Eigen::VectorXcd v0 = apply(random_vector());
  V.col(0) = v0.normalized();

  Eigen::MatrixXcd T, Q;
  Eigen::Index k = 0;  // columns of the current Krylov-Schur decomposition
  int nconv = 0, restart = 0;
  std::string schur_failure;  // ComplexSchur did not converge: T and Q are not a Schur form
  for (;; ++restart) {
    // Expand Op V_j = V_{j+1} H to m columns (classical Gram-Schmidt, reorthogonalised once).
    for (Eigen::Index j = k; j < m; ++j) {
      Eigen::VectorXcd w = apply(V.col(j));
      const auto basis = V.leftCols(j + 1);
      Eigen::VectorXcd h = basis.adjoint() * w;
      w.noalias() -= basis * h;
      const Eigen::VectorXcd h2 = basis.adjoint() * w;
      w.noalias() -= basis * h2;
      h += h2;
      H.col(j).head(j + 1) += h;
      double beta = w.norm();
      if (beta <= 1e-14 * h.norm()) {  // invariant subspace: continue with a fresh orthogonal direction
        beta = 0;
        if (j + 1 >= n) {  // the basis spans the whole space: nothing is left to add
          V.col(j + 1).setZero();
          H(j + 1, j) = 0;
          continue;
        }
        w = random_vector();
        for (int pass = 0; pass < 2; ++pass) w -= basis * (basis.adjoint() * w);
        V.col(j + 1) = w.normalized();
      } else {
        V.col(j + 1) = w / beta;
      }
      H(j + 1, j) = beta;
    }
    // Schur form of the Rayleigh quotient, wanted (largest |nu|) values first.
    Eigen::ComplexSchur<Eigen::MatrixXcd> schur(H.topRows(m));
    if (schur.info() != Eigen::Success) {
      schur_failure = "the Schur decomposition of the " + std::to_string(m) + "x" + std::to_string(m) +
                      " Rayleigh quotient did not converge at restart " + std::to_string(restart + 1);
      nconv = 0;
      break;
    }
    T = schur.matrixT();
    Q = schur.matrixU();
    for (Eigen::Index p = 0; p < m; ++p) {
      Eigen::Index best = p;
      for (Eigen::Index q = p + 1; q < m; ++q)
        if (std::abs(T(q, q)) > std::abs(T(best, best))) best = q;
      for (Eigen::Index q = best; q > p; --q) swap_schur(T, Q, q - 1);
    }
    const Eigen::RowVectorXcd b = H.row(m) * Q;  // residual row of the decomposition
    nconv = 0;
    for (Eigen::Index i = 0; i < nev; ++i) {
      const Eigen::VectorXcd y = triangular_eigenvector(T, i);
      const double residual = std::abs(b.head(i + 1).dot(y.conjugate())) / y.norm();
      if (residual <= options.tolerance * std::abs(T(i, i))) ++nconv;
      else break;
    }
    if (nconv >= nev || restart + 1 >= options.max_iterations) break;
    // Thick restart: keep the leading Schur vectors (Krylov-Schur truncation).
    const Eigen::Index keep = std::min<Eigen::Index>(m - 1, nev + (m - nev) / 2);
    V.leftCols(keep) = V.leftCols(m) * Q.leftCols(keep);
    V.col(keep) = V.col(m);
    H.setZero();
    H.topLeftCorner(keep, keep) = T.topLeftCorner(keep, keep);
    H.row(keep).head(keep) = b.head(keep);
    k = keep;
  }
  summary.iterations = restart + 1;
  summary.solves = solver.stats().solves;
  const bool ritz_converged = schur_failure.empty() && nconv >= nev;

  // Ritz pairs: lambda = sigma + 1/nu, v = V Q y, sorted by distance to sigma.
  std::vector<std::pair<cd, Eigen::VectorXcd>> pairs;
  for (Eigen::Index i = 0; i < nconv; ++i) {
    const Eigen::VectorXcd y = triangular_eigenvector(T, i);
    Eigen::VectorXcd v = V.leftCols(m) * (Q.leftCols(i + 1) * y);
    pairs.emplace_back(sigma + 1.0 / T(i, i), v.normalized());
  }
  std::stable_sort(pairs.begin(), pairs.end(),
                   [&](const auto& a, const auto& b) { return std::abs(a.first - sigma) < std::abs(b.first - sigma); });
  if (pairs.size() > static_cast<std::size_t>(options.count)) pairs.resize(options.count);  // drop the guard pairs
  summary.converged_count = static_cast<int>(pairs.size());
  result.eigenvalues.resize(static_cast<Eigen::Index>(pairs.size()));
  result.vectors.resize(n, static_cast<Eigen::Index>(pairs.size()));
  const Eigen::SparseMatrix<cd> Ac = A.cast<cd>();
  const Eigen::SparseMatrix<double> abs_a = A.cwiseAbs(), abs_b = B.cwiseAbs();
  for (std::size_t j = 0; j < pairs.size(); ++j) {
    const auto& [lambda, v] = pairs[j];
    result.eigenvalues(j) = lambda;
    result.vectors.col(j) = v;
    const Eigen::VectorXcd av = Ac * v, bv = Bc * v;
    const double r = (av - lambda * bv).norm();
    const double residual = r / (av.norm() + std::abs(lambda) * bv.norm());
    summary.max_relative_residual = std::max(summary.max_relative_residual, residual);
    // The residual against the magnitudes that cancel in it (|A| |v|, |B| |v|): its rounding floor
    // is a few eps whatever the conditioning, so it can be held to the tolerance.
    const Eigen::VectorXd abs_v = v.cwiseAbs();
    const double den = (abs_a * abs_v).norm() + std::abs(lambda) * (abs_b * abs_v).norm();
    const double eta = den > 0 ? r / den : (r > 0 ? std::numeric_limits<double>::infinity() : 0.0);
    if (!(eta <= summary.max_backward_error)) summary.max_backward_error = eta;  // NaN-safe max
  }
  summary.converged = ritz_converged && summary.converged_count == options.count &&
                      summary.max_backward_error <= options.tolerance;
  const std::string residual_check = "max_backward_error = " + to_display(summary.max_backward_error) +
                                     (summary.max_backward_error <= options.tolerance ? " <= " : " > ") + "tolerance " +
                                     to_display(options.tolerance);
  if (summary.converged)
    summary.message = "converged: " + std::to_string(nconv) + " eigenpairs (" + std::to_string(nev - options.count) +
                      " guard pairs beyond count), " + residual_check;
  else if (!schur_failure.empty())
    summary.message = "not converged: " + schur_failure;
  else if (ritz_converged)
    summary.message = "not converged: the Ritz estimates met the tolerance but the recomputed residuals do not (" +
                      residual_check + "); a tolerance below the rounding floor of a residual (a few eps) cannot be met, otherwise suspect the factorisation or the shift";
  else
    summary.message = "not converged: " + std::to_string(nconv) + " of " + std::to_string(nev) + " eigenpairs after " +
                      std::to_string(summary.iterations) + " restarts (raise max_iterations or krylov_dimension), " +
                      residual_check;
  summary.message += "; ncv = " + std::to_string(m);
  summary.total_seconds = seconds_since(t_start);
  return result;
}

}  // namespace ssmkit
