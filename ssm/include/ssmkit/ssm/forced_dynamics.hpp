// The forced response model of a normal-form SSM of m >= 1 complex master pairs under a periodic load
// (docs/ARCHITECTURE.md, "Forced response, one model for every normal-form SSM"):
//  - the phase-rotated reduced dynamics (rotating_dynamics.hpp): each pair j (its master coordinate
//    q_j with Im lambda > 0) answers at r_j Omega, r_j = round(omega_j / Omega_ref) (omega_j = Im lambda_j),
//    and w_j = q_j e^{-i r_j Omega t}; the autonomous R's kept monomials up to `order` (rows by pair,
//    exponents in pair order (q_0, conj q_0, q_1, ...)), and the O(eps) part's kept terms with their
//    coefficients interpolated in Omega on the Chebyshev nodes of [lo, hi] (OmegaSeries);
//  - the output map: every output row of the system and the physical modal amplitude of every master
//    pair (eta_j = phi_j^T M x with phi_j the real M-normalised mode shape), as
//      y(t) = Re sum_m Y_m p(t)^m + eps sum_terms (Y1(Omega) p(t)^e e^{i h Omega t} + c.c.),
//    p(t) the SSM's master coordinates on the periodic orbit, q_j(t) = w_j e^{i r_j Omega t};
//  - on a fixed point x of the rotated dynamics: p(t), y(t), max_t |y(t)| per row, and the full model's
//    state (x, v) at t = 0 on the orbit (to start a full-model run there).
// The non-autonomous part is the load's O(eps) part to Taylor order nonautonomous_order in p
// (MechanicalSsmBuilder::forced with the SSM, solved at each node): its kept R1 terms (p^0: the load's
// projection; order > 0 e.g. |q|^2 e^{i Omega t} and q^2 e^{-i Omega t} for a 2-D SSM) and W1's output
// terms, with their exponents, in the same structures.
// Bad input throws ssmkit::Error: not a normal form of complex pairs, a load resonant with no master,
// masters without the ratio (omega_j / Omega_ref far from an integer), options out of range.
#pragma once

#include <ssmkit/ssm/mechanical_ssm.hpp>
#include <ssmkit/ssm/rotating_dynamics.hpp>

#include <Eigen/Core>

#include <functional>
#include <string>
#include <utility>
#include <vector>

