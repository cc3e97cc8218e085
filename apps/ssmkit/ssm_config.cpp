#include "ssm_config.hpp"

#include "ssm_setup.hpp"

#include <ssmkit/core/error.hpp>

#include <fmt/format.h>
#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cmath>

namespace ssmkit::cli {

namespace {

using fem::ConfigReader;

/// A list of {k, cos, sin} (ssm.forcing.harmonics, loads[i].harmonics): k >= 1 and distinct, finite amplitudes not both 0.
std::vector<ssm::LoadHarmonic> read_harmonics(const ConfigReader& r, const YAML::Node& node, const std::string& key) {
  if (!node.IsSequence() || node.size() == 0)
    r.fail(node, key, ConfigReader::show(node), "need a non-empty list of {k, cos, sin}, e.g. [{k: 1, cos: 1}, {k: 3, cos: 0.2}]");
  std::vector<ssm::LoadHarmonic> out;
  for (std::size_t i = 0; i < node.size(); ++i) {
    const YAML::Node h = node[i];
    const std::string at = key + "[" + std::to_string(i) + "]";
    r.require_map(h, at, {"k", "cos", "sin"});
    ssm::LoadHarmonic a;
    a.cos = r.given(h["cos"]) || r.given(h["sin"]) ? 0.0 : 1.0;
    a.k = r.integer(h["k"], at + ".k", 0, "an integer k >= 1 (the harmonic cos(k Omega t))");
    r.require(r.given(h["k"]), h, at + ".k", "the harmonic's k (an integer >= 1)");
    r.require(a.k >= 1, h["k"], at + ".k", "an integer k >= 1 (the harmonic cos(k Omega t); k = 0, a static load, is not a forcing)");
    for (std::size_t j = 0; j < out.size(); ++j)
      r.require(out[j].k != a.k, h["k"], at + ".k",
                "a harmonic not given before (k = " + std::to_string(a.k) + " is " + key + "[" + std::to_string(j) + "]: add their cos and sin)");
    a.cos = r.real(h["cos"], at + ".cos", a.cos, "a finite amplitude");
    a.sin = r.real(h["sin"], at + ".sin", 0.0, "a finite amplitude");
    r.require(std::isfinite(a.cos) && std::isfinite(a.sin) && (a.cos != 0 || a.sin != 0), h, at, "finite cos and sin, not both 0");
    out.push_back(a);
  }
  return out;
}

/// ssm.forcing.parametric: exactly one source of K_p (matrix | dof + stiffness | axial_load) and its study's sizes.
void parse_parametric(const ConfigReader& r, const YAML::Node& f, SsmJobConfig::Forcing& forcing) {
  const YAML::Node p = f["parametric"];
  r.require(r.given(p), p, "ssm.forcing.parametric", "a map {matrix | dof + stiffness | axial_load} with type parametric");
  r.require_map(p, "ssm.forcing.parametric", {"matrix", "dof", "stiffness", "axial_load", "tongue_points", "nodes"});
  auto& q = forcing.parametric;
  q.matrix = r.text(p["matrix"], "ssm.forcing.parametric.matrix", q.matrix, "a Matrix Market file");
  q.dof = r.integer(p["dof"], "ssm.forcing.parametric.dof", q.dof, "a free DOF (0-based)");
  q.stiffness = r.real(p["stiffness"], "ssm.forcing.parametric.stiffness", q.stiffness, "a stiffness (N/m)");
  q.axial_load = r.text(p["axial_load"], "ssm.forcing.parametric.axial_load", q.axial_load, "the name of an actuator of the model");
  const int sources = (r.given(p["matrix"]) ? 1 : 0) + (r.given(p["dof"]) ? 1 : 0) + (r.given(p["axial_load"]) ? 1 : 0);
  r.require(sources == 1, p, "ssm.forcing.parametric", "exactly one of matrix, dof (with stiffness), axial_load");
  r.require(!r.given(p["dof"]) || q.dof >= 0, p["dof"], "ssm.forcing.parametric.dof", "a free DOF >= 0 (0-based)");
  r.require(r.given(p["dof"]) == r.given(p["stiffness"]), p, "ssm.forcing.parametric.stiffness",
            "a stiffness (N/m) with dof, and only with dof");
  r.require(!r.given(p["stiffness"]) || (std::isfinite(q.stiffness) && q.stiffness != 0), p["stiffness"],
            "ssm.forcing.parametric.stiffness", "a finite nonzero stiffness (N/m)");
  q.tongue_points = r.integer(p["tongue_points"], "ssm.forcing.parametric.tongue_points", q.tongue_points, "an integer 2..10000");
  r.require(q.tongue_points >= 2 && q.tongue_points <= 10000, p["tongue_points"], "ssm.forcing.parametric.tongue_points", "2..10000");
  q.nodes = r.integer(p["nodes"], "ssm.forcing.parametric.nodes", q.nodes, "an integer 2..64");
  r.require(q.nodes >= 2 && q.nodes <= 64, p["nodes"], "ssm.forcing.parametric.nodes", "2..64");
}

SsmJobConfig read(const fem::ConfigTree& config) {
  SsmJobConfig c;
  c.source = config.source;
  const ConfigReader r(config);
  const YAML::Node& root = config.root;

  if (const YAML::Node s = root["ssm"]; r.given(s)) {
    r.require_map(s, "ssm",
                  {"master_modes", "master_frequency_range", "orders", "style", "output", "modes", "memory_budget_mb", "threads",
                   "nearby_shift_iterations", "nearby_held_factors", "forcing", "backbone", "validation"});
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
    c.nearby_shift_iterations = r.integer(s["nearby_shift_iterations"], "ssm.nearby_shift_iterations", c.nearby_shift_iterations,
                                          "0 (factorise every shift) or a number of GMRES iterations");
    r.require(c.nearby_shift_iterations >= 0 && c.nearby_shift_iterations <= 500, s["nearby_shift_iterations"],
              "ssm.nearby_shift_iterations", "0 (factorise every shift) .. 500");
    c.nearby_held_factors = r.integer(s["nearby_held_factors"], "ssm.nearby_held_factors", c.nearby_held_factors, "an integer 1..64");
    r.require(c.nearby_held_factors >= 1 && c.nearby_held_factors <= 64, s["nearby_held_factors"], "ssm.nearby_held_factors",
              "1..64 anchor factors a lane");

    if (const YAML::Node f = s["forcing"]; r.given(f)) {
      r.require_map(f, "ssm.forcing", {"type", "load", "eps", "harmonic", "harmonics", "loads", "base", "parametric", "superharmonic",
                                       "output_harmonics", "omega_range", "points", "nodes", "nonautonomous_order", "amplitude_curves"});
      c.forcing.enabled = true;
      c.forcing.type = r.text(f["type"], "ssm.forcing.type", c.forcing.type, "load, base or parametric");
      r.require(c.forcing.type == "load" || c.forcing.type == "base" || c.forcing.type == "parametric", f["type"], "ssm.forcing.type",
                "need load (a load shape or several, the default), base (a support acceleration) or parametric (a periodic stiffness)");
      const bool base = c.forcing.type == "base";
      const bool parametric = c.forcing.type == "parametric";
      r.require(!r.given(f["harmonic"]) || !r.given(f["harmonics"]), f["harmonics"], "ssm.forcing.harmonics",
                "either harmonic or harmonics, not both");
      r.require(!r.given(f["loads"]) || (!r.given(f["load"]) && !r.given(f["harmonic"]) && !r.given(f["harmonics"])), f["loads"],
                "ssm.forcing.loads", "either loads (each with its harmonics) or load with harmonic/harmonics, not both");
      r.require(!base || (!r.given(f["load"]) && !r.given(f["loads"]) && !r.given(f["eps"])), f, "ssm.forcing",
                "type base without load, loads or eps (the load is -M r a(t); its amplitude is base.acceleration)");
      r.require(base == r.given(f["base"]), f["base"], "ssm.forcing.base",
                base ? "a map {direction, acceleration, output} with type base" : "type base (set ssm.forcing.type: base)");
      r.require(!parametric || (!r.given(f["loads"]) && !r.given(f["harmonics"]) && !r.given(f["output_harmonics"])), f, "ssm.forcing",
                "type parametric without loads, harmonics or output_harmonics (the forcing is eps cos(Omega t) K_p x)");
      r.require(!parametric || !r.given(f["amplitude_curves"]), f["amplitude_curves"], "ssm.forcing.amplitude_curves",
                "type load or base (the curves continue a load's forced response in eps; type parametric has its own study)");
      r.require(parametric || !r.given(f["parametric"]), f["parametric"], "ssm.forcing.parametric", "type parametric (set ssm.forcing.type: parametric)");
      if (parametric) {
        c.forcing.omega_low = 0.97;
        c.forcing.omega_high = 1.03;
        parse_parametric(r, f, c.forcing);
      }
      c.forcing.load = r.text(f["load"], "ssm.forcing.load", c.forcing.load, "the name of an actuator of the model");
      c.forcing.eps = r.real(f["eps"], "ssm.forcing.eps", c.forcing.eps, "a finite number");
      r.require(std::isfinite(c.forcing.eps) && c.forcing.eps > 0, f["eps"], "ssm.forcing.eps", "a positive amplitude factor");
      c.forcing.harmonic = r.integer(f["harmonic"], "ssm.forcing.harmonic", c.forcing.harmonic, "an integer >= 1");
      r.require(c.forcing.harmonic >= 1, f["harmonic"], "ssm.forcing.harmonic", "an integer >= 1");
      if (r.given(f["harmonics"])) c.forcing.harmonics = read_harmonics(r, f["harmonics"], "ssm.forcing.harmonics");
      if (const YAML::Node loads = f["loads"]; r.given(loads)) {
        if (!loads.IsSequence() || loads.size() == 0)
          r.fail(loads, "ssm.forcing.loads", ConfigReader::show(loads), "need a non-empty list of {load, harmonics}");
        for (std::size_t i = 0; i < loads.size(); ++i) {
          const std::string at = "ssm.forcing.loads[" + std::to_string(i) + "]";
          r.require_map(loads[i], at, {"load", "harmonics"});
          SsmJobConfig::Forcing::NamedLoad l;
          l.load = r.text(loads[i]["load"], at + ".load", "", "the name of an actuator of the model");
          r.require(!l.load.empty(), loads[i], at + ".load", "the name of an actuator of the model");
          l.harmonics = r.given(loads[i]["harmonics"]) ? read_harmonics(r, loads[i]["harmonics"], at + ".harmonics")
                                                        : std::vector<ssm::LoadHarmonic>{{1, 1.0, 0.0}};
          c.forcing.loads.push_back(std::move(l));
        }
      }
      if (const YAML::Node b = f["base"]; base) {
        r.require_map(b, "ssm.forcing.base", {"direction", "acceleration", "output"});
        c.forcing.base.direction = r.text(b["direction"], "ssm.forcing.base.direction", "", "a translation direction of the model (u, v, w)");
        r.require(!c.forcing.base.direction.empty(), b, "ssm.forcing.base.direction", "a translation direction of the model (u, v, w)");
        c.forcing.base.acceleration = r.real(b["acceleration"], "ssm.forcing.base.acceleration", 0.0, "a positive amplitude (m/s^2)");
        r.require(std::isfinite(c.forcing.base.acceleration) && c.forcing.base.acceleration > 0, b["acceleration"], "ssm.forcing.base.acceleration",
                  "a positive amplitude a0 of a(t) = a0 sum_h (cos_h cos + sin_h sin)(k_h Omega t), m/s^2");
        const std::string output = r.text(b["output"], "ssm.forcing.base.output", "relative", "relative or absolute");
        r.require(output == "relative" || output == "absolute", b["output"], "ssm.forcing.base.output",
                  "need relative (displacements relative to the base) or absolute (relative + the base's)");
        c.forcing.base.absolute = output == "absolute";
      }
      c.forcing.output_harmonics = r.integer(f["output_harmonics"], "ssm.forcing.output_harmonics", c.forcing.output_harmonics,
                                             "an integer 0..64 (harmonics 0..H of each output reported)");
      r.require(!r.given(f["output_harmonics"]) || (c.forcing.output_harmonics >= 0 && c.forcing.output_harmonics <= 64), f["output_harmonics"],
                "ssm.forcing.output_harmonics", "an integer 0..64 (harmonics 0..H of each output reported)");
      const auto range = r.reals(f["omega_range"], "ssm.forcing.omega_range", {c.forcing.omega_low, c.forcing.omega_high},
                                 "[low, high] as multiples of the master frequency");
      r.require(range.size() == 2 && std::isfinite(range[0]) && std::isfinite(range[1]) && range[0] > 0 && range[0] < range[1],
                f["omega_range"], "ssm.forcing.omega_range", "[low, high] with 0 < low < high (multiples of the master frequency)");
      c.forcing.omega_low = range[0];
      c.forcing.omega_high = range[1];
      c.forcing.points = r.integer(f["points"], "ssm.forcing.points", c.forcing.points, "an integer >= 20");
      r.require(c.forcing.points >= 20 && c.forcing.points <= 1000000, f["points"], "ssm.forcing.points", "20..1e6 samples");
      c.forcing.nodes = r.integer(f["nodes"], "ssm.forcing.nodes", c.forcing.nodes, "an integer 2..64");
      r.require(c.forcing.nodes >= 2 && c.forcing.nodes <= 64, f["nodes"], "ssm.forcing.nodes", "2..64 Chebyshev nodes of omega_range");
      // The orders are read above: K is bounded by the highest one.
      const int top = *std::max_element(c.orders.begin(), c.orders.end());
      const std::string expected_k = "an integer 0.." + std::to_string(top - 1) + " (below the highest of ssm.orders, " + std::to_string(top) +
                                "; omit it for order - 1 at each order)";
      c.forcing.nonautonomous_order = r.integer(f["nonautonomous_order"], "ssm.forcing.nonautonomous_order", c.forcing.nonautonomous_order,
                                                expected_k);
      r.require(!r.given(f["nonautonomous_order"]) || (c.forcing.nonautonomous_order >= 0 && c.forcing.nonautonomous_order <= top - 1),
                f["nonautonomous_order"], "ssm.forcing.nonautonomous_order", expected_k);
      if (const YAML::Node curves = f["amplitude_curves"]; r.given(curves)) {
        if (!curves.IsSequence())
          r.fail(curves, "ssm.forcing.amplitude_curves", ConfigReader::show(curves), "need a list of {omega, eps_max}");
        for (std::size_t i = 0; i < curves.size(); ++i) {
          const std::string at = "ssm.forcing.amplitude_curves[" + std::to_string(i) + "]";
          r.require_map(curves[i], at, {"omega", "eps_max", "max_step", "max_points"});
          ssm::AmplitudeCurve a;
          r.require(r.given(curves[i]["omega"]) && r.given(curves[i]["eps_max"]), curves[i], at, "a map with omega and eps_max");
          a.omega = r.real(curves[i]["omega"], at + ".omega", a.omega, "a multiple of the first master's frequency inside omega_range");
          r.require(std::isfinite(a.omega) && a.omega >= c.forcing.omega_low && a.omega <= c.forcing.omega_high, curves[i]["omega"],
                    at + ".omega",
                    fmt::format("a multiple of the first master's frequency inside ssm.forcing.omega_range [{}, {}]", c.forcing.omega_low,
                                c.forcing.omega_high));
          a.eps_max = r.real(curves[i]["eps_max"], at + ".eps_max", a.eps_max, "a positive amplitude (the units of eps)");
          r.require(std::isfinite(a.eps_max) && a.eps_max > 0, curves[i]["eps_max"], at + ".eps_max",
                    "a positive amplitude: the curve's largest eps (type base: the largest acceleration)");
          a.max_step = r.real(curves[i]["max_step"], at + ".max_step", a.max_step, "a positive arclength");
          r.require(std::isfinite(a.max_step) && a.max_step > 0, curves[i]["max_step"], at + ".max_step", "a positive arclength");
          a.max_points = r.integer(curves[i]["max_points"], at + ".max_points", a.max_points, "an integer >= 1");
          r.require(a.max_points >= 1 && a.max_points <= 1000000, curves[i]["max_points"], at + ".max_points", "1..1e6 points");
          c.forcing.amplitude_curves.push_back(a);
        }
      }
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
        r.require(c.forcing.type == "load" && !r.given(f["loads"]) && !r.given(f["harmonics"]), h, "ssm.forcing.superharmonic",
                  "a single load (type load, its harmonic 1; no loads, harmonics, base or parametric) with superharmonic");
        r.require(!r.given(f["amplitude_curves"]), f["amplitude_curves"], "ssm.forcing.amplitude_curves",
                  "no superharmonic (the curves continue the primary resonance's rotated model in eps)");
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
      r.require_map(v, "ssm.validation", {"frequencies", "periods", "free_decay", "method", "modulation_cycles"});
      c.validation.frequencies = r.integer(v["frequencies"], "ssm.validation.frequencies", c.validation.frequencies, "an integer >= 0");
      r.require(c.validation.frequencies >= 0 && c.validation.frequencies <= 50, v["frequencies"], "ssm.validation.frequencies",
                "0..50 forced steady states");
      c.validation.periods = r.integer(v["periods"], "ssm.validation.periods", c.validation.periods, "an integer >= 1");
      r.require(c.validation.periods >= 1 && c.validation.periods <= 10000, v["periods"], "ssm.validation.periods", "1..10000 forcing periods");
      c.validation.free_decay = r.boolean(v["free_decay"], "ssm.validation.free_decay", c.validation.free_decay);
      c.validation.modulation_cycles =
          r.real(v["modulation_cycles"], "ssm.validation.modulation_cycles", c.validation.modulation_cycles, "0..100 cycles");
      r.require(std::isfinite(c.validation.modulation_cycles) && c.validation.modulation_cycles >= 0 && c.validation.modulation_cycles <= 100,
                v["modulation_cycles"], "ssm.validation.modulation_cycles", "0..100 cycles");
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

std::optional<ssm::StudyForcing> study_forcing(const SsmJobConfig& config, const MechanicalSystem& system, const fem::FemModel* mesh,
                                               const std::string& config_path) {
  const SsmJobConfig::Forcing& f = config.forcing;
  if (!f.enabled || f.type == "parametric") return std::nullopt;
  ssm::StudyForcing sf;
  sf.eps = f.eps;
  sf.harmonic = f.harmonic;
  sf.omega_low = f.omega_low;
  sf.omega_high = f.omega_high;
  sf.points = f.points;
  sf.interpolation_nodes = f.nodes;
  sf.nonautonomous_order = f.nonautonomous_order;
  sf.output_harmonics = f.output_harmonics;
  sf.amplitude_curves = f.amplitude_curves;
  sf.superharmonic = f.superharmonic;
  sf.order_in_eps = f.order_in_eps;
  const std::vector<ssm::LoadHarmonic> harmonics = !f.harmonics.empty() ? f.harmonics : std::vector<ssm::LoadHarmonic>{{f.harmonic, 1.0, 0.0}};
  if (f.type == "base") {
    require(mesh != nullptr, config_path + ": ssm.forcing.type", "base",
            "a model built from the config (a user's model has no mesh to translate: give the inertial load -M r as a load)");
    const fem::BaseTranslation r = fem::base_translation(*mesh, f.base.direction, config_path + ": ssm.forcing.base.direction");
    sf.eps = f.base.acceleration;
    sf.base = ssm::StudyBase{r.field, r.inertia, harmonics, f.base.direction, f.base.absolute};
  } else if (!f.loads.empty()) {
    for (std::size_t i = 0; i < f.loads.size(); ++i) {
      const int a = index_of_name(system.actuator_names, f.loads[i].load, config_path + ": ssm.forcing.loads[" + std::to_string(i) + "].load",
                                  "an actuator");
      sf.loads.push_back({system.actuators.col(a), f.loads[i].load, f.loads[i].harmonics});
    }
  } else {
    const int a = index_of_name(system.actuator_names, f.load, config_path + ": ssm.forcing.load", "an actuator");
    sf.shape = system.actuators.col(a);
    sf.name = f.load;
    if (!f.harmonics.empty()) sf.loads.push_back({sf.shape, f.load, f.harmonics});
  }
  return sf;
}

}  // namespace ssmkit::cli
