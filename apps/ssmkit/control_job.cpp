// `ssmkit control` and the design/check sweep of `ssmkit run` (control_job.hpp). The app parses,
// calls one library function per stage and writes files; the mathematics lives in control/, ssm/.
#include "control_job.hpp"

#include "command.hpp"
#include "control_config.hpp"
#include "model_source.hpp"
#include "output_files.hpp"
#include "pendulum_job.hpp"
#include "report_values.hpp"
#include "ssm_setup.hpp"

#include <ssmkit/control/design_steps.hpp>
#include <ssmkit/control/linear_modal_model.hpp>
#include <ssmkit/control/mechanical_closed_loop.hpp>
#include <ssmkit/control/periodic_tracking_fit.hpp>
#include <ssmkit/core/error.hpp>
#include <ssmkit/fem/model_config.hpp>
#include <ssmkit/ssm/mechanical_control.hpp>
#include <ssmkit/ssm/mechanical_ssm.hpp>
#include <ssmkit/ssm/study.hpp>

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <exception>
#include <filesystem>
#include <iostream>
#include <limits>
#include <mutex>
#include <numbers>
#include <optional>
#include <thread>

namespace ssmkit::cli {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;
using Sparse = Eigen::SparseMatrix<double>;

// ---- the SSM ROM ---------------------------------------------------------------------------------
using SsmRom = ssm::MechanicalControlledModel;
constexpr const char* kSsmRom = "ssm::MechanicalControlledModel";
SsmRom build_ssm_rom(ssm::MechanicalSsmBuilder& builder, const ssm::MechanicalSsm& autonomous, const control::PeriodicFeedbackLaw& law,
                     const ssm::MechanicalControlPorts& ports, int parametric_order, const Progress& say) {
  ssm::ParametricPartOptions po;
  po.order = parametric_order;
  po.progress = say;
  return ssm::controlled_model(builder, autonomous, law, ports, po);
}

Sparse rows_of(const Sparse& outputs, const std::vector<int>& rows, Eigen::Index total_rows, Eigen::Index first_row) {
  std::vector<Eigen::Triplet<double>> t;
  const Sparse by_row = Sparse(outputs.transpose());  // column r of by_row = output row r
  for (std::size_t i = 0; i < rows.size(); ++i)
    for (Sparse::InnerIterator it(by_row, rows[i]); it; ++it)
      t.emplace_back(first_row + static_cast<Eigen::Index>(i), it.row(), it.value());
  Sparse s(total_rows, outputs.cols());
  s.setFromTriplets(t.begin(), t.end());
  return s;
}

/// One design (one ROM, one amplitude): the fit and its full-model check.
struct Design {
  control::PeriodicTrackingResult fit;
  bool fitted = false;                // the fit converged
  bool checked = false;               // the full model ran to the end, bounded
  std::string status = "not run";     // ok | fit failed | diverged | check failed
  std::string message;
  control::LoopPerformance performance;
  control::MechanicalClosedLoopResult run;
  double fit_s = 0, check_s = 0;
};

/// The fit of one design on its ROM (the full-model check follows, check_design).
template <class Model>
Design fit_design(const Model& rom, const control::PeriodicFeedbackLaw& law, const control::PeriodicReference& reference,
                  const control::PeriodicTrackingOptions& options, const std::string& label, const Progress& say) {
  Design d;
  const auto t0 = Clock::now();
  d.fit = control::fit_periodic_tracking(rom, law, reference, options);
  d.fit_s = seconds_since(t0);
  const auto& s = d.fit.summary;
  d.fitted = s.converged;
  say(fmt::format("  {} fit: {} in {} iterations, {:.3f} s; ROM RMSE {:.3g} % of A, peak |u| {:.4g}, orbit {}", label,
                  s.converged ? "converged" : "FAILED (" + s.message + ")", s.iterations, d.fit_s, 100 * s.relative_rmse,
                  s.max_control, s.stable ? "stable" : (s.orbit_converged ? "UNSTABLE" : "not found by shooting")));
  if (!d.fitted) {
    d.status = "fit failed";
    d.message = s.message;
  }
  return d;
}

/// The full model in closed loop from rest with a fitted design; tracking after the transient.
void check_design(Design& d, const control::PeriodicFeedbackLaw& law, const control::PeriodicReference& reference,
                  const control::MechanicalLoop& loop, const ControlJobConfig& cfg, const std::string& label, const Progress& say) {
  if (!d.fitted) return;
  const double T = 2 * std::numbers::pi / law.omega;
  const int n = cfg.check.periods * cfg.check.samples_per_period;
  const Eigen::VectorXd times = Eigen::VectorXd::LinSpaced(n + 1, 0.0, cfg.check.periods * T);
  control::MechanicalClosedLoopOptions lo;
  lo.relative_tolerance = cfg.check.relative_tolerance;
  // Errors are judged against A: absolute tolerances rtol A on displacements and rotations and
  // rtol A Omega on velocities (MechanicalClosedLoopOptions.displacement_scale) keep every component
  // (tip ~ A, rotations ~ A / L, the slaved membrane motion ~ A^2 / L) accurate to ~rtol of the tracked scale.
  lo.displacement_scale = reference.cosines().cwiseAbs().maxCoeff();
  lo.divergence_bound = cfg.check.divergence_bound;
  const int dofs = static_cast<int>(loop.plant.dof());
  lo.progress_interval = 5 * T;
  lo.progress = [&say, &label, dofs](const ssmkit::OdeProgress& p) { say("    " + label + " design, full model: " + control::progress_line(p, dofs)); };
  const Eigen::VectorXd rest = Eigen::VectorXd::Zero(dofs);
  say(fmt::format("  {} design on the full model: {} periods from rest ...", label, cfg.check.periods));
  const auto t1 = Clock::now();
  d.run = control::simulate_mechanical_closed_loop(loop, law, d.fit.coefficients, rest, rest, times, lo);
  d.check_s = seconds_since(t1);
  if (!d.run.summary.success) {
    d.status = d.run.summary.diverged ? "diverged" : "check failed";
    d.message = d.run.summary.message;
    say(fmt::format("  {} design on the full model: {} at t = {:.4g} s ({}; {:.1f} s)", label, d.status, d.run.summary.reached_time,
                    d.message, d.check_s));
    return;
  }
  d.checked = true;
  d.status = "ok";
  d.performance = control::loop_performance(d.run, reference, 0, (cfg.check.periods - cfg.check.measure_periods) * T);
  say(fmt::format("  {} design on the full model: tracking RMSE {:.3g} % of A, peak |u| {:.4g} ({} steps, {} factorisations, {:.1f} s)",
                  label, 100 * d.performance.relative_rmse, d.performance.peak_control, d.run.summary.steps,
                  d.run.summary.factorizations, d.check_s));
}

/// Both designs' full-model checks, on two threads when the machine has two cores (each run is
/// one CVODE integration with its own factorisations; the plant is shared read-only).
void check_both(Design& a, const std::string& label_a, Design& b, const std::string& label_b, const control::PeriodicFeedbackLaw& law,
                const control::PeriodicReference& reference, const control::MechanicalLoop& loop, const ControlJobConfig& cfg,
                const Progress& say) {
  std::mutex lines;
  const Progress locked = [&](const std::string& line) {
    std::lock_guard<std::mutex> lock(lines);
    say(line);
  };
  if (std::thread::hardware_concurrency() < 2 || !a.fitted || !b.fitted) {
    check_design(a, law, reference, loop, cfg, label_a, locked);
    check_design(b, law, reference, loop, cfg, label_b, locked);
    return;
  }
  std::exception_ptr error;
  std::thread other([&] {
    try {
      check_design(b, law, reference, loop, cfg, label_b, locked);
    } catch (...) {
      error = std::current_exception();
    }
  });
  try {
    check_design(a, law, reference, loop, cfg, label_a, locked);
  } catch (...) {
    other.join();
    throw;
  }
  other.join();
  if (error) std::rethrow_exception(error);
}

json design_json(const Design& d, const control::PeriodicFeedbackLaw& law) {
  const auto& s = d.fit.summary;
  json coefficients = json::object();
  for (int k = 0; k < law.parameter_count(); ++k) coefficients[law.coefficient_name(k)] = d.fit.coefficients[k];
  json j = {{"status", d.status},
            {"message", d.message},
            {"fit",
             {{"converged", s.converged}, {"message", s.message}, {"termination", s.termination}, {"iterations", s.iterations},
              {"rom_relative_rmse", s.relative_rmse}, {"periodicity_defect", s.periodicity_defect}, {"max_control", s.max_control},
              {"rms_control", s.rms_control}, {"effort_within_bound", s.effort_within_bound}, {"orbit_stable", s.stable},
              {"max_floquet_modulus", s.max_floquet_modulus}, {"seconds", d.fit_s}}},
            {"coefficients", d.fitted ? json(std::vector<double>(d.fit.coefficients.data(), d.fit.coefficients.data() + d.fit.coefficients.size()))
                                      : json(nullptr)},
            {"coefficients_by_name", d.fitted ? coefficients : json(nullptr)},
            {"orbit_start", std::vector<double>(d.fit.initial_state.data(), d.fit.initial_state.data() + d.fit.initial_state.size())}};
  if (d.fitted)
    j["full_model"] = {{"success", d.run.summary.success}, {"diverged", d.run.summary.diverged}, {"message", d.run.summary.message},
                       {"reached_time", d.run.summary.reached_time}, {"steps", d.run.summary.steps},
                       {"factorizations", d.run.summary.factorizations}, {"seconds", d.check_s}};
  if (d.checked)
    j["full_model"].update({{"rmse", d.performance.rmse}, {"relative_rmse", d.performance.relative_rmse},
                            {"max_error", d.performance.max_error}, {"peak_control", d.performance.peak_control},
                            {"settling_time", std::isfinite(d.performance.settling_time) ? json(d.performance.settling_time) : json(nullptr)}});
  return j;
}

json number_or_null(bool ok, double value) { return ok ? json(value) : json(nullptr); }

}  // namespace

