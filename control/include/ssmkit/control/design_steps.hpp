// Design steps around the tracking fit that are not pendulum-specific:
//  * feedforward_guess: the law's power-0 (feedforward) coefficients from the linearised
//    inverse dynamics m y*'' + c y*' + k y* = u of the tracked output (a mode or a 1-DOF plant),
//    a start for the fit with zero gains;
//  * design_with_gain_in_linear_part: a gain D_g y larger than the spectral gap is better kept
//    exact in the linear part of the system the reduced model is built for. Pass 0 fits with the
//    start's gain k0 in A; every further pass rebuilds the model around A + b k0 H with k0 = the
//    fitted total gain and refits, so the model's own parameter D_g is the small deviation c_g - k0;
//  * modal_damping_gain: the velocity-feedback gain that gives one mode a chosen closed-loop
//    damping ratio (ssm/feedback_law.hpp "Choosing outputs": fed back, not fitted);
//  * max_deviation: the ROM-vs-full-model check on a common output grid.
#pragma once

#include <ssmkit/control/feedback_law.hpp>
#include <ssmkit/control/periodic_reference.hpp>
#include <ssmkit/control/tracking_fit.hpp>
#include <ssmkit/core/timing.hpp>
#include <ssmkit/ssm/mechanical_spectrum.hpp>

#include <Eigen/Core>

#include <optional>
#include <utility>

namespace ssmkit::control {

/// Linear dynamics of the tracked output, m y'' + c y' + k y = u (units of the law's input).
struct OutputDynamics {
  double mass = 1.0;       ///< m > 0
  double damping = 0.0;    ///< c >= 0
  double stiffness = 0.0;  ///< k
};

/// D with the power-0 coefficients of input 0 set to the Fourier coefficients of
/// u* = m y*'' + c y*' + k y* on the law's harmonics (gains and other powers zero). Throws
/// ssmkit::Error when the law has more than one input or its Omega is not the reference's.
Eigen::VectorXd feedforward_guess(const PeriodicFeedbackLaw& law, const OutputDynamics& dynamics,
                                  const PeriodicReference& reference);

/// The gain g of the law term u = g (h^T v) (force shape b = load, velocity output h) that gives
/// mode `mode` (0-based) of a proportionally damped spectrum the closed-loop damping ratio
/// `target_ratio`. With the mass-normalised shape phi the mode's equation is
///   eta'' + (2 zeta w - g (b^T phi)(h^T phi)) eta' + w^2 eta = 0   (other modes' coupling neglected),
/// so g = -2 w (target - zeta) / ((b^T phi)(h^T phi)): negative for a collocated pair (b = h), the
/// damping the linear modal ROM of that mode then has exactly. Throws ssmkit::Error for a
/// non-proportional spectrum, an unknown mode, sizes != N, a target outside [0, 1), or a mode
/// that the actuator or the output does not see.
double modal_damping_gain(const ssm::MechanicalSpectrum& spectrum, int mode, const Eigen::VectorXd& load,
                          const Eigen::VectorXd& velocity_output, double target_ratio);

/// max |a_k - b_k| over t_k in [t0, t1] (common grid). Throws on different lengths.
double max_deviation(const Eigen::VectorXd& times, const Eigen::VectorXd& a, const Eigen::VectorXd& b, double t0,
                     double t1);

template <class Model>
struct LinearGainDesign {
  std::optional<Model> model;              ///< the last model, built around A + b k0 H
  FitResult fit;                           ///< in the model's parameters (D_g = c_g - k0)
  Eigen::VectorXd model_parameters;        ///< D for the model
  Eigen::VectorXd coefficients;            ///< the law's coefficients (D_g + k0)
  double linear_gain = 0;                  ///< k0 in the linear part
  int passes = 0;
  double build_s = 0, fit_s = 0;
};

/// passes >= 1; build(k0) returns the reduced model with gain k0 in its linear part, fit(model,
/// start) the tracking fit from `start` (model parameters). gain_index is the law's coefficient
/// of y^1 (e.g. law.index(1, 0, Harmonic::constant)).
template <class Build, class Fit>
auto design_with_gain_in_linear_part(Build&& build, Fit&& fit, int gain_index, const Eigen::VectorXd& start,
                                     double start_gain, int passes) {
  using Model = std::decay_t<decltype(build(0.0))>;
  LinearGainDesign<Model> d;
  Eigen::VectorXd total = start;
  d.linear_gain = start_gain;
  for (int pass = 0; pass < passes; ++pass) {
    if (pass > 0) d.linear_gain = total[gain_index];
    auto t0 = Clock::now();
    d.model.emplace(build(d.linear_gain));
    d.build_s += seconds_since(t0);
    t0 = Clock::now();
    Eigen::VectorXd D = total;
    D[gain_index] -= d.linear_gain;
    d.fit = fit(*d.model, D);
    d.fit_s += seconds_since(t0);
    total = d.fit.coefficients;
    total[gain_index] += d.linear_gain;
    d.passes = pass + 1;
  }
  d.model_parameters = d.fit.coefficients;
  d.coefficients = total;
  return d;
}

}  // namespace ssmkit::control
