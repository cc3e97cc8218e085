#include "ssm_config.hpp"

#include <ssmkit/core/error.hpp>

#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cmath>

namespace ssmkit::cli {

namespace {

using fem::ConfigReader;

SsmJobConfig read(const fem::ConfigTree& config) {
  SsmJobConfig c;
  c.source = config.source;
  const ConfigReader r(config);
  const YAML::Node& root = config.root;

  if (const YAML::Node s = root["ssm"]; r.given(s)) {
    r.require_map(s, "ssm",
                  {"master_modes", "master_frequency_range", "orders", "style", "output", "modes", "memory_budget_mb", "threads",
                   "forcing", "backbone", "validation"});
    c.master_frequency_range = r.reals(s["master_frequency_range"], "ssm.master_frequency_range", c.master_frequency_range,
                                       "a list [low, high] of frequencies (rad/s)");
    c.master_modes = r.integers(s["master_modes"], "ssm.master_modes", c.master_modes, "a list of mode numbers, e.g. [1] or [1, 2]");
    if (!c.master_frequency_range.empty()) {
      const auto& range = c.master_frequency_range;
      r.require(range.size() == 2 && std::isfinite(range[0]) && std::isfinite(range[1]) && 0 <= range[0] && range[0] <= range[1],
                s["master_frequency_range"], "ssm.master_frequency_range", "[low, high] with 0 <= low <= high (rad/s)");
      r.require(!r.given(s["master_modes"]), s["master_modes"], "ssm.master_modes",
                "either master_modes or master_frequency_range, not both");
    }
    r.require(!c.master_modes.empty() && std::all_of(c.master_modes.begin(), c.master_modes.end(), [](int m) { return m >= 1; }),
              s["master_modes"], "ssm.master_modes", "mode numbers >= 1 (1 = the slowest)");
    c.orders = r.integers(s["orders"], "ssm.orders", c.orders, "a list of orders, e.g. [3, 5, 7]");
    r.require(!c.orders.empty() && std::all_of(c.orders.begin(), c.orders.end(), [](int k) { return k >= 1 && k <= 25; }),
              s["orders"], "ssm.orders", "orders in 1..25");
    std::sort(c.orders.begin(), c.orders.end());
    c.orders.erase(std::unique(c.orders.begin(), c.orders.end()), c.orders.end());
    c.style = r.choice(s["style"], "ssm.style", c.style, {ssm::ParametrizationStyle::normal_form, ssm::ParametrizationStyle::graph});
    c.output = r.text(s["output"], "ssm.output", c.output, "the name of an output of the model");
    c.modes = r.integer(s["modes"], "ssm.modes", c.modes, "a number of modes >= 1");
    r.require(c.modes >= 1, s["modes"], "ssm.modes", "a number of modes >= 1");
    c.memory_budget_mb = r.real(s["memory_budget_mb"], "ssm.memory_budget_mb", c.memory_budget_mb, "a positive number of MB");
    r.require(std::isfinite(c.memory_budget_mb) && c.memory_budget_mb > 0, s["memory_budget_mb"], "ssm.memory_budget_mb",
              "a positive number of MB");
    c.threads = r.integer(s["threads"], "ssm.threads", c.threads, "0 (the machine's threads) or a number of threads");
    r.require(c.threads >= 0 && c.threads <= 256, s["threads"], "ssm.threads", "0 (the machine's threads) .. 256");

    if (const YAML::Node f = s["forcing"]; r.given(f)) {
      r.require_map(f, "ssm.forcing", {"load", "eps", "harmonic", "omega_range", "points", "nonautonomous_order", "superharmonic"});
      c.forcing.enabled = true;
      c.forcing.load = r.text(f["load"], "ssm.forcing.load", c.forcing.load, "the name of an actuator of the model");
      c.forcing.eps = r.real(f["eps"], "ssm.forcing.eps", c.forcing.eps, "a finite number");
      r.require(std::isfinite(c.forcing.eps) && c.forcing.eps > 0, f["eps"], "ssm.forcing.eps", "a positive amplitude factor");
      c.forcing.harmonic = r.integer(f["harmonic"], "ssm.forcing.harmonic", c.forcing.harmonic, "an integer >= 1");
      r.require(c.forcing.harmonic >= 1, f["harmonic"], "ssm.forcing.harmonic", "an integer >= 1");
      const auto range = r.reals(f["omega_range"], "ssm.forcing.omega_range", {c.forcing.omega_low, c.forcing.omega_high},
                                 "[low, high] as multiples of the master frequency");
      r.require(range.size() == 2 && std::isfinite(range[0]) && std::isfinite(range[1]) && range[0] > 0 && range[0] < range[1],
                f["omega_range"], "ssm.forcing.omega_range", "[low, high] with 0 < low < high (multiples of the master frequency)");
      c.forcing.omega_low = range[0];
      c.forcing.omega_high = range[1];
      c.forcing.points = r.integer(f["points"], "ssm.forcing.points", c.forcing.points, "an integer >= 20");
      r.require(c.forcing.points >= 20 && c.forcing.points <= 1000000, f["points"], "ssm.forcing.points", "20..1e6 samples");
      // The orders are read above: K is bounded by the highest one.
      const int top = *std::max_element(c.orders.begin(), c.orders.end());
      const std::string expected_k = "an integer 0.." + std::to_string(top - 1) + " (below the highest of ssm.orders, " + std::to_string(top) +
                                "; omit it for order - 1 at each order)";
      c.forcing.nonautonomous_order = r.integer(f["nonautonomous_order"], "ssm.forcing.nonautonomous_order", c.forcing.nonautonomous_order,
                                                expected_k);
      r.require(!r.given(f["nonautonomous_order"]) || (c.forcing.nonautonomous_order >= 0 && c.forcing.nonautonomous_order <= top - 1),
                f["nonautonomous_order"], "ssm.forcing.nonautonomous_order", expected_k);
      if (const YAML::Node h = f["superharmonic"]; r.given(h)) {
        r.require_map(h, "ssm.forcing.superharmonic", {"k", "order_in_eps"});
        const std::string expected_ratio = "an integer k >= 2 (the resonance Omega ~ omega / k; k = 1 is the primary one)";
        c.forcing.superharmonic = r.integer(h["k"], "ssm.forcing.superharmonic.k", 3, expected_ratio);
        r.require(c.forcing.superharmonic >= 2 && c.forcing.superharmonic <= 16, h["k"], "ssm.forcing.superharmonic.k", expected_ratio + ", at most 16");
        const std::string expected_order = "an integer k.." + std::to_string(top) +
                                           " (the drive eps^k needs degree k in the load; the highest of ssm.orders bounds it)";
        c.forcing.order_in_eps = r.integer(h["order_in_eps"], "ssm.forcing.superharmonic.order_in_eps", c.forcing.superharmonic, expected_order);
        r.require(c.forcing.order_in_eps >= c.forcing.superharmonic && c.forcing.order_in_eps <= top, h["order_in_eps"],
                  "ssm.forcing.superharmonic.order_in_eps", expected_order);
        r.require(c.forcing.harmonic == 1, f["harmonic"], "ssm.forcing.harmonic", "1 with superharmonic (the load's first harmonic)");
      }
    }
    if (const YAML::Node b = s["backbone"]; r.given(b)) {
      r.require_map(b, "ssm.backbone", {"points", "max_amplitude"});
      c.backbone.points = r.integer(b["points"], "ssm.backbone.points", c.backbone.points, "an integer >= 2");
      r.require(c.backbone.points >= 2 && c.backbone.points <= 100000, b["points"], "ssm.backbone.points", "2..1e5 points");
      c.backbone.max_amplitude = r.real(b["max_amplitude"], "ssm.backbone.max_amplitude", c.backbone.max_amplitude, "an output amplitude >= 0");
      r.require(std::isfinite(c.backbone.max_amplitude) && c.backbone.max_amplitude >= 0, b["max_amplitude"], "ssm.backbone.max_amplitude",
                "an output amplitude >= 0");
    }
    if (const YAML::Node v = s["validation"]; r.given(v)) {
      r.require_map(v, "ssm.validation", {"frequencies", "periods", "free_decay", "method"});
      c.validation.frequencies = r.integer(v["frequencies"], "ssm.validation.frequencies", c.validation.frequencies, "an integer >= 0");
      r.require(c.validation.frequencies >= 0 && c.validation.frequencies <= 50, v["frequencies"], "ssm.validation.frequencies",
                "0..50 forced steady states");
      c.validation.periods = r.integer(v["periods"], "ssm.validation.periods", c.validation.periods, "an integer >= 1");
      r.require(c.validation.periods >= 1 && c.validation.periods <= 10000, v["periods"], "ssm.validation.periods", "1..10000 forcing periods");
      c.validation.free_decay = r.boolean(v["free_decay"], "ssm.validation.free_decay", c.validation.free_decay);
      c.validation.method = r.choice(v["method"], "ssm.validation.method", c.validation.method,
                                     {ssm::SteadyStateMethod::automatic, ssm::SteadyStateMethod::shooting, ssm::SteadyStateMethod::periods});
    }
  }

  if (const YAML::Node solver = root["solver"]; r.given(solver)) {
    r.require_map(solver, "solver", {"backend", "factorization_memory_mb"});
    // The config's names; "auto" is ShiftedSolver's automatic choice.
    c.solver_backend = r.choice(solver["backend"], "solver.backend", c.solver_backend,
                                {std::pair<std::string_view, FactorizationBackend>{"auto", FactorizationBackend::automatic},
                                 {"cholmod", FactorizationBackend::cholmod},
                                 {"umfpack", FactorizationBackend::umfpack},
                                 {"mumps", FactorizationBackend::mumps}});
    r.require(c.solver_backend != FactorizationBackend::mumps || mumps_available(), solver["backend"], "solver.backend",
              "a backend of this build: ssmkit was configured without MUMPS (SSMKIT_WITH_MUMPS=OFF)");
    c.factorization_memory_mb = r.real(solver["factorization_memory_mb"], "solver.factorization_memory_mb",
                                       c.factorization_memory_mb, "0 (80 % of the available memory) or a positive number of MB");
    r.require(std::isfinite(c.factorization_memory_mb) && c.factorization_memory_mb >= 0, solver["factorization_memory_mb"],
              "solver.factorization_memory_mb", "0 (80 % of the available memory) or a positive number of MB");
  }
  return c;
}

}  // namespace

int SsmJobConfig::max_order() const { return *std::max_element(orders.begin(), orders.end()); }

SsmJobConfig parse_ssm_config(const fem::ConfigTree& config) {
  return fem::read_config(config, [&] { return read(config); });
}

}  // namespace ssmkit::cli
