// general_eigenpairs: A v = lambda B v nearest a complex shift sigma by a complex Krylov-Schur
// iteration (Stewart 2001; krylov_schur.hpp) on the shift-invert operator Op = (A - sigma B)^{-1} B, whose
// eigenvalues nu = 1/(lambda - sigma) are largest in modulus for the lambda nearest sigma.
// Spectra's Arnoldi solvers work on real operators only (GenEigsComplexShiftSolver uses the
// real part of a complex resolvent, which mixes the pairs at sigma and conj(sigma)), so the
// complex iteration is ssmkit's own; (A - sigma B) is factorised once through a ShiftedSolver
// (complex UMFPACK for complex sigma, a real factorisation for real sigma).
#include <ssmkit/core/eigen_solver.hpp>
#include <ssmkit/core/krylov_schur.hpp>
#include <ssmkit/core/shifted_solver.hpp>
#include <ssmkit/core/timing.hpp>

#include <Eigen/Eigenvalues>

#include <algorithm>
#include <limits>
#include <numeric>

namespace ssmkit {
namespace {

using cd = std::complex<double>;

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

  KrylovSchurOptions ko;
  ko.count = options.count;
  ko.tolerance = options.tolerance;
  ko.max_iterations = options.max_iterations;
  ko.krylov_dimension = options.krylov_dimension;
  const KrylovSchurResult ks = krylov_schur_largest(apply, n, ko);
  const int nev = ks.nev, m = ks.ncv;
  const auto nconv = static_cast<int>(ks.values.size());
  summary.krylov_dimension = m;
  summary.computed_count = nev;
  summary.iterations = ks.iterations;
  summary.solves = solver.stats().solves;
  const bool ritz_converged = ks.converged;

  // Ritz pairs: lambda = sigma + 1/nu, v = V Q y, sorted by distance to sigma.
  std::vector<std::pair<cd, Eigen::VectorXcd>> pairs;
  for (int i = 0; i < nconv; ++i) pairs.emplace_back(sigma + 1.0 / ks.values(i), ks.vectors.col(i));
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
  else if (ritz_converged)
    summary.message = "not converged: the Ritz estimates met the tolerance but the recomputed residuals do not (" +
                      residual_check + "); a tolerance below the rounding floor of a residual (a few eps) cannot be met, otherwise suspect the factorisation or the shift";
  else
    summary.message = "not converged: " + ks.failure + ", " + residual_check;
  summary.message += "; ncv = " + std::to_string(m);
  summary.total_seconds = seconds_since(t_start);
  return result;
}

}  // namespace ssmkit
