// The SSM study of a mechanical system as library calls: what `ssmkit ssm` runs, stage by stage,
// for any program that has a MechanicalSystem (docs/ARCHITECTURE.md "The SSM study"):
//   spectrum_for_order      the slow spectrum, grown in one pass until it covers the frequencies an
//                           order-P SSM of the masters reaches (the outer resonance check needs them);
//   study_ssm               the SSM to order P (MechanicalSsmBuilder, mechanical_ssm.hpp) on the
//                           system's strain form when it has one, with its resonance report;
//   study_reduced_dynamics  per reported order: the normal form's ratio-test radius, the trusted
//                           domain (invariance residual on the full model), the backbone, the
//                           invariance residual along it and the forced response of the polar normal form;
//   check_on_full_model     forced steady states and a free decay of the full model (CVODE) started
//                           on the SSM, against the reduced model.
// Each result's to_json() gives the keys `ssmkit ssm` writes into results.json (a JSON object as
// text: nlohmann/json stays inside the library), so a program of its own reports the same.
// Errors of bad input are ssmkit::Error naming `where` + the option (the CLI passes the config
// file and section); numerical outcomes (a forced response that stops early, an integrator that
// fails) come back in the results.
#pragma once

#include <ssmkit/core/mechanical_system.hpp>
#include <ssmkit/core/sparse_factorization.hpp>
#include <ssmkit/ssm/mechanical_spectrum.hpp>
#include <ssmkit/ssm/forced_dynamics.hpp>
#include <ssmkit/ssm/superharmonic.hpp>
#include <ssmkit/ssm/mechanical_ssm.hpp>
#include <ssmkit/ssm/polar_dynamics.hpp>

#include <Eigen/Core>

#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

