// Periodic tracking control of a mechanical system designed on its SSM as library calls: what
// `ssmkit control` runs after the SSM study (ssmkit/ssm/study.hpp: spectrum_for_order, study_ssm),
// stage by stage (docs/ARCHITECTURE.md "Data flow of `ssmkit control`"):
//   tracking_ports     where the law acts and what it reads (an actuator, fed-back outputs, the
//                      tracked output) as ssm::MechanicalControlPorts;
//   tracking_law       the Taylor-Fourier law at the reference's frequency, the velocity gain that
//                      gives the first master a chosen closed-loop damping ratio (modal formula,
//                      design_steps.hpp modal_damping_gain; fixed, not fitted), the fixed and
//                      regularised coefficients;
//   tracking_roms      the two reduced models the law is designed on: the SSM ROM (the SSM's O(eps)
//                      part for the law, ssm::controlled_model) and, as the baseline, the linear
//                      modal ROM of the same masters;
//   design_tracking    one law fitted on one ROM for one reference (fit_periodic_tracking with
//                      tracking_fit_options);
//   check_on_full_model  the full model (tracking_loop, CVODE) in closed loop from rest with a
//                      fitted design, the tracking performance after the transient; two designs
//                      concurrently;
//   sweep_tracking     per reference amplitude: both designs and their full-model checks;
//   tracking_study     all of it in that order, after the SSM study's spectrum_for_order and
//                      study_ssm: what `ssmkit control` and Python's control_study run.
// Each result's to_json() gives the keys `ssmkit control` writes into results.json (a JSON object
// as text: nlohmann/json stays inside the library), the sweep's CSV files come from the sweep.
// Errors of bad input are ssmkit::Error naming `where` + the option (the CLI passes the config
// file and section); numerical outcomes (a fit that does not converge, a loop that diverges)
// come back in the designs, by their status.
#pragma once

#include <ssmkit/control/design_steps.hpp>
#include <ssmkit/control/feedback_law.hpp>
#include <ssmkit/control/linear_modal_model.hpp>
#include <ssmkit/control/mechanical_closed_loop.hpp>
#include <ssmkit/control/periodic_reference.hpp>
#include <ssmkit/control/periodic_tracking_fit.hpp>
#include <ssmkit/control/reduced_model.hpp>
#include <ssmkit/core/mechanical_system.hpp>
#include <ssmkit/core/shifted_solver.hpp>
#include <ssmkit/ssm/mechanical_control.hpp>
#include <ssmkit/ssm/study.hpp>

#include <Eigen/Core>

#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

namespace ssmkit::control {

/// One line of progress (may be empty).
using StudyProgress = std::function<void(const std::string&)>;

// ---- ports --------------------------------------------------------------------------------------

struct TrackingPortsOptions {
  int actuator = 0;                         ///< column of system.actuators: the law's one input u (its load b != 0)
  std::vector<int> feedback_displacements;  ///< rows of system.outputs whose displacements the law reads (y, first)
  std::vector<int> feedback_velocities;     ///< rows whose velocities it reads (y, after the displacements)
  int tracked = 0;                          ///< the row whose displacement tracks the reference
  std::string where = "TrackingPortsOptions";  ///< prefix of error messages (the CLI: "CONFIG: control")
};

struct TrackingPorts {
  ssm::MechanicalControlPorts ports;  ///< inputs N x 1, Hx and Hv o x N (y = Hx x + Hv v), Ox 1 x N (tracked)
  int displacements = 0;              ///< the first rows of y read displacements, the next `velocities` velocities
  int velocities = 0;
  std::string actuator;               ///< the actuator's name (system.actuator_names, or "actuator K")
  [[nodiscard]] int outputs() const { return displacements + velocities; }
};

/// Throws ssmkit::Error for an index out of range, no fed-back output, or an actuator whose load is zero.
TrackingPorts tracking_ports(const MechanicalSystem& system, const TrackingPortsOptions& options);

// ---- the law ------------------------------------------------------------------------------------

struct TrackingLawOptions {
  double frequency = 1.0;            ///< the law's Omega in multiples of the first master's w (> 0): the reference's
  int taylor_order = 1;              ///< monomials of y up to this degree (0..8)
  std::vector<int> harmonics{0, 1};  ///< the law's harmonic set (0 = constant), each >= 0
  /// false: only the feedforward (y^0) terms and the orbit start are fitted, the other gains stay 0;
  /// true: they are fitted too, with a Tikhonov term gain_regularization on each.
  bool fit_gains = false;
  double gain_regularization = 0.01;  ///< >= 0, used with fit_gains
  /// Closed-loop damping ratio [0, 1) of the first master given by the constant gain on the first
  /// fed-back velocity (modal formula, fixed); 0: that gain is treated like the others.
  double damping_ratio = 0.05;
  std::string where = "TrackingLawOptions";  ///< prefix of error messages (the CLI: "CONFIG: control")
  StudyProgress progress;
};

struct TrackingLaw {
  PeriodicFeedbackLaw law;
  double master_frequency = 0;    ///< w of the first master, rad/s
  double omega = 0;               ///< the law's (and the reference's) Omega, rad/s
  double frequency = 1.0;         ///< Omega / w
  int taylor_order = 0;
  std::vector<int> harmonics;
  double damping_ratio = 0;       ///< options.damping_ratio
  int gain_index = -1;            ///< the velocity gain's coefficient (-1: none)
  double gain = 0;                ///< its value
  std::vector<int> fixed;         ///< coefficients held at their start (the gain, unfitted gains)
  std::vector<int> regularized;   ///< fitted gains under the Tikhonov term
  double gain_regularization = 0; ///< its weight (0 without fit_gains)
  /// The first master's tracked-output dynamics m y'' + c y' + k y = u (its damping: the loop's
  /// damping ratio when the gain sets one), when the actuator and the tracked output both see it.
  std::optional<OutputDynamics> tracked_mode;

