#include "control_config.hpp"

#include <ssmkit/core/error.hpp>

#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cmath>
#include <set>

namespace ssmkit::cli {

namespace {

using fem::ConfigReader;

ControlJobConfig read(const fem::ConfigTree& config) {
  const std::string& source = config.source;
  ControlJobConfig c;
  c.source = source;
  const ConfigReader r(config);
  const YAML::Node s = config.root["control"];
  if (!r.given(s))
    throw Error(source + ": control", "(missing)", "a control: section (apps/ssmkit/control_config.hpp lists its keys)");
  r.require_map(s, "control",
                {"actuator", "feedback_displacements", "feedback_velocities", "tracked", "master_modes", "ssm_order",
                 "parametric_order", "modes", "threads", "damping_ratio", "law", "reference", "fit", "check"});
  const auto name_list = [&](const char* name) {
    const std::string key = std::string("control.") + name;
    auto v = r.texts(s[name], key, {}, "a list of output names of the model, e.g. [tip_w]");
    r.require(std::all_of(v.begin(), v.end(), [](const std::string& n) { return !n.empty(); }), s[name], key, "non-empty output names");
    return v;
  };
  c.actuator = r.text(s["actuator"], "control.actuator", c.actuator, "the name of an actuator of the model");
  r.require(!c.actuator.empty(), s["actuator"], "control.actuator", "the name of an actuator of the model (the law's input)");
  c.feedback_displacements = name_list("feedback_displacements");
  c.feedback_velocities = name_list("feedback_velocities");
  r.require(!c.feedback_displacements.empty() || !c.feedback_velocities.empty(), s["feedback_displacements"],
            "control.feedback_displacements", "at least one fed-back output (feedback_displacements or feedback_velocities)");
  c.tracked = r.text(s["tracked"], "control.tracked", c.tracked, "the name of an output of the model");
  r.require(!c.tracked.empty(), s["tracked"], "control.tracked", "the name of the output that tracks the reference");
  c.master_modes = r.integers(s["master_modes"], "control.master_modes", c.master_modes, "a list of mode numbers, e.g. [1]");
  r.require(!c.master_modes.empty() && c.master_modes.size() <= 2 &&
                std::all_of(c.master_modes.begin(), c.master_modes.end(), [](int m) { return m >= 1; }),
            s["master_modes"], "control.master_modes", "one or two mode numbers >= 1 (a 2-D or 4-D ROM: shooting handles up to 4)");
  c.ssm_order = r.integer(s["ssm_order"], "control.ssm_order", c.ssm_order, "an integer 1..25");
  r.require(c.ssm_order >= 1 && c.ssm_order <= 25, s["ssm_order"], "control.ssm_order", "an integer 1..25");
  c.parametric_order = r.integer(s["parametric_order"], "control.parametric_order", c.parametric_order, "an integer >= 0");
  r.require(c.parametric_order >= 0 && c.parametric_order < c.ssm_order, s["parametric_order"], "control.parametric_order", "0..ssm_order-1");
  c.modes = r.integer(s["modes"], "control.modes", c.modes, "a number of modes >= 1");
  r.require(c.modes >= 1, s["modes"], "control.modes", "a number of modes >= 1");
  c.threads = r.integer(s["threads"], "control.threads", c.threads, "0 (the machine's threads) or a number of threads");
  r.require(c.threads >= 0 && c.threads <= 256, s["threads"], "control.threads", "0 (the machine's threads) .. 256");
  c.damping_ratio = r.real(s["damping_ratio"], "control.damping_ratio", c.damping_ratio, "a damping ratio in [0, 1)");
  r.require(std::isfinite(c.damping_ratio) && c.damping_ratio >= 0 && c.damping_ratio < 1, s["damping_ratio"], "control.damping_ratio",
            "a damping ratio in [0, 1)");
  r.require(c.damping_ratio == 0 || !c.feedback_velocities.empty(), s["damping_ratio"], "control.damping_ratio",
            "0 without a fed-back velocity (the damping gain multiplies the first of feedback_velocities)");

  if (const YAML::Node l = s["law"]; r.given(l)) {
    r.require_map(l, "control.law", {"frequency", "taylor_order", "harmonics", "fit_gains", "gain_regularization"});
    c.law.frequency = r.real(l["frequency"], "control.law.frequency", c.law.frequency, "a multiple of the first master's frequency (0: the reference's)");
    r.require(std::isfinite(c.law.frequency) && c.law.frequency >= 0, l["frequency"], "control.law.frequency", ">= 0 (0: the reference's)");
    c.law.taylor_order = r.integer(l["taylor_order"], "control.law.taylor_order", c.law.taylor_order, "an integer 0..8");
    r.require(c.law.taylor_order >= 0 && c.law.taylor_order <= 8, l["taylor_order"], "control.law.taylor_order", "an integer 0..8");
    c.law.harmonics = r.integers(l["harmonics"], "control.law.harmonics", c.law.harmonics, "a list of harmonics, e.g. [0, 1]");
    const std::set<int> distinct(c.law.harmonics.begin(), c.law.harmonics.end());
    r.require(!c.law.harmonics.empty() && distinct.size() == c.law.harmonics.size() &&
                  std::all_of(c.law.harmonics.begin(), c.law.harmonics.end(), [](int h) { return h >= 0 && h <= 16; }),
              l["harmonics"], "control.law.harmonics", "distinct harmonics in 0..16");
    c.law.fit_gains = r.boolean(l["fit_gains"], "control.law.fit_gains", c.law.fit_gains);
    c.law.gain_regularization = r.real(l["gain_regularization"], "control.law.gain_regularization", c.law.gain_regularization, "a weight >= 0");
    r.require(std::isfinite(c.law.gain_regularization) && c.law.gain_regularization >= 0, l["gain_regularization"],
              "control.law.gain_regularization", "a weight >= 0");
  }
  if (const YAML::Node ref = s["reference"]; r.given(ref)) {
    r.require_map(ref, "control.reference", {"frequency", "amplitudes"});
    c.reference.frequency = r.real(ref["frequency"], "control.reference.frequency", c.reference.frequency, "a multiple of the first master's frequency");
    r.require(std::isfinite(c.reference.frequency) && c.reference.frequency > 0, ref["frequency"], "control.reference.frequency",
              "> 0 (multiples of w_1)");
    c.reference.amplitudes = r.reals(ref["amplitudes"], "control.reference.amplitudes", c.reference.amplitudes, "a list of amplitudes (output units)");
    r.require(!c.reference.amplitudes.empty() && std::all_of(c.reference.amplitudes.begin(), c.reference.amplitudes.end(),
                                                             [](double a) { return std::isfinite(a) && a > 0; }),
              ref["amplitudes"], "control.reference.amplitudes", "a non-empty list of amplitudes > 0 (output units), small to large");
  }
  if (c.law.frequency > 0 && std::abs(c.law.frequency - c.reference.frequency) > 1e-12 * c.reference.frequency)
    r.fail(s["law"]["frequency"], "control.law.frequency", to_display(c.law.frequency),
           "the reference's frequency " + to_display(c.reference.frequency) + " (x w_1) or 0: a law of another period cannot track the reference");
  if (const YAML::Node f = s["fit"]; r.given(f)) {
    r.require_map(f, "control.fit", {"steps_per_period", "periodicity_weight", "effort_bound", "effort_weight", "max_iterations"});
    c.fit.steps_per_period = r.integer(f["steps_per_period"], "control.fit.steps_per_period", c.fit.steps_per_period, "an integer >= 8");
    r.require(c.fit.steps_per_period >= 8 && c.fit.steps_per_period <= 100000, f["steps_per_period"], "control.fit.steps_per_period",
              "8..1e5 RK4 steps");
    c.fit.periodicity_weight = r.real(f["periodicity_weight"], "control.fit.periodicity_weight", c.fit.periodicity_weight, "a weight > 0");
    r.require(std::isfinite(c.fit.periodicity_weight) && c.fit.periodicity_weight > 0, f["periodicity_weight"], "control.fit.periodicity_weight",
              "a weight > 0");
    c.fit.effort_bound = r.real(f["effort_bound"], "control.fit.effort_bound", c.fit.effort_bound, "a force >= 0");
    r.require(std::isfinite(c.fit.effort_bound) && c.fit.effort_bound >= 0, f["effort_bound"], "control.fit.effort_bound", "a force >= 0 (0: none)");
    c.fit.effort_weight = r.real(f["effort_weight"], "control.fit.effort_weight", c.fit.effort_weight, "a weight >= 0");
    r.require(std::isfinite(c.fit.effort_weight) && c.fit.effort_weight >= 0, f["effort_weight"], "control.fit.effort_weight", "a weight >= 0");
    c.fit.max_iterations = r.integer(f["max_iterations"], "control.fit.max_iterations", c.fit.max_iterations, "an integer >= 1");
    r.require(c.fit.max_iterations >= 1, f["max_iterations"], "control.fit.max_iterations", "an integer >= 1");
  }
  if (const YAML::Node k = s["check"]; r.given(k)) {
    r.require_map(k, "control.check", {"periods", "measure_periods", "samples_per_period", "relative_tolerance", "divergence_bound"});
    c.check.periods = r.integer(k["periods"], "control.check.periods", c.check.periods, "an integer >= 2");
    r.require(c.check.periods >= 2 && c.check.periods <= 10000, k["periods"], "control.check.periods", "2..10000 periods");
    c.check.measure_periods = r.integer(k["measure_periods"], "control.check.measure_periods", c.check.measure_periods, "an integer >= 1");
    r.require(c.check.measure_periods >= 1 && c.check.measure_periods < c.check.periods, k["measure_periods"], "control.check.measure_periods",
              "1..periods-1");
    c.check.samples_per_period = r.integer(k["samples_per_period"], "control.check.samples_per_period", c.check.samples_per_period, "an integer >= 8");
    r.require(c.check.samples_per_period >= 8 && c.check.samples_per_period <= 10000, k["samples_per_period"], "control.check.samples_per_period",
              "8..10000");
    c.check.relative_tolerance = r.real(k["relative_tolerance"], "control.check.relative_tolerance", c.check.relative_tolerance, "a tolerance in (0, 1)");
    r.require(c.check.relative_tolerance > 0 && c.check.relative_tolerance < 1, k["relative_tolerance"], "control.check.relative_tolerance",
              "a tolerance in (0, 1)");
    c.check.divergence_bound = r.real(k["divergence_bound"], "control.check.divergence_bound", c.check.divergence_bound, "a bound > 0 (output units)");
    r.require(std::isfinite(c.check.divergence_bound) && c.check.divergence_bound > 0, k["divergence_bound"], "control.check.divergence_bound",
              "a bound > 0");
  }
  return c;
}

}  // namespace

ControlJobConfig parse_control_config(const fem::ConfigTree& config) {
  return fem::read_config(config, [&] { return read(config); });
}

}  // namespace ssmkit::cli
