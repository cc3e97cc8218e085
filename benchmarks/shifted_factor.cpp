// bench_shifted_factor: what one complex shifted factorisation of K + s C + s^2 M costs on the
// von Karman plate of data/configs/ssmtool-vonkarman-plate.yaml, and the levers on it, each
// measured in the same run and printed as a ratio:
//  - stored zeros: the assembled matrix (the plate's K stores its zero membrane-bending
//    coupling) against the same matrix without them (what ShiftedSolver factorises);
//  - ordering: AMD (UMFPACK's default) against METIS nested dissection;
//  - concurrency: two shifts factorised (and solved) by two sibling ShiftedSolvers on two
//    threads against the same two one after the other.
// The shifts are the SSM's: s1 = 2 lambda_1 and s2 = 3 lambda_1 (lambda_1 the slowest damped
// eigenvalue). Usage:
//   build/benchmarks/bench_shifted_factor [--cells 100] [--rhs 8] [--repeats 1]
// (100 cells per side: 60,006 DOF; 130: 101,406.) The BLAS is whichever libblas.so.3 the
// loader finds: run it once more with LD_LIBRARY_PATH pointing at OpenBLAS's folder to compare.
// Prints one JSON object; no assertions.
#include <ssmkit/core/allocator.hpp>
#include <ssmkit/core/blas.hpp>
#include <ssmkit/core/shifted_solver.hpp>
#include <ssmkit/core/process_usage.hpp>
#include <ssmkit/core/timing.hpp>
#include <ssmkit/fem/model.hpp>
#include <ssmkit/fem/model_config.hpp>
#include <ssmkit/ssm/mechanical_spectrum.hpp>

#include <nlohmann/json.hpp>

#include <complex>
#include <ctime>
#include <exception>
#include <iostream>
#include <random>
#include <string>
#include <thread>
#include <vector>

#include "bench_support.hpp"

namespace {

using cd = std::complex<double>;
using ssmkit::Clock;
using ssmkit::seconds_since;

struct Timing {
  double factor_s = 0, factor_cpu_s = 0, solve_s = 0, mb = 0, backward_error = 0;
};

using ssmkit::thread_cpu_seconds;

Timing factor_and_solve(ssmkit::ShiftedSolver& solver, cd s, const Eigen::MatrixXcd& b) {
  Timing t;
  const auto t0 = Clock::now();
  const double c0 = thread_cpu_seconds();
  solver.factor(s);
  t.factor_cpu_s = thread_cpu_seconds() - c0;
  t.factor_s = seconds_since(t0);
  const auto t1 = Clock::now();
  const Eigen::MatrixXcd x = solver.solve(s, b);
  t.solve_s = seconds_since(t1);
  t.mb = solver.stats().cached_mb;
  t.backward_error = solver.accuracy(s)->worst_backward_error;
  if (!x.allFinite()) throw ssmkit::Error("bench_shifted_factor: a non-finite solution");
  solver.clear();
  return t;
}

nlohmann::json to_json(const Timing& t) {
  return {{"factor_s", t.factor_s}, {"factor_cpu_s", t.factor_cpu_s}, {"solve_s", t.solve_s}, {"factor_mb", t.mb}, {"backward_error", t.backward_error}};
}

}  // namespace