json run_control_job(const ControlJobArguments& args, std::ostream& log, std::ostream& table) {
  const auto t_start = Clock::now();
  const auto say = [&log](const std::string& line) { log << "ssmkit control: " << line << std::endl; };
  const fs::path out = args.out;
  check_output_folder(out);
  OutputRecord record(out);
  json timings = json::object();

  // ---- configuration ----------------------------------------------------------------------------
  const bool embedded = args.config.empty();
  const std::string source = embedded ? "(embedded default = data/configs/vonkarman-beam-control.yaml)" : args.config;
  const std::string raw = embedded ? std::string(default_control_config()) : fem::read_config_text(args.config);
  const std::string text = fem::apply_config_overrides(raw, source, args.overrides);
  const ControlJobConfig cfg = parse_control_config(text, source);

  // ---- model --------------------------------------------------------------------------------------
  fem::BuildOptions build;
  build.check_positive_definite = false;  // the eigen solver factorises K and reports a singular one
  const ModelSource model(raw, source, args.overrides, build);
  const MechanicalSystem& sys = model.system();
  const Eigen::Index N = sys.dof();
  timings["assembly_s"] = model.setup_seconds();
  say(fmt::format("{} ({}): {} free DOF, nnz(K) = {}", model.description(), source, N, sys.K.nonZeros()));
  const int actuator = index_of_name(sys.actuator_names, cfg.actuator, source + ": control.actuator", "an actuator");
  std::vector<int> yd, yv;
  for (const auto& name : cfg.feedback_displacements)
    yd.push_back(index_of_name(sys.output_names, name, source + ": control.feedback_displacements", "an output"));
  for (const auto& name : cfg.feedback_velocities)
    yv.push_back(index_of_name(sys.output_names, name, source + ": control.feedback_velocities", "an output"));
  const int tracked = index_of_name(sys.output_names, cfg.tracked, source + ": control.tracked", "an output");
  const int o = static_cast<int>(yd.size() + yv.size());
  ssm::MechanicalControlPorts ports;
  ports.inputs = sys.actuators.col(actuator);
  ports.Hx = rows_of(sys.outputs, yd, o, 0);
  ports.Hv = rows_of(sys.outputs, yv, o, static_cast<Eigen::Index>(yd.size()));
  ports.Ox = rows_of(sys.outputs, {tracked}, 1, 0);
  require(ports.inputs.cwiseAbs().maxCoeff() > 0, source + ": control.actuator", cfg.actuator, "an actuator with a nonzero load");

  // ---- spectrum -----------------------------------------------------------------------------------
  record.checkpoint("the spectrum");
  ssm::SpectrumForOrderOptions so;
  so.order = cfg.ssm_order;
  so.count = cfg.modes;
  so.master_modes.clear();
  for (int m : cfg.master_modes) so.master_modes.push_back(m - 1);
  so.where = source + ": control";
  so.progress = say;
  const ssm::StudySpectrum study_spectrum = ssm::spectrum_for_order(sys, so);
  const ssm::MechanicalSpectrum& spectrum = study_spectrum.spectrum;
  const std::vector<int>& master_modes = study_spectrum.master_modes;
  timings["spectrum_s"] = study_spectrum.seconds;
  const double w1 = spectrum.frequencies(master_modes.front());
  say(fmt::format("{} modes, {:.6g} .. {:.6g} rad/s in {:.2f} s (assembly {:.2f} s); first master w = {:.6g} rad/s, zeta = {:.3g}",
                  spectrum.mode_count(), spectrum.frequencies(0), spectrum.frequencies(spectrum.mode_count() - 1),
                  study_spectrum.seconds, model.setup_seconds(), w1, spectrum.damping_ratios(master_modes.front())));

  // ---- the autonomous SSM -------------------------------------------------------------------------
  record.checkpoint("the SSM");
  ssm::MechanicalSsmOptions mo;
  mo.order = cfg.ssm_order;
  mo.threads = cfg.threads;
  mo.progress = say;
  const ssm::SsmStudy study = ssm::study_ssm(sys, study_spectrum, mo);
  ssm::MechanicalSsmBuilder& builder = *study.builder;
  const ssm::MechanicalSsm& autonomous = study.ssm;
  const std::vector<int>& master = study_spectrum.master;
  timings["ssm_s"] = study.seconds;
  const ShiftedSolverStats ssm_work = builder.solver_stats();
  say(fmt::format("SSM of order {} in {:.2f} s", cfg.ssm_order, study.seconds));

  // ---- the law and the two ROMs -------------------------------------------------------------------
  const double omega = cfg.law_frequency() * w1;
  control::TaylorFourierFamily family;
  family.taylor_order = cfg.law.taylor_order;
  family.harmonics = cfg.law.harmonics;
  family.inputs = 1;
  family.outputs = o;
  const control::PeriodicFeedbackLaw law = control::PeriodicFeedbackLaw::taylor_fourier(omega, family);
  Eigen::VectorXd start = Eigen::VectorXd::Zero(law.parameter_count());
  std::vector<int> fixed, regularized;
  int gain_index = -1;
  double gain = 0;
  if (cfg.damping_ratio > 0) {
    std::vector<int> powers(static_cast<std::size_t>(o), 0);
    powers[yd.size()] = 1;  // the first fed-back velocity
    for (std::size_t q = 0; q < law.terms.size(); ++q)
      if (law.terms[q].output_powers == powers && law.terms[q].harmonic == 0) gain_index = static_cast<int>(q);
    require(gain_index >= 0, source + ": control.damping_ratio", cfg.damping_ratio,
            "a law with a constant term on the velocity (control.law.taylor_order >= 1 and harmonic 0 in control.law.harmonics)");
    const Eigen::VectorXd hv = Eigen::VectorXd(Sparse(ports.Hv.row(static_cast<Eigen::Index>(yd.size()))).transpose());
    gain = control::modal_damping_gain(spectrum, master_modes.front(), ports.inputs.col(0), hv, cfg.damping_ratio);
    say(fmt::format("velocity gain {:.6g} ({}) from the modal formula: closed-loop damping ratio {:g} of mode {} (fixed, not fitted)",
                    gain, law.coefficient_name(gain_index), cfg.damping_ratio, cfg.master_modes.front()));
  }
  for (int q : law.gain_indices()) {
    if (q == gain_index) continue;
    if (!cfg.law.fit_gains) fixed.push_back(q);
    else regularized.push_back(q);
  }
  if (gain_index >= 0) {
    start[gain_index] = gain;
    fixed.push_back(gain_index);
  }
  say(fmt::format("law: {} coefficients ({} fitted), Omega = {:.6g} rad/s = {:g} w_1", law.parameter_count(),
                  law.parameter_count() - static_cast<int>(fixed.size()), omega, cfg.law_frequency()));

  record.checkpoint("the reduced models");
  const auto t_rom = Clock::now();
  const control::LinearModalModel linear = control::linear_modal_model(spectrum, master, law, ports);
  timings["linear_rom_s"] = seconds_since(t_rom);
  const auto t_ssm_rom = Clock::now();
  const SsmRom ssm_rom = build_ssm_rom(builder, autonomous, law, ports, cfg.parametric_order, say);
  timings["ssm_rom_s"] = seconds_since(t_ssm_rom);
  const ShiftedSolverStats eps_work = builder.solver_stats().since(ssm_work);
  say(fmt::format("ROMs: linear modal ({}-D), SSM ROM = {} ({}-D)", linear.dimension(), kSsmRom, ssm_rom.dimension()));

  // ---- the full model's loop ----------------------------------------------------------------------
  control::MechanicalLoop loop;
  loop.plant = MechanicalOde::of(sys);  // the linear force through B, as in the SSM (0.27 % on omega_1 at 10^4 beam DOF)
  loop.actuators = {control::Actuator::distributed(ports.inputs.col(0), cfg.actuator)};
  loop.feedback.displacement = ports.Hx;
  loop.feedback.velocity = ports.Hv;
  loop.observed.displacement = ports.Ox;

  // ---- the sweep ----------------------------------------------------------------------------------
  std::vector<double> amplitudes = cfg.reference.amplitudes;
  std::sort(amplitudes.begin(), amplitudes.end());
  control::PeriodicTrackingOptions fo;
  fo.tracked_row = o;  // [y; observed]: the observed tracked output
  fo.steps_per_period = cfg.fit.steps_per_period;
  fo.periodicity_weight = cfg.fit.periodicity_weight;
  fo.effort_bound = cfg.fit.effort_bound;
  fo.effort_weight = cfg.fit.effort_weight;
  fo.max_iterations = cfg.fit.max_iterations;
  fo.fixed_coefficients = fixed;
  fo.regularized_coefficients = regularized;
  fo.gain_regularization = cfg.law.fit_gains ? cfg.law.gain_regularization : 0.0;

  json cases = json::array(), rmse_ssm = json::array(), rmse_lin = json::array(), coefficients = json::array();
  json fit_times = json::array(), check_times = json::array();
  std::vector<std::vector<double>> sweep_rows;
  std::optional<Design> top_ssm, top_lin;
  const double mode_phi_b = ports.inputs.col(0).dot(spectrum.modes.col(master_modes.front()));
  const double mode_phi_h = Eigen::VectorXd(Sparse(ports.Ox.row(0)).transpose()).dot(spectrum.modes.col(master_modes.front()));
  for (std::size_t i = 0; i < amplitudes.size(); ++i) {
    const double A = amplitudes[i];
    record.checkpoint(fmt::format("the designs for A = {:g}", A));
    say(fmt::format("amplitude {}/{}: z*(t) = {:g} cos({:.6g} t)", i + 1, amplitudes.size(), A, omega));
    const control::PeriodicReference reference(omega, 0.0, Eigen::VectorXd::Constant(1, A), Eigen::VectorXd::Zero(1));
    // Start: the feedforward of the first mode's linear closed loop (mode's output dynamics).
    control::PeriodicTrackingOptions lo = fo;
    lo.initial_coefficients = start;
    const double coupling = mode_phi_b * mode_phi_h;
    if (coupling > 0) {
      const double m = 1 / coupling, zeta = cfg.damping_ratio > 0 ? cfg.damping_ratio : spectrum.damping_ratios(master_modes.front());
      Eigen::VectorXd ff = control::feedforward_guess(law, {m, 2 * zeta * w1 * m, w1 * w1 * m}, reference);
      if (gain_index >= 0) ff[gain_index] = gain;
      lo.initial_coefficients = ff;
    }
    Design lin = fit_design(linear, law, reference, lo, "linear ROM", say);
    control::PeriodicTrackingOptions ss = fo;
    ss.initial_coefficients = lin.fit.coefficients;  // the linear design is the SSM fit's start
    if (lin.fit.initial_state.size() == ssm_rom.dimension()) ss.initial_state = lin.fit.initial_state;
    Design ssm_design = fit_design(ssm_rom, law, reference, ss, "SSM ROM", say);
    check_both(ssm_design, "SSM ROM", lin, "linear ROM", law, reference, loop, cfg, say);

    cases.push_back({{"reference_amplitude", A}, {"ssm", design_json(ssm_design, law)}, {"linear", design_json(lin, law)}});
    rmse_ssm.push_back(number_or_null(ssm_design.checked, ssm_design.performance.relative_rmse));
    rmse_lin.push_back(number_or_null(lin.checked, lin.performance.relative_rmse));
    coefficients.push_back({{"ssm", design_json(ssm_design, law)["coefficients"]}, {"linear", design_json(lin, law)["coefficients"]}});
    fit_times.push_back({{"ssm", ssm_design.fit_s}, {"linear", lin.fit_s}});
    check_times.push_back({{"ssm", ssm_design.check_s}, {"linear", lin.check_s}});
    const double nan = std::numeric_limits<double>::quiet_NaN();
    sweep_rows.push_back({A, ssm_design.checked ? ssm_design.performance.relative_rmse : nan, lin.checked ? lin.performance.relative_rmse : nan,
                          ssm_design.checked ? ssm_design.performance.peak_control : nan, lin.checked ? lin.performance.peak_control : nan,
                          ssm_design.fitted ? ssm_design.fit.summary.relative_rmse : nan, lin.fitted ? lin.fit.summary.relative_rmse : nan,
                          ssm_design.checked ? 1.0 : 0.0, lin.checked ? 1.0 : 0.0});
    if (i + 1 == amplitudes.size()) {
      top_ssm = std::move(ssm_design);
      top_lin = std::move(lin);
    }
  }
  timings["fits_s"] = fit_times;
  timings["checks_s"] = check_times;

  // ---- files ---------------------------------------------------------------------------------------
  json results;
  results["config"] = source;
  results["overrides"] = args.overrides;
  results["dof"] = N;
  results["nnz"] = sys.K.nonZeros();
  const auto work_json = [](const ShiftedSolverStats& w) {
    return nlohmann::json{{"factorizations", w.factorizations}, {"solves", w.solves}, {"rhs_columns", w.rhs_columns},
                          {"factor_work_s", w.factor_seconds}, {"solve_work_s", w.solve_seconds}};
  };
  results["solver"] = {{"ssm", work_json(ssm_work)}, {"eps_part", work_json(eps_work)}};
  results["element"] = model.element();
  results["ssm_order"] = cfg.ssm_order;
  results["parametric_order"] = cfg.parametric_order;
  results["ssm_rom"] = kSsmRom;
  results["master_modes"] = cfg.master_modes;
  results["master_frequency_rad_s"] = w1;
  results["omega_rad_s"] = omega;
  results["law"] = {{"coefficients", law.parameter_count()}, {"taylor_order", cfg.law.taylor_order}, {"harmonics", cfg.law.harmonics},
                    {"outputs", o}, {"velocity_gain", gain}, {"velocity_gain_index", gain_index}, {"damping_ratio", cfg.damping_ratio},
                    {"fixed_coefficients", fixed}};
  json names = json::array();
  for (int k = 0; k < law.parameter_count(); ++k) names.push_back(law.coefficient_name(k));
  results["coefficient_names"] = names;
  results["reference_amplitude"] = amplitudes;
  results["rmse_rel_ssm"] = rmse_ssm;
  results["rmse_rel_linear"] = rmse_lin;
  results["control_coefficients"] = coefficients;
  results["cases"] = cases;
  std::string sweep = "reference_amplitude,rmse_rel_ssm,rmse_rel_linear,peak_control_ssm,peak_control_linear,rom_rmse_rel_ssm,"
                      "rom_rmse_rel_linear,checked_ssm,checked_linear\n";
  for (const auto& r : sweep_rows) {
    for (std::size_t k = 0; k < r.size(); ++k) sweep += (k ? "," : "") + (std::isnan(r[k]) ? std::string("nan") : fmt::format("{:.10g}", r[k]));
    sweep += "\n";
  }
  record.write("sweep.csv", sweep);
  {
    // Tracking against time at the largest amplitude, both designs (empty columns: not run).
    const Design* designs[] = {&*top_ssm, &*top_lin};
    const control::PeriodicReference reference(omega, 0.0, Eigen::VectorXd::Constant(1, amplitudes.back()), Eigen::VectorXd::Zero(1));
    Eigen::Index rows = 0;
    const Eigen::VectorXd* times = nullptr;
    for (const Design* d : designs)
      if (d->run.times.size() > rows) rows = d->run.times.size(), times = &d->run.times;
    std::string csv = "t,reference,y_ssm,y_linear,u_ssm,u_linear\n";
    for (Eigen::Index k = 0; times && k < rows; ++k) {
      const double t = (*times)[k];
      csv += fmt::format("{:.10g},{:.10g}", t, reference.value(t));
      for (int col = 0; col < 2; ++col)
        for (const Design* d : designs) {
          const auto& m = col == 0 ? d->run.observed : d->run.control;
          csv += k < m.cols() && m.rows() > 0 ? fmt::format(",{:.10g}", m(0, k)) : std::string(",nan");
        }
      csv += "\n";
    }
    record.write("tracking.csv", csv);
  }
  results["tracking_csv"] = {{"file", "tracking.csv"}, {"reference_amplitude", amplitudes.back()}};
  results["timings"] = timings;
  results["timings"]["total_s"] = seconds_since(t_start);
  results["peak_rss_mb"] = peak_rss_mb();
  record.write("results.json", results.dump(2) + "\n");

  // ---- the summary table (failures by their status, never as numbers) -----------------------------
  table << fmt::format("{:>12}  {:>18}  {:>18}  {:>14}  {:>14}\n", "A (m)", "SSM design RMSE", "linear design RMSE", "SSM peak |u|",
                       "linear peak |u|");
  for (std::size_t i = 0; i < amplitudes.size(); ++i) {
    const json& c = cases[i];
    const auto cell = [](const json& d) {
      return d["status"] == "ok" ? fmt::format("{:.3g} %", 100 * d["full_model"]["relative_rmse"].get<double>()) : d["status"].get<std::string>();
    };
    const auto peak = [](const json& d) {
      return d["status"] == "ok" ? fmt::format("{:.4g}", d["full_model"]["peak_control"].get<double>()) : std::string("-");
    };
    table << fmt::format("{:>12.4g}  {:>18}  {:>18}  {:>14}  {:>14}\n", amplitudes[i], cell(c["ssm"]), cell(c["linear"]), peak(c["ssm"]),
                         peak(c["linear"]));
  }
  table << fmt::format("(full-model tracking RMSE after {} periods from rest, over the last {}; relative to A; SSM ROM: {})\n",
                       cfg.check.periods - cfg.check.measure_periods, cfg.check.measure_periods, kSsmRom);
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