namespace ssmkit::ssm {

/// One line of progress per stage (may be empty).
using StudyProgress = std::function<void(const std::string&)>;

// ---- spectrum ---------------------------------------------------------------------------------

struct SpectrumForOrderOptions {
  int order = 5;                       ///< the SSM's highest order P (>= 1): modes up to 1.1 P w_master are computed
  int count = 10;                      ///< modes computed at least (raised to one past the highest master; <= N - 1)
  std::vector<int> master_modes{0};    ///< 0-based modes the SSM is built on (ascending frequency), 1..8 of them
  /// rad/s [low, high]: the masters are every mode in it instead (empty: master_modes).
  std::vector<double> master_frequency_range;
  int max_count = 400;                 ///< modes at most when growing towards the cover frequency
  /// The eigen solver's factorisations: mumps puts them on MUMPS (every rank of a served mpirun);
  /// any other value keeps the eigen solver's own choice (CHOLMOD for an SPD K - sigma M).
  FactorizationBackend backend = FactorizationBackend::automatic;
  std::string where = "SpectrumForOrderOptions";  ///< prefix of error messages (the CLI: "CONFIG: ssm")
  StudyProgress progress;
};

struct StudySpectrum {
  MechanicalSpectrum spectrum;
  std::vector<int> master_modes;  ///< 0-based modes of the SSM
  std::vector<int> master;        ///< their eigenvalue indices into spectrum.eigenvalues
  double seconds = 0;
  /// eigenvalues, natural_frequencies_rad_s, damping_ratios (every computed mode).
  [[nodiscard]] std::string to_json() const;
};

/// The spectrum of `system` (its Rayleigh damping and strain form when it has them) with the
/// masters and every mode up to 1.1 x order x (the fastest master's frequency). When the first
/// `count` modes fall short, the eigen solver grows from there (2 count, 4 count, ...) instead of
/// starting again. Throws ssmkit::Error for masters that are not computed modes, more than 8,
/// a cover frequency out of reach with max_count modes, or an eigen solve that fails.
StudySpectrum spectrum_for_order(const MechanicalSystem& system, const SpectrumForOrderOptions& options);

// ---- the SSM ----------------------------------------------------------------------------------

/// The SSM to options.order with the builder kept for what follows (forced parts, residuals,
/// the full-model checks). The builder holds references to `system` and `spectrum.spectrum`:
/// both must outlive it. options.strain is taken from the system.
struct SsmStudy {
  std::unique_ptr<MechanicalSsmBuilder> builder;
  MechanicalResonanceReport resonances;
  MechanicalSsm ssm;
  bool normal_form = true;  ///< the style (inner resonances are kept in R in normal form)
  FactorizationBackend backend = FactorizationBackend::automatic;  ///< options.solver.backend
  double seconds = 0;  ///< of compute()
  /// spectral_quotient, master_modes, order, resonances, factorizations, solves, solver (backend,
  /// ranks, shifts_by_backend, auto_probes: automatic's decisions by probe or memory), worst_solves, timings.per_order.
  [[nodiscard]] std::string to_json(const StudySpectrum& spectrum) const;
};

/// Reports the resonances on options.progress before the expansion starts: prepare_ssm, then compute_ssm.
SsmStudy study_ssm(const MechanicalSystem& system, const StudySpectrum& spectrum, MechanicalSsmOptions options);
/// The builder and its resonance report, the SSM not yet computed (for a caller that checks
/// builder->memory_estimate first, as the benchmark does).
SsmStudy prepare_ssm(const MechanicalSystem& system, const StudySpectrum& spectrum, MechanicalSsmOptions options);
/// The SSM of a prepared study (builder->compute()) and its seconds.
void compute_ssm(SsmStudy& study);

// ---- reduced dynamics -------------------------------------------------------------------------

/// One harmonic of a load or of a base acceleration: cos cos(k Omega t) + sin sin(k Omega t).
struct LoadHarmonic {
  int k = 1;         ///< >= 1, distinct within a load
  double cos = 1;    ///< finite (the load's units: its shape times this)
  double sin = 0;    ///< finite
};

/// A load shape with its own harmonics: shape sum_h (cos_h cos(k_h Omega t) + sin_h sin(k_h Omega t)).
struct StudyLoad {
  Eigen::VectorXd shape;                ///< N
  std::string name = "load";            ///< for progress lines
  std::vector<LoadHarmonic> harmonics;  ///< >= 1, distinct k
};

/// A base excitation (docs/ARCHITECTURE.md, "Multi-harmonic loads and base excitation"): the supports translate
/// along r with the acceleration a(t) = eps sum_h (cos_h cos(k_h Omega t) + sin_h sin(k_h Omega t)) (m/s^2); in
/// displacements relative to the base the structure carries the inertial load -(M r) a(t).
struct StudyBase {
  Eigen::VectorXd field;                ///< N: r on the free DOF (a unit rigid translation along the base's direction)
  /// N: (M r) on the free DOF from the whole field r (the supports' mass coupling included: a consistent mass
  /// matrix couples the first free nodes to the constrained ones); empty: system.M * field.
  Eigen::VectorXd inertia;
  std::vector<LoadHarmonic> harmonics;  ///< of a(t) / eps, >= 1, distinct k
  std::string direction = "base";       ///< for progress lines
  /// The outputs (amplitudes, harmonics) as absolute displacements y + (H r) d(t), d(t) the base's displacement
  /// -eps sum_h (cos_h cos + sin_h sin) / (k_h Omega)^2; false: relative to the base (the state's own).
  bool absolute = false;
};

/// A response-vs-amplitude curve (docs/ARCHITECTURE.md, "Response against the forcing amplitude"): the fixed points of
/// the phase-rotated reduced dynamics at one forcing frequency, continued in eps from 0 (the linear response) to eps_max.
struct AmplitudeCurve {
  /// The forcing frequency as a multiple of the first master's frequency (as omega_low, omega_high), inside
  /// [omega_low, omega_high]: the O(eps) part is interpolated over that range only.
  double omega = 1;
  double eps_max = 0;       ///< > 0, finite: the curve's largest eps (StudyForcing::eps's units; a base: the acceleration)
  /// > 0: the continuation's largest step in arclength of (x / U, eps / eps_max), U the linear response's |w| at eps_max.
  double max_step = 0.01;
  int max_points = 2000;    ///< >= 1: points per leg
};

/// A periodic load over Omega in [omega_low, omega_high] w_master: eps shape cos(harmonic Omega t) (the default),
/// eps sum of `loads` with their harmonics, or a base excitation (`base`).
struct StudyForcing {
  Eigen::VectorXd shape;            ///< N: the load's shape (e.g. an actuator column)
  std::string name = "load";        ///< for progress lines
  double eps = 1;                   ///< amplitude factor, > 0
  int harmonic = 1;                 ///< k >= 1 of cos(k Omega t)
  double omega_low = 0.9;           ///< the range's ends as multiples of the first master's frequency, 0 < low < high
  double omega_high = 1.1;
  int points = 2000;                ///< rho samples of the forced response (ForcedResponseOptions.rho_points; nonautonomous order 0)
  int interpolation_nodes = 7;      ///< Chebyshev nodes of [low, high] where the O(eps) part is solved (>= 2)
  /// Taylor order K in p of the O(eps) part (docs/ARCHITECTURE.md, "The O(eps) part to order K"): -1 (the
  /// default): order - 1 at each reported order; 0: the load's p^0 part alone (a 2-D SSM: the polar level-set
  /// sweep, the forced response of earlier versions); K >= 1: min(K, order - 1) at each reported order, at most
  /// (the highest reported order) - 1. K > 0 costs (number of multi-indices of order <= K) factorisations per
  /// node (a 2-D SSM: (K + 1)(K + 2) / 2), and the forced response is then continued in Omega (forced_dynamics.hpp).
  int nonautonomous_order = -1;
  /// Several loads with their own harmonics, non-empty: the load is eps sum_l loads[l] (shape and harmonic unused).
  std::vector<StudyLoad> loads;
  /// A base excitation: the load is -eps (M r) a(t) (shape, harmonic and loads unused; eps the acceleration's amplitude).
  std::optional<StudyBase> base;
  /// Harmonics 0..H of each output reported at every forced-response point (H >= 0; -1: max(3, the load's highest
  /// harmonic)). The continuation paths only (nonautonomous order > 0, or a 2m-D SSM); the level-set sweep reports none.
  int output_harmonics = -1;
  /// Response-vs-amplitude curves at fixed Omega, each continued in eps at every reported order (the continuation
  /// paths only: a 2-D SSM at nonautonomous order > 0, or a 2m-D SSM; empty: none).
  std::vector<AmplitudeCurve> amplitude_curves;
  /// k >= 2: the superharmonic resonance Omega ~ omega / k of a 2-D normal-form SSM (superharmonic.hpp; omega_range
  /// then multiples of the master frequency near 1 / k, the load's harmonic 1); 0: the load's own resonance.
  int superharmonic = 0;
  int order_in_eps = 0;             ///< the superharmonic phase expansion's degree in the load, k..the SSM's order (0: k)
};

/// The study's periodic load (forcing.harmonic, loads or base): c_k = sum_l shape_l (cos - i sin) / 2 per distinct k,
/// sorted by k (the single harmonic: PeriodicLoad::cosine). Throws ssmkit::Error naming `where`.loads[l].harmonics[h].k
/// (or .base.harmonics) for k <= 0 or a k given twice, non-finite amplitudes, and shapes of the wrong size.
PeriodicLoad study_load(const StudyForcing& forcing, const MechanicalSystem& system, const std::string& where);

/// The highest output harmonic reported (StudyForcing::output_harmonics resolved).
int study_output_harmonics(const StudyForcing& forcing);

struct ReducedDynamicsOptions {
  std::vector<int> orders;          ///< reported orders, each 1..the SSM's order (empty: the SSM's order)
  int output_row = 0;               ///< the row of system.outputs whose amplitudes are reported
  double backbone_max_amplitude = 0;  ///< output amplitude the backbone reaches (0: the trusted domain's edge)
  int backbone_points = 60;         ///< >= 2
  std::optional<StudyForcing> forcing;
  double trusted_residual = 1e-2;   ///< the trusted domain: invariance residual of the highest order below this
  /// Inner resonances of the masters are reported as ratios r_a : r_b = w_a : w_b of coprime
  /// integers up to max_ratio_integer whose relative detuning |r_b w_a - r_a w_b| / (r_a w_b) is
  /// at most this (0.02: a plate's 1:1 pair 0.5 % apart, a tuned beam's 1:3 at 0.02 %).
  double ratio_tolerance = 0.02;
  int max_ratio_integer = 5;        ///< >= 1
  std::string where = "ReducedDynamicsOptions";
  StudyProgress progress;
};

/// One monomial of the reduced dynamics p_row' = ... + coefficient p^exponents + ... (R of the
/// SSM; exponents over the master coordinates in the SSM's order: (q_1, conj q_1, q_2, ...)).
struct ReducedMonomial {
  int row = 0;
  std::vector<int> exponents;
  std::complex<double> coefficient;
};

/// Two master modes in (near-)resonance w_a : w_b ~ r_a : r_b (1-based mode numbers, w_a < w_b).
struct MasterRatio {
  int mode_a = 0, mode_b = 0;
  int ratio_a = 1, ratio_b = 1;
  double detuning = 0;  ///< |r_b w_a - r_a w_b| / (r_a w_b)
  [[nodiscard]] std::string label() const;  ///< "1:3"
};

/// The master modes' inner resonances: for each pair the smallest-integer ratio within tolerance.
std::vector<MasterRatio> master_ratios(const MechanicalSpectrum& spectrum, const std::vector<int>& master_modes, double tolerance,
                                       int max_integer);

/// The reduced dynamics of a 2-D normal-form SSM of a complex pair (polar form rho' = a(rho),
/// theta' = b(rho)) read at one output. Other SSMs: polar = false; the reduced vector field's
/// monomials, the masters' ratios and the output coefficients are there for every SSM.
struct ReducedDynamicsStudy {
  struct BackbonePoint {
    int order;
    double amplitude, frequency, damping, rho;
  };
  struct ResidualPoint {
    int order;
    double rho, amplitude, relative_residual;
  };
  struct FrcPoint {
    int order;
    double omega, amplitude;
    bool stable;
    int branch;
    double rho;
    bool trusted;  ///< rho inside the trusted domain
    Eigen::VectorXd state = {};  ///< nonautonomous order > 0: the rotated model's fixed point (Re w, Im w); else empty
    /// outputs x (H + 1), H = StudyForcing::output_harmonics: y_r(t) = Re sum_h C(r, h) e^{i h Omega t} (C(r, 0) the
    /// mean, real); absolute displacements with an absolute base output. Continuation paths only; else empty.
    Eigen::MatrixXcd harmonics = {};
  };

