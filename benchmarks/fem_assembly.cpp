// Assembly and nonlinear-force benchmark of the finite-element models at ~10^5 DOF (JSON on stdout).
//   build/benchmarks/bench_fem_assembly [--beam-elements 35000] [--plate-cells 130] [--repeat 20]
// For each model: assembly time (M, K, von Kármán force), mechanism check (sparse LDL^T of K),
// peak RSS after it, one f(x) and one K_t(x) evaluation (median of --repeat), memory of the
// force representation per DOF.
#include <ssmkit/core/process_usage.hpp>
#include <ssmkit/core/timing.hpp>
#include <ssmkit/fem/model.hpp>

#include <nlohmann/json.hpp>

#include <sys/resource.h>

#include <algorithm>
#include <cstring>
#include <iostream>
#include <random>
#include <string>

namespace {

using ssmkit::Clock;
using ssmkit::seconds_since;

using ssmkit::peak_rss_mb;

template <class F>
double median_seconds(int repeat, F&& f) {
  std::vector<double> t;
  for (int i = 0; i < repeat; ++i) {
    const auto start = Clock::now();
    f();
    t.push_back(seconds_since(start));
  }
  std::sort(t.begin(), t.end());
  return t[t.size() / 2];
}

nlohmann::json measure(const std::string& name, const ssmkit::fem::ModelConfig& config, int repeat) {
  ssmkit::fem::BuildOptions no_check;
  no_check.check_positive_definite = false;
  const ssmkit::fem::FemModel model = ssmkit::fem::build_model(config, no_check);
  const double rss_after_assembly = peak_rss_mb();
  const auto check_start = Clock::now();
  ssmkit::fem::require_positive_definite_stiffness(model.system.K);
  const double check_seconds = seconds_since(check_start);
  const Eigen::Index n = model.system.dof();
  std::mt19937 rng(1);
  std::uniform_real_distribution<double> unit(-1e-3, 1e-3);
  Eigen::VectorXd x(n), f(n);
  for (auto& v : x) v = unit(rng);
  const double f_seconds = median_seconds(repeat, [&] { model.force->evaluate(x, f); });
  const double kt_seconds = median_seconds(std::max(1, repeat / 4), [&] { volatile auto nnz = model.force->tangent(x).nonZeros(); (void)nnz; });
  return {{"model", name},
          {"dof", n},
          {"elements", model.mesh.element_count()},
          {"nnz_K", model.system.K.nonZeros()},
          {"assembly_time_s", model.assembly_seconds},
          {"peak_rss_mb_after_assembly", rss_after_assembly},
          {"mechanism_check_time_s", check_seconds},
          {"peak_rss_mb", peak_rss_mb()},
          {"force_evaluation_time_s", f_seconds},
          {"tangent_time_s", kt_seconds},
          {"force_bytes_per_dof", static_cast<double>(model.force->memory_bytes()) / n},
          {"integration_points", model.force->point_count()}};
}

}  // namespace

int main(int argc, char** argv) {
  int beam_elements = 35000, plate_cells = 130, repeat = 20;
  for (int i = 1; i + 1 < argc; i += 2) {
    if (!std::strcmp(argv[i], "--beam-elements")) beam_elements = std::stoi(argv[i + 1]);
    else if (!std::strcmp(argv[i], "--plate-cells")) plate_cells = std::stoi(argv[i + 1]);
    else if (!std::strcmp(argv[i], "--repeat")) repeat = std::stoi(argv[i + 1]);
    else { std::cerr << "unknown option " << argv[i] << '\n'; return 2; }
  }
  nlohmann::json out = nlohmann::json::array();
  const std::string configs = std::string(SSMKIT_SOURCE_DIR) + "/data/configs";
  if (beam_elements > 0)
    out.push_back(measure("ssmtool-vonkarman-beam", ssmkit::fem::load_model_config(configs + "/ssmtool-vonkarman-beam.yaml",
                                                                                    {"mesh.elements=" + std::to_string(beam_elements)}), repeat));
  if (plate_cells > 0)
    out.push_back(measure("ssmtool-vonkarman-plate",
                          ssmkit::fem::load_model_config(configs + "/ssmtool-vonkarman-plate.yaml",
                                                         {"mesh.nx=" + std::to_string(plate_cells), "mesh.ny=" + std::to_string(plate_cells)}),
                          repeat));
  std::cout << out.dump(2) << std::endl;
}
