// Ceres least-squares design of a periodic feedback law on a reduced model's periodic orbit
// (docs/ARCHITECTURE.md, Control fit): the unknowns are the law's coefficients D AND the orbit's start p0 = p(0);
// the model is integrated over ONE period from p0 by fixed-step RK4 (templated: Jets pass through
// the whole period) and the residuals are
//   1. tracking:    (y_row(t_k) - z*(t_k)) / (A sqrt(n)) at the n RK4 steps t_k of [0, T)
//                   (A = max |z* - mean z*|: the cost is relative RMSE^2 / 2);
//   2. periodicity: w_per * s (p(T) - p0) / A, with s = |d y_row / dp| at p = 0 (output units);
//   3. effort:      a hinge w_u max(0, |u_k| - u_max) / (u_max sqrt(n)) per step and input (a soft
//                   bound on the peak force) and/or w_rms u_k / sqrt(n) (a penalty on the RMS force),
//                   u_k = kappa(y(t_k), Omega t_k; D) from the law at the model's outputs y (the
//                   first law.outputs rows of the model's full state: [y; observed]).
//   4. optionally a Tikhonov term w_g D_q on chosen (free) gains: on the orbit alone a gain on y can
//      be traded against feedforward terms (tracking_fit.hpp, "The ill-posed direction");
// Coefficients can be held fixed at their start (e.g. a velocity gain chosen by rule for damping,
// design_steps.hpp modal_damping_gain, rather than fitted). Compared with fit_tracking_law (a
// transient from a given start over a window of periods) this poses the steady-state problem
// directly: one period of integration, no transient in the metric, and the orbit's start is
// optimised with it. The orbit need not be stable for the residuals to vanish, so stability is a
// result: periodic_orbit (shooting from the fitted p0, same RK4 discretisation) gives the Floquet
// multipliers of the fitted orbit.
#pragma once

#include <ssmkit/control/feedback_law.hpp>
#include <ssmkit/control/periodic_orbit.hpp>
#include <ssmkit/control/periodic_reference.hpp>
#include <ssmkit/control/reduced_model.hpp>

#include <Eigen/Core>

#include <string>
#include <vector>

namespace ssmkit::control {

struct PeriodicTrackingOptions {
  int tracked_row = 0;             ///< row of the model's full state [y; observed] that tracks z* (0..N-1)
  int steps_per_period = 200;      ///< RK4 steps over one period (>= 8); one tracking residual per step
  double periodicity_weight = 10;  ///< w_per (> 0): weight of p(T) - p0, in units of the reference amplitude
  double periodicity_tolerance = 1e-6;  ///< converged only when s |p(T) - p0| / A <= this (> 0)
  double effort_bound = 0;         ///< u_max (> 0, force units) of the hinge on |u_k|; 0: no bound
  double effort_weight = 10;       ///< w_u (>= 0) of the hinge
  double effort_rms_weight = 0;    ///< w_rms (>= 0, 1 / force units) of the RMS-force penalty; 0: none
  std::vector<int> fixed_coefficients;  ///< indices of D held at initial_coefficients (not fitted)
  double gain_regularization = 0;       ///< w_g (>= 0): residuals w_g D_q for q in regularized_coefficients
  std::vector<int> regularized_coefficients;  ///< e.g. the free gains (PeriodicFeedbackLaw::gain_indices())
  Eigen::VectorXd initial_coefficients; ///< start of D (size n_p); empty: zeros
  Eigen::VectorXd initial_state;   ///< start of p0 (size d); empty: the model's periodic orbit at the start D (zeros if shooting fails)
  int max_iterations = 100;        ///< Levenberg-Marquardt iterations (>= 1)
  double function_tolerance = 1e-12, gradient_tolerance = 1e-12, parameter_tolerance = 1e-10;  ///< Ceres (> 0)
  PeriodicOrbitOptions orbit;      ///< the stability check (steps_per_period and initial_guess are set from the fit)
  /// Throws ssmkit::Error listing every bad field (sizes against the model's d, n_p and N).
  void validate(int dimension, int parameter_count, int full_dimension) const;
};

struct PeriodicTrackingSummary {
  /// Ceres converged (not an iteration limit or a failure), the residuals are finite and the
  /// orbit closes (periodicity_defect <= periodicity_tolerance). A false fit is no result.
  bool converged = false;
  std::string termination;          ///< Ceres' report, one line
  std::string message;              ///< why not converged (empty when converged)
  int iterations = 0;
  double initial_cost = 0, final_cost = 0;
  double rmse = 0;                  ///< sqrt(mean (y_row - z*)^2) over the period on the model, output units
  double relative_rmse = 0;         ///< rmse / A
  double periodicity_defect = 0;    ///< s |p(T) - p0| / A
  double max_control = 0;           ///< max |u| over the period and the inputs
  double rms_control = 0;           ///< RMS of u over the period and the inputs
  bool effort_within_bound = true;  ///< max_control <= effort_bound (1e-3 slack; true without a bound)
  bool orbit_converged = false;     ///< shooting from the fitted p0 converged
  bool stable = false;              ///< every |Floquet multiplier| < 1 (the orbit attracts)
  double max_floquet_modulus = 0;
  double seconds = 0;
};

struct PeriodicTrackingResult {
  Eigen::VectorXd coefficients;  ///< D (n_p)
  Eigen::VectorXd initial_state; ///< p0 (d)
  Eigen::VectorXd times;         ///< t_k = k T / steps, k = 0..steps-1
  Eigen::VectorXd tracked;       ///< y_row(t_k) on the model
  Eigen::MatrixXd control;       ///< inputs x steps: u(t_k)
  PeriodicTrackingSummary summary;
};

/// Throws ssmkit::Error on bad input: options, a law that is not the model's (n_p, Omega, more
/// outputs than the model's full state), a reference whose period is not the law's, a reference
/// without amplitude, more free unknowns (free coefficients + d) than tracking samples. A fit that
/// does not converge comes back with summary.converged = false and a message.
template <ReducedModel M>
PeriodicTrackingResult fit_periodic_tracking(const M& model, const PeriodicFeedbackLaw& law, const PeriodicReference& reference,
                                             const PeriodicTrackingOptions& options = {});

}  // namespace ssmkit::control