  /// A point of the forced response of a 2m-D normal-form SSM (m >= 2 complex pairs): a fixed point of the
  /// phase-rotated reduced dynamics (forced_dynamics.hpp) found by continuation in Omega.
  struct MultiFrcPoint {
    int order = 0;
    double omega = 0;
    int branch = 0;
    bool stable = false;
    Eigen::VectorXd outputs;   ///< max_t |y(t)| per output row of the system
    Eigen::VectorXd masters;   ///< |w_j| per master pair: the normal-form amplitude
    Eigen::VectorXd modal;     ///< max_t |phi_j^T M x(t)| per master pair: the physical modal amplitude
    Eigen::VectorXd state;     ///< the fixed point (Re w_0, Im w_0, ...)
    Eigen::MatrixXcd harmonics;  ///< outputs x (H + 1): as FrcPoint::harmonics (the system's output rows)
    double decay = 0;          ///< -max Re of the rotated Jacobian's eigenvalues (> 0: stable; small near a fold or Hopf point)
  };
  /// A fold, Hopf or branch point of that forced response.
  struct FrcBifurcation {
    BifurcationType type = BifurcationType::fold;
    int order = 0, branch = 0;
    int segment = 0;           ///< between the branch's points segment and segment + 1 (in multi_frc's order of the branch)
    double omega = 0;
    double amplitude = 0;      ///< at the output row
    double frequency = 0;      ///< hopf: the frequency of the modulation born there (rad/s); else 0
    Eigen::VectorXd state;
  };
  /// A periodic orbit of a backbone family of a 2m-D SSM (the conservative reduced dynamics).
  struct MultiBackbonePoint {
    int order = 0;
    int branch = 0;
    double frequency = 0;      ///< rad/s of the response's fundamental (Omega of the rotating frame)
    Eigen::VectorXd outputs;   ///< max_t |y(t)| per output row
    Eigen::VectorXd masters;   ///< |w_j| per pair
    std::string family;        ///< "mode k", "in-phase", "anti-phase", "elliptic", "coupled"
  };

