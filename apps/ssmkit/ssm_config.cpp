#include "ssm_config.hpp"

#include "config_section.hpp"

#include <ssmkit/core/error.hpp>
#include <ssmkit/core/sparse_factorization.hpp>

#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cmath>
#include <set>

namespace ssmkit::cli {

int SsmJobConfig::max_order() const { return *std::max_element(orders.begin(), orders.end()); }

SsmJobConfig parse_ssm_config(const std::string& yaml_text, const std::string& source) {
  YAML::Node root;
  try {
    root = YAML::Load(yaml_text);
  } catch (const YAML::ParserException& e) {
    throw Error(source + ": line " + std::to_string(e.mark.line + 1), "(unparsable)", std::string("valid YAML: ") + e.msg);
  }
  SsmJobConfig c;
  c.source = source;
  const YAML::Node node = root.IsMap() ? root["ssm"] : YAML::Node();
  const Section s(node, "ssm", source,
                  {"master_modes", "master_frequency_range", "orders", "style", "output", "modes", "memory_budget_mb", "threads", "forcing",
                   "backbone", "validation"});
  c.master_frequency_range = s.get("master_frequency_range", c.master_frequency_range, "a list [low, high] of frequencies (rad/s)");
  c.master_modes = s.get("master_modes", c.master_modes, "a list of mode numbers, e.g. [1] or [1, 2]");
  if (!c.master_frequency_range.empty()) {
    s.require(c.master_frequency_range.size() == 2 && std::isfinite(c.master_frequency_range[0]) &&
                  std::isfinite(c.master_frequency_range[1]) && 0 <= c.master_frequency_range[0] &&
                  c.master_frequency_range[0] <= c.master_frequency_range[1],
              "master_frequency_range", "[low, high] with 0 <= low <= high (rad/s)");
    s.require(!s.has("master_modes"), "master_modes", "either master_modes or master_frequency_range, not both");
  }
  s.require(!c.master_modes.empty() && std::all_of(c.master_modes.begin(), c.master_modes.end(), [](int m) { return m >= 1; }),
            "master_modes", "mode numbers >= 1 (1 = the slowest)");
  c.orders = s.get("orders", c.orders, "a list of orders, e.g. [3, 5, 7]");
  s.require(!c.orders.empty() && std::all_of(c.orders.begin(), c.orders.end(), [](int k) { return k >= 1 && k <= 25; }), "orders",
            "orders in 1..25");
  std::sort(c.orders.begin(), c.orders.end());
  c.orders.erase(std::unique(c.orders.begin(), c.orders.end()), c.orders.end());
  c.style = s.get("style", c.style, "normal_form or graph");
  s.require(c.style == "normal_form" || c.style == "graph", "style", "normal_form or graph");
  c.output = s.get("output", c.output, "the name of an output of the model");
  c.modes = s.get("modes", c.modes, "a number of modes >= 1");
  s.require(c.modes >= 1, "modes", "a number of modes >= 1");
  c.memory_budget_mb = s.get("memory_budget_mb", c.memory_budget_mb, "a positive number of MB");
  s.require(std::isfinite(c.memory_budget_mb) && c.memory_budget_mb > 0, "memory_budget_mb", "a positive number of MB");
  c.threads = s.get("threads", c.threads, "0 (the machine's threads) or a number of threads");
  s.require(c.threads >= 0 && c.threads <= 256, "threads", "0 (the machine's threads) .. 256");

  const Section solver(root.IsMap() ? root["solver"] : YAML::Node(), "solver", source, {"backend"});
  c.solver_backend = solver.get("backend", c.solver_backend, "auto, cholmod, umfpack or mumps");
  solver.require(c.solver_backend == "auto" || c.solver_backend == "cholmod" || c.solver_backend == "umfpack" ||
                     c.solver_backend == "mumps",
                 "backend", "auto, cholmod, umfpack or mumps");
  solver.require(c.solver_backend != "mumps" || mumps_available(), "backend",
                 "a backend of this build: ssmkit was configured without MUMPS (SSMKIT_WITH_MUMPS=OFF)");

  if (s.has("forcing")) {
    const Section f(s["forcing"], "ssm.forcing", source, {"load", "eps", "harmonic", "omega_range", "points"});
    c.forcing.enabled = true;
    c.forcing.load = f.get("load", c.forcing.load, "the name of an actuator of the model");
    c.forcing.eps = f.get("eps", c.forcing.eps, "a finite number");
    f.require(std::isfinite(c.forcing.eps) && c.forcing.eps > 0, "eps", "a positive amplitude factor");
    c.forcing.harmonic = f.get("harmonic", c.forcing.harmonic, "an integer >= 1");
    f.require(c.forcing.harmonic >= 1, "harmonic", "an integer >= 1");
    const auto range = f.get("omega_range", std::vector<double>{c.forcing.omega_low, c.forcing.omega_high},
                             "[low, high] as multiples of the master frequency");
    f.require(range.size() == 2 && std::isfinite(range[0]) && std::isfinite(range[1]) && range[0] > 0 && range[0] < range[1],
              "omega_range", "[low, high] with 0 < low < high (multiples of the master frequency)");
    c.forcing.omega_low = range[0];
    c.forcing.omega_high = range[1];
    c.forcing.points = f.get("points", c.forcing.points, "an integer >= 20");
    f.require(c.forcing.points >= 20 && c.forcing.points <= 1000000, "points", "20..1e6 samples");
  }
  if (s.has("backbone")) {
    const Section b(s["backbone"], "ssm.backbone", source, {"points", "max_amplitude"});
    c.backbone.points = b.get("points", c.backbone.points, "an integer >= 2");
    b.require(c.backbone.points >= 2 && c.backbone.points <= 100000, "points", "2..1e5 points");
    c.backbone.max_amplitude = b.get("max_amplitude", c.backbone.max_amplitude, "an output amplitude >= 0");
    b.require(std::isfinite(c.backbone.max_amplitude) && c.backbone.max_amplitude >= 0, "max_amplitude", "an output amplitude >= 0");
  }
  if (s.has("validation")) {
    const Section v(s["validation"], "ssm.validation", source, {"frequencies", "periods", "free_decay"});
    c.validation.frequencies = v.get("frequencies", c.validation.frequencies, "an integer >= 0");
    v.require(c.validation.frequencies >= 0 && c.validation.frequencies <= 50, "frequencies", "0..50 forced steady states");
    c.validation.periods = v.get("periods", c.validation.periods, "an integer >= 1");
    v.require(c.validation.periods >= 1 && c.validation.periods <= 10000, "periods", "1..10000 forcing periods");
    c.validation.free_decay = v.get("free_decay", c.validation.free_decay, "true or false");
  }
  return c;
}

}  // namespace ssmkit::cli
