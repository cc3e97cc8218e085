// `ssmkit bench [--quick] [--out DIR] [--cases a,b] [--threads T] [--memory-budget-mb MB] [--list]`:
// the reduction benchmark over mesh sizes, SSM dimensions and orders (docs/BENCHMARKS.md).
//
// Each case runs in a child process of its own (`ssmkit bench --run-case NAME --case-out FILE`),
// so its peak RSS is its own and a case that fails or is killed does not take the others with
// it. After every case DIR/results.json (a `cases` list), results.csv and results.md are
// rewritten atomically: an interrupted suite keeps what it finished. At the end
// scripts/plot_bench.py draws time and memory against DOF (log-log, fitted exponents).
//
// Per case: DOF, stored entries of K, seconds per stage (assembly, eigen, SSM per order,
// the reduced dynamics: ssm::study_reduced_dynamics as ssmkit ssm runs it, its keys in
// NAME-ssm.json), peak RSS, factorisations, solves, invariance residual at 0.1 thickness, and the
// physical-limit line measured in the same process: one numeric factorisation at a
// representative shift (2 lambda_1) times the distinct shifts, plus the solves' work;
// limit_ratio = SSM time / that line. The line's factorisation runs alone, on the BLAS's own
// threads (OpenBLAS: every core), the SSM's lanes side by side on one BLAS thread each: with
// several lanes the ratio can fall below 1.
// Cases flagged for ablations also run, on the same model in the same process, (a) without
// conjugate symmetry, conjugate factor reuse and symbolic reuse, (b) one 2N x 2N first-order
// factorisation at the same shift against the N x N one, (c) the force as global COO tensors
// against element-level composition, (d) one column per solve against block solves.
// data/anchors/*.json hold the published figures of other tools (SSMTool, MORFE) with their
// provenance; a case naming an anchor prints its ratio to it, with the anchor's hardware.
// The control cases (control-beam-*) run the whole control job of `ssmkit run` (ssmkit control
// on data/configs/vonkarman-beam-control.yaml at A = 6 mm): its stages' times (model, spectrum,
// SSM, the law's O(eps) part, the fits on both ROMs, both designs' full-model checks of 20
// periods) and the full-model tracking errors, from the job's own results.json.
// results.json says whether this ssmkit is built with AddressSanitizer ("address_sanitizer"):
// such a build's peak RSS and times include the sanitizer's own.
// Memory: before its SSM starts, each case measures what it holds (RSS after assembly, spectrum
// and the builder) and estimates what the SSM adds (MechanicalSsmBuilder::memory_estimate: the
// coefficients; per lane the resident memory one factorisation at the representative shift adds
// on the lane's thread, measured), and a case whose
// estimate exceeds --memory-budget-mb is skipped there with a message rather than started.
#include "command.hpp"
#include "control_job.hpp"
#include "output_files.hpp"
#include "report_values.hpp"
#include "pendulum_job.hpp"
#include "ssm_config.hpp"
#include "ssm_setup.hpp"

#include <ssmkit/core/allocator.hpp>
#include <ssmkit/core/blas.hpp>
#include <ssmkit/core/error.hpp>
#include <ssmkit/core/process_usage.hpp>
#include <ssmkit/core/sparse_factorization.hpp>
#include <ssmkit/core/tensor_force.hpp>
#include <ssmkit/fem/model.hpp>
#include <ssmkit/fem/model_config.hpp>
#include <ssmkit/fem/von_karman_force.hpp>
#include <ssmkit/ssm/mechanical_spectrum.hpp>
#include <ssmkit/ssm/study.hpp>
#include <ssmkit/ssm/mechanical_ssm.hpp>

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include <fcntl.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <csignal>
#include <cstring>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <limits>
#include <map>
#include <sstream>
#include <thread>
#include <atomic>
#include <chrono>
#include <cstdio>

extern char** environ;