namespace ssmkit::ssm {

struct ForcedDynamicsOptions {
  double omega_low = 0;            ///< rad/s, > 0: the forcing frequencies the model is built for, [omega_low, omega_high]
  double omega_high = 0;           ///< rad/s, > omega_low
  int nodes = 7;                   ///< Chebyshev nodes of [lo, hi] where the O(eps) part is solved, 1..64 (1: constant in Omega)
  int order = 0;                   ///< the autonomous part's truncation, 1..the SSM's order (0: the SSM's order)
  /// Taylor order K in p of the O(eps) part, 0..order - 1 (0: the load's p^0 part). Each node then solves
  /// (K + 1)(K + 2)/2 shifts Lambda_m + i k Omega per load harmonic k for a 2-D SSM, (number of multi-indices
  /// of order <= K) in general, one factorisation each (MechanicalSsmBuilder::forced with the SSM).
  int nonautonomous_order = 0;
  /// rad/s, >= 0: where the ratios r_j and the kept forcing terms are decided, so they do not change along a
  /// sweep (0: the middle of [lo, hi]).
  double omega_reference = 0;
  /// Largest relative detuning |r_j Omega_ref - omega_j| / omega_j of a master pair, in (0, 0.5): beyond it the
  /// masters lack the ratio (the pair does not answer at an integer multiple of Omega).
  double ratio_tolerance = 0.05;
  std::string where = "ForcedDynamicsOptions";  ///< prefix of error messages
  /// Throws ssmkit::Error naming every invalid field.
  void validate() const;
};

/// One O(eps) term of the output map: eps (Y1(Omega) p^exponents e^{i harmonic Omega t} + c.c.) per row.
/// A self-conjugate term (harmonic 0, exponents equal to their conjugate) is real and counted once.
struct ForcedOutputTerm {
  std::vector<int> exponents;        ///< d powers over the SSM's master coordinates (all 0: the p^0 term)
  int harmonic = 1;                  ///< h >= 0
  std::vector<OmegaSeries> rows;     ///< Y1(Omega) per row of the output map
  bool self_conjugate = false;
};

/// The rows y(t) of the forced response: the system's outputs, then one modal amplitude per master pair.
struct ForcedOutputMap {
  std::vector<std::string> names;     ///< per row: the output's name ("output k" without one), then "mode k" (1-based)
  int outputs = 0;                    ///< the first `outputs` rows are the system's output rows
  Eigen::MatrixXcd autonomous;        ///< rows x (the SSM's multi-indices of order <= order): Y_m
  std::vector<ForcedOutputTerm> forced;
  [[nodiscard]] Eigen::Index rows() const { return autonomous.rows(); }
};

/// What the O(eps) part cost over the nodes and how well its Chebyshev series resolve it.
struct ForcedDynamicsStatistics {
  int nodes = 0, nonautonomous_order = 0;
  long factorizations = 0, solves = 0;  ///< over all nodes
  /// Shifts solved by GMRES against a nearby shift's factor, its iterations, and the misses then factorised
  /// (ParametricPartStatistics), over all nodes.
  long nearby_solves = 0, nearby_iterations = 0, nearby_fallbacks = 0;
  double seconds = 0;                   ///< of the O(eps) solves over all nodes
  double seconds_per_node = 0;
  double max_backward_error = 0;
  /// Interpolation-error estimates of the Chebyshev series, per row of the forcing (output), the worst row:
  /// sum over the row's terms of U^|m| (|c_{n-2}| + |c_{n-1}|) relative to sum U^|m| sum |c_n|, the relative error
  /// of the O(eps) part at the amplitude U (a bound when the coefficients fall by >= 2 per degree).
  double forcing_tail = 0, output_tail = 0;
  double response_scale = 0;  ///< U = max_j eps |f_j| / |Re lambda_j|: |q| of the linear resonance
};

class ForcedDynamics {
 public:
  [[nodiscard]] const PhaseRotatedNormalForm& form() const { return dynamics_.form(); }
  [[nodiscard]] const RotatingDynamics& dynamics() const { return dynamics_; }
  [[nodiscard]] const ForcedOutputMap& output_map() const { return outputs_; }
  [[nodiscard]] int modes() const { return dynamics_.modes(); }
  [[nodiscard]] int order() const { return order_; }
  [[nodiscard]] int nonautonomous_order() const { return nonautonomous_order_; }
  [[nodiscard]] const ForcedDynamicsStatistics& statistics() const { return statistics_; }
  [[nodiscard]] double eps() const { return load_.eps; }
  /// The load's harmonics k (PeriodicLoad::harmonics).
  [[nodiscard]] const std::vector<int>& load_harmonics() const { return load_.harmonics; }
  [[nodiscard]] double omega_low() const { return lo_; }
  [[nodiscard]] double omega_high() const { return hi_; }
  [[nodiscard]] double omega_reference() const { return reference_; }
  /// The SSM coordinate of each pair's q_j (Im lambda > 0), in pair order.
  [[nodiscard]] const std::vector<int>& pair_coordinates() const { return pair_; }
  /// omega_j = Im lambda_j per pair, rad/s.
  [[nodiscard]] const Eigen::VectorXd& pair_frequencies() const { return omega_; }
  /// Samples per forcing period of amplitudes(): 16 x the highest harmonic of y(t) (>= 128).
  [[nodiscard]] int samples_per_period() const { return samples_; }