  /// The start of a fit for `reference`: the feedforward of tracked_mode (feedforward_guess) with
  /// the gain, or zeros with the gain without tracked_mode.
  [[nodiscard]] Eigen::VectorXd start_for(const PeriodicReference& reference) const;
  /// master_frequency_rad_s, omega_rad_s, law {coefficients, taylor_order, harmonics, outputs,
  /// velocity_gain, velocity_gain_index, damping_ratio, fixed_coefficients}, coefficient_names.
  [[nodiscard]] std::string to_json() const;
};

/// The law on the outputs of `ports` at options.frequency x the first master's frequency of
/// `spectrum` (proportionally damped). Throws ssmkit::Error for bad options, a damping ratio
/// without a constant term on the first fed-back velocity, or one the modal formula cannot give.
TrackingLaw tracking_law(const ssm::StudySpectrum& spectrum, const TrackingPorts& ports, const TrackingLawOptions& options);

// ---- the reduced models -------------------------------------------------------------------------

struct TrackingRomsOptions {
  int parametric_order = 3;  ///< Taylor order in p of the SSM's O(eps) part (0..the SSM's order - 1)
  StudyProgress progress;
};

struct TrackingRoms {
  static constexpr const char* ssm_rom_name = "ssm::MechanicalControlledModel";
  LinearModalModel linear;              ///< the linear modal ROM of the SSM's masters
  ssm::MechanicalControlledModel ssm;   ///< the SSM ROM
  ShiftedSolverStats ssm_work;          ///< the builder's solver work for the autonomous SSM (before the O(eps) part)
  ShiftedSolverStats eps_work;          ///< for the O(eps) part
  double linear_seconds = 0, ssm_seconds = 0;
  /// solver {ssm, eps_part}, ssm_rom, parametric_order, timings {linear_rom_s, ssm_rom_s}.
  [[nodiscard]] std::string to_json() const;
};

/// Both ROMs for `law` through `ports`, the SSM ROM from `study` (computed on that spectrum; its
/// builder computes the O(eps) part). Throws ssmkit::Error as ssm::controlled_model and
/// linear_modal_model do (a parametric order >= the SSM's, ports that do not fit the law).
TrackingRoms tracking_roms(const ssm::StudySpectrum& spectrum, const ssm::SsmStudy& study, const TrackingLaw& law,
                           const TrackingPorts& ports, const TrackingRomsOptions& options);

// ---- one design ---------------------------------------------------------------------------------

/// What the fit on a ROM is given (PeriodicTrackingOptions' fields of the same names).
struct TrackingFitOptions {
  int steps_per_period = 200;     ///< RK4 steps over the period: tracking samples (>= 8)
  double periodicity_weight = 10; ///< weight of p(T) - p0 (> 0)
  double effort_bound = 0;        ///< soft bound on max |u| (force units; 0: none)
  double effort_weight = 10;      ///< weight of its hinge (>= 0)
  int max_iterations = 100;       ///< Levenberg-Marquardt iterations (>= 1)
};

/// The fit options of `law` for a ROM whose full state is [y; observed]: the tracked row, the
/// fixed and regularised coefficients (the initial coefficients and state are left empty).
PeriodicTrackingOptions tracking_fit_options(const TrackingLaw& law, const TrackingFitOptions& fit);

/// One design (one ROM, one reference): the fit and its full-model check.
struct TrackingDesign {
  std::string rom;                    ///< "SSM ROM", "linear ROM": names it in progress lines
  PeriodicTrackingResult fit;
  bool fitted = false;                ///< the fit converged
  bool checked = false;               ///< the full model ran to the end, bounded
  std::string status = "not run";     ///< ok | fit failed | diverged | check failed
  std::string message;                ///< why not ok (the fit's or the integrator's message)
  LoopPerformance performance;        ///< when checked
  MechanicalClosedLoopResult run;     ///< the full model's outputs (when fitted)
  double fit_seconds = 0, check_seconds = 0;
  /// status, message, fit {...}, coefficients (null unless fitted), coefficients_by_name, orbit_start,
  /// full_model {success, ..., and when checked rmse, relative_rmse, max_error, peak_control, settling_time}.
  [[nodiscard]] std::string to_json(const PeriodicFeedbackLaw& law) const;
};

/// Fits `law` on `rom` for `reference` (fit_periodic_tracking with `options`); one progress line.
/// A fit that does not converge is status "fit failed"; bad input throws as the fit does.
template <ReducedModel M>
TrackingDesign design_tracking(const M& rom, const PeriodicFeedbackLaw& law, const PeriodicReference& reference,
                               const PeriodicTrackingOptions& options, const std::string& label, const StudyProgress& progress = {});

// ---- the full model -----------------------------------------------------------------------------

/// The full model with the law's actuator force and outputs (MechanicalOde::of(system): the
/// strain form when the system has one).
MechanicalLoop tracking_loop(const MechanicalSystem& system, const TrackingPorts& ports);

struct TrackingCheckOptions {
  int periods = 20;                 ///< periods simulated from rest (>= 2)
  int measure_periods = 3;          ///< tracking measured over the last ones (1..periods-1)
  int samples_per_period = 64;      ///< stored outputs per period (>= 8)
  double relative_tolerance = 1e-7; ///< CVODE (0 < rtol < 1); absolute tolerances rtol A (and rtol A Omega on velocities)
  double divergence_bound = 1.0;    ///< |y| beyond this (output units) is a diverged loop (> 0)
  bool concurrent = true;           ///< two designs on two threads when the machine has two cores
  std::string where = "TrackingCheckOptions";  ///< prefix of error messages (the CLI: "CONFIG: control.check")
  StudyProgress progress;
};

/// The full model in closed loop from rest with a fitted design over options.periods periods;
/// the tracking RMSE over the last measure_periods (status ok), or diverged / check failed with
/// the integrator's message. A design that is not fitted is left as it is.
void check_on_full_model(TrackingDesign& design, const PeriodicFeedbackLaw& law, const PeriodicReference& reference,
                         const MechanicalLoop& loop, const TrackingCheckOptions& options);
/// Both designs, on two threads when options.concurrent, both are fitted and the machine has two
/// cores (each run is one CVODE integration with its own factorisations; the loop is shared
/// read-only). Progress lines come whole, one at a time.
void check_on_full_model(TrackingDesign& a, TrackingDesign& b, const PeriodicFeedbackLaw& law, const PeriodicReference& reference,
                         const MechanicalLoop& loop, const TrackingCheckOptions& options);

// ---- the sweep ----------------------------------------------------------------------------------

struct TrackingSweepOptions {
  std::vector<double> amplitudes{1e-3};  ///< reference amplitudes A (output units, each > 0), run small to large
  TrackingFitOptions fit;
  TrackingCheckOptions check;            ///< the full-model checks (their progress is the sweep's)
  std::string where = "TrackingSweepOptions";  ///< prefix of error messages (the CLI: "CONFIG: control")
  StudyProgress progress;
  /// Called before each amplitude with what comes next (the CLI stops there on Ctrl-C).
  std::function<void(const std::string&)> checkpoint;
};

struct TrackingCase {
  double amplitude = 0;               ///< A of z*(t) = A cos(Omega t)
  TrackingDesign ssm, linear;
};

struct TrackingSweep {
  double omega = 0;                   ///< the references' Omega, rad/s
  std::vector<TrackingCase> cases;    ///< ascending amplitude
  /// reference_amplitude, rmse_rel_ssm, rmse_rel_linear (null unless checked), control_coefficients,
  /// cases [{reference_amplitude, ssm, linear}], timings {fits_s, checks_s}.
  [[nodiscard]] std::string to_json(const PeriodicFeedbackLaw& law) const;
  /// sweep.csv: one row per amplitude (RMSE and peak |u| on the full model, ROM RMSE, checked flags; nan: none).
  [[nodiscard]] std::string sweep_csv() const;
  /// tracking.csv: t, reference, y and u of both designs against time at the largest amplitude (nan: not run).
  [[nodiscard]] std::string tracking_csv() const;
};

/// Per amplitude (sorted): the linear ROM's design from tracked_mode's feedforward, the SSM ROM's
/// from the linear design's coefficients and orbit start, both checked on the full model of
/// `system` through `ports`. Throws ssmkit::Error for no amplitudes or one <= 0, bad check options,
/// or what the fit throws (more free unknowns than samples).
TrackingSweep sweep_tracking(const MechanicalSystem& system, const TrackingPorts& ports, const TrackingLaw& law,
                             const TrackingRoms& roms, const TrackingSweepOptions& options);

// ---- the whole study ----------------------------------------------------------------------------

/// Every stage's options, in the order tracking_study runs them. The stages' own `where`,
/// `progress` and `checkpoint` fields are set from the study's (`where` as the prefix of every
/// message; the sweep's full-model checks get where + ".check").
struct TrackingStudyOptions {
  TrackingPortsOptions ports;
  /// The SSM's order, the modes computed and the 0-based masters (spectrum_for_order).
  ssm::SpectrumForOrderOptions spectrum;
  /// The SSM (study_ssm); its order is spectrum.order.
  ssm::MechanicalSsmOptions ssm;
  TrackingLawOptions law;
  TrackingRomsOptions roms;
  TrackingSweepOptions sweep;
  std::string where = "TrackingStudyOptions";  ///< prefix of error messages (the CLI: "CONFIG: control")
  StudyProgress progress;                      ///< one line per stage, design and check (may be empty)
  /// Called before the spectrum, the SSM, the reduced models and each amplitude with what comes
  /// next (the CLI and Python stop there on Ctrl-C by throwing; may be empty).
  std::function<void(const std::string&)> checkpoint;
};

/// Every stage's result. The SSM's builder (and the SSM ROM through it) refers to `spectrum` and
/// to the system given to tracking_study, so a study stays where it was made (no copy, no move):
/// the system must outlive it.
struct TrackingStudy {
  TrackingPorts ports;
  ssm::StudySpectrum spectrum;
  ssm::SsmStudy ssm;
  std::optional<TrackingLaw> law;     ///< set when the study returns
  std::optional<TrackingRoms> roms;   ///< set when the study returns
  TrackingSweep sweep;

  TrackingStudy() = default;
  TrackingStudy(const TrackingStudy&) = delete;
  TrackingStudy& operator=(const TrackingStudy&) = delete;
  /// The stages' results.json keys (each a JSON object as text, in stage order: the SSM's
  /// spectrum and solver keys are the caller's to add, as `ssmkit control` adds only timings).
  [[nodiscard]] std::vector<std::string> json_parts() const;
};

/// tracking_ports, spectrum_for_order, study_ssm, tracking_law, tracking_roms and sweep_tracking on
/// `system` with `options`. Throws what the stages throw (ssmkit::Error naming options.where and the
/// option for bad input) and what options.checkpoint throws.
std::unique_ptr<TrackingStudy> tracking_study(const MechanicalSystem& system, const TrackingStudyOptions& options);

}  // namespace ssmkit::control
