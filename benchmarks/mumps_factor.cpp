// bench_mumps_factor: one complex shifted factorisation of K + s C + s^2 M on the von Karman
// plate of data/configs/ssmtool-vonkarman-plate.yaml at s = 2 lambda_1 (the SSM's first
// nonlinear shift), complex UMFPACK LU against MUMPS SYM = 2 (complex symmetric LDL^T), both on
// the same METIS ordering's pattern (ShiftedSolver's default), one process, one rank:
//  - direct (SparseFactorization): analysis, factorisation (wall and thread CPU), factor
//    nonzeros and MB, the resident memory the factor holds afterwards and the peak resident
//    growth during the factorisation (/proc/self/statm sampled every 2 ms), a block solve of
//    --rhs columns and its backward error (after SparseFactorization's refinement);
//  - through ShiftedSolver (what the SSM sees: the matrix on the union pattern, the checks,
//    MUMPS's rcond estimate): the first factor(s) (with the analysis) and a later one;
//  - the lever's ratios mumps / umfpack of each;
//  - "auto": what ShiftedSolverOptions.backend = automatic decides at s with its default
//    threshold (auto_probe_min_size): each backend's probe time and factor MB and the choice
//    (null below the threshold; --auto-min-size N replaces it). --auto-only 1 measures this alone.
// On P ranks (mpirun -np P: rank 0 runs the benchmark, ranks 1..P-1 serve MUMPS, mpi_ranks.hpp)
// MUMPS's factorisations and solves span every rank; UMFPACK runs on rank 0 alone (the workers
// idle, without spinning). "peak_rss_mb_per_rank" is each rank's resident peak (VmHWM): rank 0
// holds the model, the matrices and UMFPACK's factor too, ranks 1..P-1 only their part of MUMPS's.
// "factor_cpu_s_per_rank": each rank's process CPU during the factorisation; on a loaded machine
// the wall time of P ranks says little, and the largest rank's CPU is what it would be with a
// core per rank (MPI waits busily inside MUMPS, so a waiting rank's time counts too).
// --model solid: MORFE's beam of 27-node hexahedra instead (data/configs/morfe-beam-h27.yaml,
// 3-D fill; --solid-cells NX,NY,NZ, default 80,4,4: 38,637 DOF). --ordering metis | amd: the
// fill-reducing ordering of both backends (METIS, ShiftedSolver's default; amd: UMFPACK's and
// MUMPS's own AMD). Each direct run also prints the analysis' estimate of the factorisation's
// peak (SparseFactorization::estimated_peak_megabytes) next to the backend's own peak count.
// Usage:
//   build/benchmarks/bench_mumps_factor [--cells 40] [--rhs 8] [--repeats 1] [--auto-only 0] [--auto-min-size 50000]
//                                       [--model plate|solid] [--solid-cells 80,4,4] [--ordering metis|amd]
//   mpirun -np 2 --oversubscribe --bind-to none build/benchmarks/bench_mumps_factor --cells 130
// (40 cells per side: 10,086 DOF; 130: 101,406.) Prints one JSON object; no assertions. The
// machine's load average before and after is in the output: other processes inflate wall time,
// thread CPU time much less.
#include <ssmkit/core/allocator.hpp>
#include <ssmkit/core/blas.hpp>
#include <ssmkit/core/mpi_ranks.hpp>
#include <ssmkit/core/shifted_solver.hpp>
#include <ssmkit/core/symmetry.hpp>
#include <ssmkit/core/process_usage.hpp>
#include <ssmkit/core/timing.hpp>
#include <ssmkit/fem/model.hpp>
#include <ssmkit/fem/model_config.hpp>
#include <ssmkit/ssm/mechanical_spectrum.hpp>

#include <nlohmann/json.hpp>

#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <complex>
#include <ctime>
#include <fstream>
#include <optional>
#include <iostream>
#include <random>
#include <string>
#include <thread>

#include "bench_support.hpp"

namespace {

using cd = std::complex<double>;
using ssmkit::Clock;
using ssmkit::seconds_since;

using ssmkit::thread_cpu_seconds;

const auto rss_mb = ssmkit::current_rss_mb;

std::string loadavg() {
  std::ifstream f("/proc/loadavg");
  std::string a, b, c;
  f >> a >> b >> c;
  return a + " " + b + " " + c;
}

/// The largest RSS seen while it lives (sampled every 2 ms on its own thread).
class RssSampler {
 public:
  RssSampler() : peak_(rss_mb()), thread_([this] {
      while (!stop_) {
        const double r = rss_mb();
        double p = peak_.load();
        while (r > p && !peak_.compare_exchange_weak(p, r)) {}
        std::this_thread::sleep_for(std::chrono::milliseconds(2));
      }
    }) {}
  double stop() {
    stop_ = true;
    thread_.join();
    return std::max(peak_.load(), rss_mb());
  }

