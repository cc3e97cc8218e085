// The control study's stages (study.hpp). The arithmetic is the one `ssmkit control` always ran;
// only where it lives changed.
#include <ssmkit/control/study.hpp>

#include <ssmkit/control/actuator.hpp>
#include <ssmkit/core/error.hpp>
#include <ssmkit/core/timing.hpp>
#include <ssmkit/ssm/mechanical_ssm.hpp>

#include <fmt/format.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <exception>
#include <mutex>
#include <numbers>
#include <thread>
#include <utility>

namespace ssmkit::control {
namespace {

using Sparse = Eigen::SparseMatrix<double>;
void say(const StudyProgress& progress, const std::string& line) {
  if (progress) progress(line);
}

/// The rows `rows` of `outputs` as rows first_row.. of a total_rows x N matrix.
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

Eigen::VectorXd dense_row(const Sparse& m, Eigen::Index row) { return Eigen::VectorXd(Sparse(m.row(row)).transpose()); }

}  // namespace

// ---- ports --------------------------------------------------------------------------------------

TrackingPorts tracking_ports(const MechanicalSystem& system, const TrackingPortsOptions& options) {
  const std::string& where = options.where;
  const Eigen::Index inputs = system.actuators.cols(), outputs = system.outputs.rows();
  require(options.actuator >= 0 && options.actuator < inputs, where + ".actuator", options.actuator,
          "an actuator column 0.." + std::to_string(inputs - 1) + " of the system");
  const auto check_row = [&](int row, const std::string& field) {
    require(row >= 0 && row < outputs, where + "." + field, row, "an output row 0.." + std::to_string(outputs - 1) + " of the system");
  };
  for (int r : options.feedback_displacements) check_row(r, "feedback_displacements");
  for (int r : options.feedback_velocities) check_row(r, "feedback_velocities");
  check_row(options.tracked, "tracked");
  require(!options.feedback_displacements.empty() || !options.feedback_velocities.empty(), where + ".feedback_displacements",
          "none", "at least one fed-back output (feedback_displacements or feedback_velocities)");

  TrackingPorts p;
  p.displacements = static_cast<int>(options.feedback_displacements.size());
  p.velocities = static_cast<int>(options.feedback_velocities.size());
  p.actuator = static_cast<Eigen::Index>(system.actuator_names.size()) == inputs
                   ? system.actuator_names[static_cast<std::size_t>(options.actuator)]
                   : "actuator " + std::to_string(options.actuator);
  const int o = p.outputs();
  p.ports.inputs = system.actuators.col(options.actuator);
  p.ports.Hx = rows_of(system.outputs, options.feedback_displacements, o, 0);
  p.ports.Hv = rows_of(system.outputs, options.feedback_velocities, o, p.displacements);
  p.ports.Ox = rows_of(system.outputs, {options.tracked}, 1, 0);
  require(p.ports.inputs.cwiseAbs().maxCoeff() > 0, where + ".actuator", p.actuator, "an actuator with a nonzero load");
  return p;
}

// ---- the law ------------------------------------------------------------------------------------

Eigen::VectorXd TrackingLaw::start_for(const PeriodicReference& reference) const {
  Eigen::VectorXd start = Eigen::VectorXd::Zero(law.parameter_count());
  if (tracked_mode) start = feedforward_guess(law, *tracked_mode, reference);
  if (gain_index >= 0) start[gain_index] = gain;
  return start;
}

TrackingLaw tracking_law(const ssm::StudySpectrum& study_spectrum, const TrackingPorts& ports, const TrackingLawOptions& options) {
  const std::string& where = options.where;
  require(std::isfinite(options.frequency) && options.frequency > 0, where + ".law.frequency", options.frequency,
          "> 0 (multiples of the first master's frequency)");
  require(std::isfinite(options.damping_ratio) && options.damping_ratio >= 0 && options.damping_ratio < 1, where + ".damping_ratio",
          options.damping_ratio, "a damping ratio in [0, 1)");
  require(options.damping_ratio == 0 || ports.velocities > 0, where + ".damping_ratio", options.damping_ratio,
          "0 without a fed-back velocity (the damping gain multiplies the first of feedback_velocities)");
  require(std::isfinite(options.gain_regularization) && options.gain_regularization >= 0, where + ".law.gain_regularization",
          options.gain_regularization, "a weight >= 0");
  const ssm::MechanicalSpectrum& spectrum = study_spectrum.spectrum;
  const int mode = study_spectrum.master_modes.front();
  const int o = ports.outputs();

  TrackingLaw t;
  t.master_frequency = spectrum.frequencies(mode);
  t.frequency = options.frequency;
  t.omega = options.frequency * t.master_frequency;
  t.taylor_order = options.taylor_order;
  t.harmonics = options.harmonics;
  t.damping_ratio = options.damping_ratio;
  ssm::TaylorFourierFamily family;
  family.taylor_order = options.taylor_order;
  family.harmonics = options.harmonics;
  family.inputs = 1;
  family.outputs = o;
  family.validate();
  t.law = PeriodicFeedbackLaw::taylor_fourier(t.omega, family);
  const PeriodicFeedbackLaw& law = t.law;
  if (options.damping_ratio > 0) {
    std::vector<int> powers(static_cast<std::size_t>(o), 0);
    powers[static_cast<std::size_t>(ports.displacements)] = 1;  // the first fed-back velocity
    for (std::size_t q = 0; q < law.terms.size(); ++q)
      if (law.terms[q].output_powers == powers && law.terms[q].harmonic == 0) t.gain_index = static_cast<int>(q);
    require(t.gain_index >= 0, where + ".damping_ratio", options.damping_ratio,
            "a law with a constant term on the velocity (law.taylor_order >= 1 and harmonic 0 in law.harmonics)");
    const Eigen::VectorXd hv = dense_row(ports.ports.Hv, ports.displacements);
    t.gain = modal_damping_gain(spectrum, mode, ports.ports.inputs.col(0), hv, options.damping_ratio);
    say(options.progress, fmt::format("velocity gain {:.6g} ({}) from the modal formula: closed-loop damping ratio {:g} of mode {} "
                                      "(fixed, not fitted)",
                                      t.gain, law.coefficient_name(t.gain_index), options.damping_ratio, mode + 1));
  }
  for (int q : law.gain_indices()) {
    if (q == t.gain_index) continue;
    if (!options.fit_gains) t.fixed.push_back(q);
    else t.regularized.push_back(q);
  }
  if (t.gain_index >= 0) t.fixed.push_back(t.gain_index);
  t.gain_regularization = options.fit_gains ? options.gain_regularization : 0.0;

  // The first master's output dynamics: eta'' + 2 zeta w eta' + w^2 eta = (b^T phi) u with
  // y = (h^T phi) eta, i.e. m y'' + c y' + k y = u with m = 1 / ((b^T phi)(h^T phi)).
  const double mode_phi_b = ports.ports.inputs.col(0).dot(spectrum.modes.col(mode));
  const double mode_phi_h = dense_row(ports.ports.Ox, 0).dot(spectrum.modes.col(mode));
  const double coupling = mode_phi_b * mode_phi_h;
  if (coupling > 0) {
    const double w1 = t.master_frequency;
    const double m = 1 / coupling, zeta = options.damping_ratio > 0 ? options.damping_ratio : spectrum.damping_ratios(mode);
    t.tracked_mode = OutputDynamics{m, 2 * zeta * w1 * m, w1 * w1 * m};
  }
  say(options.progress, fmt::format("law: {} coefficients ({} fitted), Omega = {:.6g} rad/s = {:g} w_1", law.parameter_count(),
                                    law.parameter_count() - static_cast<int>(t.fixed.size()), t.omega, options.frequency));
  return t;
}

// ---- the reduced models -------------------------------------------------------------------------

TrackingRoms tracking_roms(const ssm::StudySpectrum& spectrum, const ssm::SsmStudy& study, const TrackingLaw& law,
                           const TrackingPorts& ports, const TrackingRomsOptions& options) {
  ssm::MechanicalSsmBuilder& builder = *study.builder;
  TrackingRoms r;
  r.ssm_work = builder.solver_stats();
  const auto t_linear = Clock::now();
  r.linear = linear_modal_model(spectrum.spectrum, spectrum.master, law.law, ports.ports);
  r.linear_seconds = seconds_since(t_linear);
  const auto t_ssm = Clock::now();
  ssm::ParametricPartOptions po;
  po.order = options.parametric_order;
  po.progress = options.progress;
  r.ssm = ssm::controlled_model(builder, study.ssm, law.law, ports.ports, po);
  r.ssm_seconds = seconds_since(t_ssm);
  r.eps_work = builder.solver_stats().since(r.ssm_work);
  say(options.progress, fmt::format("ROMs: linear modal ({}-D), SSM ROM = {} ({}-D)", r.linear.dimension(), TrackingRoms::ssm_rom_name,
                                    r.ssm.dimension()));
  return r;
}

// ---- one design ---------------------------------------------------------------------------------

PeriodicTrackingOptions tracking_fit_options(const TrackingLaw& law, const TrackingFitOptions& fit) {
  PeriodicTrackingOptions o;
  o.tracked_row = law.law.outputs;  // [y; observed]: the observed tracked output
  o.steps_per_period = fit.steps_per_period;
  o.periodicity_weight = fit.periodicity_weight;
  o.effort_bound = fit.effort_bound;
  o.effort_weight = fit.effort_weight;
  o.max_iterations = fit.max_iterations;
  o.fixed_coefficients = law.fixed;
  o.regularized_coefficients = law.regularized;
  o.gain_regularization = law.gain_regularization;
  return o;
}

template <ReducedModel M>
TrackingDesign design_tracking(const M& rom, const PeriodicFeedbackLaw& law, const PeriodicReference& reference,
                               const PeriodicTrackingOptions& options, const std::string& label, const StudyProgress& progress) {
  TrackingDesign d;
  d.rom = label;
  const auto t0 = Clock::now();
  d.fit = fit_periodic_tracking(rom, law, reference, options);
  d.fit_seconds = seconds_since(t0);
  const auto& s = d.fit.summary;
  d.fitted = s.converged;
  say(progress, fmt::format("  {} fit: {} in {} iterations, {:.3f} s; ROM RMSE {:.3g} % of A, peak |u| {:.4g}, orbit {}", label,
                            s.converged ? "converged" : "FAILED (" + s.message + ")", s.iterations, d.fit_seconds,
                            100 * s.relative_rmse, s.max_control,
                            s.stable ? "stable" : (s.orbit_converged ? "UNSTABLE" : "not found by shooting")));
  if (!d.fitted) {
    d.status = "fit failed";
    d.message = s.message;
  }
  return d;
}

template TrackingDesign design_tracking<LinearModalModel>(const LinearModalModel&, const PeriodicFeedbackLaw&, const PeriodicReference&,
                                                          const PeriodicTrackingOptions&, const std::string&, const StudyProgress&);
template TrackingDesign design_tracking<ssm::MechanicalControlledModel>(const ssm::MechanicalControlledModel&, const PeriodicFeedbackLaw&,
                                                                        const PeriodicReference&, const PeriodicTrackingOptions&,
                                                                        const std::string&, const StudyProgress&);

// ---- the full model -----------------------------------------------------------------------------

MechanicalLoop tracking_loop(const MechanicalSystem& system, const TrackingPorts& ports) {
  MechanicalLoop loop;
  loop.plant = MechanicalOde::of(system);  // the linear force through B, as in the SSM (0.27 % on omega_1 at 10^4 beam DOF)
  loop.actuators = {Actuator::distributed(ports.ports.inputs.col(0), ports.actuator)};
  loop.feedback.displacement = ports.ports.Hx;
  loop.feedback.velocity = ports.ports.Hv;
  loop.observed.displacement = ports.ports.Ox;
  return loop;
}

namespace {

void validate(const TrackingCheckOptions& o) {
  Violations v;
  v.require(o.periods >= 2, o.where + ".periods", o.periods, ">= 2 periods");
  v.require(o.measure_periods >= 1 && o.measure_periods < o.periods, o.where + ".measure_periods", o.measure_periods, "1..periods-1");
  v.require(o.samples_per_period >= 8, o.where + ".samples_per_period", o.samples_per_period, ">= 8");
  v.require(o.relative_tolerance > 0 && o.relative_tolerance < 1, o.where + ".relative_tolerance", o.relative_tolerance,
            "a tolerance in (0, 1)");
  v.require(std::isfinite(o.divergence_bound) && o.divergence_bound > 0, o.where + ".divergence_bound", o.divergence_bound, "a bound > 0");
  v.throw_if_any(o.where);
}

void check_fitted(TrackingDesign& d, const PeriodicFeedbackLaw& law, const PeriodicReference& reference, const MechanicalLoop& loop,
                  const TrackingCheckOptions& check, const StudyProgress& progress) {
  if (!d.fitted) return;
  const std::string& label = d.rom;
  const double T = 2 * std::numbers::pi / law.omega;
  const int n = check.periods * check.samples_per_period;
  const Eigen::VectorXd times = Eigen::VectorXd::LinSpaced(n + 1, 0.0, check.periods * T);
  MechanicalClosedLoopOptions lo;
  lo.relative_tolerance = check.relative_tolerance;
  // Errors are judged against A: absolute tolerances rtol A on displacements and rotations and
  // rtol A Omega on velocities (MechanicalClosedLoopOptions.displacement_scale) keep every component
  // (tip ~ A, rotations ~ A / L, the slaved membrane motion ~ A^2 / L) accurate to ~rtol of the tracked scale.
  lo.displacement_scale = reference.cosines().cwiseAbs().maxCoeff();
  lo.divergence_bound = check.divergence_bound;
  const int dofs = static_cast<int>(loop.plant.dof());
  lo.progress_interval = 5 * T;
  lo.progress = [&progress, &label, dofs](const OdeProgress& p) {
    say(progress, "    " + label + " design, full model: " + progress_line(p, dofs));
  };
  const Eigen::VectorXd rest = Eigen::VectorXd::Zero(dofs);
  say(progress, fmt::format("  {} design on the full model: {} periods from rest ...", label, check.periods));
  const auto t0 = Clock::now();
  d.run = simulate_mechanical_closed_loop(loop, law, d.fit.coefficients, rest, rest, times, lo);
  d.check_seconds = seconds_since(t0);
  if (!d.run.summary.success) {
    d.status = d.run.summary.diverged ? "diverged" : "check failed";
    d.message = d.run.summary.message;
    say(progress, fmt::format("  {} design on the full model: {} at t = {:.4g} s ({}; {:.1f} s)", label, d.status,
                              d.run.summary.reached_time, d.message, d.check_seconds));
    return;
  }
  d.checked = true;
  d.status = "ok";
  d.performance = loop_performance(d.run, reference, 0, (check.periods - check.measure_periods) * T);
  say(progress, fmt::format("  {} design on the full model: tracking RMSE {:.3g} % of A, peak |u| {:.4g} ({} steps, {} factorisations, "
                            "{:.1f} s)",
                            label, 100 * d.performance.relative_rmse, d.performance.peak_control, d.run.summary.steps,
                            d.run.summary.factorizations, d.check_seconds));
}

}  // namespace

void check_on_full_model(TrackingDesign& design, const PeriodicFeedbackLaw& law, const PeriodicReference& reference,
                         const MechanicalLoop& loop, const TrackingCheckOptions& options) {
  validate(options);
  check_fitted(design, law, reference, loop, options, options.progress);
}

void check_on_full_model(TrackingDesign& a, TrackingDesign& b, const PeriodicFeedbackLaw& law, const PeriodicReference& reference,
                         const MechanicalLoop& loop, const TrackingCheckOptions& options) {
  validate(options);
  std::mutex lines;
  const StudyProgress locked = [&](const std::string& line) {
    std::lock_guard<std::mutex> lock(lines);
    say(options.progress, line);
  };
  if (!options.concurrent || std::thread::hardware_concurrency() < 2 || !a.fitted || !b.fitted) {
    check_fitted(a, law, reference, loop, options, locked);
    check_fitted(b, law, reference, loop, options, locked);
    return;
  }
  std::exception_ptr error;
  std::thread other([&] {
    try {
      check_fitted(b, law, reference, loop, options, locked);
    } catch (...) {
      error = std::current_exception();
    }
  });
  try {
    check_fitted(a, law, reference, loop, options, locked);
  } catch (...) {
    other.join();
    throw;
  }
  other.join();
  if (error) std::rethrow_exception(error);
}

// ---- the sweep ----------------------------------------------------------------------------------

TrackingSweep sweep_tracking(const MechanicalSystem& system, const TrackingPorts& ports, const TrackingLaw& law,
                             const TrackingRoms& roms, const TrackingSweepOptions& options) {
  const std::string& where = options.where;
  require(!options.amplitudes.empty(), where + ".reference.amplitudes", "[]", "a non-empty list of amplitudes > 0 (output units)");
  for (double a : options.amplitudes)
    require(std::isfinite(a) && a > 0, where + ".reference.amplitudes", a, "amplitudes > 0 (output units)");
  validate(options.check);
  std::vector<double> amplitudes = options.amplitudes;
  std::sort(amplitudes.begin(), amplitudes.end());
  TrackingCheckOptions check = options.check;
  check.progress = options.progress;
  const MechanicalLoop loop = tracking_loop(system, ports);
  const PeriodicTrackingOptions fo = tracking_fit_options(law, options.fit);

  TrackingSweep sweep;
  sweep.omega = law.omega;
  for (std::size_t i = 0; i < amplitudes.size(); ++i) {
    const double A = amplitudes[i];
    if (options.checkpoint) options.checkpoint(fmt::format("the designs for A = {:g}", A));
    say(options.progress, fmt::format("amplitude {}/{}: z*(t) = {:g} cos({:.6g} t)", i + 1, amplitudes.size(), A, law.omega));
    const PeriodicReference reference(law.omega, 0.0, Eigen::VectorXd::Constant(1, A), Eigen::VectorXd::Zero(1));
    // The linear design starts from the feedforward of the first mode's linear closed loop.
    PeriodicTrackingOptions lo = fo;
    lo.initial_coefficients = law.start_for(reference);
    TrackingCase c;
    c.amplitude = A;
    c.linear = design_tracking(roms.linear, law.law, reference, lo, "linear ROM", options.progress);
    PeriodicTrackingOptions so = fo;
    so.initial_coefficients = c.linear.fit.coefficients;  // the linear design is the SSM fit's start
    if (c.linear.fit.initial_state.size() == roms.ssm.dimension()) so.initial_state = c.linear.fit.initial_state;
    c.ssm = design_tracking(roms.ssm, law.law, reference, so, "SSM ROM", options.progress);
    check_on_full_model(c.ssm, c.linear, law.law, reference, loop, check);
    sweep.cases.push_back(std::move(c));
  }
  return sweep;
}

// ---- the whole study ----------------------------------------------------------------------------

std::vector<std::string> TrackingStudy::json_parts() const {
  if (!law || !roms) throw Error("TrackingStudy::json_parts: the study has not finished");
  return {law->to_json(), roms->to_json(), sweep.to_json(law->law)};
}

std::unique_ptr<TrackingStudy> tracking_study(const MechanicalSystem& system, const TrackingStudyOptions& options) {
  const auto next = [&options](const std::string& stage) {
    if (options.checkpoint) options.checkpoint(stage);
  };
  auto study = std::make_unique<TrackingStudy>();
  TrackingPortsOptions po = options.ports;
  po.where = options.where;
  study->ports = tracking_ports(system, po);

  next("the spectrum");
  ssm::SpectrumForOrderOptions so = options.spectrum;
  so.where = options.where;
  so.progress = options.progress;
  study->spectrum = ssm::spectrum_for_order(system, so);
  const ssm::MechanicalSpectrum& sp = study->spectrum.spectrum;
  const int first = study->spectrum.master_modes.front();
  say(options.progress, fmt::format("{} modes, {:.6g} .. {:.6g} rad/s in {:.2f} s; first master w = {:.6g} rad/s, zeta = {:.3g}",
                                    sp.mode_count(), sp.frequencies(0), sp.frequencies(sp.mode_count() - 1), study->spectrum.seconds,
                                    sp.frequencies(first), sp.damping_ratios(first)));

  next("the SSM");
  ssm::MechanicalSsmOptions mo = options.ssm;
  mo.order = so.order;
  mo.progress = options.progress;
  study->ssm = ssm::study_ssm(system, study->spectrum, mo);
  say(options.progress, fmt::format("SSM of order {} in {:.2f} s", mo.order, study->ssm.seconds));

  TrackingLawOptions lo = options.law;
  lo.where = options.where;
  lo.progress = options.progress;
  study->law = tracking_law(study->spectrum, study->ports, lo);

  next("the reduced models");
  TrackingRomsOptions ro = options.roms;
  ro.progress = options.progress;
  study->roms = tracking_roms(study->spectrum, study->ssm, *study->law, study->ports, ro);

  TrackingSweepOptions wo = options.sweep;
  wo.where = options.where;
  wo.check.where = options.where + ".check";
  wo.progress = options.progress;
  wo.checkpoint = options.checkpoint;
  study->sweep = sweep_tracking(system, study->ports, *study->law, *study->roms, wo);
  return study;
}

}  // namespace ssmkit::control
