// Large-scale SSM benchmark (the 10^4-10^6 DOF figures of docs/BENCHMARKS.md; JSON on stdout,
// progress on stderr):
//   build/benchmarks/bench_ssm_large --case plate4d   # 4-D SSM (first two pairs) to O(5), plate >= 60,000 DOF
//   build/benchmarks/bench_ssm_large --case plate2d   # 2-D SSM to O(7), plate ~10^5 DOF
//   build/benchmarks/bench_ssm_large --case beam2d    # 2-D SSM to O(7), beam ~10^5 DOF
//   build/benchmarks/bench_ssm_large --case mems3d    # 2-D SSM to O(5), tet10 nanostring meshed by Gmsh, ~10^6 DOF
// Options: --cells N (plate cells per side; default 100 for plate4d, 130 for plate2d; mems3d: cells along
//          the string, default 4800: 1,007,895 DOF, data/configs/mems-string-tet10.yaml),
//          --elements N (beam, default 35000), --order K, --modes a,b (1-based master modes),
//          --threads T (shifts factorised concurrently; 0, the default: the machine's threads).
//          --control K (also the O(eps) part of a 9-coefficient tip feedback law to Taylor order K),
//          --dashpot c (N s/m from the first output's DOF to ground: non-proportional damping, the
//          quadratic-pencil spectrum and the assembled K, C), --quadratic 1 (the quadratic-pencil
//          spectrum even for Rayleigh damping, to compare it with the proportional path).
//          --backend auto|umfpack|mumps (ShiftedSolverOptions.backend of the SSM's shifted solves),
//          --min-rcond r (ShiftedSolverOptions.min_rcond of the SSM's shifts and the eigen solver's; default 1e-14).
// On P ranks: mpirun -np P --oversubscribe --bind-to none build/benchmarks/bench_ssm_large
// --backend mumps ... (rank 0 runs the benchmark, ranks 1..P-1 serve MUMPS: mpi_ranks.hpp); the
// JSON then has every rank's resident peak (peak_rss_mb_per_rank, rank 0 first) and their sum.
// The 10^6-DOF case (MUMPS over MPI ranks): --case plate2d --cells 410 --order 5 --backend mumps, 1,008,606 DOF.
// Per order: seconds, factorisations, solves, the shares of factorisation / solves /
// nonlinearity, and the ratio of the order's time to its physical limit (the factorisations and
// solves it cannot avoid). Also: spectrum time, assembly time, peak RSS, and the invariance
// residual of the highest order at a small amplitude on the full model.
#include <ssmkit/core/allocator.hpp>
#include <ssmkit/core/blas.hpp>
#include <ssmkit/core/mpi_ranks.hpp>
#include <ssmkit/core/timing.hpp>
#include <ssmkit/fem/model.hpp>
#include <ssmkit/ssm/mechanical_control.hpp>
#include <ssmkit/ssm/mechanical_spectrum.hpp>
#include <ssmkit/ssm/mechanical_ssm.hpp>

#include <nlohmann/json.hpp>

#include <sys/resource.h>

#include <cstring>
#include <iostream>
#include <numeric>
#include <sstream>
#include <string>

#include "bench_support.hpp"

namespace {
using ssmkit::Clock;
using ssmkit::bench::peak_rss_mb;
using ssmkit::seconds_since;
}  // namespace

