// Time integration with SUNDIALS CVODE (variable-order BDF, Newton iteration).
//
// Two problem forms:
//  * FirstOrderOde: B z' = f(t, z). CVODE integrates z' = B^{-1} f(t, z) with B factorised
//    once (sparse LU); the Newton systems I - gamma B^{-1} J are solved exactly as
//    (B - gamma J) x = B b, so B never needs an explicit inverse.
//      - dense_jacobian: CVODE's dense matrix and dense LU (small systems);
//      - sparse_jacobian: (B - gamma J) by sparse LU, symbolic analysis reused while the
//        pattern stays the same;
//      - neither: CVODE's difference-quotient dense Jacobian (small systems only).
//    Both dense paths refuse N > OdeOptions.max_dense_size with an Error asking for
//    sparse_jacobian: a dense N x N matrix and N difference quotients per Jacobian at FE size
//    are the wrong tool (10^4 DOF: 800 MB, 10^4 right-hand side calls a Jacobian).
//  * MechanicalOde: M x'' + C x' + K x + f(x) = g(t, x, v), integrated as z = [x; v] with
//    z' = [v; M^{-1}(g - C v - K x - f)]. The 2N x 2N Newton systems are reduced to
//        (M + gamma C + gamma^2 K_t) w = M r_v - gamma K_t r_x,   u = r_x + gamma w,
//    K_t = K + df/dx - dg/dx and C replaced by C_t = C - dg/dv, one sparse N x N
//    factorisation per CVODE linear-solver setup (symbolic analysis once per pattern; the
//    matrix is assembled on one fixed pattern, so a setup that only changes gamma is O(nnz)).
//    K x + C v in the right-hand side is summed in compensated arithmetic
//    (MechanicalOde.compensated_linear_force): on fine meshes the plain sum's rounding is
//    velocity noise that CVODE's error test cannot pass.
//    dg/dx and dg/dv enter only if external_tangent is given (otherwise modified Newton,
//    fine while the external term is not the stiff part). Symmetric Newton matrices are
//    factorised by CHOLMOD, others (e.g. with a feedback tangent) by UMFPACK; a CHOLMOD
//    factorisation that finds the matrix indefinite switches to UMFPACK for good, any other
//    failure does not. The force and external-force outputs are zeroed before every call.
//    A Newton factorisation that fails for lack of memory stops the integration
//    (summary.success = false, unrecoverable); any other failure lets CVODE cut the step.
//
// Time convention: output_times(0) is the initial time t0 and states.col(0) the initial
// state; the trajectory holds the state at every output time reached.
// Failure policy: bad input (sizes, non-finite values, non-increasing times, invalid options)
// throws ssmkit::Error; integration failures (step-size collapse, Newton or error-test
// failures, too many steps, a right-hand side that keeps returning non-finite values) come
// back in Trajectory::summary with success = false and the times reached so far. Exceptions
// thrown by user callbacks are re-thrown unchanged.
#pragma once

#include <ssmkit/core/mechanical_system.hpp>

#include <Eigen/Core>
#include <Eigen/SparseCore>

#include <functional>
#include <string>
#include <utility>