 private:
  std::atomic<double> peak_;
  std::atomic<bool> stop_{false};
  std::thread thread_;
};

/// CPU seconds each rank spent between two usage_per_rank() calls (process CPU: for rank 0 the
/// memory sampler's thread too, ~1 %; MPI's busy waits inside MUMPS count, so the largest entry
/// is near the wall time the factorisation takes when every rank has a core of its own).
std::vector<double> cpu_between(const std::vector<ssmkit::RankUsage>& a, const std::vector<ssmkit::RankUsage>& b) {
  std::vector<double> d;
  for (std::size_t k = 0; k < std::min(a.size(), b.size()); ++k) d.push_back(b[k].cpu_seconds - a[k].cpu_seconds);
  return d;
}

nlohmann::json direct(ssmkit::FactorizationBackend backend, const Eigen::SparseMatrix<cd>& a, const Eigen::MatrixXcd& b,
                      int repeats, ssmkit::FactorizationOrdering ordering) {
  using namespace ssmkit;
  SparseFactorization<cd> f(backend);
  f.set_ordering(ordering);
  f.set_symmetric(true);  // MUMPS: SYM = 2 (UMFPACK ignores it)
  const auto ta = Clock::now();
  f.analyze(a);
  const double analysis_s = seconds_since(ta);
  // The first factorisation measures memory too; later ones (refactorisations of the same
  // object: MUMPS JOB = 2 on its instance, UMFPACK a new Numeric) only time.
  double best = 1e300, best_cpu = 0, held = 0, peak = 0;
  std::vector<double> best_rank_cpu;
  for (int r = 0; r < std::max(1, repeats); ++r) {
    const double before = rss_mb();
    std::optional<RssSampler> sampler;
    if (r == 0) sampler.emplace();
    const std::vector<RankUsage> u0 = usage_per_rank();
    const auto t0 = Clock::now();
    const double c0 = thread_cpu_seconds();
    f.factorize(a);
    const double cpu = thread_cpu_seconds() - c0, wall = seconds_since(t0);
    const std::vector<double> rank_cpu = cpu_between(u0, usage_per_rank());
    if (r == 0) {
      peak = sampler->stop() - before;
      held = rss_mb() - before;
    }
    if (wall < best) {
      best = wall;
      best_cpu = cpu;
      best_rank_cpu = rank_cpu;
    }
  }
  const std::vector<RankUsage> s0 = usage_per_rank();
  const auto ts = Clock::now();
  const Eigen::MatrixXcd x = f.solve(b);
  const double solve_s = seconds_since(ts);
  const std::vector<double> solve_rank_cpu = cpu_between(s0, usage_per_rank());
  if (!x.allFinite()) throw Error("bench_mumps_factor: a non-finite solution");
  return {{"backend", to_string(f.backend())},
          {"ordering_used", to_string(f.ordering_used())},
          {"analysis_s", analysis_s},
          {"factor_s", best},
          {"factor_cpu_s", best_cpu},
          {"factor_cpu_s_per_rank", best_rank_cpu},
          {"factor_cpu_s_max_rank", *std::max_element(best_rank_cpu.begin(), best_rank_cpu.end())},
          {"factor_nonzeros", f.factor_nonzeros()},
          {"factor_mb", f.factor_megabytes()},
          {"peak_mb", f.peak_megabytes()},
          {"estimated_peak_mb", f.estimated_peak_megabytes()},
          {"rss_held_mb", held},
          {"rss_peak_growth_mb", peak},
          {"solve_s", solve_s},
          {"solve_columns", b.cols()},
          {"solve_cpu_s_per_rank", solve_rank_cpu},
          {"backward_error", f.last_backward_error()},
          {"rcond", f.rcond()}};
}

nlohmann::json through_shifted_solver(ssmkit::FactorizationBackend backend, const ssmkit::MechanicalSystem& sys, cd s,
                                      const Eigen::MatrixXcd& b, ssmkit::FactorizationOrdering ordering) {
  using namespace ssmkit;
  ShiftedSolverOptions options;
  options.backend = backend;
  options.ordering = ordering;
  ShiftedSolver solver(sys.K, sys.C, sys.M, options);
  const auto t0 = Clock::now();
  solver.factor(s);
  const double first = seconds_since(t0);
  solver.clear();
  const auto t1 = Clock::now();
  const double c1 = thread_cpu_seconds();
  solver.factor(s);
  const double cpu = thread_cpu_seconds() - c1, again = seconds_since(t1);
  const auto t2 = Clock::now();
  solver.solve(s, b);
  const double solve_s = seconds_since(t2);
  return {{"analysis_and_first_factor_s", first},
          {"factor_s", again},
          {"factor_cpu_s", cpu},
          {"factor_mb", solver.stats().cached_mb},
          {"solve_s", solve_s},
          {"backward_error", solver.accuracy(s)->worst_backward_error},
          {"rcond", solver.accuracy(s)->rcond}};
}

/// The probe of backend = automatic at s (default options): the decision, or null below the threshold.
nlohmann::json auto_decision(const ssmkit::MechanicalSystem& sys, cd s, Eigen::Index min_size) {
  using namespace ssmkit;
  ShiftedSolverOptions options;
  options.auto_probe_min_size = min_size;
  ShiftedSolver solver(sys.K, sys.C, sys.M, options);
  const auto t0 = Clock::now();
  solver.factor(s);
  const double wall = seconds_since(t0);
  const std::optional<AutoBackendChoice> c = solver.auto_choice();
  if (!c) return {{"chosen", nullptr}, {"min_size", min_size}, {"first_factor_s", wall}};
  return {{"chosen", to_string(c->backend)},
          {"umfpack_s", c->umfpack_seconds},
          {"mumps_s", c->mumps_seconds},
          {"umfpack_cpu_s", c->umfpack_cpu_seconds},
          {"mumps_cpu_s", c->mumps_cpu_seconds},
          {"by_cpu_time", c->by_cpu_time},
          {"umfpack_mb", c->umfpack_mb},
          {"mumps_mb", c->mumps_mb},
          {"by_memory", c->by_memory},
          {"failure", c->failure},
          {"reason", to_string(c->reason)},
          {"umfpack_estimate_mb", c->umfpack_estimate_mb},
          {"mumps_estimate_mb", c->mumps_estimate_mb},
          {"probe_with_analyses_s", wall},
          {"factorizations", solver.stats().factorizations}};
}

}  // namespace