  bool polar = false;
  /// A 2m-D normal-form SSM of m >= 2 complex pairs: backbones and forced response of its phase-rotated dynamics.
  bool multimode = false;
  std::vector<std::string> output_names;    ///< every output row (multimode)
  std::vector<int> pair_modes;              ///< 1-based mode of each master pair (multimode)
  std::vector<MultiFrcPoint> multi_frc;     ///< every reported order (multimode with forcing)
  std::vector<FrcBifurcation> bifurcations; ///< every reported order (with forcing: multimode, or 2-D at nonautonomous order > 0)
  std::vector<MultiBackbonePoint> multi_backbone;  ///< every reported order (multimode)
  /// The highest reported order's forced response model (multimode with forcing, and a 2-D SSM with forcing at
  /// nonautonomous order > 0; shared with the full-model check).
  std::shared_ptr<const ForcedDynamics> forced_model;
  /// What the O(eps) part cost (with forcing): its solves at the Omega samples and the sweeps made from it.
  struct ForcedPartCost {
    std::vector<int> nonautonomous_orders;  ///< K at each reported order (orders' order)
    int omega_samples = 0;                  ///< Omega values where the O(eps) part was solved (Chebyshev nodes, + 1 for the
                                            ///< p^0 model's resonant coefficient at the master frequency)
    long factorizations = 0, solves = 0;    ///< of the builder's shifted solver over those solves
    /// Shifts solved by GMRES against a nearby shift's factor instead of their own factorisation, its
    /// iterations, and the misses then factorised (MechanicalSsmOptions.nearby_shift_iterations)
    long nearby_solves = 0, nearby_iterations = 0, nearby_fallbacks = 0;
    long force_calls = -1;                  ///< evaluations of a black-box force by those solves (-1: not counted)
    double seconds = 0;                     ///< wall time of the O(eps) solves
    double seconds_per_omega = 0;           ///< seconds / omega_samples
    std::vector<double> sweep_seconds;      ///< per reported order: the forced response from the model (no N-sized work)
    double autonomous_ssm_seconds = 0;      ///< the SSM's compute() (SsmStudy::seconds), for the ratio
    /// Chebyshev interpolation-error estimates of the O(eps) coefficients (ForcedDynamicsStatistics; the model's
    /// paths only, -1 for the p^0 polar sweep's output interpolant).
    double forcing_tail = -1, output_tail = -1;
    bool level_set = false;  ///< the p^0 polar level-set sweep (a 2-D SSM at nonautonomous order 0), else continuation in Omega
  };
  std::optional<ForcedPartCost> forced_cost;
  /// A point of a response-vs-amplitude curve (StudyForcing::amplitude_curves): a fixed point of the rotated model at
  /// (Omega, eps).
  struct AmplitudePoint {
    int branch = 0;            ///< 0: the branch from the linear response at eps = 0; others from branch points or seeds
    double eps = 0;
    bool stable = false;
    double decay = 0;          ///< -max Re of the rotated Jacobian's eigenvalues (1/s; > 0: stable)
    Eigen::VectorXd outputs;   ///< max_t |y(t)| per output row of the system (absolute with an absolute base output)
    Eigen::VectorXd masters;   ///< |w_j| per master pair: the normal-form amplitude
    Eigen::VectorXd modal;     ///< max_t |phi_j^T M x(t)| per master pair
    Eigen::VectorXd state;     ///< the fixed point (Re w_0, Im w_0, ...)
  };
  /// A fold, Hopf or branch point of a curve in eps.
  struct AmplitudeBifurcation {
    BifurcationType type = BifurcationType::fold;
    int branch = 0, segment = 0;  ///< between the branch's points segment and segment + 1 (in the curve's order of the branch)
    double eps = 0;
    double amplitude = 0;      ///< at the output row
    double frequency = 0;      ///< hopf: the frequency of the modulation born there (rad/s); else 0
    bool located = true;       ///< bisected to the continuation's event tolerance
    Eigen::VectorXd state;
  };
  /// One curve at one reported order.
  struct AmplitudeResponse {
    int order = 0;
    int curve = 0;             ///< index into StudyForcing::amplitude_curves
    double omega = 0;          ///< rad/s
    double eps_max = 0;
    std::vector<AmplitudePoint> points;               ///< by branch, each in arclength order
    std::vector<AmplitudeBifurcation> bifurcations;
    /// Where the curve crosses the study's eps (when <= eps_max): the fixed points at (Omega, StudyForcing::eps), the
    /// Omega-response's points at this Omega (Newton at fixed eps from the crossing segment's chord).
    std::vector<AmplitudePoint> at_study_eps;
    std::vector<std::string> warnings;                ///< a leg that stopped early, a seed or crossing that failed
  };
  std::vector<AmplitudeResponse> amplitude_curves;  ///< every curve at every reported order (orders' order, then curves')
  /// The superharmonic resonance (StudyForcing::superharmonic; superharmonic.hpp) at the SSM's order.
  struct SuperharmonicPoint {
    double omega = 0;            ///< rad/s
    double harmonic = 0;         ///< |y_k|: harmonic k of the output row
    double amplitude = 0;        ///< max_t |y(t)| of the output row
    double q = 0;                ///< |w|: the master's normal-form amplitude
    bool stable = false;
    Eigen::VectorXd state;       ///< the rotated model's fixed point (Re w, Im w)
  };
  struct SuperharmonicResponse {
    int k = 0, order_in_eps = 0, order = 0;
    std::vector<SuperharmonicPoint> points;   ///< the response curve by continuation in Omega
    double peak_omega = 0, peak_harmonic = 0; ///< the largest |y_k| on the curve
    double residual_at_peak = 0;              ///< the autonomous SSM's invariance residual at the peak's |q| (its domain)
    SuperharmonicStatistics statistics;
    double sweep_seconds = 0;
    std::string message;                      ///< the continuation's outcome
    std::shared_ptr<const SuperharmonicDynamics> model;
  };
  std::optional<SuperharmonicResponse> superharmonic;
  int order = 0;                    ///< the SSM's (highest) order
  std::vector<ReducedMonomial> reduced_dynamics;  ///< every nonzero coefficient of R, by multi-index then row
  std::vector<MasterRatio> inner_resonances;      ///< of the master modes (master_ratios)
  std::vector<int> orders;
  int output_row = 0;
  Eigen::RowVectorXcd output_coefficients;  ///< Y_m = h^T w_m over the SSM's multi-index set
  std::vector<std::complex<double>> gamma;  ///< normal form gamma_k (polar only)
  double master_frequency = 0;      ///< rad/s, the first master's
  double rho_convergence = 0;       ///< ratio-test radius of the normal form's series (inf: none)
  double rho_trusted = 0, rho_backbone = 0, rho_frc = 0;
  std::vector<BackbonePoint> backbone;       ///< every order, in order
  std::vector<ResidualPoint> residuals;      ///< invariance residual at 1/4, 1/2, 1 of the backbone's rho
  std::vector<FrcPoint> frc;                 ///< every order (empty without forcing); rho = |w| of the rotated model at K > 0
  std::vector<std::string> messages;         ///< what a forced-response sweep reported (per order)
  std::optional<PeriodicLoad> load;
  std::optional<StudyForcing> forcing;       ///< the options' forcing (with a load)
  PolarNormalForm top_form;                  ///< the highest order's polar form (forcing included)
  double forced_part_seconds = -1;           ///< < 0: no forced part
  double seconds = 0;