  /// The SSM's master coordinates p(t) (its coordinate order) on the periodic orbit of the fixed point x
  /// (2m entries, Cartesian (Re w_0, Im w_0, ...)) at forcing frequency Omega.
  [[nodiscard]] Eigen::VectorXcd coordinates(const Eigen::VectorXd& x, double omega, double t) const;
  /// Every row of the output map at time t on that orbit (with_load = false: the autonomous rows alone, for
  /// orbits of the unforced dynamics such as backbones).
  [[nodiscard]] Eigen::VectorXd outputs_at(const Eigen::VectorXd& x, double omega, double t, bool with_load = true) const;
  /// max over one forcing period of |y(t)| per row: samples_per_period() samples, each local maximum within
  /// the sampling error of the largest refined by golden section (the sampled maximum of a trigonometric
  /// polynomial of degree K is within K^2 (pi / N)^2 / 2 of the true one, Bernstein: 2 % at N = 16 K).
  [[nodiscard]] Eigen::VectorXd amplitudes(const Eigen::VectorXd& x, double omega, bool with_load = true) const;
  /// The full model's displacement and velocity at t = 0 on the orbit: W(p(0)), V(p(0)) truncated at order()
  /// plus eps times the O(eps) part to nonautonomous_order() solved at Omega itself (its shifts at Omega, on
  /// `builder`, the one the SSM and this model were built with).
  void full_state(MechanicalSsmBuilder& builder, const Eigen::VectorXd& x, double omega, Eigen::VectorXd& x0,
                  Eigen::VectorXd& v0) const;
  /// The same model with the autonomous part truncated at a lower order (1..order()): its monomials and output
  /// columns of higher degree dropped, the O(eps) part kept (no new solves).
  [[nodiscard]] ForcedDynamics truncated(int order) const;
  /// The same with the O(eps) part cut to Taylor order nonautonomous_order (0..min(nonautonomous_order(), order - 1))
  /// too: its forcing and output terms of higher degree in p dropped, no new solves. The O(eps) coefficients of
  /// degree k do not depend on where the expansion stops, so this is forced_dynamics at (order,
  /// nonautonomous_order) on the same nodes, to rounding; statistics() stay those of the solves made.
  [[nodiscard]] ForcedDynamics truncated(int order, int nonautonomous_order) const;
  /// The same model at another load amplitude eps (finite, >= 0): the rotated field already takes eps as an
  /// argument (its O(eps) coefficients are per unit eps), and the O(eps) output terms, linear_scale() and
  /// full_state() follow eps(); no new solves.
  [[nodiscard]] ForcedDynamics with_eps(double eps) const;
  /// The linear response scale: max over the p^0 forcing terms of eps |c(Omega_ref)| / |Re lambda_j| (|w_j| at a
  /// linear resonance; |Re lambda_j| floored at 1e-6 |lambda_j| for an undamped pair).
  [[nodiscard]] double linear_scale() const;