namespace ssmkit {

/// Where an integration is, reported to OdeOptions.progress after every output time.
struct OdeProgress {
  double time = 0;         ///< the output time just reached
  Eigen::Index output = 0; ///< its index in output_times
  long steps = 0, rhs_evaluations = 0, factorizations = 0, error_test_failures = 0;
  int order = 0;           ///< BDF order of the last step
  double last_step = 0;    ///< size of the last internal step
  double wall_seconds = 0; ///< since the start of integrate()
  /// The stored column at `time` (the state, or MechanicalOde.output rows of it).
  Eigen::VectorXd stored;
  /// The component with the largest weighted local error estimate |e_i| / (rtol |y_i| + atol_i)
  /// of the last step, and that ratio (<= 1 passed the error test): which component limits the step.
  Eigen::Index limiting_component = -1;
  double limiting_error = 0;
};

struct OdeOptions {
  double relative_tolerance = 1e-8;   ///< > 0; CVODE's scalar relative tolerance
  double absolute_tolerance = 1e-10;  ///< >= 0; scalar absolute tolerance (same units as z)
  /// Optional per-component absolute tolerances (the state's size, each >= 0, finite); replaces
  /// absolute_tolerance when given. Components of very different scales (displacements,
  /// rotations, velocities of a structure) need their own.
  Eigen::VectorXd absolute_tolerances;
  long max_steps = 1000000;           ///< >= 1; total internal steps over the whole interval
  double max_step = 0;                ///< >= 0; largest internal step, 0: unbounded
  int max_order = 5;                  ///< 1..5; CVODE's largest BDF order
  /// CVODE's BDF stability-limit detection (CVodeSetStabLimDet): lowers the order when orders
  /// >= 3 go unstable on lightly damped oscillatory components.
  bool stability_limit_detection = false;
  /// >= 0; wall-clock limit of the whole integration, 0: none. Checked at every right-hand side
  /// evaluation, so a collapsing step size cannot hang the caller; reported in the summary.
  double max_wall_seconds = 0;
  /// Optional; called after every output time. Returning false stops the integration there
  /// (summary.stopped_by_caller, success = false), e.g. when a closed loop diverges.
  std::function<bool(const OdeProgress&)> progress;
  /// >= 1; FirstOrderOde without sparse_jacobian: the largest N for CVODE's dense N x N
  /// Jacobian (given or by difference quotients); a larger N throws.
  long max_dense_size = 1000;
  /// Throws ssmkit::Error listing every invalid field.
  void validate() const;
};

struct OdeSummary {
  bool success = false;
  std::string message;  ///< what happened, in words (CVODE's flag translated, plus its own message)
  long steps = 0, rhs_evaluations = 0, jacobian_evaluations = 0, linear_setups = 0, nonlinear_failures = 0,
       error_test_failures = 0;
  double reached_time = 0;
  long nonlinear_iterations = 0;
  long factorizations = 0;     ///< numeric sparse factorisations of Newton matrices (structured paths)
  long symbolic_analyses = 0;  ///< sparse pattern analyses (1 unless the Jacobian pattern grew)
  bool step_limit = false;         ///< stopped by OdeOptions.max_steps
  bool wall_time_limit = false;    ///< stopped by OdeOptions.max_wall_seconds
  bool stopped_by_caller = false;  ///< OdeOptions.progress returned false
  double wall_seconds = 0;         ///< wall-clock time of the integration
};

struct Trajectory {
  Eigen::VectorXd times;
  Eigen::MatrixXd states;  ///< column k = state at times(k)
  OdeSummary summary;
};

using Rhs = std::function<void(double t, const Eigen::Ref<const Eigen::VectorXd>& z, Eigen::Ref<Eigen::VectorXd> dzdt_times_B)>;

/// B z' = f(t, z). B empty: identity. Jacobian optional (dense for small systems, sparse for
/// large); without one, CVODE's difference quotients on a dense matrix (small systems only).
/// If both Jacobians are given, the sparse one is used.
struct FirstOrderOde {
  Rhs rhs;
  std::function<void(double t, const Eigen::Ref<const Eigen::VectorXd>& z, Eigen::Ref<Eigen::MatrixXd> jacobian)> dense_jacobian;
  std::function<Eigen::SparseMatrix<double>(double t, const Eigen::Ref<const Eigen::VectorXd>& z)> sparse_jacobian;
  Eigen::SparseMatrix<double> mass;
};

Trajectory integrate(const FirstOrderOde& ode, const Eigen::VectorXd& z0, const Eigen::VectorXd& output_times,
                     const OdeOptions& options = {});

/// M x'' + C x' + K x + f(x) = g(t, x, v); M symmetric positive definite, C or K may be
/// empty (0 x 0 = zero).
struct MechanicalOde {
  Eigen::SparseMatrix<double> M, C, K;
  /// f(x), may be empty (linear); f is zero on entry (add into it or assign, either works).
  std::function<void(const Eigen::Ref<const Eigen::VectorXd>& x, Eigen::Ref<Eigen::VectorXd> f)> force;
  std::function<Eigen::SparseMatrix<double>(const Eigen::Ref<const Eigen::VectorXd>& x)> force_tangent;  ///< df/dx; required with force
  std::function<void(double t, const Eigen::Ref<const Eigen::VectorXd>& x, const Eigen::Ref<const Eigen::VectorXd>& v,
                     Eigen::Ref<Eigen::VectorXd> g)>
      external;  ///< may be empty; g is zero on entry
  /// Optional (dg/dx, dg/dv) at (t, x, v); either may be 0 x 0 (zero). Puts the external
  /// term (e.g. a feedback law) into the Newton matrix.
  std::function<std::pair<Eigen::SparseMatrix<double>, Eigen::SparseMatrix<double>>(
      double t, const Eigen::Ref<const Eigen::VectorXd>& x, const Eigen::Ref<const Eigen::VectorXd>& v)>
      external_tangent;
  /// Optional output observer, o x 2N acting on [x; v]: when non-empty, Trajectory::states
  /// holds output * [x; v] (o rows) per output time instead of the 2N-row state, so a long run
  /// at 10^4 DOF stores only what is asked for (e.g. a tip displacement and velocity).
  Eigen::SparseMatrix<double> output;
  /// K x + C v in the right-hand side summed in compensated (twice-working-precision)
  /// arithmetic, about 3x the flops of a plain product. On a fine mesh the plain sum's rounding
  /// (eps |K| |x|, ~10^11 x |K x| at 10^4 beam DOF) becomes velocity noise that CVODE's error
  /// test cannot pass, and the step collapses; false only to measure that.
  bool compensated_linear_force = true;
  /// K = B^T B, C = alpha M + beta K in strain form (checked against K and C): when enabled the
  /// right-hand side's linear force is B^T (B (x + beta v)) + alpha M v, each product summed
  /// compensated as above, and the assembled K, C serve only the Newton matrix (an approximate
  /// Jacobian costs Newton iterations, never accuracy). Why: the assembled K's own rounding
  /// (eps |K| per entry, eps cond K on the slow modes) shifts a fine cantilever's first frequency
  /// (-0.27 % at 10^4 beam DOF), so a full model integrated with it resonates elsewhere than its
  /// SSM, which is computed through B. Disabled (the default): K x + C v.
  StrainForm strain;

  /// The ODE of a whole system: its M, C, K, its force f(x) with df/dx (none for a linear system)
  /// and its strain form (MechanicalSystem::strain; disabled when the system has none). External
  /// terms and outputs are the caller's to add.
  [[nodiscard]] static MechanicalOde of(const MechanicalSystem& system);
  [[nodiscard]] Eigen::Index dof() const { return M.rows(); }
};

/// states = [x; v] (2N rows), or output * [x; v] when MechanicalOde.output is given.
Trajectory integrate(const MechanicalOde& ode, const Eigen::VectorXd& x0, const Eigen::VectorXd& v0,
                     const Eigen::VectorXd& output_times, const OdeOptions& options = {});

}  // namespace ssmkit
