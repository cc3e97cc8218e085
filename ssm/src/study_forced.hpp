// The pieces of the study's forced response that the 2-D and the 2m-D paths share (study.hpp): the O(eps)
// part to order K on the Chebyshev nodes (ForcedDynamics) with its cost, the model at each reported order,
// the sweep in Omega turned into the study's points, and the full model's forced steady state converged by
// shooting or by periods until periodic (docs/ARCHITECTURE.md, "The O(eps) part to order K").
#pragma once

#include <ssmkit/ssm/study.hpp>

#include <optional>
#include <string>

namespace ssmkit::ssm::detail {

/// K at a reported order: StudyForcing::nonautonomous_order, -1 meaning order - 1, at most order - 1.
int nonautonomous_order_at(const StudyForcing& forcing, int order);

/// The forced response model at the highest reported order and its K (forced_dynamics on the study's builder,
/// the load's O(eps) part solved at forcing.interpolation_nodes Chebyshev nodes of [lo, hi]), with what the
/// solves cost recorded in r.forced_cost (orders, omega samples, factorisations, seconds).
std::shared_ptr<ForcedDynamics> study_forced_model(const SsmStudy& study, const StudyForcing& forcing, const PeriodicLoad& load,
                                                   double lo, double hi, double reference, const std::string& where,
                                                   ReducedDynamicsStudy& r);

/// The model at a reported order: top truncated to (order, K at order), or top itself.
ForcedDynamics model_at_order(const ForcedDynamics& top, const StudyForcing& forcing, int order);
/// The same with K at order read from r.forced_cost (the study's record of it).
ForcedDynamics model_at_order(const ForcedDynamics& top, const ReducedDynamicsStudy& r, int order);

/// max_t |y_row(t)| on the orbit of the fixed point x (absolute with an absolute base output), and with `harmonics`
/// the orbit's harmonics 0..study_output_harmonics(forcing) of every system output (study_harmonics.hpp).
/// max_t |y(t)| of every row of the model's output map (absolute system outputs with an absolute base output; the
/// modal rows relative), with `harmonics` as output_amplitude's.
Eigen::VectorXd output_amplitudes(const ForcedDynamics& model, const StudyForcing& forcing, const MechanicalSystem& system,
                                  const Eigen::VectorXd& x, double omega, Eigen::MatrixXcd* harmonics);
double output_amplitude(const ForcedDynamics& model, const StudyForcing& forcing, const MechanicalSystem& system, const Eigen::VectorXd& x,
                        double omega, int row, Eigen::MatrixXcd* harmonics);

/// One line: the O(eps) terms of R1 the model keeps (pair, monomial, harmonic) and the load harmonics that enter W1 only.
std::string kept_forcing_terms(const ForcedDynamics& model);

/// The forced response of a 2-D SSM at nonautonomous order > 0: frequency_sweep of the model at every reported
/// order into r.frc (amplitude at the output row, rho = |w|, trusted by r.rho_trusted) and r.bifurcations;
/// r.forced_model is the top order's model.
void polar_forced_response(const SsmStudy& study, const ReducedDynamicsOptions& options, double lo, double hi,
                           ReducedDynamicsStudy& r);

/// Newton at fixed Omega on a model's rotated field from x (damped by halving on ||F||); nullopt when it fails.
std::optional<Eigen::VectorXd> fixed_point(const ForcedDynamics& model, Eigen::VectorXd x, double omega);

/// The largest stable fixed point of `model` at Omega (Newton from the chords of the order's points bracketing
/// Omega and from its points and folds near Omega, each root's stability from its Jacobian's eigenvalues);
/// nullopt when none is found.
std::optional<Eigen::VectorXd> largest_stable_fixed_point(const ForcedDynamics& model, const ReducedDynamicsStudy& r, int order,
                                                          double omega);

/// A forced steady state of the full model started at (x0, v0), converged by shooting or by periods.
struct FullModelSteadyState {
  Eigen::VectorXd amplitudes;      ///< max_t |y(t)| per output row over the converged period
  Eigen::VectorXd x, v;            ///< the converged orbit's state at t = 0 (a period start; the periods method: the last)
  bool shooting = false;
  double defect = 0;               ///< FullModelCheck::ForcedSteadyState::periodicity_defect
  int periods = 0, newton_steps = 0, krylov_iterations = 0, extrapolations = 0;
  bool success = false;            ///< the integrations succeeded (shooting: and Newton converged)
  std::string message;
  double seconds = 0;
  /// "(periodicity defect 1.2e-10, 2 Newton steps, 3.1 s)" or "(100 periods, 14 extrapolations, periodicity defect ..., ok)".
  [[nodiscard]] std::string summary() const;
};

/// Whether options.method picks shooting for `system`.
bool use_shooting(const MechanicalSystem& system, const FullModelCheckOptions& options);

/// The full model under `load` at Omega from (x0, v0): by shooting (amplitudes from the converged orbit,
/// ShootingOptions::samples per period) or by periods (options.periods at least, 10 x at most, until the
/// defect is below options.periodicity_tolerance, with reduced rank extrapolation; 256 samples a period).
FullModelSteadyState full_model_steady_state(const MechanicalSystem& system, const PeriodicLoad& load, double omega,
                                             const Eigen::VectorXd& x0, const Eigen::VectorXd& v0, const FullModelCheckOptions& options,
                                             bool shooting);

/// The full model under the load from (x0, v0), one forcing period at a time (study_forced.cpp says how).
struct PeriodicRun {
  std::vector<Eigen::VectorXd> period_maxima;   ///< per period: max_t |y(t)| per output (256 samples a period)
  Eigen::VectorXd last_maxima;
  Eigen::VectorXd x, v;                         ///< the state at the end of the last period (t = 0 of the load's phase)
  double defect = 0;                            ///< of the last period
  int periods = 0, extrapolations = 0;
  bool success = true;
  std::string message;
  double seconds = 0;
};
PeriodicRun run_periods(const MechanicalSystem& s, const PeriodicLoad& load, double omega, Eigen::VectorXd x, Eigen::VectorXd v,
                        int min_periods, int max_periods, double defect_target, bool extrapolate);

}  // namespace ssmkit::ssm::detail