int main(int argc, char** argv) {
  ssmkit::tune_allocator();
  using namespace ssmkit;
  try {
    if (const auto status = serve_worker_ranks()) return *status;  // ranks 1..P-1: served MUMPS, done
  } catch (const std::exception& e) {
    std::cerr << "bench_mumps_factor: " << e.what() << '\n';
    return 1;
  }
  const bench::Options options("bench_mumps_factor", argc, argv,
                               {"--cells", "--rhs", "--repeats", "--auto-only", "--auto-min-size", "--model", "--solid-cells", "--ordering"});
  const int cells = static_cast<int>(options.integer("--cells", 40)), rhs = static_cast<int>(options.integer("--rhs", 8));
  const int repeats = static_cast<int>(options.integer("--repeats", 1)), auto_only = static_cast<int>(options.integer("--auto-only", 0));
  const long auto_min_size = options.integer("--auto-min-size", ssmkit::ShiftedSolverOptions{}.auto_probe_min_size);
  const std::string model_name = options.text("--model", "plate"), solid_cells = options.text("--solid-cells", "80,4,4");
  const std::string ordering_name = options.text("--ordering", "metis");
  try {
    if (!mumps_available()) throw Error("bench_mumps_factor: this build has no MUMPS (SSMKIT_WITH_MUMPS=OFF)");
    const std::string load_before = loadavg();
    if (model_name != "plate" && model_name != "solid") throw Error("bench_mumps_factor: --model", model_name, "plate or solid");
    if (ordering_name != "metis" && ordering_name != "amd") throw Error("bench_mumps_factor: --ordering", ordering_name, "metis or amd");
    const FactorizationOrdering ordering = ordering_name == "amd" ? FactorizationOrdering::amd : FactorizationOrdering::metis;
    const bool solid = model_name == "solid";
    const bench::ShippedModel shipped = bench::shipped_model(
        solid ? "morfe-beam-h27.yaml" : "ssmtool-vonkarman-plate.yaml",
        solid ? std::vector<std::string>{"mesh.cells=[" + solid_cells + "]"}
              : std::vector<std::string>{"mesh.nx=" + std::to_string(cells), "mesh.ny=" + std::to_string(cells)});
    const MechanicalSystem& sys = shipped.model.system;
    const cd s = 2.0 * shipped.lambda_1;

    // The matrix ShiftedSolver factorises: stored zeros dropped, the symmetric part (K, C, M are
    // symmetric to rounding: relative_asymmetry below).
    Eigen::SparseMatrix<cd> a = (sys.K.cast<cd>() + s * sys.C.cast<cd>() + (s * s) * sys.M.cast<cd>()).pruned(0.0, 0.0);
    const Eigen::SparseMatrix<cd> at = a.transpose();
    a = cd(0.5) * (a + at);
    a.makeCompressed();

    std::mt19937 rng(7);
    std::normal_distribution<double> g;
    Eigen::MatrixXcd b(sys.dof(), rhs);
    for (Eigen::Index i = 0; i < b.size(); ++i) b.data()[i] = cd(g(rng), g(rng));
    std::cerr << "bench_mumps_factor: " << sys.dof() << " DOF, s = " << s << ", load " << load_before << '\n';

    const nlohmann::json automatic = auto_decision(sys, s, auto_min_size);
    std::cerr << "bench_mumps_factor: auto: " << automatic.dump() << '\n';
    if (auto_only) {
      std::cout << nlohmann::json{{"benchmark", "mumps_factor"},
                                  {"dof", sys.dof()},
                                  {"shift", {s.real(), s.imag()}},
                                  {"auto", automatic},
                                  {"ranks", factorization_ranks()},
                                  {"load_average_before", load_before},
                                  {"load_average_after", loadavg()}}
                       .dump(2)
                << '\n';
      return 0;
    }
    nlohmann::json d = nlohmann::json::object(), via = nlohmann::json::object();
    for (const FactorizationBackend backend : {FactorizationBackend::mumps, FactorizationBackend::umfpack}) {
      d[to_string(backend)] = direct(backend, a, b, repeats, ordering);
      std::cerr << "bench_mumps_factor: direct " << to_string(backend) << ": " << d[to_string(backend)].dump() << '\n';
      via[to_string(backend)] = through_shifted_solver(backend, sys, s, b, ordering);
      std::cerr << "bench_mumps_factor: ShiftedSolver " << to_string(backend) << ": " << via[to_string(backend)].dump() << '\n';
    }
    const auto ratio = [&](const nlohmann::json& j, const char* key) {
      return j["mumps"][key].get<double>() / j["umfpack"][key].get<double>();
    };
    std::vector<double> peak_rss;
    for (const RankUsage& u : usage_per_rank()) peak_rss.push_back(u.peak_rss_mb);
    const nlohmann::json out = {
        {"benchmark", "mumps_factor"},
        {"model", solid ? "solid (data/configs/morfe-beam-h27.yaml, mesh.cells=[" + solid_cells + "])" : "plate"},
        {"ordering", ordering_name},
        {"dof", sys.dof()},
        {"nnz_shifted", a.nonZeros()},
        {"shift", {s.real(), s.imag()}},
        {"relative_asymmetry_K", relative_asymmetry(sys.K)},
        {"direct", d},
        {"shifted_solver", via},
        {"auto", automatic},
        {"mumps_over_umfpack",
         {{"factor_s", ratio(d, "factor_s")},
          {"factor_cpu_s", ratio(d, "factor_cpu_s")},
          {"factor_cpu_s_max_rank", ratio(d, "factor_cpu_s_max_rank")},
          {"factor_mb", ratio(d, "factor_mb")},
          {"rss_held_mb", ratio(d, "rss_held_mb")},
          {"rss_peak_growth_mb", ratio(d, "rss_peak_growth_mb")},
          {"solve_s", ratio(d, "solve_s")},
          {"shifted_solver_factor_s", ratio(via, "factor_s")},
          {"shifted_solver_factor_cpu_s", ratio(via, "factor_cpu_s")}}},
        {"ranks", factorization_ranks()},
        {"peak_rss_mb_per_rank", peak_rss},
        {"blas", blas_info().name},
        {"load_average_before", load_before},
        {"load_average_after", loadavg()},
        {"peak_rss_mb", bench::peak_rss_mb()}};
    std::cout << out.dump(2) << '\n';
  } catch (const std::exception& e) {
    std::cerr << "bench_mumps_factor: " << e.what() << '\n';
    return 1;
  }
  return 0;
}
