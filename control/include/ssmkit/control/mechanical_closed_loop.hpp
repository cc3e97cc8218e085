// The closed loop on a full mechanical model (docs/ARCHITECTURE.md, Time integration):
//   M x'' + C x' + K x + f(x) = sum_i b_i kappa_i(y, Omega t; D),   y = Hx x + Hv v,
// integrated by core's SUNDIALS mechanical path (ssmkit::integrate(MechanicalOde): CVODE BDF with
// N x N Newton solves M + gamma C_t + gamma^2 K_t). The feedback force enters the Newton matrix
// through its tangent dg/dx = B (dkappa/dy) Hx, dg/dv = B (dkappa/dy) Hv, with B = [b_1 ... b_m]:
// sparse (B and H have a few nonzeros a column/row) and of rank <= min(inputs, outputs).
// Only outputs are stored: the fed-back y, the observed outputs and the control forces at each
// output time (core's MechanicalOde.output), never the 2N x steps state.
//
// At 10^4 DOF the linear force is summed compensated (MechanicalOde.compensated_linear_force):
// the plain sum's rounding eps |K| |x| ~1e11 |K x| is velocity noise that CVODE's error test
// cannot pass (docs/BENCHMARKS.md, the full-model closed loop at 10^4 DOF). Recommended for a
// structure: relative_tolerance = 1e-6 and displacement_scale = the expected amplitude of the
// tracked displacement (the reference amplitude); the tip displacement then changes by ~5e-5 of
// its amplitude when the tolerances are tightened 10x (bench_control_beam_closed_loop).
#pragma once

#include <ssmkit/control/actuator.hpp>
#include <ssmkit/control/feedback_law.hpp>
#include <ssmkit/control/output_map.hpp>
#include <ssmkit/control/periodic_reference.hpp>
#include <ssmkit/core/ode.hpp>

#include <Eigen/Core>
#include <Eigen/SparseCore>

#include <functional>
#include <string>
#include <vector>

