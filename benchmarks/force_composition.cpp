// Order-by-order composition of the von Kármán force with an SSM-like polynomial field at
// ~10^5 DOF (JSON on stdout): the generic composer (quadratic()/cubic() per unordered pair and
// triple, NonlinearForce::make_composer) vs the quadrature-point composer of VonKarmanForce.
//   build/benchmarks/bench_force_composition [--beam-elements 35000] [--plate-cells 100]
//       [--order-2d 7] [--order-4d 5] [--generic-max-order 99]
// For each model and a 2-D (orders 2..order-2d) and a 4-D (orders 2..order-4d) field with random
// complex coefficients, per order: CPU (and wall) seconds of compose() over the order's indices
// for both composers and their ratio, CPU seconds of the quadrature composer's add(), the largest relative
// difference of the two results, and the splitting counts; per composer the bytes kept per index.
// Orders above --generic-max-order skip the generic composer (it is the slow reference).
#include <ssmkit/core/splittings.hpp>
#include <ssmkit/core/process_usage.hpp>
#include <ssmkit/core/timing.hpp>
#include <ssmkit/fem/model.hpp>

#include <nlohmann/json.hpp>

#include <sys/resource.h>
#include <time.h>

#include <algorithm>
#include <complex>
#include <cstring>
#include <iostream>
#include <random>
#include <string>

namespace {

using ssmkit::Clock;
using ssmkit::seconds_since;

// The machine is shared: CPU seconds of this (single-threaded) process are the figure to
// compare; wall seconds are reported beside them.
const auto cpu_seconds = ssmkit::process_cpu_seconds;

struct Stopwatch {
  double wall = 0, cpu = 0;
  template <class F>
  void time(F&& f) {
    const auto start = Clock::now();
    const double cpu_start = cpu_seconds();
    f();
    cpu += cpu_seconds() - cpu_start;
    wall += seconds_since(start);
  }
};

using ssmkit::peak_rss_mb;

nlohmann::json compose_field(const ssmkit::fem::VonKarmanForce& force, int variables, int max_order, int generic_max_order) {
  const ssmkit::MultiIndexSet set(variables, max_order);
  const Eigen::Index n = force.dof();
  const auto generic = force.NonlinearForce::make_composer();
  const auto quadrature = force.make_composer();
  std::mt19937 rng(static_cast<unsigned>(variables));
  std::uniform_real_distribution<double> unit(-1, 1);
  Eigen::VectorXcd x(n), expected(n), got(n);
  ssmkit::Splittings s;
  nlohmann::json orders = nlohmann::json::array();
  Stopwatch generic_total, quadrature_total;
  for (int k = 1; k <= max_order; ++k) {
    const bool with_generic = k <= generic_max_order;
    Stopwatch generic_s, quadrature_s, add_s;
    double difference = 0;
    std::size_t pairs = 0, unordered_pairs = 0, triples = 0;
    for (const Eigen::Index m : set.of_order(k)) {
      if (k >= 2) {
        ssmkit::splittings(set, m, s);
        pairs += s.pairs.size();
        triples += s.triples.size();
        for (const auto& [a, b] : s.pairs) unordered_pairs += a <= b;
        if (with_generic) generic_s.time([&] { generic->compose(m, s.pairs, s.triples, expected); });
        quadrature_s.time([&] { quadrature->compose(m, s.pairs, {}, got); });
        if (with_generic) difference = std::max(difference, (got - expected).norm() / expected.norm());
      }
      for (auto& v : x) v = {unit(rng), unit(rng)};
      if (k < generic_max_order) generic->add(m, x);  // used by the generic composes of later orders
      add_s.time([&] { quadrature->add(m, x); });
    }
    if (k < 2) continue;
    generic_total.wall += generic_s.wall, generic_total.cpu += generic_s.cpu;
    quadrature_total.wall += quadrature_s.wall, quadrature_total.cpu += quadrature_s.cpu;
    nlohmann::json o = {{"order", k},
                        {"indices", set.of_order(k).size()},
                        {"ordered_pairs", pairs},
                        {"unordered_pairs", unordered_pairs},
                        {"ordered_triples", triples},
                        {"von_karman_compose_cpu_s", quadrature_s.cpu},
                        {"von_karman_compose_wall_s", quadrature_s.wall},
                        {"von_karman_add_cpu_s", add_s.cpu}};
    if (with_generic) {
      o["generic_compose_cpu_s"] = generic_s.cpu;
      o["generic_compose_wall_s"] = generic_s.wall;
      o["ratio_generic_over_von_karman_cpu"] = generic_s.cpu / quadrature_s.cpu;
      o["max_relative_difference"] = difference;
    }
    orders.push_back(o);
  }
  return {{"variables", variables},
          {"max_order", max_order},
          {"indices", set.size() - 1},
          {"orders", orders},
          {"generic_compose_total_cpu_s", generic_total.cpu},
          {"von_karman_compose_total_cpu_s", quadrature_total.cpu},
          {"generic_compose_total_wall_s", generic_total.wall},
          {"von_karman_compose_total_wall_s", quadrature_total.wall},
          {"generic_bytes_per_index", generic->bytes_per_index()},
          {"von_karman_bytes_per_index", quadrature->bytes_per_index()},
          {"von_karman_bytes", quadrature->bytes()},
          {"peak_rss_mb", peak_rss_mb()}};
}

nlohmann::json measure(const std::string& name, const ssmkit::fem::ModelConfig& config, int order_2d, int order_4d,
                       int generic_max_order) {
  ssmkit::fem::BuildOptions no_check;
  no_check.check_positive_definite = false;
  const ssmkit::fem::FemModel model = ssmkit::fem::build_model(config, no_check);
  const ssmkit::fem::VonKarmanForce& force = *model.force;
  nlohmann::json fields = nlohmann::json::array();
  if (order_2d >= 2) fields.push_back(compose_field(force, 2, order_2d, generic_max_order));
  if (order_4d >= 2) fields.push_back(compose_field(force, 4, order_4d, generic_max_order));
  return {{"model", name},
          {"dof", force.dof()},
          {"integration_points", force.point_count()},
          {"force_bytes", force.memory_bytes()},
          {"fields", fields}};
}

}  // namespace

