// The superharmonic resonance Omega ~ omega / k (k >= 2) of a 2-D normal-form SSM under a periodic load
// (docs/ARCHITECTURE.md, "Beyond O(eps): the load as phase variables"). At O(eps) no term of R1 is resonant there;
// the SSM over (p, u, conj u), u = eps e^{i Omega t} (MechanicalSsmBuilder::phase_expansion) keeps in R the
// near-resonant terms of higher degree in u: the eps^k term u^k that drives the master at k Omega, and e.g.
// q u conj(u) (an eps^2 detuning and damping), q^2 conj(u)^3. In the frame w = q e^{-i k Omega t} they are autonomous
// (RotatingDynamics with ratio k, each term's harmonic a - b and power eps^{a+b}); its fixed points are the periodic
// responses, whose output has its k-th harmonic from the master and the lower ones from W's u-terms.
// The coefficients depend on Omega: solved at the Chebyshev nodes of [omega_low, omega_high] and interpolated
// (OmegaSeries, with the series' tail as the error estimate), as the O(eps) part of forced_dynamics.hpp.
// Bad input throws ssmkit::Error naming the field: a ratio k < 2, an eps order below k, a range whose middle is
// not near omega / k, an SSM that is not a 2-D normal form.
#pragma once

#include <ssmkit/ssm/continuation.hpp>
#include <ssmkit/ssm/mechanical_ssm.hpp>
#include <ssmkit/ssm/rotating_dynamics.hpp>

#include <Eigen/Core>

#include <memory>
#include <string>
#include <vector>

namespace ssmkit::ssm {

struct SuperharmonicOptions {
  double omega_low = 0;          ///< rad/s, > 0: the range the model is built for, around omega / ratio
  double omega_high = 0;         ///< rad/s, > omega_low
  int ratio = 3;                 ///< k >= 2: the resonance Omega ~ omega / k
  int eps_order = 0;             ///< degree in (u, conj u), k..the SSM's order (0: k)
  int nodes = 7;                 ///< Chebyshev nodes of the range, 1..64 (each one phase expansion)
  double omega_reference = 0;    ///< rad/s, >= 0: where the kept terms are decided (0: the range's middle)
  double ratio_tolerance = 0.05; ///< in (0, 0.5): largest |k Omega_ref - omega| / omega
  std::string where = "SuperharmonicOptions";  ///< prefix of error messages (the config's key)
  void validate() const;
};

struct SuperharmonicStatistics {
  int nodes = 0;
  long factorizations = 0;       ///< over all nodes
  double seconds = 0, seconds_per_node = 0;
  double max_backward_error = 0;
  /// Interpolation error estimate of the kept coefficients (|c_{n-2}| + |c_{n-1}| over sum |c_i| of each series,
  /// the worst term) and of the output rows.
  double forcing_tail = 0, output_tail = 0;
  double response_scale = 0;     ///< U = eps^k |c_k| / |Re lambda|: |q| of the linear superharmonic peak
};

class SuperharmonicDynamics {
 public:
  [[nodiscard]] const RotatingDynamics& dynamics() const { return dynamics_; }
  [[nodiscard]] int ratio() const { return ratio_; }
  [[nodiscard]] int eps_order() const { return eps_order_; }
  [[nodiscard]] double eps() const { return load_.eps; }
  [[nodiscard]] const PeriodicLoad& load() const { return load_; }
  [[nodiscard]] double omega_low() const { return lo_; }
  [[nodiscard]] double omega_high() const { return hi_; }
  [[nodiscard]] double omega_reference() const { return reference_; }
  [[nodiscard]] const SuperharmonicStatistics& statistics() const { return statistics_; }
  /// Row names: the system's outputs, then "pair 1" (the master's modal amplitude phi^T M x).
  [[nodiscard]] const std::vector<std::string>& output_names() const { return names_; }

  /// The SSM's master coordinates p(t) on the orbit of the fixed point x = (Re w, Im w): q = w e^{i k Omega t}.
  [[nodiscard]] Eigen::VectorXcd coordinates(const Eigen::VectorXd& x, double omega, double t) const;
  /// Every output row at time t on that orbit: Re sum_n Y_n(Omega) p^m u^a conj(u)^b, u = eps e^{i Omega t}.
  [[nodiscard]] Eigen::VectorXd outputs_at(const Eigen::VectorXd& x, double omega, double t) const;
  /// |y_h| per row: twice the modulus of the h-th Fourier coefficient of y(t) (h >= 1; exact: y is a trigonometric
  /// polynomial of degree <= k order, sampled at more than twice that).
  [[nodiscard]] Eigen::VectorXd harmonic_amplitudes(const Eigen::VectorXd& x, double omega, int h) const;
  /// max over a period of |y(t)| per row (samples 64 k order points, then golden-section on the largest: to ~1e-12).
  [[nodiscard]] Eigen::VectorXd amplitudes(const Eigen::VectorXd& x, double omega) const;
  /// The full model's state at t = 0 on the orbit: W, V of the phase expansion solved at Omega itself.
  void full_state(MechanicalSsmBuilder& builder, const Eigen::VectorXd& x, double omega, Eigen::VectorXd& x0,
                  Eigen::VectorXd& v0) const;
  /// The state of the linear superharmonic response at Omega: w = -eps^k c_k / (lambda - i k Omega).
  [[nodiscard]] Eigen::VectorXd linear_state(double omega) const;

 private:
  friend SuperharmonicDynamics superharmonic_dynamics(const MechanicalSsm&, MechanicalSsmBuilder&, const PeriodicLoad&,
                                                      const SuperharmonicOptions&);
  explicit SuperharmonicDynamics(RotatingDynamics d) : dynamics_(std::move(d)) {}
  RotatingDynamics dynamics_;
  const MechanicalSsm* ssm_ = nullptr;
  PeriodicLoad load_;
  std::shared_ptr<const MultiIndexSet> set_;  // (p, u, conj u)
  std::vector<std::vector<OmegaSeries>> rows_;  // per output row, per index of set_: Y_n(Omega)
  std::vector<std::string> names_;
  int ratio_ = 3, eps_order_ = 3, pair_ = 0, conj_ = 1;
  double lo_ = 0, hi_ = 0, reference_ = 0;
  std::complex<double> lambda_{};
  SuperharmonicStatistics statistics_;
};

/// The model of `ssm` (a 2-D normal form, built by `builder`) under `load` (harmonic 1) near omega / k.
SuperharmonicDynamics superharmonic_dynamics(const MechanicalSsm& ssm, MechanicalSsmBuilder& builder, const PeriodicLoad& load,
                                             const SuperharmonicOptions& options);

/// The response curve over [omega_low, omega_high] by continuation in Omega from the linear response at omega_low
/// (on x / U and F / (Omega_ref U)), with stability and folds; u = x (physical), mu = Omega.
ContinuationBranch superharmonic_sweep(const SuperharmonicDynamics& model, double max_step = 0.02, int max_points = 4000);

}  // namespace ssmkit::ssm