namespace ssmkit::control {

/// M x'' + C x' + K x + f(x) = (inputs): the plant without control is core's mechanical ODE
/// (MechanicalOde::of(system): M, C, K, f with df/dx, the strain form when the system has one; the
/// linear force through B as the SSM computes it). The loop supplies the external term (the
/// feedback force) and the outputs: a plant's own `external` and `output` must be empty.
using MechanicalPlant = MechanicalOde;

/// Plant, actuators (one per law input), fed-back outputs (one row per law output) and the
/// outputs to store.
struct MechanicalLoop {
  MechanicalPlant plant;
  std::vector<Actuator> actuators;
  OutputMap feedback;  ///< the law's y
  OutputMap observed;  ///< stored per output time besides y and u; may be empty
  /// Throws ssmkit::Error naming every size mismatch against the law (inputs, outputs).
  void validate(const PeriodicFeedbackLaw& law) const;
};

/// Error control. CVODE's test is |e_i| <= rtol |y_i| + atol_i on every component of [x; v].
/// With displacement_scale X > 0 (the expected amplitude of the motion, units of x; e.g. the
/// reference amplitude of the tracked output) the absolute tolerances are atol_x = rtol X for
/// every displacement or rotation and atol_v = rtol X W for every velocity, W = frequency_scale:
/// each component is then held to rtol of the motion's amplitude instead of to a fixed
/// absolute_tolerance in every unit. That matters on a structure: the rotations near a clamp
/// and the velocities of the stiffer modes are tiny and noisy compared with a tip displacement,
/// and a fixed 1e-10 made them decide the step (bench_control_beam_closed_loop). X = 0 keeps
/// the scalar absolute_tolerance for all components.
struct MechanicalClosedLoopOptions {
  double relative_tolerance = 1e-8;  ///< CVODE tolerances (> 0, < 1)
  double absolute_tolerance = 1e-10; ///< (> 0), units of x and v; used when displacement_scale = 0
  double displacement_scale = 0;     ///< X (>= 0, units of x), see above; 0: absolute_tolerance
  /// W (>= 0, rad/s): velocities are held to rtol X W; 0: the law's Omega (1 without harmonics).
  double frequency_scale = 0;
  double max_step = 0;               ///< largest internal step (>= 0; 0: unbounded)
  long max_steps = 1000000;          ///< internal steps over the whole run (>= 1); reported when hit
  int max_order = 5;                 ///< largest BDF order (1..5)
  bool stability_limit_detection = false;  ///< OdeOptions.stability_limit_detection
  double max_wall_seconds = 0;       ///< wall-clock limit (>= 0; 0: none); reported when hit, never a hang
  /// |y| or |observed| beyond this counts as unstable (> 0); checked at every output time, the
  /// integration stops at the first output beyond it.
  double divergence_bound = 1e3;
  bool feedback_tangent = true;      ///< put dg/dx, dg/dv into the Newton matrix (false: modified Newton)
  bool compensated_linear_force = true;  ///< MechanicalOde.compensated_linear_force (false only to measure its effect)
  /// Optional progress report, called every progress_interval of simulated time (at the first
  /// output time past each multiple); progress_line() formats one.
  std::function<void(const OdeProgress&)> progress;
  /// > 0 or 0: one law period 2 pi / Omega (every output time without harmonics).
  double progress_interval = 0;
  void validate() const;
};

/// One line for a progress report: time, steps, factorisations, wall seconds, BDF order and
/// step, and the component that limits the step (x[i] or v[i] of an N-DOF model).
std::string progress_line(const OdeProgress& progress, int dofs);

struct ClosedLoopSummary {
  bool success = false;     ///< integrated to the last time, bounded
  bool diverged = false;    ///< left the divergence bound (unstable closed loop)
  std::string integrator;   ///< "cvode-bdf" (SUNDIALS CVODE through ssmkit::integrate)
  std::string message;
  long steps = 0, rhs_evaluations = 0;
  long factorizations = 0;  ///< N x N Newton factorisations
  double reached_time = 0;
  long nonlinear_iterations = 0, nonlinear_failures = 0, error_test_failures = 0, jacobian_evaluations = 0;
  bool step_limit = false;       ///< stopped by max_steps
  bool wall_time_limit = false;  ///< stopped by max_wall_seconds
  double wall_seconds = 0;
};

struct MechanicalClosedLoopResult {
  Eigen::VectorXd times;
  Eigen::MatrixXd feedback;  ///< o x n: y(t_k)
  Eigen::MatrixXd observed;  ///< r x n: the observed outputs (0 rows when none)
  Eigen::MatrixXd control;   ///< m x n: u(t_k) = kappa(y(t_k), Omega t_k; D)
  ClosedLoopSummary summary;
};

/// From (x0, v0) at times(0) through every time. Throws ssmkit::Error on bad input (loop vs law
/// sizes, D, x0/v0 sizes, non-increasing times, a law with harmonics and no Omega); integration
/// failures and divergence come back in the summary.
MechanicalClosedLoopResult simulate_mechanical_closed_loop(const MechanicalLoop& loop, const PeriodicFeedbackLaw& law,
                                                           const Eigen::VectorXd& D, const Eigen::VectorXd& x0,
                                                           const Eigen::VectorXd& v0, const Eigen::VectorXd& times,
                                                           const MechanicalClosedLoopOptions& options = {});

/// How a stored output tracks a periodic reference.
struct LoopPerformance {
  double rmse = 0;           ///< sqrt(mean (y - y*)^2) over t >= t_begin, output units
  double relative_rmse = 0;  ///< rmse / reference amplitude (max |y* - mean| over a period)
  double max_error = 0;
  double peak_control = 0;   ///< max |u| over all inputs and all times (the actuator's peak force)
  double settling_time = 0;  ///< first time after which |y - y*| stays <= settle_fraction * amplitude; NaN if never
  int samples = 0;
};

/// Tracking of row `row` of result.observed (or of result.feedback when from_feedback) against
/// `reference` over [t_begin, end]. Throws ssmkit::Error when the loop diverged or failed, the
/// row does not exist or the window is empty.
LoopPerformance loop_performance(const MechanicalClosedLoopResult& result, const PeriodicReference& reference, int row,
                                 double t_begin, double settle_fraction = 0.02, bool from_feedback = false);

}  // namespace ssmkit::control
