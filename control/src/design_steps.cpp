#include <ssmkit/control/design_steps.hpp>

#include <ssmkit/core/error.hpp>

#include <algorithm>
#include <cmath>

namespace ssmkit::control {

Eigen::VectorXd feedforward_guess(const PeriodicFeedbackLaw& law, const OutputDynamics& dynamics,
                                  const PeriodicReference& reference) {
  law.validate();
  require(law.inputs == 1, "feedforward_guess law inputs", law.inputs, "1 (any number of outputs: only the power-0 terms are set)");
  require(std::abs(law.omega - reference.omega()) <= 1e-12 * reference.omega(), "feedforward_guess law omega", law.omega,
          "the reference's Omega = " + to_display(reference.omega()) + " rad/s");
  require(std::isfinite(dynamics.mass) && dynamics.mass > 0, "OutputDynamics.mass", dynamics.mass, "> 0");
  const double m = dynamics.mass, c = dynamics.damping, k = dynamics.stiffness, w = reference.omega();
  Eigen::VectorXd D = Eigen::VectorXd::Zero(law.parameter_count());
  for (std::size_t q = 0; q < law.terms.size(); ++q) {
    const FeedbackTerm& t = law.terms[q];
    if (std::any_of(t.output_powers.begin(), t.output_powers.end(), [](int p) { return p > 0; })) continue;
    const auto Q = static_cast<Eigen::Index>(q);
    if (t.harmonic == 0) {
      D[Q] = k * reference.mean();
      continue;
    }
    if (t.harmonic > reference.harmonics()) continue;
    // y* = a_h cos(h w t) + b_h sin(h w t): u* = (k - m wh^2) y* + c y*'
    const double wh = t.harmonic * w, a = reference.cosines()[t.harmonic - 1], b = reference.sines()[t.harmonic - 1];
    D[Q] = t.trig == Trig::cosine ? (k - m * wh * wh) * a + c * wh * b : (k - m * wh * wh) * b - c * wh * a;
  }
  return D;
}

double modal_damping_gain(const ssm::MechanicalSpectrum& spectrum, int mode, const Eigen::VectorXd& load,
                          const Eigen::VectorXd& velocity_output, double target_ratio) {
  require(spectrum.proportional, "modal_damping_gain spectrum", "non-proportional", "a proportionally damped spectrum (undamped modes)");
  require(mode >= 0 && mode < spectrum.mode_count(), "modal_damping_gain mode", mode,
          "a computed mode 0.." + std::to_string(spectrum.mode_count() - 1));
  require(load.size() == spectrum.dof() && velocity_output.size() == spectrum.dof(), "modal_damping_gain load/output size",
          std::to_string(load.size()) + ", " + std::to_string(velocity_output.size()), "N = " + std::to_string(spectrum.dof()));
  require(std::isfinite(target_ratio) && target_ratio >= 0 && target_ratio < 1, "modal_damping_gain target_ratio", target_ratio,
          "a damping ratio in [0, 1)");
  const Eigen::VectorXd phi = spectrum.modes.col(mode);
  const double coupling = load.dot(phi) * velocity_output.dot(phi);
  require(std::abs(coupling) > 1e-14 * load.norm() * velocity_output.norm(), "modal_damping_gain coupling (b^T phi)(h^T phi)",
          coupling, "nonzero: the actuator and the velocity output must both see the mode");
  const double w = spectrum.frequencies(mode), zeta = spectrum.damping_ratios(mode);
  return -2 * w * (target_ratio - zeta) / coupling;
}

double max_deviation(const Eigen::VectorXd& times, const Eigen::VectorXd& a, const Eigen::VectorXd& b, double t0,
                     double t1) {
  require(a.size() == times.size() && b.size() == times.size(), "max_deviation sizes",
          std::to_string(a.size()) + ", " + std::to_string(b.size()), "one value per time (" + std::to_string(times.size()) + ")");
  double worst = 0;
  for (Eigen::Index k = 0; k < times.size(); ++k)
    if (times[k] >= t0 - 1e-12 && times[k] <= t1 + 1e-12) worst = std::max(worst, std::abs(a[k] - b[k]));
  return worst;
}

}  // namespace ssmkit::control
