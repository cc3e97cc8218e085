// The `ssm:` section of a model config (data/configs/*.yaml), read by `ssmkit ssm`:
//
//   ssm:
//     master_modes: [1]            # undamped modes (1-based) spanning the master subspace, or
//     master_frequency_range: []   # [low, high] rad/s: every computed mode in it
//     orders: [3, 5, 7]            # reported orders; the expansion is computed to the highest (1..25)
//     style: normal_form           # normal_form | graph
//     output: tip_w                # an output of the model (default: the first); a user's model: a model.outputs name
//     modes: 10                    # modes computed first (grown to cover order x the fastest master)
//     memory_budget_mb: 16384
//     threads: 0                   # shifts of an order factorised concurrently (0: the machine's threads)
//     nearby_shift_iterations: 0   # O(eps) part: GMRES iterations against a nearby shift's factor before
//                                  # factorising (0, the default: factorise every shift; MechanicalSsmOptions)
//     nearby_held_factors: 1       # O(eps) part: anchor factors a lane keeps (MechanicalSsmOptions)
//     forcing:                     # omit for backbones only
//       load: body_force           # an actuator of the model (a user's model: a model.loads name): eps * (its load) * cos(harmonic Omega t)
//       eps: 5.0e-4
//       harmonic: 1                # or harmonics: [{k: 1, cos: 1}, {k: 3, cos: 0.2, sin: 0}]: eps load sum (cos cos + sin sin)(k Omega t)
//       # loads: [{load: body_force, harmonics: [{k: 1, cos: 1}]}, {load: tip, harmonics: [{k: 3, sin: 2}]}]  (instead of load)
//       # type: base               # a support acceleration instead of a load (no load, loads, eps):
//       # base: {direction: w, acceleration: 0.5, output: relative}   # a(t) = acceleration x the harmonics (m/s^2) along a
//       #                          # translation of the constrained DOFs; inertial load -M r a(t); output relative | absolute
//       output_harmonics: 3        # harmonics 0..H of every output at each FRC point (default max(3, highest load harmonic))
//       omega_range: [0.9, 1.1]    # times the first master's frequency (a 2m-D SSM: continuation in Omega,
//                                  # every output and master pair reported, folds, Hopf and branch points)
//       points: 2000               # rho grid on which the level-set FRC brackets its turning points (nonautonomous_order 0)
//       nodes: 7                   # Chebyshev nodes of omega_range where the O(eps) part is solved and interpolated between
//                                  # (2..64; results.json forced_part.interpolation_*_tail estimate the interpolation error)
//       nonautonomous_order: 6     # Taylor order K in p of the O(eps) part, 0..P-1 (P = the highest of orders); at each
//                                  # reported order min(K, order - 1). Default: order - 1 at each order. 0: the load's p^0
//                                  # part alone (a 2-D SSM: the polar level-set sweep of earlier versions, for comparison);
//                                  # K > 0: the forced response continued in Omega, with folds (docs/ARCHITECTURE.md)
//       amplitude_curves: [{omega: 1.02, eps_max: 1.0e-3}]   # response against eps at fixed Omega (times the first
//                                  # master's frequency, inside omega_range), continued from eps = 0 to eps_max, with
//                                  # folds in eps; optional max_step (0.01) and max_points (2000). The continuation
//                                  # paths only (not nonautonomous_order 0 of a 2-D SSM). One amplitude_curve_K.csv each.
//       type: load                 # load | parametric: a periodic stiffness eps cos(Omega t) K_p x near Omega = 2 omega
//       parametric:                # type parametric: exactly one of matrix | dof + stiffness | axial_load
//         matrix: kp.mtx           # K_p from a Matrix Market file (N x N over the free DOF, symmetric; relative to the config)
//         dof: 12                  # a point stiffness at a free DOF (0-based) ...
//         stiffness: 1.0           # ... of this stiffness (N/m)
//         axial_load: tip_axial    # an actuator of the model: the geometric stiffness of its static load (an axial end load)
//         tongue_points: 41        # Omega values of the instability tongue's boundary
//         nodes: 7                 # Chebyshev nodes of the range where the O(eps) part is solved
//                                  # (omega_range is then in multiples of 2 omega, default [0.97, 1.03]; nonautonomous_order >= 1)
//       superharmonic: {k: 3, order_in_eps: 3}   # the superharmonic resonance Omega ~ omega / k (k >= 2) of a 2-D SSM:
//                                  # omega_range then around 1/k (e.g. [0.33, 0.337]), harmonic 1; the SSM over the load's
//                                  # phase variables to degree order_in_eps (k..the highest order; default k) in them
//                                  # (docs/ARCHITECTURE.md, "Beyond O(eps)"); superharmonic.csv, results.json superharmonic
//     backbone: {points: 60, max_amplitude: 0}   # output amplitude range; 0: where the invariance residual < 1e-2
//     validation: {frequencies: 3, periods: 10, free_decay: true}   # full-model checks (0 / false: none)
//       method: auto               # auto | shooting | periods: how a forced steady state is converged from the ROM's
//                                  # orbit. shooting: Newton on x(T) - x(0), each step by GMRES on one variational
//                                  # direction at a time (about 2 s an orbit at 30 DOF, 5 min at 300); periods: from
//                                  # `periods` up to 10 x periods forcing periods until the periodicity defect is below
//                                  # 1e-7 (with extrapolation); auto: shooting up to 100 DOF, else periods. The defect
//                                  # is printed beside each point.
//       modulation_cycles: 5       # 2m-D SSMs past a Hopf point: the full model started on the ROM's modulated response
//                                  # (its rotating field's limit cycle) for this many of its cycles (0: 10 x periods from
//                                  # the unstable periodic orbit); results.json validation.past_hopf
//   solver:
//     backend: auto                # auto | cholmod | umfpack | mumps: the shifted factorisations of the SSM
//                                  # (ShiftedSolverOptions.backend; auto = ShiftedSolver's automatic choice)
//     factorization_memory_mb: 0   # auto: an LU whose estimate exceeds it goes to MUMPS (0: 80 % of the available memory)
// Every key is checked (fem/config_reader.hpp): unknown keys, keys given twice and bad values are
// errors naming the file, the line and the key.
// The model is the config's built one (element: ..., fem/model_config.hpp) or a user's model
// given by files (model: M, K, C, force, loads, outputs; fem/user_model.hpp; `ssmkit export`
// writes one): ssm.output and ssm.forcing.load then name an entry of model.outputs and
// model.loads, and ssm.vtu is skipped (no mesh).
#pragma once

