// Backbone and forced response of a 2-D SSM from its reduced dynamics alone, in polar form.
// The normal form on a complex pair (master coordinates q, conj q) with one resonant harmonic h:
//   q' = lambda q + sum_{k>=1} gamma_k q^{k+1} conj(q)^k + eps f e^{i h Omega t}     (h Omega ~ Im lambda)
// With q = rho e^{i theta} and psi = theta - h Omega t:
//   rho'     = a(rho) + eps Re(f e^{-i psi}),   a(rho) = Re(lambda) rho + sum Re(gamma_k) rho^{2k+1}
//   rho psi' = rho (b(rho) - h Omega) + eps Im(f e^{-i psi}),   b(rho) = Im(lambda) + sum Im(gamma_k) rho^{2k}
// Fixed points lie on the level set a^2 + rho^2 (b - h Omega)^2 = eps^2 |f|^2, solved for Omega
// explicitly on a rho grid (every branch, isolas included; no continuation in Omega), and are
// periodic orbits q(t) = rho e^{i (h Omega t + psi)} of the reduced dynamics. Stability: the
// eigenvalues of the 2x2 Jacobian of (rho', psi') (similar to the Cartesian one at a fixed point).
#pragma once

#include <array>
#include <complex>
#include <string>
#include <vector>

namespace ssmkit::ssm {

/// The reduced dynamics above. gamma[k-1] multiplies q^{k+1} conj(q)^k (R0's coefficient at the
/// multi-index (k+1, k)); forcing is f, R1's coefficient at (m = 0, h). For a load eps f0 cos(Omega t)
/// at primary resonance with the normalisation v^T B v = 1 (left vector = v; docs/ARCHITECTURE.md,
/// Systems): f = phi^T f0 / 2,
/// phi the displacement part of v (the e^{+i Omega t} half of the cosine; the other half is not resonant).
struct PolarNormalForm {
  std::complex<double> lambda{0.0, 1.0};          ///< master eigenvalue, Im lambda > 0 (the member of the pair q follows)
  std::vector<std::complex<double>> gamma;        ///< gamma_1, gamma_2, ...: finite (may be empty: linear)
  std::complex<double> forcing{0.0, 0.0};         ///< f per unit eps, finite (0: autonomous, backbone only)
  int harmonic = 1;                               ///< h >= 1: resonance h Omega ~ Im lambda (1: primary)