int main(int argc, char** argv) {
  ssmkit::tune_allocator();  // as the ssmkit tool does (core/allocator.hpp)
  using namespace ssmkit;
  try {
    if (const auto status = serve_worker_ranks()) return *status;  // ranks 1..P-1: served MUMPS, done
  } catch (const std::exception& e) {
    std::cerr << "bench_ssm_large: " << e.what() << '\n';
    return 1;
  }
  FactorizationBackend backend = FactorizationBackend::automatic;
  double min_rcond = ShiftedSolverOptions{}.min_rcond;
  std::string which = "plate4d";
  int cells = 0, elements = 35000, order = 0, threads = 0;
  double dashpot = 0;
  bool quadratic = false;
  int control_order = -1;  // --control K: the eps-part of a tip feedback law to Taylor order K (-1: none)
  std::vector<int> modes;
  for (int i = 1; i + 1 < argc; i += 2) {
    const std::string key = argv[i];
    if (key == "--case") which = argv[i + 1];
    else if (key == "--cells") cells = std::stoi(argv[i + 1]);
    else if (key == "--elements") elements = std::stoi(argv[i + 1]);
    else if (key == "--order") order = std::stoi(argv[i + 1]);
    else if (key == "--threads") threads = std::stoi(argv[i + 1]);
    else if (key == "--dashpot") dashpot = std::stod(argv[i + 1]);
    else if (key == "--quadratic") quadratic = std::stoi(argv[i + 1]) != 0;
    else if (key == "--control") control_order = std::stoi(argv[i + 1]);
    else if (key == "--min-rcond") min_rcond = std::stod(argv[i + 1]);
    else if (key == "--backend") {
      const std::string b = argv[i + 1];
      if (b == "mumps") backend = FactorizationBackend::mumps;
      else if (b == "umfpack") backend = FactorizationBackend::umfpack;
      else if (b == "auto") backend = FactorizationBackend::automatic;
      else {
        std::cerr << "--backend " << b << ": expected auto, umfpack or mumps\n";
        return 2;
      }
    }
    else if (key == "--modes") {
      std::stringstream in(argv[i + 1]);
      for (std::string m; std::getline(in, m, ',');) modes.push_back(std::stoi(m) - 1);
    } else {
      std::cerr << "unknown option " << key << '\n';
      return 2;
    }
  }
  if (which != "plate4d" && which != "plate2d" && which != "beam2d" && which != "mems3d") {
    std::cerr << "--case " << which << ": expected plate4d, plate2d, beam2d or mems3d\n";
    return 2;
  }
  const bool mems = which == "mems3d";
  const bool plate = which == "plate4d" || which == "plate2d";
  if (cells == 0) cells = which == "plate4d" ? 100 : mems ? 4800 : 130;
  if (order == 0) order = which == "plate4d" || mems ? 5 : 7;
  if (modes.empty()) modes = which == "plate4d" ? std::vector<int>{0, 1} : std::vector<int>{0};
  const std::string config = std::string(SSMKIT_SOURCE_DIR) + "/data/configs/" +
                             (mems ? "mems-string-tet10.yaml" : plate ? "ssmtool-vonkarman-plate.yaml" : "ssmtool-vonkarman-beam.yaml");
  std::vector<std::string> overrides;
  if (mems) overrides = {"mesh.parameters={nx: " + std::to_string(cells) + "}"};
  else if (plate) overrides = {"mesh.nx=" + std::to_string(cells), "mesh.ny=" + std::to_string(cells)};
  else overrides = {"mesh.elements=" + std::to_string(elements)};
  try {
    const auto t0 = Clock::now();
    const fem::ModelConfig cfg = fem::load_model_config(config, overrides);
    fem::BuildOptions build;
    build.check_positive_definite = false;
    const fem::FemModel model = fem::build_model(cfg, build);
    MechanicalSystem system = model.system;
    if (dashpot > 0) {
      const Eigen::SparseMatrix<double, Eigen::RowMajor> H = system.outputs;
      const Eigen::Index dof = Eigen::SparseMatrix<double, Eigen::RowMajor>::InnerIterator(H, 0).col();
      Eigen::SparseMatrix<double> D(system.dof(), system.dof());
      D.insert(dof, dof) = dashpot;
      system.C = system.C + D;
    }
    const bool rayleigh = dashpot == 0;
    const double assembly = seconds_since(t0);
    std::cerr << "bench_ssm_large: " << which << ", " << system.dof() << " DOF, assembled in " << assembly << " s\n";
    ssm::MechanicalSpectrumOptions so;
    so.count = 10;
    if (rayleigh) so.rayleigh = ssm::RayleighDamping{cfg.damping.alpha, cfg.damping.beta};
    if (quadratic) so.damping = ssm::DampingModel::non_proportional;
    if (backend == FactorizationBackend::mumps) so.backend = backend;  // the eigen solver's operator too, as ssmkit ssm does
    so.min_rcond = min_rcond;                                           // and its rcond floor
    const auto t1 = Clock::now();
    ssm::MechanicalSpectrum spectrum = ssm::mechanical_spectrum(system, so, model.system.strain.B);
    double fastest = 0;
    for (int m : modes) fastest = std::max(fastest, spectrum.frequencies(m));
    if (spectrum.covered_frequency < 1.1 * order * fastest) {
      so.cover_frequency = 1.1 * order * fastest;
      spectrum = ssm::mechanical_spectrum(system, so, model.system.strain.B);
    }
    const double spectrum_s = seconds_since(t1);
    std::cerr << "bench_ssm_large: " << spectrum.mode_count() << " modes in " << spectrum_s << " s: " << spectrum.method << "\n";
    ssm::MechanicalSsmOptions mo;
    mo.order = order;
    mo.threads = threads;
    mo.solver.backend = backend;
    mo.solver.min_rcond = min_rcond;
    mo.progress = [](const std::string& line) { std::cerr << "bench_ssm_large: " << line << '\n'; };
    // The beam's shifted solves in strain form (K = B^T B; cond(K) ~ 1e18 at 35000 Hermite elements).
    // Not with a dashpot: C is not alpha M + beta K then.
    const bool strain_form = rayleigh && model.system.strain.B.rows() > 0;
    if (strain_form) mo.strain = {model.system.strain.B, cfg.damping.alpha, cfg.damping.beta};
    ssm::MechanicalSsmBuilder builder(system, spectrum, ssm::eigenvalues_of_modes(spectrum, modes), mo);
    const auto t2 = Clock::now();
    const ssm::MechanicalSsm ssm = builder.compute();
    const double ssm_s = seconds_since(t2);
    nlohmann::json per_order = nlohmann::json::array();
    for (const auto& st : ssm.statistics())
      per_order.push_back({{"order", st.order}, {"seconds", st.seconds}, {"coefficients", st.coefficients}, {"solved", st.solved},
                           {"shifts", st.shifts}, {"factorizations", st.factorizations}, {"solves", st.solves},
                           {"rhs_columns", st.rhs_columns}, {"factor_share", st.seconds > 0 ? st.factor_seconds / st.seconds : 0},
                           {"solve_share", st.seconds > 0 ? st.solve_seconds / st.seconds : 0},
                           {"nonlinearity_share", st.seconds > 0 ? st.nonlinearity_seconds / st.seconds : 0},
                           {"ratio_to_physical_limit", st.overhead_ratio()}, {"max_backward_error", st.max_backward_error},
                           {"memory_mb", st.memory_mb}, {"threads", st.threads}});
    // Invariance residual at a small amplitude (largest linear displacement 0.1 thickness).
    Eigen::VectorXcd p = Eigen::VectorXcd::Zero(ssm.dimension());
    const double rho = 0.1 * cfg.geometry.thickness / (2 * ssm.master_vectors().col(0).cwiseAbs().maxCoeff());
    p(0) = rho;
    p(ssm.conjugate_coordinate()[0]) = rho;
    const double residual = ssm.invariance_residual(builder, p);
    // The O(eps) part of a tip feedback law (tip force; y = tip displacement and velocity of the
    // first output's DOF; Taylor order 1 x harmonics {0, 1}: 9 coefficients) at Omega = omega_1.
    nlohmann::json control = nullptr;
    if (control_order >= 0) {
      const Eigen::SparseMatrix<double, Eigen::RowMajor> H = system.outputs;
      const int dof = static_cast<int>(Eigen::SparseMatrix<double, Eigen::RowMajor>::InnerIterator(H, 0).col());
      const int n = static_cast<int>(system.dof());
      ssm::TaylorFourierFamily family;
      family.outputs = 2;
      const auto law = ssm::PeriodicFeedbackLaw::taylor_fourier(std::abs(ssm.master_eigenvalues()(0).imag()), family);
      // The collocated ports without the observed output: the benchmark times the law's part only.
      ssm::MechanicalControlPorts ports = ssm::MechanicalControlPorts::collocated(n, dof);
      ports.Ox = Eigen::SparseMatrix<double>();
      ssm::ParametricPartOptions po;
      po.order = control_order;
      po.progress = mo.progress;
      const auto t3 = Clock::now();
      const ssm::MechanicalControlledModel rom = ssm::controlled_model(builder, ssm, law, ports, po);
      const double control_s = seconds_since(t3);
      const auto& cs = rom.statistics();
      control = {{"order", control_order},       {"parameters", rom.parameter_count()}, {"forcings", cs.responses},
                 {"shifts", cs.shifts},          {"factorizations", cs.factorizations}, {"solves", cs.solves},
                 {"rhs_columns", cs.rhs_columns}, {"seconds", control_s},              {"factor_work_s", cs.factor_seconds},
                 {"solve_work_s", cs.solve_seconds}, {"nonlinearity_s", cs.nonlinearity_seconds},
                 {"max_backward_error", cs.max_backward_error}};
    }
    std::vector<double> per_rank, cpu_per_rank;
    for (const RankUsage& u : usage_per_rank()) {
      per_rank.push_back(u.peak_rss_mb);
      cpu_per_rank.push_back(u.cpu_seconds);
    }
    nlohmann::json out = {{"case", which},
                          {"dof", system.dof()},
                          {"master_modes", modes},
                          {"order", order},
                          {"strain_form", strain_form},
                          {"dashpot", dashpot},
                          {"spectrum_proportional", spectrum.proportional},
                          {"spectrum_solves", spectrum.summary.solves},
                          {"spectrum_max_backward_error", spectrum.summary.max_backward_error},
                          {"spectrum_method", spectrum.method},
                          {"first_eigenvalue", {spectrum.eigenvalues(0).real(), spectrum.eigenvalues(0).imag()}},
                          {"assembly_s", assembly},
                          {"spectrum_s", spectrum_s},
                          {"modes_computed", spectrum.mode_count()},
                          {"ssm_s", ssm_s},
                          {"threads_requested", threads},
                          {"blas", blas_info().name},
                          {"factorizations", builder.solver_stats().factorizations},
                          {"factor_work_s", builder.solver_stats().factor_seconds},
                          {"total_s", seconds_since(t0)},
                          {"peak_rss_mb", peak_rss_mb()},
                          {"backend", to_string(backend)},
                          {"min_rcond", min_rcond},
                          {"smallest_rcond", builder.solver_stats().smallest_rcond},
                          {"largest_factor_mb", builder.solver_stats().largest_factor_mb},
                          {"ranks", factorization_ranks()},
                          {"peak_rss_mb_per_rank", per_rank},
                          {"peak_rss_mb_all_ranks", std::accumulate(per_rank.begin(), per_rank.end(), 0.0)},
                          {"cpu_s_per_rank", cpu_per_rank},
                          {"invariance_residual_at_0.1h", residual},
                          {"per_order", per_order},
                          {"control_part", control}};
    std::cout << out.dump(2) << '\n';
  } catch (const std::exception& e) {
    std::cerr << "bench_ssm_large: " << e.what() << '\n';
    return 1;
  }
  return 0;
}
