#include "control_config.hpp"

#include "config_section.hpp"

#include <ssmkit/core/error.hpp>

#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cmath>
#include <set>

namespace ssmkit::cli {

ControlJobConfig parse_control_config(const std::string& yaml_text, const std::string& source) {
  YAML::Node root;
  try {
    root = YAML::Load(yaml_text);
  } catch (const YAML::ParserException& e) {
    throw Error(source + ": line " + std::to_string(e.mark.line + 1), "(unparsable)", std::string("valid YAML: ") + e.msg);
  }
  ControlJobConfig c;
  c.source = source;
  const YAML::Node node = root.IsMap() ? root["control"] : YAML::Node();
  if (!node.IsDefined() || node.IsNull())
    throw Error(source + ": control", "(missing)", "a control: section (apps/ssmkit/control_config.hpp lists its keys)");
  const Section s(node, "control", source,
                  {"actuator", "feedback_displacements", "feedback_velocities", "tracked", "master_modes", "ssm_order",
                   "parametric_order", "modes", "threads", "damping_ratio", "law", "reference", "fit", "check"});
  const auto name_list = [&](const char* key, std::vector<std::string> fallback) {
    auto v = s.get(key, fallback, "a list of output names of the model, e.g. [tip_w]");
    s.require(std::all_of(v.begin(), v.end(), [](const std::string& n) { return !n.empty(); }), key, "non-empty output names");
    return v;
  };
  c.actuator = s.get("actuator", c.actuator, "the name of an actuator of the model");
  s.require(!c.actuator.empty(), "actuator", "the name of an actuator of the model (the law's input)");
  c.feedback_displacements = name_list("feedback_displacements", {});
  c.feedback_velocities = name_list("feedback_velocities", {});
  s.require(!c.feedback_displacements.empty() || !c.feedback_velocities.empty(), "feedback_displacements",
            "at least one fed-back output (feedback_displacements or feedback_velocities)");
  c.tracked = s.get("tracked", c.tracked, "the name of an output of the model");
  s.require(!c.tracked.empty(), "tracked", "the name of the output that tracks the reference");
  c.master_modes = s.get("master_modes", c.master_modes, "a list of mode numbers, e.g. [1]");
  s.require(!c.master_modes.empty() && c.master_modes.size() <= 2 &&
                std::all_of(c.master_modes.begin(), c.master_modes.end(), [](int m) { return m >= 1; }),
            "master_modes", "one or two mode numbers >= 1 (a 2-D or 4-D ROM: shooting handles up to 4)");
  c.ssm_order = s.get("ssm_order", c.ssm_order, "an integer 1..25");
  s.require(c.ssm_order >= 1 && c.ssm_order <= 25, "ssm_order", "an integer 1..25");
  c.parametric_order = s.get("parametric_order", c.parametric_order, "an integer >= 0");
  s.require(c.parametric_order >= 0 && c.parametric_order < c.ssm_order, "parametric_order", "0..ssm_order-1");
  c.modes = s.get("modes", c.modes, "a number of modes >= 1");
  s.require(c.modes >= 1, "modes", "a number of modes >= 1");
  c.threads = s.get("threads", c.threads, "0 (the machine's threads) or a number of threads");
  s.require(c.threads >= 0 && c.threads <= 256, "threads", "0 (the machine's threads) .. 256");
  c.damping_ratio = s.get("damping_ratio", c.damping_ratio, "a damping ratio in [0, 1)");
  s.require(std::isfinite(c.damping_ratio) && c.damping_ratio >= 0 && c.damping_ratio < 1, "damping_ratio", "a damping ratio in [0, 1)");
  s.require(c.damping_ratio == 0 || !c.feedback_velocities.empty(), "damping_ratio",
            "0 without a fed-back velocity (the damping gain multiplies the first of feedback_velocities)");

  if (s.has("law")) {
    const Section l(s["law"], "control.law", source, {"frequency", "taylor_order", "harmonics", "fit_gains", "gain_regularization"});
    c.law.frequency = l.get("frequency", c.law.frequency, "a multiple of the first master's frequency (0: the reference's)");
    l.require(std::isfinite(c.law.frequency) && c.law.frequency >= 0, "frequency", ">= 0 (0: the reference's)");
    c.law.taylor_order = l.get("taylor_order", c.law.taylor_order, "an integer 0..8");
    l.require(c.law.taylor_order >= 0 && c.law.taylor_order <= 8, "taylor_order", "an integer 0..8");
    c.law.harmonics = l.get("harmonics", c.law.harmonics, "a list of harmonics, e.g. [0, 1]");
    const std::set<int> distinct(c.law.harmonics.begin(), c.law.harmonics.end());
    l.require(!c.law.harmonics.empty() && distinct.size() == c.law.harmonics.size() &&
                  std::all_of(c.law.harmonics.begin(), c.law.harmonics.end(), [](int h) { return h >= 0 && h <= 16; }),
              "harmonics", "distinct harmonics in 0..16");
    c.law.fit_gains = l.get("fit_gains", c.law.fit_gains, "true or false");
    c.law.gain_regularization = l.get("gain_regularization", c.law.gain_regularization, "a weight >= 0");
    l.require(std::isfinite(c.law.gain_regularization) && c.law.gain_regularization >= 0, "gain_regularization", "a weight >= 0");
  }
  if (s.has("reference")) {
    const Section r(s["reference"], "control.reference", source, {"frequency", "amplitudes"});
    c.reference.frequency = r.get("frequency", c.reference.frequency, "a multiple of the first master's frequency");
    r.require(std::isfinite(c.reference.frequency) && c.reference.frequency > 0, "frequency", "> 0 (multiples of w_1)");
    c.reference.amplitudes = r.get("amplitudes", c.reference.amplitudes, "a list of amplitudes (output units)");
    r.require(!c.reference.amplitudes.empty() && std::all_of(c.reference.amplitudes.begin(), c.reference.amplitudes.end(),
                                                             [](double a) { return std::isfinite(a) && a > 0; }),
              "amplitudes", "a non-empty list of amplitudes > 0 (output units), small to large");
  }
  if (c.law.frequency > 0 && std::abs(c.law.frequency - c.reference.frequency) > 1e-12 * c.reference.frequency)
    throw Error(source + ": control.law.frequency", to_display(c.law.frequency),
                "the reference's frequency " + to_display(c.reference.frequency) +
                    " (x w_1) or 0: a law of another period cannot track the reference");
  if (s.has("fit")) {
    const Section f(s["fit"], "control.fit", source, {"steps_per_period", "periodicity_weight", "effort_bound", "effort_weight", "max_iterations"});
    c.fit.steps_per_period = f.get("steps_per_period", c.fit.steps_per_period, "an integer >= 8");
    f.require(c.fit.steps_per_period >= 8 && c.fit.steps_per_period <= 100000, "steps_per_period", "8..1e5 RK4 steps");
    c.fit.periodicity_weight = f.get("periodicity_weight", c.fit.periodicity_weight, "a weight > 0");
    f.require(std::isfinite(c.fit.periodicity_weight) && c.fit.periodicity_weight > 0, "periodicity_weight", "a weight > 0");
    c.fit.effort_bound = f.get("effort_bound", c.fit.effort_bound, "a force >= 0");
    f.require(std::isfinite(c.fit.effort_bound) && c.fit.effort_bound >= 0, "effort_bound", "a force >= 0 (0: none)");
    c.fit.effort_weight = f.get("effort_weight", c.fit.effort_weight, "a weight >= 0");
    f.require(std::isfinite(c.fit.effort_weight) && c.fit.effort_weight >= 0, "effort_weight", "a weight >= 0");
    c.fit.max_iterations = f.get("max_iterations", c.fit.max_iterations, "an integer >= 1");
    f.require(c.fit.max_iterations >= 1, "max_iterations", "an integer >= 1");
  }
  if (s.has("check")) {
    const Section k(s["check"], "control.check", source,
                    {"periods", "measure_periods", "samples_per_period", "relative_tolerance", "divergence_bound"});
    c.check.periods = k.get("periods", c.check.periods, "an integer >= 2");
    k.require(c.check.periods >= 2 && c.check.periods <= 10000, "periods", "2..10000 periods");
    c.check.measure_periods = k.get("measure_periods", c.check.measure_periods, "an integer >= 1");
    k.require(c.check.measure_periods >= 1 && c.check.measure_periods < c.check.periods, "measure_periods", "1..periods-1");
    c.check.samples_per_period = k.get("samples_per_period", c.check.samples_per_period, "an integer >= 8");
    k.require(c.check.samples_per_period >= 8 && c.check.samples_per_period <= 10000, "samples_per_period", "8..10000");
    c.check.relative_tolerance = k.get("relative_tolerance", c.check.relative_tolerance, "a tolerance in (0, 1)");
    k.require(c.check.relative_tolerance > 0 && c.check.relative_tolerance < 1, "relative_tolerance", "a tolerance in (0, 1)");
    c.check.divergence_bound = k.get("divergence_bound", c.check.divergence_bound, "a bound > 0 (output units)");
    k.require(std::isfinite(c.check.divergence_bound) && c.check.divergence_bound > 0, "divergence_bound", "a bound > 0");
  }
  return c;
}

}  // namespace ssmkit::cli
