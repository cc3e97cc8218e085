// bench_core_eigen: the core spectral pipeline on a generated 2-D FE-like pair of ~10^5 DOF.
// Usage: bench_core_eigen [--n 317] [--modes 10] [--ncv 0] [--tol 1e-10]
// K, M: bilinear (Q1) stiffness and consistent mass on an n x n interior grid of the unit
// square (Dirichlet), K = K1 (x) M1 + M1 (x) K1, M = M1 (x) M1, whose eigenvalues are the
// sums lambda_p + lambda_q of the 1-D linear-element pair (closed form, reported as the error).
// Prints one JSON object; no assertions.
#include <ssmkit/core/eigen_solver.hpp>
#include <ssmkit/core/shifted_solver.hpp>
#include <ssmkit/core/sparse_factorization.hpp>
#include <ssmkit/core/process_usage.hpp>
#include <ssmkit/core/timing.hpp>

#include <nlohmann/json.hpp>

#include <sys/resource.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <iostream>
#include <numbers>
#include <string>
#include <vector>

#include "bench_support.hpp"

namespace {

using ssmkit::Clock;
using ssmkit::seconds_since;

/// Process CPU time (user + system, all threads): wall times on the shared machine include waiting.
const auto cpu_seconds = ssmkit::process_cpu_seconds;

using ssmkit::peak_rss_mb;

}  // namespace

int main(int argc, char** argv) {
  int n = 317, modes = 10, ncv = 0;
  double tol = 1e-10;
  for (int i = 1; i + 1 < argc; i += 2) {
    const std::string key = argv[i];
    if (key == "--n") n = std::stoi(argv[i + 1]);
    else if (key == "--modes") modes = std::stoi(argv[i + 1]);
    else if (key == "--ncv") ncv = std::stoi(argv[i + 1]);
    else if (key == "--tol") tol = std::stod(argv[i + 1]);
    else {
      std::cerr << "unknown option " << key << " (use --n, --modes, --ncv, --tol)\n";
      return 2;
    }
  }
  const double h = 1.0 / (n + 1);
  const auto [K, M] = ssmkit::bench::q1_laplacian(n);
  nlohmann::json out;
  out["problem"] = {{"grid", n}, {"dof", K.rows()}, {"nnz_K", K.nonZeros()}, {"element", "Q1 stiffness + consistent mass"}};

  // CHOLMOD factorisation of K alone: analysis, numeric factorisation, one solve.
  {
    ssmkit::SparseFactorization<double> f(ssmkit::FactorizationBackend::cholmod, true);
    auto t0 = Clock::now();
    f.analyze(K);
    const double analyse = seconds_since(t0);
    t0 = Clock::now();
    const double cpu0 = cpu_seconds();
    f.factorize(K);
    const double factor = seconds_since(t0), factor_cpu = cpu_seconds() - cpu0;
    const Eigen::VectorXd b = Eigen::VectorXd::Ones(K.rows());
    t0 = Clock::now();
    const Eigen::VectorXd x = f.solve(b);
    const double solve = seconds_since(t0);
    out["cholmod"] = {{"analyze_seconds", analyse}, {"factorize_seconds", factor}, {"factorize_cpu_seconds", factor_cpu},
                      {"solve_seconds", solve},
                      {"factor_nonzeros", f.factor_nonzeros()}, {"factor_mb", f.factor_megabytes()},
                      {"relative_residual", (K * x - b).norm() / b.norm()}};
  }

  // The slowest `modes` eigenpairs by shift-invert Lanczos about 0.
  ssmkit::SymmetricEigenOptions options;
  options.count = modes;
  options.tolerance = tol;
  options.krylov_dimension = ncv;
  const auto t0 = Clock::now();
  const double cpu0 = cpu_seconds();
  const ssmkit::SymmetricEigenResult eig = ssmkit::symmetric_eigenpairs(K, M, options);
  const double eig_seconds = seconds_since(t0), eig_cpu = cpu_seconds() - cpu0;
  // Closed form: sums of the 1-D eigenvalues, the `modes` smallest.
  std::vector<double> exact;
  for (int p = 1; p <= modes + 1; ++p)
    for (int q = 1; q <= modes + 1; ++q) {
      const auto l1 = [&](int k) {
        const double c = std::cos(k * std::numbers::pi * h);
        return 6.0 / (h * h) * (1 - c) / (2 + c);
      };
      exact.push_back(l1(p) + l1(q));
    }
  std::sort(exact.begin(), exact.end());
  double max_error = 0;
  for (Eigen::Index j = 0; j < eig.eigenvalues.size(); ++j)
    max_error = std::max(max_error, std::abs(eig.eigenvalues(j) - exact[j]) / exact[j]);
  const auto& s = eig.summary;
  out["eigen"] = {{"modes", modes}, {"ncv", s.krylov_dimension}, {"ritz_pairs_iterated", s.computed_count},
                  {"cpu_seconds", eig_cpu}, {"tolerance", tol}, {"converged", s.converged},
                  {"converged_count", s.converged_count}, {"restarts", s.iterations}, {"solves", s.solves},
                  {"factor_seconds", s.factor_seconds}, {"total_seconds", eig_seconds},
                  {"seconds_per_solve", s.solves > 0 ? (s.total_seconds - s.factor_seconds) / s.solves : 0.0},
                  {"max_relative_residual", s.max_relative_residual},
                  {"max_relative_eigenvalue_error_vs_closed_form", max_error},
                  {"lowest_eigenvalue", eig.eigenvalues.size() ? eig.eigenvalues(0) : 0.0},
                  {"message", s.message}};

  // One complex shifted factorisation K + s C + s^2 M with Rayleigh C = a M + b K (1 % damping
  // at the first two frequencies), s = the first damped eigenvalue, and one solve.
  {
    const double w1 = std::sqrt(exact[0]), w2 = std::sqrt(exact[1] > exact[0] ? exact[1] : exact[2]);
    const double zeta = 0.01, beta = 2 * zeta / (w1 + w2), alpha = beta * w1 * w2;
    const Eigen::SparseMatrix<double> C = alpha * M + beta * K;
    ssmkit::ShiftedSolver solver(K, C, M);
    const std::complex<double> shift(-zeta * w1, 1.5 * w1);
    auto t1 = Clock::now();
    const double cpu0 = cpu_seconds();
    solver.factor(shift);
    const double factor = seconds_since(t1), factor_cpu = cpu_seconds() - cpu0;
    const Eigen::VectorXcd b = Eigen::VectorXcd::Constant(K.rows(), std::complex<double>(1, 0.5));
    t1 = Clock::now();
    const Eigen::VectorXcd x = solver.solve(shift, b);
    const double solve = seconds_since(t1);
    const Eigen::SparseMatrix<std::complex<double>> A =
        K.cast<std::complex<double>>() + shift * C.cast<std::complex<double>>() + (shift * shift) * M.cast<std::complex<double>>();
    out["complex_shift"] = {{"shift", {shift.real(), shift.imag()}}, {"factorize_seconds", factor},
                            {"factorize_cpu_seconds", factor_cpu}, {"solve_seconds", solve}, {"factor_mb", solver.stats().cached_mb},
                            {"relative_residual", (A * x - b).norm() / b.norm()}};
  }
  out["peak_rss_mb"] = peak_rss_mb();
  out["process_cpu_seconds"] = cpu_seconds();
  std::cout << out.dump(2) << std::endl;
  return 0;
}