  /// Throws ssmkit::Error listing every violation (non-finite entries, Im lambda <= 0, h < 1).
  void validate() const;
  [[nodiscard]] double a(double rho) const;           ///< radial rate of the autonomous part
  [[nodiscard]] double b(double rho) const;           ///< angular rate (rad/s) of the autonomous part
  [[nodiscard]] double a_over_rho(double rho) const;  ///< a(rho)/rho, finite at rho = 0
  [[nodiscard]] double da(double rho) const;          ///< a'(rho)
  [[nodiscard]] double db(double rho) const;          ///< b'(rho)
};

/// One backbone point: the free oscillation on the SSM at normal-form amplitude rho.
/// damping is SSMLearn's instantaneous damping ratio -a/(rho |b|) (decay rate over frequency);
/// at rho = 0 it is -Re lambda / Im lambda = zeta / sqrt(1 - zeta^2) for lambda = -zeta w + i w sqrt(1 - zeta^2),
/// i.e. the modal zeta to relative zeta^2 / 2.
struct BackbonePoint {
  double rho = 0;         ///< normal-form amplitude |q|
  double frequency = 0;   ///< b(rho), rad/s (the damped instantaneous frequency theta')
  double damping = 0;     ///< -a(rho) / (rho |b(rho)|), dimensionless
  double decay_rate = 0;  ///< -a(rho) / rho, 1/s (the amplitude decays like e^{-decay_rate t} locally)
};

struct BackboneOptions {
  double rho_max = 0;   ///< > 0, finite: the last amplitude (stay inside the SSM's domain of convergence)
  int points = 201;     ///< >= 2, uniform in rho from 0 to rho_max inclusive
  void validate() const;
};

/// Throws ssmkit::Error for an invalid form or options.
std::vector<BackbonePoint> backbone(const PolarNormalForm& form, const BackboneOptions& options);

/// One fixed point of the polar system: the periodic orbit q(t) = rho e^{i (h omega t + psi)}.
struct FixedPoint {
  double omega = 0;   ///< forcing frequency Omega, rad/s
  double rho = 0;     ///< > 0 (forced fixed points never sit at rho = 0)
  double psi = 0;     ///< phase lag of q behind the forcing harmonic, in (-pi, pi]
  bool stable = false;                                 ///< both Jacobian eigenvalues have negative real part
  std::array<std::complex<double>, 2> eigenvalues{};   ///< of the 2x2 Jacobian of (rho', psi')
};

/// q(t) = rho e^{i (h Omega t + psi)}: the master coordinate on the periodic orbit of `point`, with
/// the time origin of the forcing (the forcing term is eps f e^{i h Omega t}; a load f0 cos(Omega t)
/// peaks at t = 0). The physical orbit is W(q(t), conj q(t), Omega t) on the SSM.
std::complex<double> master_coordinate(const PolarNormalForm& form, const FixedPoint& point, double t);
/// The angle theta(t) = h Omega t + psi of q(t).
double orbit_phase(const PolarNormalForm& form, const FixedPoint& point, double t);

/// (rho', psi') at any (rho > 0, psi) for forcing amplitude eps and frequency Omega.
std::array<double, 2> polar_vector_field(const PolarNormalForm& form, double eps, double omega, double rho, double psi);
/// Its Jacobian d(rho', psi')/d(rho, psi), row-major, analytic.
std::array<double, 4> polar_jacobian(const PolarNormalForm& form, double eps, double omega, double rho, double psi);

struct ForcedResponseOptions {
  double epsilon = 1;      ///< eps > 0, finite: the level set is eps |f|
  double omega_min = 0;    ///< rad/s, 0 < omega_min < omega_max
  double omega_max = 0;    ///< rad/s, finite
  double rho_max = 0;      ///< > 0, finite: fixed points are sought for rho in (0, rho_max]
  int rho_points = 2000;   ///< >= 16: the grid on which turning points (eps^2|f|^2 = a^2) are bracketed
  double tolerance = 2e-3; ///< (0, 0.1]: largest step between points, relative to the Omega range and rho extent
  int max_points = 200000; ///< >= 100: budget for all branches together
  void validate() const;
};

/// One connected piece of the response curve inside [omega_min, omega_max], ordered along the curve.
struct ForcedResponseBranch {
  std::vector<FixedPoint> points;
  bool closed = false;              ///< an isola entirely inside the range (last point repeats the first)
  bool reaches_rho_max = false;     ///< an end sits at rho_max: the curve goes on beyond it
  int interval = 0;                 ///< which rho interval of the level set it comes from (0 = lowest)
};

/// Numerical outcome of forced_response (never thrown).
struct ForcedResponseSummary {
  int level_set_intervals = 0;  ///< rho intervals where eps^2|f|^2 >= a^2 (each one curve: the first from rho -> 0 is
                                ///< the main branch, any other an isola unless it reaches rho_max)
  int isolas = 0;               ///< closed curves not connected to rho -> 0 with some point in the range (whole or in pieces)
  int folds = 0;                ///< stability changes along the branches (saddle-nodes, Hopf points); each is
                                ///< bisected on the curve: two points ~1e-16 apart straddle it
  int points = 0;
  bool reaches_rho_max = false;  ///< some curve leaves through rho_max: raise rho_max or accept the truncation
  bool point_budget_exhausted = false;  ///< refinement stopped at max_points: coarser than tolerance somewhere
  bool range_misses_backbone = false;   ///< [omega_min, omega_max] holds no backbone frequency b(rho)/h, rho <= rho_max:
                                        ///< what is left there is the far off-resonant tail, outside the normal form's use
  std::string message;          ///< empty, or what went wrong and what to change (empty range, truncation)
};

struct ForcedResponse {
  std::vector<ForcedResponseBranch> branches;
  ForcedResponseSummary summary;
};

/// Every fixed point with Omega in [omega_min, omega_max] and rho in (0, rho_max]. Throws
/// ssmkit::Error for an invalid form or options and for eps |f| = 0 (no forcing).
ForcedResponse forced_response(const PolarNormalForm& form, const ForcedResponseOptions& options);

/// Every fixed point at one Omega with rho in (0, rho_max] (sign changes of a^2 + rho^2 (b - h Omega)^2
/// - eps^2|f|^2 on rho_points grid intervals, refined by bisection; a tangential double root, i.e.
/// Omega exactly at a fold, can be missed). Ascending in rho. Throws like forced_response.
std::vector<FixedPoint> fixed_points_at(const PolarNormalForm& form, double eps, double omega, double rho_max,
                                        int rho_points = 4000);

/// The fixed point at (omega, rho) on the level set: psi from e^{-i psi} = -(a + i rho (b - h omega)) / (eps f),
/// and its stability.
FixedPoint make_fixed_point(const PolarNormalForm& form, double eps, double omega, double rho);

}  // namespace ssmkit::ssm