  /// The points of the highest order.
  [[nodiscard]] std::vector<BackbonePoint> top_backbone() const;
  [[nodiscard]] std::vector<FrcPoint> top_frc() const;
  /// reduced_dynamics, inner_resonances, output_coefficients, normal_form_gamma, rho_convergence_estimate, rho_trusted, backbone(_by_order),
  /// frc(_by_order), bifurcations (multimode; 2-D at nonautonomous order > 0), amplitude_curves (with curves), forced_part (nonautonomous_order(_by_order),
  /// cost per Omega sample and per sweep, factorizations, ratio to the autonomous SSM), invariance_residual,
  /// timings.forced_part_s, timings.reduced_dynamics_s.
  [[nodiscard]] std::string to_json() const;
};

/// Throws ssmkit::Error for a reported order outside 1..P, an output row out of range, bad
/// forcing values, or (no nonlinear force and no ratio-test radius) system.amplitude_scale = 0.
ReducedDynamicsStudy study_reduced_dynamics(const MechanicalSystem& system, const StudySpectrum& spectrum, const SsmStudy& ssm,
                                            const ReducedDynamicsOptions& options);

// ---- the full model ---------------------------------------------------------------------------

/// How the full-model check converges a forced steady state started on the ROM's orbit.
enum class SteadyStateMethod {
  automatic,  ///< shooting up to FullModelCheckOptions::shooting_max_dof DOF, periods beyond
  shooting,   ///< Newton on z(T) - z(0) by matrix-free GMRES (shooting.hpp, ShootingSolver::krylov) to a defect of 1e-8
  periods,    ///< forcing periods from the ROM's orbit until the periodicity defect is below periodicity_tolerance
};
const char* to_string(SteadyStateMethod method);  ///< "auto", "shooting", "periods"

struct FullModelCheckOptions {
  /// Forced steady states: the stable response's peak and points spread on both sides of it where it is above a
  /// tenth of the peak, 1e-3 w_master or more from a fold and from each other (2-D), the largest stable point of each
  /// stable piece of the response (2m-D); 0: none.
  int frequencies = 3;
  /// >= 2: the periods method's least number of forcing periods (it runs on to 10 x periods until periodic).
  int periods = 30;
  SteadyStateMethod method = SteadyStateMethod::automatic;
  /// automatic's largest model for shooting, N >= 1: each GMRES iteration of a Newton step integrates the orbit
  /// with one variational direction over a period, and a lightly damped structure needs about as many
  /// iterations as it has Floquet multipliers away from 0 (its slow modes). Measured: the 30-DOF beam ~2 s an
  /// orbit (9-13 iterations a step, 1-3 steps); the 298-DOF 1:3 beam ~5 min (16 a step, 4-5 steps).
  long shooting_max_dof = 100;
  /// The periods method's target, in (0, 1): ||z(t) - z(t - T)|| / ||z(t)||, z = (x, v / Omega), at the end of a period.
  /// Started on the ROM's orbit a lightly damped structure keeps the ROM's error as a transient decaying like
  /// e^{-zeta omega t} (zeta ~ 4e-4: 0.2 % a period); reduced rank extrapolation every 7 periods removes it.
  double periodicity_tolerance = 1e-7;
  bool free_decay = true;           ///< a free decay from the SSM at half the backbone's amplitude, 5 periods
  /// 2m-D: the run past a Hopf point covers this many cycles of the modulation the ROM predicts there (its
  /// rotating field's limit cycle), started on that cycle; 0: 10 x periods from the unstable orbit instead.
  double modulation_cycles = 5;
  StudyProgress progress;
  /// Called before each full-model run with what comes next (the CLI stops there on Ctrl-C).
  std::function<void(const std::string&)> checkpoint;
};

struct FullModelCheck {
  struct ForcedSteadyState {
    double omega, amplitude_rom, amplitude_full, relative_error, rho;
    bool inside_trusted_domain;
    int periods;
    double seconds;
    bool integrator_success;
    std::string integrator_message;
    bool shooting = false;          ///< converged by shooting (else: periods integrated until periodic)
    /// shooting: max(|x(T) - x(0)| / |x|, |v(T) - v(0)| / |v|) of the orbit; periods: ||z(t) - z(t - T)|| / ||z(t)|| of
    /// the last period, z = (x, v / Omega)
    double periodicity_defect = -1;
    int newton_steps = 0;
    int gmres_iterations = 0;       ///< shooting: monodromy-vector products over all Newton steps
    int extrapolations = 0;         ///< periods: reduced rank extrapolations made
    /// Harmonics 0..H of the output row (as FrcPoint::harmonics): the ROM's orbit and the converged full-model orbit's
    /// (one period integrated from it, 256 samples, a DFT); empty at nonautonomous order 0.
    Eigen::VectorXcd harmonics_rom, harmonics_full;
  };
  struct FreeDecay {
    double rho0 = 0;
    int periods = 0;
    double relative_rms_error = 0, seconds = 0;
    bool integrator_success = false;
    Eigen::VectorXd times, full, rom;  ///< the output over the run
  };
  /// A forced steady state of a 2m-D SSM's response (multimode): every output, the ROM at every reported order.
  struct MultiSteadyState {
    double omega = 0;
    int branch = 0;
    std::vector<int> orders;              ///< reported orders, ascending
    Eigen::MatrixXd amplitude_rom;        ///< outputs x orders: max_t |y| on the ROM's orbit of that order
    Eigen::VectorXd amplitude_full;       ///< outputs: max_t |y| over the last period of the full model
    Eigen::MatrixXd relative_error;       ///< outputs x orders: |rom - full| / full
    int periods = 0;                      ///< forcing periods integrated (shooting: 0)
    bool shooting = false;                ///< converged by shooting (its defect then as in ForcedSteadyState)
    int newton_steps = 0, gmres_iterations = 0;
    double periodicity_defect = 0;        ///< periods: ||z(t_end) - z(t_end - T)|| / ||z(t_end)||, z = (x, v / Omega)
    double decay = 0;                     ///< the ROM's -max Re eigenvalue there (1/s): how fast a transient dies
    double seconds = 0;
    bool integrator_success = false;
    std::string integrator_message;
  };
  /// A run past a Hopf point (multimode): the full model's response is modulated where the ROM's fixed point is
  /// unstable. Omega is midway between two Hopf points of the branch (else a little beyond the one), where the
  /// ROM's rotating field has a limit cycle (a torus of the physical frame): the full model starts on it and runs
  /// modulation_cycles of its period; without one, from the unstable orbit for 10 x periods.
  struct ModulatedResponse {
    double omega = 0;                     ///< rad/s, beyond the Hopf point on its unstable side
    double hopf_omega = 0, modulation_frequency = 0;   ///< the Hopf point and its critical frequency (rad/s)
    /// Of the per-period maxima of the output: over the last two cycles of the run from the ROM's cycle, else over
    /// the last half of the run.
    double amplitude_min = 0, amplitude_max = 0;
    double rom_fixed_point_amplitude = 0;              ///< the unstable fixed point's amplitude
    bool rom_cycle = false;                            ///< the ROM's limit cycle found (the run started on it)
    std::string rom_message;                           ///< what the ROM's trajectory did when it found none
    /// The ROM's modulation over its cycle: the output's amplitude at each forcing period (min, max) and the period (s).
    double rom_amplitude_min = 0, rom_amplitude_max = 0, rom_modulation_period = 0;
    /// The full model's modulation period (s): the mean spacing of its per-period maxima's largest values near each
    /// whole ROM cycle after the start, refined by a parabola (0: fewer than two, modulation_cycles < 2.5).
    double modulation_period = 0;
    int periods = 0;
    double seconds = 0;
    bool integrator_success = false;
  };
  /// A converged full-model orbit near the superharmonic peak: harmonic k of the output row against the ROM's.
  struct SuperharmonicSteadyState {
    double omega = 0, harmonic_rom = 0, harmonic_full = 0, relative_error = 0;
    double periodicity_defect = 0, seconds = 0;
    int newton_steps = 0;
    bool converged = false;
    std::string message;
  };
  std::vector<ForcedSteadyState> forced;
  std::vector<SuperharmonicSteadyState> superharmonic;
  std::vector<MultiSteadyState> multi_forced;
  std::optional<ModulatedResponse> modulated;
  std::vector<std::string> output_names;  ///< multimode: the rows of the amplitudes above
  bool forced_checked = false;      ///< the forced steady states were attempted (validation.csv is written)
  std::optional<FreeDecay> free_decay;
  double seconds = 0;
  /// validation {forced_steady_states, free_decay}, timings.validation_s.
  [[nodiscard]] std::string to_json() const;
};

/// Full-model runs (MechanicalOde::of(system): the strain form when the system has one) against
/// the reduced dynamics of `reduced` (nothing to check unless it is polar).
FullModelCheck check_on_full_model(const MechanicalSystem& system, const SsmStudy& ssm, const ReducedDynamicsStudy& reduced,
                                   const FullModelCheckOptions& options);

}  // namespace ssmkit::ssm