namespace {

namespace fs = std::filesystem;
using json = nlohmann::json;
using ssmkit::Clock;
using ssmkit::seconds_since;
using cd = std::complex<double>;


struct BenchCase {
  std::string name;
  std::string model;      // beam | plate | solid
  int size = 0;           // beam elements, plate cells per side, solid cells along the beam (x)
  std::vector<int> modes; // undamped master modes, 0-based
  int order = 0;
  bool quick = false;     // in --quick
  bool ablations = false; // (a), (b), (d)
  bool tensor_ablation = false;  // (c): the COO tensors of the force are built, keep it small
  std::string anchor;     // a key of "cases" in one of data/anchors/*.json
  bool control = false;   // the control job (design on both ROMs, full-model checks) instead of the SSM stages
  int cross_cells = 0;    // solid: cells across the section, in y and in z (data/configs/morfe-beam-h27.yaml)
  std::string config = {};  // a file of data/configs/; empty: the model's (case_config_file)
  std::vector<std::string> overrides = {};  // applied after the size's, as --set would
};

// About 10^3, 10^4, 10^5 DOF beams (3 DOF per node) and 10^3, 10^4, 6x10^4, 10^5 DOF plates
// (6 per node; an even cell count, so that the centre output is a node); 2-D to O(7), 4-D to O(5).
const std::vector<BenchCase>& suite() {
  static const std::vector<BenchCase> cases = {
      {"beam-1e3-2d-o7", "beam", 333, {0}, 7, true, false, true, ""},
      {"beam-1e4-2d-o7", "beam", 3333, {0}, 7, true, false, false, ""},
      {"beam-1e4-4d-o5", "beam", 3333, {0, 1}, 5, true, true, false, ""},
      {"beam-1e5-2d-o7", "beam", 35000, {0}, 7, false, false, false, ""},
      {"plate-1e3-2d-o7", "plate", 12, {0}, 7, true, false, true, ""},
      {"plate-1e4-2d-o7", "plate", 40, {0}, 7, true, false, false, ""},
      {"plate-1e4-4d-o5", "plate", 40, {0, 1}, 5, true, true, false, ""},
      // SSMTool's vonKarmanPlate_parallel case (data/configs/ssmtool-plate-1to1.yaml at 100 x 100):
      // the 4-D SSM of the 1:1 pair (modes 2 and 3) to O(5) and its forced response, the same work
      // as the anchor's manifold and forced-response times; all four of its outputs are nodes here.
      // The O(eps) part at p^0, as SSMTool's 2m-D forced response (FRC_cont_ep, SSM_isol2ep): its
      // reduced dynamics carries the leading-order forcing R_1's p^0 coefficient (rNonauto, solved
      // once at Omega = omega), its output map the p^0 W_1; ssmkit interpolates both in Omega.
      {"plate-6e4-4d-o5", "plate", 100, {1, 2}, 5, false, false, false, "vonkarman_plate_60006_1to1", false, 0,
       "ssmtool-plate-1to1.yaml",
       {"outputs=[{name: w_0.2_0.3, x: 0.2, y: 0.3, direction: w}, {name: w_0.7_0.3, x: 0.7, y: 0.3, direction: w}, "
        "{name: w_0.25_0.25, x: 0.25, y: 0.25, direction: w}, {name: w_0.75_0.25, x: 0.75, y: 0.25, direction: w}]",
        "ssm.forcing.nonautonomous_order=0"}},
      {"plate-1e5-2d-o7", "plate", 130, {0}, 7, false, false, false, ""},
      // MORFE's benchmark beam itself (data/configs/morfe-beam-h27.yaml: 27-node hexahedra on the
      // nodes of MORFE's meshes beam_h27_NXx2x2 and 160x4x4, the same material and clamps), the 2-D
      // SSM of the first pair at the orders MORFE timed; the ratio is to MORFE's seconds on the
      // same model (data/anchors/morfe.json).
      {"solid-1425-2d-o7", "solid", 10, {0}, 7, true, false, false, "morfe_beam_h27_1425_2d_o7", false, 2},
      {"solid-2925-2d-o7", "solid", 20, {0}, 7, true, false, false, "morfe_beam_h27_2925_2d_o7", false, 2},
      {"solid-5925-2d-o7", "solid", 40, {0}, 7, true, false, false, "morfe_beam_h27_5925_2d_o7", false, 2},
      {"solid-11925-2d-o7", "solid", 80, {0}, 7, false, false, false, "morfe_beam_h27_11925_2d_o7", false, 2},
      {"solid-23925-2d-o7", "solid", 160, {0}, 7, false, false, false, "morfe_beam_h27_23925_2d_o7", false, 2},
      {"solid-47925-2d-o7", "solid", 320, {0}, 7, false, false, false, "morfe_beam_h27_47925_2d_o7", false, 2},
      {"solid-77517-2d-o5", "solid", 160, {0}, 5, false, false, false, "morfe_beam_h27_77517_2d_o5", false, 4},
      // The 77,517-DOF case's cross-section (4 x 4 cells) on a quarter of its length, no anchor:
      // its profile at a size that runs in a minute (the 3-D fill per DOF is the big case's).
      {"solid-19197-2d-o5", "solid", 40, {0}, 5, false, false, false, "", false, 4},
      // `ssmkit run` at about 10^3 DOF (quick) and at its own 10^4 DOF, one amplitude (6 mm).
      {"control-beam-1e3", "beam", 334, {0}, 7, true, false, false, "", true},
      {"control-beam-1e4", "beam", 3334, {0}, 7, false, false, false, "", true},
  };
  return cases;
}

const BenchCase& find_case(const std::string& name) {
  std::string names;
  for (const BenchCase& c : suite()) {
    if (c.name == name) return c;
    names += (names.empty() ? "" : ", ") + c.name;
  }
  throw ssmkit::Error("ssmkit bench: case", name, "one of " + names);
}

double estimated_dof(const BenchCase& c) {
  if (c.model == "solid") {  // 27-node bricks, both x-end faces clamped: (2 nx - 1)(2 ny + 1)(2 nz + 1) free nodes
    const double section = (2.0 * c.cross_cells + 1) * (2.0 * c.cross_cells + 1);
    return 3.0 * (2.0 * c.size - 1) * section;
  }
  return c.model == "beam" ? 3.0 * c.size : 6.0 * (c.size + 1) * (c.size + 1);
}

using ssmkit::current_rss_mb;

/// The largest resident set size (MB) while `work` runs, sampled every millisecond from
/// /proc/self/statm by a second thread (read(2) into a stack buffer: the sampler allocates nothing).
template <class Work>
double peak_rss_during(Work&& work) {
  const auto sample = [] {
    const int fd = open("/proc/self/statm", O_RDONLY);
    if (fd < 0) return 0.0;
    char buffer[128] = {};
    const ssize_t got = read(fd, buffer, sizeof buffer - 1);
    close(fd);
    if (got <= 0) return 0.0;
    double pages_total = 0, pages_resident = 0;
    if (std::sscanf(buffer, "%lf %lf", &pages_total, &pages_resident) != 2) return 0.0;
    return pages_resident * static_cast<double>(sysconf(_SC_PAGESIZE)) / (1024.0 * 1024.0);
  };
  std::atomic<bool> done{false};
  double peak = sample();
  std::thread sampler([&] {
    while (!done.load()) {
      peak = std::max(peak, sample());
      std::this_thread::sleep_for(std::chrono::milliseconds(1));
    }
  });
  try {
    work();
  } catch (...) {
    done = true;
    sampler.join();
    throw;
  }
  done = true;
  sampler.join();
  return std::max(peak, sample());
}

double available_mb() {
  std::ifstream in("/proc/meminfo");
  std::string key;
  double kb = 0;
  std::string unit;
  while (in >> key >> kb >> unit)
    if (key == "MemAvailable:") return kb / 1024.0;
  return 0;
}

// ---------------------------------------------------------------------------------------------
// One case, in the child process.

std::string case_config_file(const BenchCase& c) {
  const std::string file = !c.config.empty()     ? c.config
                           : c.model == "plate" ? "ssmtool-vonkarman-plate.yaml"
                           : c.model == "solid" ? "morfe-beam-h27.yaml"
                                                : "ssmtool-vonkarman-beam.yaml";
  return std::string(SSMKIT_SOURCE_DIR) + "/data/configs/" + file;
}

/// The size's overrides, then the case's own, as --set would apply them.
std::vector<std::string> case_overrides(const BenchCase& c) {
  std::vector<std::string> overrides;
  if (c.model == "plate") overrides = {"mesh.nx=" + std::to_string(c.size), "mesh.ny=" + std::to_string(c.size)};
  else if (c.model == "solid")
    overrides = {fmt::format("mesh.cells=[{},{},{}]", c.size, c.cross_cells, c.cross_cells)};
  else overrides = {"mesh.elements=" + std::to_string(c.size)};
  overrides.insert(overrides.end(), c.overrides.begin(), c.overrides.end());
  return overrides;
}

ssmkit::fem::ModelConfig case_config(const BenchCase& c) {
  return ssmkit::fem::load_model_config(case_config_file(c), case_overrides(c));
}

struct SsmRun {
  double seconds = 0;
  ssmkit::ShiftedSolverStats stats;
  double nonlinearity_s = 0;
  long shifts = 0;
  json per_order = json::array();
};

/// The figures of a computed SSM: its seconds, the builder's solver statistics, per order.
SsmRun summarise(const ssmkit::ssm::MechanicalSsm& ssm, const ssmkit::ssm::MechanicalSsmBuilder& builder, double seconds) {
  SsmRun run;
  run.seconds = seconds;
  run.stats = builder.solver_stats();
  for (const auto& st : ssm.statistics()) {
    run.nonlinearity_s += st.nonlinearity_seconds;
    run.shifts += st.shifts;
    if (st.order < 2) continue;
    run.per_order.push_back({{"order", st.order}, {"seconds", st.seconds}, {"shifts", st.shifts},
                             {"factorizations", st.factorizations}, {"solves", st.solves}, {"rhs_columns", st.rhs_columns},
                             {"factor_work_s", st.factor_seconds}, {"solve_work_s", st.solve_seconds},
                             {"nonlinearity_s", st.nonlinearity_seconds}, {"threads", st.threads},
                             {"max_backward_error", st.max_backward_error}, {"memory_mb", st.memory_mb}});
  }
  return run;
}

/// An ablation's SSM: a fresh builder with `options`, computed and summarised.
SsmRun run_ssm(const ssmkit::MechanicalSystem& system, const ssmkit::ssm::MechanicalSpectrum& spectrum,
               const std::vector<int>& master, const ssmkit::ssm::MechanicalSsmOptions& options) {
  ssmkit::ssm::MechanicalSsmBuilder builder(system, spectrum, master, options);
  const auto t0 = Clock::now();
  const ssmkit::ssm::MechanicalSsm ssm = builder.compute();
  const double seconds = seconds_since(t0);
  return summarise(ssm, builder, seconds);
}

/// (b): one numeric factorisation of the first-order pencil at s, A - s B with z = (x, v),
/// B = [[C, M], [M, 0]], A = [[-K, 0], [0, M]] (the symmetric linearisation): 2N x 2N.
double first_order_factorisation_seconds(const ssmkit::MechanicalSystem& sys, cd s, long& factor_nonzeros) {
  const Eigen::Index n = sys.dof();
  std::vector<Eigen::Triplet<cd>> t;
  const auto add = [&t](const Eigen::SparseMatrix<double>& a, Eigen::Index r0, Eigen::Index c0, cd scale) {
    for (Eigen::Index j = 0; j < a.outerSize(); ++j)
      for (Eigen::SparseMatrix<double>::InnerIterator it(a, j); it; ++it)
        if (it.value() != 0.0) t.emplace_back(r0 + it.row(), c0 + it.col(), scale * it.value());
  };
  add(sys.K, 0, 0, -1.0);
  if (sys.C.rows() > 0) add(sys.C, 0, 0, -s);
  add(sys.M, 0, n, -s);
  add(sys.M, n, 0, -s);
  add(sys.M, n, n, 1.0);
  Eigen::SparseMatrix<cd> a(2 * n, 2 * n);
  a.setFromTriplets(t.begin(), t.end());
  a.makeCompressed();
  ssmkit::SparseFactorization<cd> f(ssmkit::FactorizationBackend::umfpack);
  f.set_ordering(ssmkit::FactorizationOrdering::metis);
  f.analyze(a);
  const auto t0 = Clock::now();
  f.factorize(a);
  const double seconds = seconds_since(t0);
  factor_nonzeros = f.factor_nonzeros();
  return seconds;
}

/// A control case: the control job in this process, its output next to the case's JSON. Its
/// peak RSS is far below any budget at these sizes (163 MB at 10^4 DOF), so no estimate is made.
json run_control_case(const BenchCase& c, int threads, const std::string& case_out) {
  ssmkit::cli::ControlJobArguments job;
  job.overrides = {"mesh.elements=" + std::to_string(c.size), "control.reference.amplitudes=[0.006]",
                   "control.ssm_order=" + std::to_string(c.order)};
  if (threads > 0) job.overrides.push_back("control.threads=" + std::to_string(threads));
  job.out = (fs::path(case_out).parent_path() / (c.name + "-control")).string();
  job.plots = false;
  std::ostringstream log, table;
  const auto t0 = Clock::now();
  const json r = ssmkit::cli::run_control_job(job, log, table);
  const json& tm = r["timings"];
  const json& design = r["cases"][0];
  const auto sum = [](const json& pair) { return pair.value("ssm", 0.0) + pair.value("linear", 0.0); };
  const double total_s = seconds_since(t0);
  json stages = {{"assembly_s", tm["assembly_s"]}, {"eigen_s", tm["spectrum_s"]}, {"ssm_s", tm["ssm_s"]},
                 {"eps_part_s", tm["ssm_rom_s"]}, {"linear_rom_s", tm["linear_rom_s"]},
                 {"fit_ssm_s", tm["fits_s"][0]["ssm"]}, {"fit_linear_s", tm["fits_s"][0]["linear"]},
                 {"check_ssm_s", tm["checks_s"][0]["ssm"]}, {"check_linear_s", tm["checks_s"][0]["linear"]}};
  const json& solver = r["solver"];
  json out = {{"name", c.name}, {"model", c.model}, {"dof", r["dof"]}, {"nnz", r["nnz"]}, {"ssm_dim", 2}, {"order", r["ssm_order"]},
              {"ssm_time_s", tm["ssm_s"]}, {"total_time_s", total_s}, {"peak_rss_mb", r["peak_rss_mb"]},
              {"factorizations", solver["ssm"]["factorizations"].get<long>() + solver["eps_part"]["factorizations"].get<long>()},
              {"solves", solver["ssm"]["solves"].get<long>() + solver["eps_part"]["solves"].get<long>()},
              {"limit_ratio", nullptr}, {"stages", stages}, {"solver", solver}, {"job_output", job.out}};
  json control = {{"reference_amplitude_m", 0.006}, {"parametric_order", r["parametric_order"]},
                  {"law_coefficients", r["law"]["coefficients"]}, {"fit_s", sum(tm["fits_s"][0])},
                  {"full_model_check_s", sum(tm["checks_s"][0])}};
  for (const char* rom : {"ssm", "linear"}) {
    const json& d = design[rom];
    const json& fm = d["full_model"];
    control[rom] = {{"status", d["status"]}, {"rmse_rel", fm.value("relative_rmse", json())}, {"steps", fm.value("steps", json())},
                    {"seconds", fm.value("seconds", json())}, {"settling_time_s", fm.value("settling_time", json())},
                    {"peak_control", fm.value("peak_control", json())}};
  }
  out["control"] = control;
  return out;
}

json run_case(const BenchCase& c, int threads, double budget_mb, const std::string& case_out) {
  using namespace ssmkit;
  const auto t_total = Clock::now();
  json out = {{"name", c.name}, {"model", c.model}, {"ssm_dim", 2 * c.modes.size()}, {"order", c.order}};
  json stages = json::object();
  const auto skip = [&](const json& estimate, double needed_mb) {
    return json{{"name", c.name}, {"model", c.model}, {"dof", out.value("dof", 0L)}, {"memory_estimate", estimate},
                {"skipped", fmt::format("needs about {:.0f} MB, the budget is {:.0f} MB (--memory-budget-mb)", needed_mb, budget_mb)}};
  };

  auto t = Clock::now();
  const fem::ModelConfig cfg = case_config(c);
  fem::BuildOptions build;
  build.check_positive_definite = false;
  const fem::FemModel model = fem::build_model(cfg, build);
  const MechanicalSystem& sys = model.system;
  stages["assembly_s"] = seconds_since(t);
  out["dof"] = sys.dof();
  out["nnz"] = Eigen::SparseMatrix<double>(sys.K.pruned(0.0, 0.0)).nonZeros();
  out["nnz_stored"] = sys.K.nonZeros();
  if (const double held = current_rss_mb(); held > budget_mb) return skip({{"assembled_rss_mb", held}}, held);

  t = Clock::now();
  ssm::SpectrumForOrderOptions so;  // the study's cover rule: modes up to 1.1 x order x the fastest master
  so.order = c.order;
  so.count = 10;
  so.master_modes = c.modes;
  so.max_count = 200;
  const ssm::StudySpectrum study_spectrum = ssm::spectrum_for_order(sys, so);
  const ssm::MechanicalSpectrum& spectrum = study_spectrum.spectrum;
  stages["eigen_s"] = seconds_since(t);
  out["modes_computed"] = spectrum.mode_count();

  // The SSM study as `ssmkit ssm` runs it (ssm::prepare_ssm + compute_ssm = ssm::study_ssm), the
  // memory check between the two.
  ssm::MechanicalSsmOptions mo;
  mo.order = c.order;
  mo.threads = threads;
  mo.strain = sys.strain;  // what prepare_ssm sets; the ablations' builders take mo as it is
  const std::vector<int>& master = study_spectrum.master;
  ssm::SsmStudy study = ssm::prepare_ssm(sys, study_spectrum, mo);
  ssm::MechanicalSsmBuilder* builder = study.builder.get();

  // The memory check, before the SSM starts: what the process holds now (model, spectrum, the
  // builder and its symbolic analyses, with the heap trimmed; at least the high-water mark so far)
  // plus what the SSM adds (its coefficients and composer data; what a lane's factorisation at
  // the representative shift adds to the resident memory, measured), with a second set of
  // coefficients when ablations keep the first.
  // Ablation (c)'s global tensors are built here, before the check, so that what they hold is
  // measured with the rest (they are the largest thing that ablation adds).
  std::shared_ptr<TensorForce> tensors;
  double tensor_build_s = 0;
  if (c.tensor_ablation)
    if (const auto vk = std::dynamic_pointer_cast<const fem::VonKarmanForce>(sys.force)) {
      t = Clock::now();
      tensors = std::make_shared<TensorForce>(vk->to_tensor_force());
      tensor_build_s = seconds_since(t);
    }
  const cd s_rep = 2.0 * spectrum.eigenvalues(master.front());
  // What a lane adds while it factorises and solves, measured: the estimate's probe factorises
  // at the representative shift once on this thread, where lane 0 works, and once on a thread of
  // its own, as lanes 1.. do (a new thread allocates from a malloc arena of its own), each from a
  // trimmed heap (trim_heap, allocator.hpp: the free blocks the heap keeps resident go back to the
  // system, so that none of them hides a lane's memory), and the resident memory each adds
  // is sampled: the factor, the shifted matrix, the backend's working memory, the arena's own.
  // That is more than the backends count: on MORFE's solid beam UMFPACK's factorisation alone
  // added 13.6 MB where its own peak count (UMFPACK_PEAK_MEMORY) is 6.6 MB at 1,425 DOF, 52.6
  // against 27.2 MB at 5,925 (docs/BENCHMARKS.md, the memory estimate).
  ssm::SsmMemoryEstimate me;
  const auto lane_rss = [&](bool own_thread) {
    trim_heap();
    const double before = current_rss_mb();
    std::exception_ptr error;
    const auto probe = [&] {
      try {
        me = builder->memory_estimate(s_rep);
      } catch (...) {
        error = std::current_exception();
      }
    };
    const double peak = peak_rss_during([&] {
      if (own_thread) std::thread(probe).join();
      else probe();
    });
    if (error) std::rethrow_exception(error);
    return std::max(0.0, peak - before);
  };
  const double lane0_rss_mb = lane_rss(false);
  const double lane_rss_mb = me.lanes > 1 ? lane_rss(true) : 0.0;
  const int holds = c.ablations || c.tensor_ablation ? 2 : 1;  // the ablations keep the first expansion while they run theirs
  // (b): one 2N x 2N factor (on the 9,606-DOF plate 1.17e6 nonzeros, 23 MB, where the N x N
  // factor holds 24.7 MB), with its matrix and triplets: two N x N factors' worth.
  const double first_order_mb = c.ablations && model.system.strain.B.rows() == 0 ? 2 * me.factor_mb : 0.0;
  // What is held is measured with the heap trimmed too: freed blocks of the assembly, the spectrum
  // and the probes would otherwise be in "held" and serve some of the SSM's allocations, by how
  // much depending on where they lie (on MORFE's beam anywhere from none to all of a lane's).
  trim_heap();
  const double held_mb = current_rss_mb(), high_water_mb = cli::peak_rss_mb();
  // The backends' own counts stay in as lower bounds (SparseFactorization::peak_megabytes: a
  // factorisation's working memory; ShiftedSolver adds the shifted matrix it was given).
  const double counted_mb = std::max(me.factor_mb, me.factorization_peak_mb);
  const double lanes_mb = std::max(counted_mb, lane0_rss_mb) + (me.lanes - 1) * std::max(counted_mb, lane_rss_mb);
  const double estimate_mb = std::max(high_water_mb, held_mb + holds * me.coefficients_mb + me.workspace_mb + lanes_mb + first_order_mb);
  const json estimate = {{"held_rss_mb", held_mb}, {"high_water_mb", high_water_mb}, {"coefficients_mb", me.coefficients_mb},
                         {"coefficient_sets", holds}, {"workspace_mb", me.workspace_mb}, {"factor_mb", me.factor_mb},
                         {"factorization_peak_mb", me.factorization_peak_mb}, {"lane0_rss_mb", lane0_rss_mb},
                         {"lane_rss_mb", lane_rss_mb}, {"lanes_mb", lanes_mb}, {"lanes", me.lanes},
                         {"first_order_factor_mb", first_order_mb}, {"estimate_mb", estimate_mb}};
  if (estimate_mb > budget_mb) return skip(estimate, estimate_mb);

  // CPU seconds of every thread of the process while the SSM runs: on a shared machine they
  // tell what the SSM costs when its wall time is stretched by other processes.
  const double ssm_cpu_start = process_cpu_seconds();
  ssm::compute_ssm(study);
  stages["ssm_cpu_s"] = process_cpu_seconds() - ssm_cpu_start;
  // The estimate is of the SSM's peak: the high-water mark when the SSM is done (the reduced
  // dynamics after it cache the forced parts' factors in the builder, which it does not count).
  const double ssm_peak_mb = cli::peak_rss_mb();
  const SsmRun base = summarise(study.ssm, *builder, study.seconds);
  const ssm::MechanicalSsm& ssm = study.ssm;
  stages["ssm_s"] = base.seconds;
  stages["ssm_per_order"] = base.per_order;
  stages["nonlinearity_s"] = base.nonlinearity_s;

  // The thickness as built (a solid's default, the smallest side, is set by build_model).
  const double h = model.config.geometry.thickness;
  const double phi_max = ssm.master_vectors().col(0).cwiseAbs().maxCoeff();
  // Invariance residual on the full model at a small amplitude (largest linear displacement 0.1 h).
  t = Clock::now();
  Eigen::VectorXcd p = Eigen::VectorXcd::Zero(ssm.dimension());
  const double rho = 0.1 * h / (2 * phi_max);
  p(0) = rho;
  p(ssm.conjugate_coordinate()[0]) = rho;
  out["invariance_residual"] = ssm.invariance_residual(*builder, p);
  stages["residual_s"] = seconds_since(t);

  // The physical-limit line: one factorisation at 2 lambda_1 times the distinct shifts, plus the solves.
  const double one_factor = builder->factorisation_seconds(s_rep);
  const double limit = one_factor * static_cast<double>(base.shifts) + base.stats.solve_seconds;
  out["one_factorization_s"] = one_factor;
  out["limit_s"] = limit;
  out["limit_ratio"] = base.seconds / limit;
  // What each shift's factorisation cost in the run (the line assumes they cost alike).
  json shift_factors = json::array();
  for (const ShiftAccuracy& r : builder->shift_records())
    shift_factors.push_back({{"abs_solver_shift", std::abs(r.shift)}, {"seconds", r.factor_seconds},
                             {"nonzeros", r.factor_nonzeros}, {"rcond", r.rcond},
                             {"backend", to_string(r.backend)}});
  out["shift_factors"] = shift_factors;
  out["factorizations"] = base.stats.factorizations;
  out["solves"] = base.stats.solves;
  out["distinct_shifts"] = base.shifts;
  out["factor_work_s"] = base.stats.factor_seconds;
  out["solve_work_s"] = base.stats.solve_seconds;
  out["ssm_time_s"] = base.seconds;
  out["threads"] = base.per_order.empty() ? 1 : base.per_order.back()["threads"].get<int>();

  // The reduced dynamics as `ssmkit ssm` computes them (ssm::study_reduced_dynamics): for a 2-D
  // SSM the backbone to an output amplitude of the thickness, the trusted domain, the residuals
  // along the backbone and the forced response at the config's ssm.forcing, at the case's order.
  // The study's keys (those of ssmkit ssm's results.json) go to NAME-ssm.json next to the case.
  // After the SSM's figures above: its forced parts' shifts are not the SSM's.
  {
    const cli::SsmJobConfig sc = cli::parse_ssm_config(fem::load_config(case_config_file(c), case_overrides(c)));
    ssm::ReducedDynamicsOptions ro;
    ro.orders = {c.order};
    ro.backbone_max_amplitude = h;
    ro.backbone_points = 60;
    ro.forcing = cli::study_forcing(sc, sys, &model, "ssmkit bench: " + c.name);
    ro.where = "ssmkit bench: " + c.name;
    const ssm::ReducedDynamicsStudy rd = ssm::study_reduced_dynamics(sys, study_spectrum, study, ro);
    stages["reduced_dynamics_s"] = rd.seconds;
    if (rd.forced_part_seconds >= 0) stages["forced_part_s"] = rd.forced_part_seconds;
    if (rd.polar) {
      out["backbone_points"] = rd.top_backbone().size();
      out["frc_points"] = rd.top_frc().size();
    }
    if (rd.multimode) {
      const auto at_top = [&](const auto& points) {
        return std::count_if(points.begin(), points.end(), [&](const auto& p) { return p.order == rd.order; });
      };
      out["backbone_points"] = at_top(rd.multi_backbone);
      out["frc_points"] = at_top(rd.multi_frc);
      out["bifurcations"] = at_top(rd.bifurcations);
    }
    // The study a user runs (spectrum, SSM, backbones and forced response with stability), without
    // the assembly, the bench's residual checks and its ablations.
    out["study_time_s"] = stages["eigen_s"].get<double>() + study.seconds + rd.seconds;
    json record = {{"dof", sys.dof()}, {"orders", ro.orders}};
    cli::merge(record, study_spectrum.to_json());
    cli::merge(record, study.to_json(study_spectrum));
    cli::merge(record, rd.to_json());
    const fs::path file = fs::path(case_out).parent_path() / (c.name + "-ssm.json");
    cli::write_file_atomically(file.string(), record.dump(2) + "\n");
    out["study_output"] = file.string();
  }


  // The ablations' reference: the same SSM once more, now that the process is warm (the first
  // run also pays for fresh memory pages and the first symbolic analyses); the faster of the two.
  double reference_s = base.seconds, reference_nonlinearity_s = base.nonlinearity_s;
  if (c.ablations || c.tensor_ablation) {
    const SsmRun again = run_ssm(sys, spectrum, master, mo);
    out["ssm_time_repeat_s"] = again.seconds;
    reference_s = std::min(base.seconds, again.seconds);
    reference_nonlinearity_s = std::min(base.nonlinearity_s, again.nonlinearity_s);
  }
  if (c.ablations) {
    json ab = json::object();
    ssm::MechanicalSsmOptions a = mo;
    a.conjugate_symmetry = false;
    a.solver.conjugate_reuse = false;
    a.solver.reuse_analysis = false;
    const SsmRun no_reuse = run_ssm(sys, spectrum, master, a);
    ab["a_no_reuse"] = {{"what", "no conjugate symmetry of the coefficients, no conjugate factor reuse, a symbolic analysis per factorisation"},
                        {"ssm_s", no_reuse.seconds}, {"factorizations", no_reuse.stats.factorizations},
                        {"reference_s", reference_s}, {"ratio", no_reuse.seconds / reference_s}};
    if (model.system.strain.B.rows() == 0) {
      long nnz2 = 0;
      const double two_n = first_order_factorisation_seconds(sys, s_rep, nnz2);
      const double ratio = two_n / one_factor;
      ab["b_first_order_2n"] = {{"what", "one 2N x 2N first-order factorisation (A - s B) against the N x N one, same shift, METIS"},
                                {"n_by_n_s", one_factor}, {"two_n_s", two_n}, {"two_n_factor_nonzeros", nnz2},
                                {"factor_ratio", ratio},
                                {"ssm_s_estimate", reference_s + (ratio - 1) * base.stats.factor_seconds / out["threads"].get<int>()},
                                {"ratio_estimate", (reference_s + (ratio - 1) * base.stats.factor_seconds / out["threads"].get<int>()) / reference_s},
                                {"note", "the SSM-level figure scales the measured factorisation work by the measured ratio"}};
    } else {
      ab["b_first_order_2n"] = {{"what", "skipped: the beam's shifted solves use its strain form, not the assembled K"}};
    }
    ssm::MechanicalSsmOptions d = mo;
    d.block_solves = false;
    const SsmRun columns = run_ssm(sys, spectrum, master, d);
    ab["d_column_solves"] = {{"what", "one right-hand side per backend solve instead of one block solve per shift"},
                             {"ssm_s", columns.seconds}, {"solve_work_s", columns.stats.solve_seconds},
                             {"factor_work_s", columns.stats.factor_seconds}, {"factorizations", columns.stats.factorizations},
                             {"block_factor_work_s", base.stats.factor_seconds},
                             {"block_solve_work_s", base.stats.solve_seconds},
                             {"reference_s", reference_s}, {"ratio", columns.seconds / reference_s},
                             {"solve_ratio", columns.stats.solve_seconds / base.stats.solve_seconds}};
    out["ablations"] = ab;
  }
  if (c.tensor_ablation) {
    if (tensors) {
      const double convert = tensor_build_s;
      MechanicalSystem with_tensors = sys;
      with_tensors.force = tensors;
      const SsmRun global = run_ssm(with_tensors, spectrum, master, mo);
      json ab = out.contains("ablations") ? out["ablations"] : json::object();
      ab["c_global_tensors"] = {{"what", "the force as global sparse COO tensors (TensorForce) against the element-level von Karman composer"},
                                {"tensor_build_s", convert}, {"ssm_s", global.seconds},
                                {"nonlinearity_s", global.nonlinearity_s}, {"element_nonlinearity_s", reference_nonlinearity_s},
                                {"nonlinearity_ratio", global.nonlinearity_s / reference_nonlinearity_s},
                                {"reference_s", reference_s}, {"ratio", global.seconds / reference_s}};
      out["ablations"] = ab;
    }
  }
  out["stages"] = stages;
  out["total_time_s"] = seconds_since(t_total);
  out["peak_rss_mb"] = ssmkit::cli::peak_rss_mb();
  out["memory_estimate"] = estimate;
  out["memory_estimate_mb"] = estimate_mb;
  out["ssm_peak_rss_mb"] = ssm_peak_mb;
  out["memory_estimate_ratio"] = estimate_mb / ssm_peak_mb;
  out["blas"] = blas_info().name;
  return out;
}

// ---------------------------------------------------------------------------------------------
// The suite, in the parent process.

struct BenchArguments {
  bool quick = false;
  bool list = false;
  std::string out = "ssmkit-bench";
  std::string cases;
  int threads = 0;
  double memory_budget_mb = 0;
  std::string run_case;   // internal: one case in this process
  std::string case_out;
  bool plots = true;
};

/// Every anchor of data/anchors/*.json, by its key (each file's "cases"), with its file's name.
json load_anchors() {
  json all = json::object();
  const fs::path folder = fs::path(SSMKIT_SOURCE_DIR) / "data" / "anchors";
  std::error_code ec;
  for (const auto& entry : fs::directory_iterator(folder, ec)) {
    if (entry.path().extension() != ".json") continue;
    std::ifstream in(entry.path());
    const json doc = json::parse(in);
    const json cases = doc.value("cases", json::object());
    for (const auto& [key, value] : cases.items()) {
      all[key] = value;
      all[key]["file"] = "data/anchors/" + entry.path().filename().string();
    }
  }
  return all;
}

/// The case's ratios to its anchor: SSM seconds per order and in all over the anchor's (over
/// the orders both have), peak RSS over the anchor's memory when it has one.
json anchor_ratios(const json& result, const std::string& key, const json& a) {
  json ratios = json::object();
  double total = 0, anchor_total = 0;
  for (const json& o : result["stages"]["ssm_per_order"]) {
    const std::string k = std::to_string(o["order"].get<int>());
    if (!a["seconds_per_order"].contains(k)) continue;
    ratios[k] = o["seconds"].get<double>() / a["seconds_per_order"][k].get<double>();
    total += o["seconds"].get<double>();
    anchor_total += a["seconds_per_order"][k].get<double>();
  }
  json out = {{"name", key}, {"tool", a["tool"]}, {"file", a["file"]}, {"source", a["source"]}, {"hardware", a["hardware"]},
              {"model", a["model"]}, {"time_ratio_per_order", ratios}, {"seconds", total}, {"anchor_seconds", anchor_total},
              {"time_ratio", total / anchor_total}};
  if (a.contains("dof")) out["anchor_dof"] = a["dof"];
  out["same_model"] = a.value("same_model", false);  // the same element, mesh, material and boundary (the anchor's "about")
  if (a.contains("memory_mb")) out["memory_ratio"] = result["peak_rss_mb"].get<double>() / a["memory_mb"].get<double>();
  if (a.contains("memory_note")) out["memory_note"] = a["memory_note"];  // e.g. the anchor's memory is an estimate, not a peak
  // The anchor's forced response as it timed it: its SSM and the forced response on it (orders
  // up to the case's), against this case's SSM and reduced-dynamics stages.
  if (a.contains("frc_seconds") && result["stages"].contains("reduced_dynamics_s")) {
    const double seconds = result["stages"]["ssm_s"].get<double>() + result["stages"]["reduced_dynamics_s"].get<double>();
    out["frc_seconds"] = seconds;
    out["anchor_frc_seconds"] = a["frc_seconds"];
    out["frc_time_ratio"] = seconds / a["frc_seconds"].get<double>();
  }
  return out;
}

/// Per series (model, SSM dimension, order) of two or more sizes: the least-squares slopes of
/// log SSM time and log peak RSS against log DOF (the plots' fitted exponents).
json fitted_exponents(const json& cases) {
  std::map<std::string, std::vector<const json*>> series;
  for (const json& c : cases)
    if (c.contains("ssm_time_s") && !c.contains("control"))  // a control case's peak is its full-model run
      series[fmt::format("{}, {}-D O({})", c["model"].get<std::string>(), c["ssm_dim"].get<int>(), c["order"].get<int>())].push_back(&c);
  json fits = json::array();
  for (const auto& [name, items] : series) {
    const auto slope = [&](const char* key) {
      double mx = 0, my = 0;
      for (const json* c : items) {
        mx += std::log((*c)["dof"].get<double>());
        my += std::log((*c)[key].get<double>());
      }
      mx /= static_cast<double>(items.size());
      my /= static_cast<double>(items.size());
      double sxy = 0, sxx = 0;
      for (const json* c : items) {
        const double dx = std::log((*c)["dof"].get<double>()) - mx;
        sxy += dx * (std::log((*c)[key].get<double>()) - my);
        sxx += dx * dx;
      }
      return sxy / sxx;
    };
    std::vector<long> dofs;
    for (const json* c : items) dofs.push_back((*c)["dof"].get<long>());
    std::sort(dofs.begin(), dofs.end());
    if (dofs.front() == dofs.back()) continue;  // one size: no slope
    fits.push_back({{"series", name}, {"dof", dofs}, {"time_exponent", slope("ssm_time_s")}, {"memory_exponent", slope("peak_rss_mb")}});
  }
  return fits;
}

std::string markdown(const json& cases, const std::string& machine) {
  std::ostringstream md;
  md << "Machine: " << machine << "\n\n";
  md << "| case | DOF | SSM dim | order | SSM time (s) | total (s) | peak RSS (MB) | factorisations | solves | limit ratio | invariance residual |\n";
  md << "|---|---|---|---|---|---|---|---|---|---|---|\n";
  for (const json& c : cases) {
    if (c.contains("skipped") || c.contains("failed")) {
      md << "| " << c["name"].get<std::string>() << " | " << (c.contains("skipped") ? "skipped: " + c["skipped"].get<std::string>() : "failed: " + c["failed"].get<std::string>()) << " |||||||||\n";
      continue;
    }
    if (c.contains("control")) continue;  // their own table below
    md << fmt::format("| {} | {} | {} | {} | {:.2f} | {:.2f} | {:.0f} | {} | {} | {:.2f} | {:.1e} |\n", c["name"].get<std::string>(),
                      c["dof"].get<long>(), c["ssm_dim"].get<int>(), c["order"].get<int>(), c["ssm_time_s"].get<double>(),
                      c["total_time_s"].get<double>(), c["peak_rss_mb"].get<double>(), c["factorizations"].get<long>(),
                      c["solves"].get<long>(), c["limit_ratio"].get<double>(), c["invariance_residual"].get<double>());
  }
  bool header = false;
  for (const json& c : cases) {
    if (!c.contains("control")) continue;
    if (!header) {
      md << "\n| control case | DOF | SSM (s) | O(eps) part (s) | fits (s) | full-model checks (s, work of both) | RMSE, SSM design | RMSE, linear design "
            "| total (s) | peak RSS (MB) |\n|---|---|---|---|---|---|---|---|---|---|\n";
      header = true;
    }
    const json& k = c["control"];
    const auto rmse = [&](const char* rom) {
      return k[rom]["rmse_rel"].is_number() ? fmt::format("{:.3g} %", 100 * k[rom]["rmse_rel"].get<double>())
                                            : k[rom]["status"].get<std::string>();
    };
    md << fmt::format("| {} | {} | {:.2f} | {:.2f} | {:.3f} | {:.1f} | {} | {} | {:.1f} | {:.0f} |\n", c["name"].get<std::string>(),
                      c["dof"].get<long>(), c["ssm_time_s"].get<double>(), c["stages"]["eps_part_s"].get<double>(),
                      k["fit_s"].get<double>(), k["full_model_check_s"].get<double>(), rmse("ssm"), rmse("linear"),
                      c["total_time_s"].get<double>(), c["peak_rss_mb"].get<double>());
  }
  header = false;
  for (const json& c : cases) {
    if (!c.contains("anchor")) continue;
    const json& a = c["anchor"];
    if (!header) {
      md << "\n| case | anchor | its hardware | its DOF | SSM s (orders compared) | anchor s | time ratio | "
            "SSM + forced response: time ratio | memory ratio |\n";
      md << "|---|---|---|---|---|---|---|---|---|\n";
      header = true;
    }
    md << fmt::format("| {} | {} | {} | {} | {:.2f} | {:.2f} | {:.3g} | {} | {} |\n", c["name"].get<std::string>(), a["tool"].get<std::string>(),
                      a["hardware"].get<std::string>(), a.contains("anchor_dof") ? std::to_string(a["anchor_dof"].get<long>()) : "-",
                      a["seconds"].get<double>(), a["anchor_seconds"].get<double>(), a["time_ratio"].get<double>(),
                      a.contains("frc_time_ratio")
                          ? fmt::format("{:.3g} ({:.1f} s / {:.0f} s)", a["frc_time_ratio"].get<double>(), a["frc_seconds"].get<double>(),
                                        a["anchor_frc_seconds"].get<double>())
                          : "-",
                      a.contains("memory_ratio") ? fmt::format("{:.2g}{}", a["memory_ratio"].get<double>(), a.contains("memory_note") ? " (" + a["memory_note"].get<std::string>() + ")" : "") : "-");
  }
  header = false;
  for (const json& c : cases) {
    if (!c.contains("ablations")) continue;
    const json& ab = c["ablations"];
    if (!header) {
      md << "\n| case | (a) no reuse: SSM time ratio | (b) 2N x 2N: factorisation ratio | (c) global tensors: nonlinearity / SSM ratio | "
            "(d) column solves: SSM time ratio |\n|---|---|---|---|---|\n";
      header = true;
    }
    const auto ratio = [&](const char* key, const char* field) {
      return ab.contains(key) && ab[key].contains(field) ? fmt::format("{:.2f}", ab[key][field].get<double>()) : std::string("-");
    };
    md << fmt::format("| {} | {} | {} | {} | {} |\n", c["name"].get<std::string>(), ratio("a_no_reuse", "ratio"),
                      ratio("b_first_order_2n", "factor_ratio"),
                      ab.contains("c_global_tensors") ? ratio("c_global_tensors", "nonlinearity_ratio") + " / " + ratio("c_global_tensors", "ratio")
                                                      : std::string("-"),
                      ratio("d_column_solves", "ratio"));
  }
  const json fits = fitted_exponents(cases);
  if (!fits.empty()) {
    md << "\n| series | DOF | SSM time ~ DOF^p | peak RSS ~ DOF^q |\n|---|---|---|---|\n";
    for (const json& f : fits) {
      std::string dofs;
      for (const json& n : f["dof"]) dofs += (dofs.empty() ? "" : ", ") + std::to_string(n.get<long>());
      md << fmt::format("| {} | {} | {:.2f} | {:.2f} |\n", f["series"].get<std::string>(), dofs, f["time_exponent"].get<double>(),
                        f["memory_exponent"].get<double>());
    }
  }
  return md.str();
}

std::string csv(const json& cases) {
  std::ostringstream s;
  s << "name,model,dof,nnz,ssm_dim,order,ssm_time_s,total_time_s,peak_rss_mb,memory_estimate_mb,factorizations,solves,limit_ratio,"
       "invariance_residual,anchor_time_ratio\n";
  for (const json& c : cases) {
    if (c.contains("skipped") || c.contains("failed") || c.contains("control")) continue;  // control: results.json, the job's sweep.csv
    s << fmt::format("{},{},{},{},{},{},{:.17g},{:.17g},{:.17g},{:.17g},{},{},{:.17g},{:.17g},{}\n", c["name"].get<std::string>(),
                     c["model"].get<std::string>(), c["dof"].get<long>(), c["nnz"].get<long>(), c["ssm_dim"].get<int>(),
                     c["order"].get<int>(), c["ssm_time_s"].get<double>(), c["total_time_s"].get<double>(),
                     c["peak_rss_mb"].get<double>(), c["memory_estimate_mb"].get<double>(), c["factorizations"].get<long>(),
                     c["solves"].get<long>(), c["limit_ratio"].get<double>(), c["invariance_residual"].get<double>(),
                     c.contains("anchor") ? fmt::format("{:.17g}", c["anchor"]["time_ratio"].get<double>()) : "");
  }
  return s.str();
}

/// Runs one case in a child process; the case's JSON, or {"failed": why}.
json spawn_case(const BenchCase& c, const BenchArguments& args, const fs::path& case_file) {
  std::vector<std::string> argv_s = {"ssmkit", "bench", "--run-case", c.name, "--case-out", case_file.string(),
                                     "--threads", std::to_string(args.threads), "--memory-budget-mb",
                                     fmt::format("{:.17g}", args.memory_budget_mb)};
  std::error_code ec;
  fs::remove(case_file, ec);  // a result left by an earlier suite must not stand in for this one
  std::vector<char*> argv;
  for (auto& a : argv_s) argv.push_back(a.data());
  argv.push_back(nullptr);
  pid_t pid = 0;
  // This executable's own inode (still there if the file was rebuilt or removed since it started).
  const std::string self = "/proc/self/exe";
  if (posix_spawn(&pid, self.c_str(), nullptr, nullptr, argv.data(), environ) != 0)
    return {{"name", c.name}, {"failed", "could not start the case process"}};
  int status = 0;
  while (waitpid(pid, &status, 0) < 0) {
    if (errno != EINTR) return {{"name", c.name}, {"failed", "lost the case process"}};
    if (ssmkit::cli::interrupt_signal() != 0) kill(pid, SIGTERM);
  }
  if (WIFSIGNALED(status)) {
    // SIGKILL is what the kernel's out-of-memory killer sends; any other signal is the case's own fault.
    const int sig = WTERMSIG(status);
    return {{"name", c.name},
            {"failed", fmt::format("killed by signal {} ({}{})", sig, strsignal(sig), sig == SIGKILL ? ": out of memory?" : "")}};
  }
  if (WEXITSTATUS(status) != 0) return {{"name", c.name}, {"failed", fmt::format("exit status {} (its error is above)", WEXITSTATUS(status))}};
  std::ifstream in(case_file);
  if (!in) return {{"name", c.name}, {"failed", "the case wrote no result"}};
  return json::parse(in);
}

void run_bench(const BenchArguments& args) {
  using namespace ssmkit;
  if (!args.run_case.empty()) {  // the child: one case, its JSON to --case-out
    require(!args.case_out.empty(), "ssmkit bench --run-case", args.run_case, "--case-out FILE as well");
    const double budget = args.memory_budget_mb > 0 ? args.memory_budget_mb : std::numeric_limits<double>::infinity();
    const BenchCase& c = find_case(args.run_case);
    const json result = c.control ? run_control_case(c, args.threads, args.case_out) : run_case(c, args.threads, budget, args.case_out);
    cli::write_file_atomically(args.case_out, result.dump(2) + "\n");
    return;
  }
  std::vector<const BenchCase*> selected;
  if (!args.cases.empty()) {
    std::stringstream in(args.cases);
    for (std::string name; std::getline(in, name, ',');) selected.push_back(&find_case(name));
  } else {
    for (const BenchCase& c : suite())
      if (!args.quick || c.quick) selected.push_back(&c);
  }
  if (args.list) {
    for (const BenchCase* c : selected)
      std::cout << fmt::format("{:18} {:5} ~{:>7.0f} DOF  {}-D SSM to O({}){}{}{}{}\n", c->name, c->model, estimated_dof(*c),
                               2 * c->modes.size(), c->order, c->quick ? "  [quick]" : "", c->ablations ? "  [ablations]" : "",
                               c->anchor.empty() ? "" : "  [anchor " + c->anchor + "]",
                               c->control ? "  [control: fits and full-model checks]" : "");
    return;
  }
  require(args.threads >= 0 && args.threads <= 256, "ssmkit bench --threads", args.threads, "0 (the machine's threads) .. 256");
  require(args.memory_budget_mb >= 0 && std::isfinite(args.memory_budget_mb), "ssmkit bench --memory-budget-mb", args.memory_budget_mb,
          "a positive number of MB (0 or none: 80 % of the available memory)");
  const double budget = args.memory_budget_mb > 0 ? args.memory_budget_mb : 0.8 * available_mb();
  require(std::isfinite(budget) && budget > 0, "ssmkit bench: the available memory", available_mb(), "readable from /proc/meminfo");
  const fs::path out(args.out);
  cli::check_output_folder(out);
  fs::create_directories(out / "cases");
  cli::OutputRecord record(out);

  const json anchors = load_anchors();
  const std::string machine =
      fmt::format("{} hardware threads, {:.0f} GB available, {}{}", std::thread::hardware_concurrency(), available_mb() / 1024,
                  blas_info().name, cli::address_sanitized ? ", built with AddressSanitizer" : "");
  if (cli::address_sanitized)
    std::cerr << "ssmkit bench: this ssmkit is built with AddressSanitizer: its peak RSS includes the sanitizer's shadow memory "
                 "and quarantine, and its times the sanitizer's checks (neither is ssmkit's own)\n";
  json cases = json::array();
  const auto t0 = Clock::now();
  const auto write_all = [&] {
    json doc = {{"machine", machine}, {"address_sanitizer", cli::address_sanitized}, {"quick", args.quick}, {"cases", cases},
                {"fitted_exponents", fitted_exponents(cases)},
                {"wall_time_s", seconds_since(t0)}};
    record.write("results.json", doc.dump(2) + "\n");
    record.write("results.csv", csv(cases));
    record.write("results.md", markdown(cases, machine));
  };
  std::size_t index = 0;
  for (const BenchCase* c : selected) {
    ++index;
    std::cerr << fmt::format("ssmkit bench: [{}/{}] {}: ~{:.0f} DOF, {}-D SSM to O({}) ...\n", index, selected.size(), c->name,
                             estimated_dof(*c), 2 * c->modes.size(), c->order);
    BenchArguments child = args;
    child.memory_budget_mb = budget;
    json result = spawn_case(*c, child, out / "cases" / (c->name + ".json"));
    if (ssmkit::cli::interrupt_signal() != 0) {  // keep this case's result if it finished, then stop
      if (result.contains("failed")) result["failed"] = "interrupted (" + result["failed"].get<std::string>() + ")";
      cases.push_back(result);
      write_all();
      record.checkpoint("the case after " + c->name);
    }
    if (result.contains("failed")) {
      std::cerr << fmt::format("ssmkit bench: {}: failed: {}\n", c->name, result["failed"].get<std::string>());
    } else if (result.contains("skipped")) {
      std::cerr << fmt::format("ssmkit bench: {}: skipped before its SSM: {}\n", c->name, result["skipped"].get<std::string>());
    } else if (result.contains("control")) {
      const json& k = result["control"];
      const auto rmse = [&](const char* rom) {
        return k[rom]["rmse_rel"].is_number() ? fmt::format("{:.3g} %", 100 * k[rom]["rmse_rel"].get<double>())
                                              : k[rom]["status"].get<std::string>();
      };
      std::cerr << fmt::format("ssmkit bench: {}: {} DOF, SSM {:.2f} s, O(eps) part {:.2f} s, fits {:.3f} s, full-model checks {:.1f} s; "
                               "full-model RMSE at 6 mm: SSM design {}, linear design {}; total {:.1f} s, {:.0f} MB peak\n",
                               c->name, result["dof"].get<long>(), result["ssm_time_s"].get<double>(),
                               result["stages"]["eps_part_s"].get<double>(), k["fit_s"].get<double>(),
                               k["full_model_check_s"].get<double>(), rmse("ssm"), rmse("linear"), result["total_time_s"].get<double>(),
                               result["peak_rss_mb"].get<double>());
    } else {
      if (!c->anchor.empty() && anchors.contains(c->anchor)) {
        const json& a = anchors[c->anchor];
        result["anchor"] = anchor_ratios(result, c->anchor, a);
        const json& r = result["anchor"];
        std::cerr << fmt::format("ssmkit bench: {}: {:.3g}x the SSM time of {} on {} ({}, {}){}{}\n", c->name, r["time_ratio"].get<double>(),
                                 a["tool"].get<std::string>(), a["hardware"].get<std::string>(), a["model"].get<std::string>(),
                                 r["file"].get<std::string>(),
                                 r.contains("frc_time_ratio") ? fmt::format(", {:.3g}x its forced-response time", r["frc_time_ratio"].get<double>()) : "",
                                 r.contains("memory_ratio") ? fmt::format(", {:.2g}x its memory{}", r["memory_ratio"].get<double>(),
                                                                          a.contains("memory_note") ? " (" + a["memory_note"].get<std::string>() + ")" : "")
                                                            : "");
      }
      std::cerr << fmt::format("ssmkit bench: {}: {} DOF, SSM {:.2f} s, total {:.2f} s, {:.0f} MB peak (estimated {:.0f} MB before "
                               "the SSM), {} factorisations, limit ratio {:.2f}, invariance residual {:.1e}\n",
                               c->name, result["dof"].get<long>(), result["ssm_time_s"].get<double>(), result["total_time_s"].get<double>(),
                               result["peak_rss_mb"].get<double>(), result["memory_estimate_mb"].get<double>(),
                               result["factorizations"].get<long>(), result["limit_ratio"].get<double>(),
                               result["invariance_residual"].get<double>());
    }
    cases.push_back(result);
    write_all();
  }
  if (args.plots && cli::pendulum::run_plot_script({out.string()}, std::cerr, "plot_bench.py")) {
    record.add("time_vs_dof.png");
    record.add("memory_vs_dof.png");
  }
  std::cout << markdown(cases, machine);
  std::cerr << fmt::format("ssmkit bench: {} cases in {:.1f} s; results in {}\n", cases.size(), seconds_since(t0), out.string());
}

void setup_bench(CLI::App& app) {
  auto args = std::make_shared<BenchArguments>();
  auto* cmd = app.add_subcommand("bench", "the reduction benchmark: beams and plates of 10^3-10^5 DOF, 2-D and 4-D SSMs, "
                                          "limit lines, ablations, anchors (results.json, CSV, markdown, plots)");
  cmd->add_flag("--quick", args->quick, "the quick subset (a few minutes)");
  cmd->add_flag("--list", args->list, "list the selected cases and stop");
  cmd->add_option("--out", args->out, "output folder")->capture_default_str();
  cmd->add_option("--cases", args->cases, "comma-separated case names (default: the whole suite, or --quick)");
  cmd->add_option("--threads", args->threads, "threads per case (0: the machine's)")->capture_default_str();
  cmd->add_option("--memory-budget-mb", args->memory_budget_mb, "skip a case whose memory, estimated before its SSM starts, is above it (default: 80 % of available memory)");
  cmd->add_flag("!--no-plots", args->plots, "no PNG plots");
  cmd->add_option("--run-case", args->run_case, "(internal) run one case in this process")->group("");
  cmd->add_option("--case-out", args->case_out, "(internal) where --run-case writes its JSON")->group("");
  cmd->callback([args] { run_bench(*args); });
}

const bool registered = ssmkit::cli::register_command(
    {"bench", "the reduction benchmark suite over mesh sizes, SSM dimensions and orders", &setup_bench});

}  // namespace
