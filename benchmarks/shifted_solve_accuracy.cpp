// bench_shifted_solve_accuracy: what the self-check of every sparse solve costs (the backward
// error of each column and its refinement, sparse_factorization.hpp).
// Usage: bench_shifted_solve_accuracy [--n 200] [--repeats 3]
// K, M: Q1 stiffness and consistent mass on an n x n grid (K = K1 (x) M1 + M1 (x) K1), C = 1e-3 K.
// For each backend path of ShiftedSolver (CHOLMOD at a real shift, real UMFPACK at a real shift
// inside the spectrum, complex UMFPACK at a complex shift) and k = 1, 8, 32 right-hand sides:
// seconds per column of SparseFactorization::solve (backend solve + backward-error check +
// refinement of the columns that need it), the same with refinement off (set_refinement_steps(0):
// the check only) and the ratio, seconds per column of the check's residual
// B - A X alone (the same product, timed here), the backward error and the refined columns.
// Prints one JSON object; no assertions.
#include <ssmkit/core/sparse_factorization.hpp>
#include <ssmkit/core/timing.hpp>

#include <nlohmann/json.hpp>

#include <algorithm>
#include <complex>
#include <cstring>
#include <iostream>
#include <random>
#include <string>
#include <vector>

#include "bench_support.hpp"

namespace {

using ssmkit::Clock;
using cd = std::complex<double>;
using ssmkit::seconds_since;

template <class Scalar>
nlohmann::json measure(const std::string& name, const Eigen::SparseMatrix<Scalar>& a, ssmkit::FactorizationBackend backend,
                       int repeats) {
  using Dense = Eigen::Matrix<Scalar, Eigen::Dynamic, Eigen::Dynamic>;
  ssmkit::SparseFactorization<Scalar> f(backend, backend == ssmkit::FactorizationBackend::cholmod);
  const auto t0 = Clock::now();
  f.factorize(a);
  nlohmann::json out = {{"path", name}, {"n", a.rows()}, {"nnz_A", a.nonZeros()}, {"nnz_factor", f.factor_nonzeros()},
                        {"factor_seconds", seconds_since(t0)}, {"rcond", f.rcond()}};
  std::mt19937 rng(1);
  std::normal_distribution<double> g;
  for (const int k : {1, 8, 32}) {
    Dense b(a.rows(), k);
    for (Eigen::Index i = 0; i < b.size(); ++i) b.data()[i] = Scalar(g(rng));
    double solve = 1e300, residual = 1e300;
    Dense x;
    for (int r = 0; r < repeats; ++r) {
      auto t = Clock::now();
      x = f.solve(b);
      solve = std::min(solve, seconds_since(t));
      t = Clock::now();
      Dense res = b;
      res.noalias() -= a * x;
      residual = std::min(residual, seconds_since(t));
      if (res.norm() < 0) std::cerr << "";  // keep the product
    }
    const double eta = f.last_backward_error();
    const long refined = f.last_refined_columns();
    // The same solve measured only (no refinement): what the check alone costs and finds.
    f.set_refinement_steps(0);
    double plain = 1e300;
    for (int r = 0; r < repeats; ++r) {
      const auto t = Clock::now();
      x = f.solve(b);
      plain = std::min(plain, seconds_since(t));
    }
    const double eta_plain = f.last_backward_error();
    f.set_refinement_steps(2);
    out["columns"].push_back({{"k", k},
                              {"solve_seconds_per_column", solve / k},
                              {"unrefined_solve_seconds_per_column", plain / k},
                              {"refined_over_unrefined", solve / plain},
                              {"unrefined_backward_error", eta_plain},
                              {"check_residual_seconds_per_column", residual / k},
                              {"check_fraction_of_solve", residual / solve},
                              {"backward_error", eta},
                              {"refined_columns", refined}});
  }
  return out;
}

}  // namespace

int main(int argc, char** argv) {
  int n = 200, repeats = 3;
  for (int i = 1; i + 1 < argc; i += 2) {
    if (!std::strcmp(argv[i], "--n")) n = std::stoi(argv[i + 1]);
    else if (!std::strcmp(argv[i], "--repeats")) repeats = std::stoi(argv[i + 1]);
  }
  const auto [K, M] = ssmkit::bench::q1_laplacian(n);
  const Eigen::SparseMatrix<double> C = 1e-3 * K;
  const double lambda1 = 2 * 9.8696;  // ~ 2 pi^2, the lowest eigenvalue
  nlohmann::json report = {{"benchmark", "shifted_solve_accuracy"}, {"grid", n}};
  report["paths"].push_back(measure<double>("cholmod real s", Eigen::SparseMatrix<double>(K + 0.5 * lambda1 * M),
                                            ssmkit::FactorizationBackend::cholmod, repeats));
  report["paths"].push_back(measure<double>("umfpack real s (indefinite)", Eigen::SparseMatrix<double>(K - 20 * lambda1 * M),
                                            ssmkit::FactorizationBackend::umfpack, repeats));
  const cd s(-0.01, std::sqrt(20 * lambda1));
  const Eigen::SparseMatrix<cd> a = K.cast<cd>() + s * C.cast<cd>() + (s * s) * M.cast<cd>();
  report["paths"].push_back(measure<cd>("umfpack complex s", a, ssmkit::FactorizationBackend::umfpack, repeats));
  std::cout << report.dump(2) << "\n";
}