#include <ssmkit/core/sparse_factorization.hpp>
#include <ssmkit/fem/config_reader.hpp>
#include <ssmkit/fem/model.hpp>
#include <ssmkit/ssm/ssm_expansion.hpp>
#include <ssmkit/ssm/study.hpp>

#include <optional>
#include <string>
#include <vector>

namespace ssmkit::cli {

struct SsmJobConfig {
  std::string source;
  std::vector<int> master_modes{1};
  std::vector<double> master_frequency_range;
  std::vector<int> orders{3, 5, 7};
  ssm::ParametrizationStyle style = ssm::ParametrizationStyle::normal_form;
  std::string output;
  int modes = 10;
  double memory_budget_mb = 16384;
  int threads = 0;
  int nearby_shift_iterations = ssm::MechanicalSsmOptions{}.nearby_shift_iterations;
  int nearby_held_factors = ssm::MechanicalSsmOptions{}.nearby_held_factors;
  /// The `solver.backend` key: auto (ShiftedSolverOptions.backend = automatic: CHOLMOD for SPD
  /// real shifts, otherwise UMFPACK, or from auto_probe_min_size = 50,000 DOF whichever of UMFPACK
  /// and MUMPS factorised the first shift faster; MUMPS on several ranks), cholmod, umfpack, mumps.
  FactorizationBackend solver_backend = FactorizationBackend::automatic;
  /// The `solver.factorization_memory_mb` key (ShiftedSolverOptions.factorization_memory_mb): with
  /// auto, what one LU may hold before MUMPS takes it instead of UMFPACK, MB; 0: 80 % of the
  /// available memory.
  double factorization_memory_mb = 0;
  struct Forcing {
    bool enabled = false;
    std::string load;
    double eps = 1.0;
    int harmonic = 1;
    double omega_low = 0.9, omega_high = 1.1;
    int points = 2000;
    int nodes = ssm::StudyForcing{}.interpolation_nodes;  ///< Chebyshev nodes of omega_range where the O(eps) part is solved
    int nonautonomous_order = -1;  ///< -1: not given (order - 1 at each reported order)
    std::string type = "load";     ///< load | base | parametric
    std::vector<ssm::LoadHarmonic> harmonics;  ///< ssm.forcing.harmonics (empty: cos(harmonic Omega t))
    struct NamedLoad {
      std::string load;
      std::vector<ssm::LoadHarmonic> harmonics;
    };
    std::vector<NamedLoad> loads;  ///< ssm.forcing.loads (empty: load with harmonic / harmonics)
    struct Base {
      std::string direction;
      double acceleration = 0;     ///< m/s^2, a0
      bool absolute = false;
    } base;
    int output_harmonics = -1;     ///< -1: not given (max(3, the load's highest harmonic))
    std::vector<ssm::AmplitudeCurve> amplitude_curves;  ///< ssm.forcing.amplitude_curves (empty: none)
    /// type parametric: eps cos(Omega t) K_p x, K_p from exactly one of matrix, dof + stiffness, axial_load.
    struct Parametric {
      std::string matrix;        ///< a Matrix Market file (relative to the config's folder), N x N symmetric
      int dof = -1;              ///< a free DOF (0-based) of a point stiffness ...
      double stiffness = 0;      ///< ... of this stiffness (N/m)
      std::string axial_load;    ///< an actuator whose static load's geometric stiffness is K_p (a beam's axial end load)
      int tongue_points = 41;
      int nodes = 7;
    } parametric;
    int superharmonic = 0;         ///< k >= 2 of ssm.forcing.superharmonic (0: none)
    int order_in_eps = 0;          ///< its order_in_eps (0: k)
  } forcing;
  struct Backbone {
    int points = 60;
    double max_amplitude = 0;
  } backbone;
  struct Validation {
    int frequencies = 3;
    int periods = 10;
    bool free_decay = true;
    ssm::SteadyStateMethod method = ssm::SteadyStateMethod::automatic;
    double modulation_cycles = 5;
  } validation;

  [[nodiscard]] int max_order() const;
};

/// Reads the `ssm` and `solver` sections of a config (fem/config_reader.hpp: read once, overrides
/// applied); a missing section gives the defaults.
SsmJobConfig parse_ssm_config(const fem::ConfigTree& config);

/// The study's forcing of ssm.forcing (empty without one, and with type parametric: ssm_parametric.hpp runs that):
/// loads by actuator name, a base translation on `mesh` (null: a user's model, which has none). Throws ssmkit::Error
/// naming `config_path`: ssm.forcing.KEY for an unknown actuator, a base without a mesh or a direction constrained
/// everywhere; before any computation.
std::optional<ssm::StudyForcing> study_forcing(const SsmJobConfig& config, const MechanicalSystem& system, const fem::FemModel* mesh,
                                               const std::string& config_path);

}  // namespace ssmkit::cli