int main(int argc, char** argv) {
  ssmkit::tune_allocator();  // as the ssmkit tool does (core/allocator.hpp)
  using namespace ssmkit;
  const bench::Options options("bench_shifted_factor", argc, argv, {"--cells", "--rhs", "--repeats"});
  const int cells = static_cast<int>(options.integer("--cells", 100)), rhs = static_cast<int>(options.integer("--rhs", 8));
  const int repeats = static_cast<int>(options.integer("--repeats", 1));
  try {
    const bench::ShippedModel shipped =
        bench::shipped_model("ssmtool-vonkarman-plate.yaml", {"mesh.nx=" + std::to_string(cells), "mesh.ny=" + std::to_string(cells)});
    const MechanicalSystem& sys = shipped.model.system;
    const cd lambda1 = shipped.lambda_1;
    const cd s1 = 2.0 * lambda1, s2 = 3.0 * lambda1;
    std::cerr << "bench_shifted_factor: " << sys.dof() << " DOF, stored entries of K " << sys.K.nonZeros() << " (nonzero "
              << Eigen::SparseMatrix<double>(sys.K.pruned(0.0, 0.0)).nonZeros() << ")" << ", lambda_1 = " << lambda1
              << '\n';

    std::mt19937 rng(7);
    std::normal_distribution<double> g;
    Eigen::MatrixXcd b(sys.dof(), rhs);
    for (Eigen::Index i = 0; i < b.size(); ++i) b.data()[i] = cd(g(rng), g(rng));

    nlohmann::json orderings = nlohmann::json::object();
    double amd_s = 0, metis_s = 0;
    for (const FactorizationOrdering ordering : {FactorizationOrdering::amd, FactorizationOrdering::metis}) {
      ShiftedSolverOptions options;
      options.ordering = ordering;
      ShiftedSolver solver(sys.K, sys.C, sys.M, options);
      const auto t0 = Clock::now();
      solver.factor(s1);  // the first factorisation includes the symbolic analysis
      const double first = seconds_since(t0);
      solver.clear();
      Timing best;
      best.factor_s = 1e300;
      for (int r = 0; r < repeats; ++r) {
        const Timing t = factor_and_solve(solver, s1, b);
        if (t.factor_s < best.factor_s) best = t;
      }
      nlohmann::json j = to_json(best);
      j["analysis_and_first_factor_s"] = first;
      orderings[to_string(ordering)] = j;
      (ordering == FactorizationOrdering::amd ? amd_s : metis_s) = best.factor_s;
      std::cerr << "bench_shifted_factor: " << to_string(ordering) << ": factor " << best.factor_s << " s (cpu "
                << best.factor_cpu_s << " s), "
                << best.mb << " MB\n";
    }

    // The same factorisation through SparseFactorization directly (no ShiftedSolver around it):
    // what the ordering applied, the factor's nonzeros, and ShiftedSolver's overhead.
    nlohmann::json direct = nlohmann::json::object();
    {
      // As assembled (stored zeros kept: what ShiftedSolver factorised before it dropped them)
      // and without the stored zeros.
      Eigen::SparseMatrix<cd> stored = sys.K.cast<cd>() + s1 * sys.C.cast<cd>() + (s1 * s1) * sys.M.cast<cd>();
      stored.makeCompressed();
      Eigen::SparseMatrix<cd> a = stored.pruned(0.0, 0.0);
      a.makeCompressed();
      {
        SparseFactorization<cd> f(FactorizationBackend::umfpack);
        f.set_ordering(FactorizationOrdering::amd);
        f.analyze(stored);
        const auto tf = Clock::now();
        const double c0 = thread_cpu_seconds();
        f.factorize(stored);
        const double factor_cpu_s = thread_cpu_seconds() - c0;
        direct["amd_with_stored_zeros"] = {{"ordering_used", to_string(f.ordering_used())},
                                           {"stored_entries", stored.nonZeros()},
                                           {"factor_s", seconds_since(tf)},
                                           {"factor_cpu_s", factor_cpu_s},
                                           {"factor_nonzeros", f.factor_nonzeros()},
                                           {"factor_mb", f.factor_megabytes()}};
        std::cerr << "bench_shifted_factor: direct amd with the stored zeros (" << stored.nonZeros() << " entries): factor "
                  << seconds_since(tf) << " s (cpu " << factor_cpu_s << " s), nnz(L+U) " << f.factor_nonzeros() << '\n';
      }
      for (const FactorizationOrdering ordering : {FactorizationOrdering::amd, FactorizationOrdering::metis}) {
        SparseFactorization<cd> f(FactorizationBackend::umfpack);
        f.set_ordering(ordering);
        const auto ta = Clock::now();
        f.analyze(a);
        const double analyse_s = seconds_since(ta);
        const auto tf = Clock::now();
        const double c0 = thread_cpu_seconds();
        f.factorize(a);
        const double factor_cpu_s = thread_cpu_seconds() - c0;
        const double factor_s = seconds_since(tf);
        direct[to_string(ordering)] = {{"ordering_used", to_string(f.ordering_used())},
                                       {"analysis_s", analyse_s},
                                       {"factor_s", factor_s},
                                       {"factor_cpu_s", factor_cpu_s},
                                       {"factor_nonzeros", f.factor_nonzeros()},
                                       {"factor_mb", f.factor_megabytes()}};
        std::cerr << "bench_shifted_factor: direct " << to_string(ordering) << " (used " << to_string(f.ordering_used())
                  << "): analysis " << analyse_s << " s, factor " << factor_s << " s (cpu " << factor_cpu_s << " s), nnz(L+U) " << f.factor_nonzeros() << '\n';
      }
    }

    // Two shifts, serial then concurrent on two siblings (METIS, analysis done beforehand).
    ShiftedSolverOptions options;
    ShiftedSolver first(sys.K, sys.C, sys.M, options);
    first.factor(s1);
    first.clear();
    ShiftedSolver second = first.sibling();
    const auto ts = Clock::now();
    const Timing a1 = factor_and_solve(first, s1, b);
    const Timing a2 = factor_and_solve(first, s2, b);
    const double serial = seconds_since(ts);
    Timing p1, p2;
    const auto tp = Clock::now();
    std::exception_ptr failure;
    std::thread worker([&] {
      try {
        p2 = factor_and_solve(second, s2, b);
      } catch (...) {
        failure = std::current_exception();
      }
    });
    std::exception_ptr own_failure;
    try {
      p1 = factor_and_solve(first, s1, b);
    } catch (...) {
      own_failure = std::current_exception();
    }
    worker.join();
    if (own_failure) std::rethrow_exception(own_failure);
    if (failure) std::rethrow_exception(failure);
    const double concurrent = seconds_since(tp);
    std::cerr << "bench_shifted_factor: two shifts serial " << serial << " s, concurrent " << concurrent << " s\n";

    const nlohmann::json out = {
        {"benchmark", "shifted_factor"},
        {"dof", sys.dof()},
        {"nnz_K", sys.K.nonZeros()},
        {"rhs_columns", rhs},
        {"shift_1", {s1.real(), s1.imag()}},
        {"shift_2", {s2.real(), s2.imag()}},
        {"orderings", orderings},
        {"direct_sparse_factorization", direct},
        {"metis_over_amd_factor_time", metis_s / amd_s},
        {"metis_without_zeros_over_amd_with_zeros_cpu",
         direct["metis"]["factor_cpu_s"].get<double>() / direct["amd_with_stored_zeros"]["factor_cpu_s"].get<double>()},
        {"two_shifts", {{"serial_s", serial},
                        {"concurrent_s", concurrent},
                        {"speedup", serial / concurrent},
                        {"serial", {to_json(a1), to_json(a2)}},
                        {"concurrent", {to_json(p1), to_json(p2)}}}},
        {"hardware_threads", std::thread::hardware_concurrency()},
        {"blas", ssmkit::blas_info().name},
        {"peak_rss_mb", bench::peak_rss_mb()}};
    std::cout << out.dump(2) << '\n';
  } catch (const std::exception& e) {
    std::cerr << "bench_shifted_factor: " << e.what() << '\n';
    return 1;
  }
  return 0;
}
