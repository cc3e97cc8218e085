// `ssmkit control` and the design/check sweep of `ssmkit run` (control_job.hpp): parse the config,
// run the control study (control::tracking_study, after the SSM study's spectrum and SSM:
// ssmkit/control/study.hpp), write results.json, sweep.csv, tracking.csv and the PNG plots.
#include "control_job.hpp"

#include "command.hpp"
#include "control_config.hpp"
#include "model_source.hpp"
#include "output_files.hpp"
#include "pendulum_job.hpp"
#include "report_values.hpp"
#include "ssm_setup.hpp"

#include <ssmkit/control/study.hpp>
#include <ssmkit/fem/model_config.hpp>
#include <ssmkit/ssm/study.hpp>

#include <fmt/format.h>

#include <filesystem>
#include <iostream>

namespace ssmkit::cli {

namespace fs = std::filesystem;
using nlohmann::json;

json run_control_job(const ControlJobArguments& args, std::ostream& log, std::ostream& table) {
  const auto t_start = Clock::now();
  const auto say = [&log](const std::string& line) { log << "ssmkit control: " << line << std::endl; };
  const fs::path out = args.out;
  check_output_folder(out);
  OutputRecord record(out);

  // ---- configuration ----------------------------------------------------------------------------
  const bool embedded = args.config.empty();
  const std::string source = embedded ? "(embedded default = data/configs/vonkarman-beam-control.yaml)" : args.config;
  const fem::ConfigTree config = embedded ? fem::parse_config(std::string(default_control_config()), source, args.overrides)
                                          : fem::load_config(args.config, args.overrides);
  const ControlJobConfig cfg = parse_control_config(config);
  const std::string where = source + ": control";

  // ---- model and ports ----------------------------------------------------------------------------
  fem::BuildOptions build;
  build.check_positive_definite = false;  // the eigen solver factorises K and reports a singular one
  const ModelSource model(config, build);
  const MechanicalSystem& sys = model.system();
  say(fmt::format("{} ({}): {} free DOF, nnz(K) = {}", model.description(), source, sys.dof(), sys.K.nonZeros()));
  control::TrackingStudyOptions options;
  options.ports.actuator = index_of_name(sys.actuator_names, cfg.actuator, where + ".actuator", "an actuator");
  for (const auto& name : cfg.feedback_displacements)
    options.ports.feedback_displacements.push_back(index_of_name(sys.output_names, name, where + ".feedback_displacements", "an output"));
  for (const auto& name : cfg.feedback_velocities)
    options.ports.feedback_velocities.push_back(index_of_name(sys.output_names, name, where + ".feedback_velocities", "an output"));
  options.ports.tracked = index_of_name(sys.output_names, cfg.tracked, where + ".tracked", "an output");
  options.spectrum.order = cfg.ssm_order;
  options.spectrum.count = cfg.modes;
  options.spectrum.master_modes.clear();
  for (int m : cfg.master_modes) options.spectrum.master_modes.push_back(m - 1);
  options.ssm.threads = cfg.threads;
  options.law.frequency = cfg.law_frequency();
  options.law.taylor_order = cfg.law.taylor_order;
  options.law.harmonics = cfg.law.harmonics;
  options.law.fit_gains = cfg.law.fit_gains;
  options.law.gain_regularization = cfg.law.gain_regularization;
  options.law.damping_ratio = cfg.damping_ratio;
  options.roms.parametric_order = cfg.parametric_order;
  options.sweep.amplitudes = cfg.reference.amplitudes;
  options.sweep.fit = {cfg.fit.steps_per_period, cfg.fit.periodicity_weight, cfg.fit.effort_bound, cfg.fit.effort_weight,
                       cfg.fit.max_iterations};
  options.sweep.check.periods = cfg.check.periods;
  options.sweep.check.measure_periods = cfg.check.measure_periods;
  options.sweep.check.samples_per_period = cfg.check.samples_per_period;
  options.sweep.check.relative_tolerance = cfg.check.relative_tolerance;
  options.sweep.check.divergence_bound = cfg.check.divergence_bound;
  options.where = where;
  options.progress = say;
  options.checkpoint = [&record](const std::string& next) { record.checkpoint(next); };
  const std::unique_ptr<control::TrackingStudy> study = control::tracking_study(sys, options);
  const control::TrackingSweep& sweep = study->sweep;

  // ---- files ---------------------------------------------------------------------------------------
  json results;
  results["config"] = source;
  results["overrides"] = args.overrides;
  results["dof"] = sys.dof();
  results["nnz"] = sys.K.nonZeros();
  results["element"] = model.element();
  results["ssm_order"] = cfg.ssm_order;
  results["master_modes"] = cfg.master_modes;
  results["timings"] = {{"assembly_s", model.setup_seconds()}, {"spectrum_s", study->spectrum.seconds}, {"ssm_s", study->ssm.seconds}};
  // Each stage's keys merged in (objects key by key: timings).
  for (const std::string& part : study->json_parts()) results.update(json::parse(part), true);
  record.write("sweep.csv", sweep.sweep_csv());
  record.write("tracking.csv", sweep.tracking_csv());
  results["tracking_csv"] = {{"file", "tracking.csv"}, {"reference_amplitude", sweep.cases.back().amplitude}};
  results["timings"]["total_s"] = seconds_since(t_start);
  results["peak_rss_mb"] = peak_rss_mb();
  record.write("results.json", results.dump(2) + "\n");

  // ---- the summary table (failures by their status, never as numbers) -----------------------------
  table << fmt::format("{:>12}  {:>18}  {:>18}  {:>14}  {:>14}\n", "A (m)", "SSM design RMSE", "linear design RMSE", "SSM peak |u|",
                       "linear peak |u|");
  const auto cell = [](const control::TrackingDesign& d) {
    return d.status == "ok" ? fmt::format("{:.3g} %", 100 * d.performance.relative_rmse) : d.status;
  };
  const auto peak = [](const control::TrackingDesign& d) {
    return d.status == "ok" ? fmt::format("{:.4g}", d.performance.peak_control) : std::string("-");
  };
  for (const control::TrackingCase& c : sweep.cases)
    table << fmt::format("{:>12.4g}  {:>18}  {:>18}  {:>14}  {:>14}\n", c.amplitude, cell(c.ssm), cell(c.linear), peak(c.ssm),
                         peak(c.linear));
  table << fmt::format("(full-model tracking RMSE after {} periods from rest, over the last {}; relative to A; SSM ROM: {})\n",
                       cfg.check.periods - cfg.check.measure_periods, cfg.check.measure_periods, control::TrackingRoms::ssm_rom_name);
  if (args.plots && pendulum::run_plot_script({out.string()}, log, "plot_control.py")) {
    record.add("tracking.png");
    record.add("error_vs_amplitude.png");
  }
  say(fmt::format("wrote {} (results.json, sweep.csv, tracking.csv{}) in {:.1f} s", out.string(), args.plots ? ", PNG" : "",
                  seconds_since(t_start)));
  return results;
}

namespace {

void setup_control(CLI::App& app) {
  auto args = std::make_shared<ControlJobArguments>();
  auto* cmd = app.add_subcommand("control", "periodic tracking control of a finite-element model: SSM vs linear-ROM design, full-model check");
  cmd->add_option("config", args->config, "model YAML with a control section, e.g. data/configs/vonkarman-beam-control.yaml")->required();
  cmd->add_option("--set", args->overrides, "override a config key, e.g. --set mesh.elements=60 --set control.reference.amplitudes=[0.01] (repeatable)");
  cmd->add_option("--out", args->out, "output folder (results.json, CSV, PNG)")->capture_default_str();
  cmd->add_flag("!--no-plots", args->plots, "skip the PNG plots");
  cmd->callback([args] { run_control_job(*args, std::cerr, std::cout); });
}

const bool registered = register_command({"control", "periodic control of a finite-element model through its SSM", &setup_control});

}  // namespace
}  // namespace ssmkit::cli