int main(int argc, char** argv) {
  int beam_elements = 35000, plate_cells = 100, order_2d = 7, order_4d = 5, generic_max_order = 99;
  for (int i = 1; i + 1 < argc; i += 2) {
    if (!std::strcmp(argv[i], "--beam-elements")) beam_elements = std::stoi(argv[i + 1]);
    else if (!std::strcmp(argv[i], "--plate-cells")) plate_cells = std::stoi(argv[i + 1]);
    else if (!std::strcmp(argv[i], "--order-2d")) order_2d = std::stoi(argv[i + 1]);
    else if (!std::strcmp(argv[i], "--order-4d")) order_4d = std::stoi(argv[i + 1]);
    else if (!std::strcmp(argv[i], "--generic-max-order")) generic_max_order = std::stoi(argv[i + 1]);
    else { std::cerr << "unknown option " << argv[i] << '\n'; return 2; }
  }
  nlohmann::json out = nlohmann::json::array();
  const std::string configs = std::string(SSMKIT_SOURCE_DIR) + "/data/configs";
  if (beam_elements > 0)
    out.push_back(measure("ssmtool-vonkarman-beam",
                          ssmkit::fem::load_model_config(configs + "/ssmtool-vonkarman-beam.yaml",
                                                         {"mesh.elements=" + std::to_string(beam_elements)}),
                          order_2d, order_4d, generic_max_order));
  if (plate_cells > 0)
    out.push_back(measure("ssmtool-vonkarman-plate",
                          ssmkit::fem::load_model_config(configs + "/ssmtool-vonkarman-plate.yaml",
                                                         {"mesh.nx=" + std::to_string(plate_cells), "mesh.ny=" + std::to_string(plate_cells)}),
                          order_2d, order_4d, generic_max_order));
  std::cout << out.dump(2) << std::endl;
}