 private:
  friend ForcedDynamics forced_dynamics(const MechanicalSsm&, MechanicalSsmBuilder&, const PeriodicLoad&,
                                        const ForcedDynamicsOptions&);
  friend ForcedDynamics unforced_dynamics(const MechanicalSsm&, const MechanicalSystem&, const ForcedDynamicsOptions&);
  friend ForcedDynamics parametric_dynamics(const MechanicalSsm&, MechanicalSsmBuilder&, const PeriodicStiffness&,
                                            const ForcedDynamicsOptions&);
  /// The O(eps) part at Omega to Taylor order K with the kept set of Omega_ref, in the load's harmonics (empty:
  /// builder.forced(ssm, load, ...); parametric_dynamics gives its own, and the load then carries eps and the harmonics).
  using Expansion = std::function<ForcedExpansion(MechanicalSsmBuilder&, double omega, int order, double omega_reference)>;
  static ForcedDynamics make(const MechanicalSsm& ssm, const MechanicalSystem& system, MechanicalSsmBuilder* builder,
                             const PeriodicLoad& load, const ForcedDynamicsOptions& options, Expansion expansion = {});
  explicit ForcedDynamics(RotatingDynamics dynamics) : dynamics_(std::move(dynamics)) {}
  RotatingDynamics dynamics_;
  ForcedOutputMap outputs_;
  const MechanicalSsm* ssm_ = nullptr;
  PeriodicLoad load_;
  Expansion expansion_;  // empty: the load's
  std::vector<int> pair_, conj_;
  Eigen::VectorXd omega_;
  int order_ = 0, nonautonomous_order_ = 0, samples_ = 128, harmonic_ = 1;
  ForcedDynamicsStatistics statistics_;  // harmonic_: the highest harmonic of y(t)
  Eigen::Index columns_ = 0;  // multi-indices of order <= order_
  double lo_ = 0, hi_ = 0, reference_ = 0;
};

/// The forced response model of `ssm` (built by `builder`) under `load`; it keeps a pointer to `ssm`, which
/// must outlive it. Outputs: builder.system().outputs and the master pairs' modal amplitudes.
/// Solves the O(eps) part at options.nodes frequencies. Throws ssmkit::Error for invalid options, an SSM
/// that is not a normal form of complex pairs, masters lacking the ratio, a load resonant with no master
/// (no load harmonic k = r_j), or a resonant harmonic the SSM's normal-form tolerance does not keep in R.
ForcedDynamics forced_dynamics(const MechanicalSsm& ssm, MechanicalSsmBuilder& builder, const PeriodicLoad& load,
                               const ForcedDynamicsOptions& options);

/// The same model without a load (eps = 0, no forcing terms, no O(eps) outputs): the autonomous reduced dynamics
/// rotated at the ratios r_j = round(omega_j / Omega_ref), for backbones. options.omega_low/high only bound
/// Omega_ref's default; outputs as forced_dynamics'. Throws like forced_dynamics (no load checks).
ForcedDynamics unforced_dynamics(const MechanicalSsm& ssm, const MechanicalSystem& system, const ForcedDynamicsOptions& options);

// ---- the forced response by continuation in Omega -------------------------------------------------

/// How frequency_sweep finds every branch of fixed points over [omega_low, omega_high]: from the linear response
/// at both ends, from a grid of guesses at seed frequencies (isolas), from extra guesses (e.g. backbone points),
/// and by switching branches at every branch point. The continuation runs on x / U (U = linear_scale()) and
/// F / (Omega_ref U), so its tolerances are relative.
struct FrequencySweepOptions {
  int seed_frequencies = 5;          ///< >= 0: interior Omega values of the isola seeding (evenly spaced; 0: no grid)
  int seed_amplitudes = 3;           ///< >= 1: amplitudes per pair, (k / seed_amplitudes) max_seed_amplitude U, each at 4 phases, and the pair at rest
  double max_seed_amplitude = 1.5;   ///< > 0, in units of U
  std::vector<Eigen::VectorXd> guesses;  ///< extra guesses of the state x (2m entries, physical), tried at every seed frequency
  double max_step = 0.02;            ///< > 0: the continuation's largest step, in arclength of the scaled variables
  int max_points = 2000;             ///< >= 1: points per leg
  bool branch_switching = true;      ///< continue the other branch through every branch point
  int max_branches = 24;             ///< >= 1: branches at most (a warning says when the cap stopped the search)
  double max_amplitude = 4;          ///< > 0, in units of U: a seeded branch whose every point is above it is dropped (a
                                     ///< spurious root of the truncated polynomial far beyond the SSM's domain)
  /// >= 0, |w| units: the amplitude scale U of the scaled variables (0: model.linear_scale(), the linear resonance's
  /// |w|; a model without a p^0 forcing term, such as parametric excitation's, has none and needs one here)
  double scale = 0;
  void validate() const;
};

struct FrequencySweep {
  std::vector<ContinuationBranch> branches;   ///< u = x (physical), mu = Omega (rad/s); tangents in the scaled variables
  std::vector<std::string> warnings;          ///< a start that failed, a leg that stalled or hit max_points, the cap
  SeedSummary seeds;                          ///< of the grid and the extra guesses
  int dropped = 0;                            ///< branches dropped above max_amplitude
  double scale = 1;                           ///< U
};

/// Every branch of fixed points of `model` at its eps over its range, with stability, folds, Hopf and branch
/// points (continuation.hpp). Throws ssmkit::Error for invalid options or guesses of the wrong size; numerical
/// outcomes are warnings in the result, with every point found kept.
FrequencySweep frequency_sweep(const ForcedDynamics& model, const FrequencySweepOptions& options = {});

// ---- backbones ------------------------------------------------------------------------------------------

/// The backbones of a 2m-D normal form: families of periodic orbits q_j = w_j e^{i r_j Omega t} of the unforced
/// reduced dynamics with its linear damping scaled by a factor kappa that lets them exist,
///   0 = F_j(w, Omega; eps = 0) - kappa Re(lambda_j) w_j,   j = 0..m-1,
/// one family member per amplitude a of a gauge pair k (w_k = a > 0, real: the phase symmetry fixed), unknowns
/// the other w_j, Omega and kappa. Undamped (Re lambda = 0 and Hamiltonian terms) this is exactly the conservative
/// families' (kappa drops out); for m = 1 it is the polar backbone Omega = b(rho), with -kappa Re lambda = a(rho) / rho
/// the damping along it; for lightly damped 2m-D forms kappa ~ 1 + the nonlinear damping's share, and the
/// family is where the forced response's peaks lie (where forcing balances damping). Branches: single-mode
/// (w_j = 0 for j != k, one per pair) from a small amplitude; coupled ones by branch switching at their branch
/// points and from seeds (the other pairs at amplitudes and phases 0, pi/2, pi, 3 pi/2 relative to the gauge's);
/// the state is Cartesian, regular where a pair is at rest (where the single-mode branches lie).
struct BackboneFamilyOptions {
  double max_amplitude = 0;    ///< > 0: the gauge pair's largest |w_k| (normal-form units)
  int seed_amplitudes = 3;     ///< >= 0: amplitudes a of the coupled seeds, (k / seed_amplitudes) max_amplitude
  double max_step = 0.02;      ///< > 0, arclength of the variables scaled by max_amplitude and the master frequency
  int max_points = 1000;       ///< >= 1 per leg
  int max_branches = 16;       ///< >= 1
  void validate() const;
};

struct BackboneFamilyPoint {
  Eigen::VectorXd state;       ///< (Re w_0, Im w_0, ...): the orbit at t = 0
  double omega = 0;            ///< rad/s: q_j turns at r_j Omega
  double kappa = 1;            ///< the linear damping's scale that balances the orbit
  double damping = 0;          ///< -kappa Re(lambda_k) / (r_k Omega) of the gauge pair: the decay rate per radian
};

struct BackboneFamily {
  int gauge = 0;               ///< the pair k whose amplitude parametrises the branch
  std::string family;          ///< "mode k" (pair k alone, 1-based), or coupled: "in-phase", "anti-phase", "elliptic" (1:1), "coupled"
  std::vector<BackboneFamilyPoint> points;
  std::vector<Bifurcation> bifurcations;  ///< of the continuation in a (u: the unknowns, mu = a)
  ContinuationSummary summary;
};

struct BackboneFamilies {
  std::vector<BackboneFamily> branches;
  std::vector<std::string> warnings;
};

/// The backbones of `model` (its autonomous part; the load is ignored). Throws ssmkit::Error for invalid options.
BackboneFamilies backbone_families(const ForcedDynamics& model, const BackboneFamilyOptions& options);

}  // namespace ssmkit::ssm
