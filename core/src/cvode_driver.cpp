#include "cvode_driver.hpp"

#include "factorization_impl.hpp"
#include "sundials_handles.hpp"

#include <ssmkit/core/error.hpp>
#include <ssmkit/core/timing.hpp>

#include <cvode/cvode_ls.h>
#include <sunlinsol/sunlinsol_dense.h>
#include <sunmatrix/sunmatrix_dense.h>

#include <cmath>
#include <exception>
#include <string>

namespace ssmkit {

void OdeOptions::validate() const {
  Violations v;
  v.require(std::isfinite(relative_tolerance) && relative_tolerance > 0, "OdeOptions.relative_tolerance",
            relative_tolerance, "a finite number > 0");
  v.require(std::isfinite(absolute_tolerance) && absolute_tolerance >= 0, "OdeOptions.absolute_tolerance",
            absolute_tolerance, "a finite number >= 0");
  v.require(max_steps >= 1, "OdeOptions.max_steps", max_steps, "at least 1");
  v.require(std::isfinite(max_step) && max_step >= 0, "OdeOptions.max_step", max_step,
            "a finite number >= 0 (0: unbounded)");
  v.require(max_dense_size >= 1, "OdeOptions.max_dense_size", max_dense_size, "at least 1");
  v.require(max_order >= 1 && max_order <= 5, "OdeOptions.max_order", max_order, "1..5 (CVODE's BDF orders)");
  v.require(std::isfinite(max_wall_seconds) && max_wall_seconds >= 0, "OdeOptions.max_wall_seconds", max_wall_seconds,
            "a finite number >= 0 (0: no limit)");
  v.require(absolute_tolerances.allFinite() && (absolute_tolerances.size() == 0 || absolute_tolerances.minCoeff() >= 0),
            "OdeOptions.absolute_tolerances", "a vector with a negative or non-finite entry",
            "finite entries >= 0 (or empty: absolute_tolerance for all)");
  v.throw_if_any("OdeOptions");
}

namespace detail {

namespace {

/// Everything a CVODE callback needs; passed as user data.
struct Session {
  const CvodeProblem* problem = nullptr;
  Eigen::Index size = 0;
  std::exception_ptr callback_error;  // re-thrown after CVode returns
  std::string cvode_message;          // the last message CVODE wanted to print
  std::string note;                   // our own diagnosis (e.g. a failed factorisation)
  Clock::time_point start = Clock::now();
  double max_wall_seconds = 0;        // 0: no limit
  bool wall_time_exceeded = false;
  double reached = 0;                 // the last output time reached
  [[nodiscard]] double elapsed() const {
    return seconds_since(start);
  }
};

Session& session_of(void* user_data) { return *static_cast<Session*>(user_data); }

Eigen::Map<const Eigen::VectorXd> view(N_Vector v, Eigen::Index n) { return {N_VGetArrayPointer(v), n}; }
Eigen::Map<Eigen::VectorXd> view_mut(N_Vector v, Eigen::Index n) { return {N_VGetArrayPointer(v), n}; }

/// Runs a callback body; user exceptions are stored and reported as unrecoverable (-1),
/// non-finite output as recoverable (1, CVODE retries with a smaller step).
template <class Body>
int guarded(Session& s, Body&& body) {
  try {
    return body() ? 0 : 1;
  } catch (...) {
    s.callback_error = std::current_exception();
    return -1;
  }
}

int rhs_callback(realtype t, N_Vector y, N_Vector ydot, void* user_data) {
  Session& s = session_of(user_data);
  if (s.max_wall_seconds > 0 && s.elapsed() > s.max_wall_seconds) {
    s.wall_time_exceeded = true;
    return -1;  // unrecoverable: CVODE stops at once
  }
  return guarded(s, [&] {
    auto out = view_mut(ydot, s.size);
    s.problem->rhs(t, view(y, s.size), out);
    if (out.allFinite()) return true;
    s.note = "the right-hand side returned a non-finite value at t = " + to_display(t);
    return false;
  });
}

int dense_jacobian_callback(realtype t, N_Vector y, N_Vector /*fy*/, SUNMatrix jac, void* user_data, N_Vector, N_Vector,
                            N_Vector) {
  Session& s = session_of(user_data);
  return guarded(s, [&] {
    Eigen::Map<Eigen::MatrixXd> j(SUNDenseMatrix_Data(jac), s.size, s.size);
    s.problem->dense_jacobian(t, view(y, s.size), j);
    if (j.allFinite()) return true;
    s.note = "the Jacobian returned a non-finite value at t = " + to_display(t);
    return false;
  });
}

// ---- the structured Newton solver: a custom SUNMatrix standing for I - gamma J and a custom
// direct SUNLinearSolver that factorises and solves it through NewtonSystem. CVODE's own
// heuristics decide when to set up (Jacobian age, gamma change, convergence failures); with a
// user linear-system function CVODE calls only getid/clone/destroy on the matrix.

SUNMatrix_ID newton_matrix_id(SUNMatrix) { return SUNMATRIX_CUSTOM; }
void newton_matrix_destroy(SUNMatrix a) { SUNMatFreeEmpty(a); }
SUNMatrix newton_matrix_clone(SUNMatrix a);

SUNMatrix make_newton_matrix(SUNContext context, Session* session) {
  SUNMatrix a = SUNMatNewEmpty(context);
  if (!a) throw Error("SUNMatNewEmpty failed (out of memory)");
  a->content = session;
  a->ops->getid = newton_matrix_id;
  a->ops->clone = newton_matrix_clone;
  a->ops->destroy = newton_matrix_destroy;
  return a;
}

SUNMatrix newton_matrix_clone(SUNMatrix a) { return make_newton_matrix(a->sunctx, static_cast<Session*>(a->content)); }

int newton_linear_system(realtype t, N_Vector y, N_Vector /*fy*/, SUNMatrix /*a*/, booleantype jok, booleantype* jcur,
                         realtype gamma, void* user_data, N_Vector, N_Vector, N_Vector) {
  Session& s = session_of(user_data);
  return guarded(s, [&] {
    bool current = false;
    s.problem->newton->assemble(t, view(y, s.size), jok != 0, current, gamma);
    *jcur = current ? SUNTRUE : SUNFALSE;
    return true;
  });
}

SUNLinearSolver_Type newton_solver_type(SUNLinearSolver) { return SUNLINEARSOLVER_DIRECT; }
SUNLinearSolver_ID newton_solver_id(SUNLinearSolver) { return SUNLINEARSOLVER_CUSTOM; }
int newton_solver_initialize(SUNLinearSolver) { return SUNLS_SUCCESS; }
int newton_solver_free(SUNLinearSolver ls) {
  SUNLinSolFreeEmpty(ls);
  return SUNLS_SUCCESS;
}

int newton_solver_setup(SUNLinearSolver ls, SUNMatrix) {
  Session& s = session_of(ls->content);
  try {
    s.problem->newton->factorize();
    return SUNLS_SUCCESS;
  } catch (const OutOfMemoryError& e) {
    // No smaller step needs less memory: unrecoverable, CVODE stops with CV_LSETUP_FAIL.
    s.note = std::string("Newton matrix factorisation failed: ") + e.what();
    return SUNLS_PACKAGE_FAIL_UNREC;
  } catch (const Error& e) {
    // A singular Newton matrix is a numerical outcome: CVODE retries with a smaller step.
    s.note = std::string("Newton matrix factorisation failed: ") + e.what();
    return SUNLS_LUFACT_FAIL;
  } catch (...) {
    s.callback_error = std::current_exception();
    return SUNLS_PACKAGE_FAIL_UNREC;
  }
}

int newton_solver_solve(SUNLinearSolver ls, SUNMatrix, N_Vector x, N_Vector b, realtype) {
  Session& s = session_of(ls->content);
  try {
    auto out = view_mut(x, s.size);
    s.problem->newton->solve(view(b, s.size), out);
    return out.allFinite() ? SUNLS_SUCCESS : SUNLS_PACKAGE_FAIL_REC;
  } catch (...) {
    s.callback_error = std::current_exception();
    return SUNLS_PACKAGE_FAIL_UNREC;
  }
}

SUNLinearSolver make_newton_solver(SUNContext context, Session* session) {
  SUNLinearSolver ls = SUNLinSolNewEmpty(context);
  if (!ls) throw Error("SUNLinSolNewEmpty failed (out of memory)");
  ls->content = session;
  ls->ops->gettype = newton_solver_type;
  ls->ops->getid = newton_solver_id;
  ls->ops->initialize = newton_solver_initialize;
  ls->ops->setup = newton_solver_setup;
  ls->ops->solve = newton_solver_solve;
  ls->ops->free = newton_solver_free;
  return ls;
}

void silence_and_record(int /*code*/, const char* module, const char* function, char* message, void* user_data) {
  session_of(user_data).cvode_message = std::string(module) + "::" + function + ": " + message;
}

/// Every CVODE flag ssmkit can meet, in words (the one translation table).
std::string describe_cvode_flag(int flag) {
  switch (flag) {
    case CV_SUCCESS: return "success";
    case CV_TOO_MUCH_WORK: return "OdeOptions.max_steps internal steps were taken before the end time (raise max_steps or loosen the tolerances)";
    case CV_TOO_MUCH_ACC: return "the requested accuracy is below what double precision allows (raise the tolerances)";
    case CV_ERR_FAILURE: return "the local error test failed repeatedly or at the minimum step (a singularity or blow-up of the solution?)";
    case CV_CONV_FAILURE: return "the Newton iteration failed to converge repeatedly or at the minimum step (inaccurate Jacobian or a singular Newton matrix?)";
    case CV_LINIT_FAIL: return "the linear solver failed to initialise";
    case CV_LSETUP_FAIL: return "the Newton matrix setup (Jacobian evaluation or factorisation) failed unrecoverably";
    case CV_LSOLVE_FAIL: return "the Newton linear solve failed unrecoverably";
    case CV_RHSFUNC_FAIL: return "the right-hand side failed unrecoverably";
    case CV_FIRST_RHSFUNC_ERR: return "the right-hand side failed (non-finite values) at the first call";
    case CV_REPTD_RHSFUNC_ERR: return "the right-hand side kept returning non-finite values as the step was reduced";
    case CV_UNREC_RHSFUNC_ERR: return "the right-hand side failed and the step could not be reduced further";
    case CV_NLS_INIT_FAIL: return "the nonlinear solver failed to initialise";
    case CV_NLS_SETUP_FAIL: return "the nonlinear solver setup failed";
    case CV_NLS_FAIL: return "the nonlinear solver failed unrecoverably";
    case CV_MEM_FAIL: return "CVODE ran out of memory";
    case CV_TOO_CLOSE: return "the output interval is too short for CVODE to start";
    case CV_ILL_INPUT: return "CVODE rejected an input";
    case CV_VECTOROP_ERR: return "a vector operation failed";
    default: return std::string("CVODE flag ") + CVodeGetReturnFlagName(flag);
  }
}

/// Throws for a failed CVODE set-up call (these fail only on internal misuse or lack of memory).
void check_setup(int flag, const char* call) {
  if (flag < 0) throw Error(std::string(call) + " failed: " + describe_cvode_flag(flag));
}

void collect_statistics(void* memory, OdeSummary& summary, const CvodeProblem& problem) {
  long value = 0;
  if (CVodeGetNumSteps(memory, &value) == CV_SUCCESS) summary.steps = value;
  if (CVodeGetNumRhsEvals(memory, &value) == CV_SUCCESS) summary.rhs_evaluations = value;
  if (CVodeGetNumLinSolvSetups(memory, &value) == CV_SUCCESS) summary.linear_setups = value;
  if (CVodeGetNumErrTestFails(memory, &value) == CV_SUCCESS) summary.error_test_failures = value;
  long iterations = 0, failures = 0;
  if (CVodeGetNonlinSolvStats(memory, &iterations, &failures) == CV_SUCCESS) {
    summary.nonlinear_iterations = iterations;
    summary.nonlinear_failures = failures;
  }
  if (CVodeGetNumJacEvals(memory, &value) == CV_SUCCESS) summary.jacobian_evaluations = value;
  if (problem.newton) {
    summary.factorizations = problem.newton->factorizations();
    summary.symbolic_analyses = problem.newton->symbolic_analyses();
  }
}

/// The progress report after output `index`: statistics so far and the step-limiting component.
OdeProgress progress_of(void* cv, const Session& session, Eigen::Index index, const Eigen::Ref<const Eigen::VectorXd>& stored,
                        const CvodeProblem& problem, N_Vector like) {
  OdeProgress p;
  p.time = session.reached;
  realtype h = 0;
  CVodeGetLastStep(cv, &h);
  CVodeGetLastOrder(cv, &p.order);
  CVodeGetNumSteps(cv, &p.steps);
  CVodeGetNumRhsEvals(cv, &p.rhs_evaluations);
  CVodeGetNumErrTestFails(cv, &p.error_test_failures);
  if (problem.newton) p.factorizations = problem.newton->factorizations();
  p.output = index;
  p.last_step = h;
  p.wall_seconds = session.elapsed();
  p.stored = stored;
  // Weighted local errors of the last step: which component decides the step size.
  const Eigen::Index n = session.size;
  SunVector weights(N_VClone(like)), errors(N_VClone(like));
  if (weights && errors && CVodeGetErrWeights(cv, weights.get()) == CV_SUCCESS &&
      CVodeGetEstLocalErrors(cv, errors.get()) == CV_SUCCESS) {
    const Eigen::VectorXd weighted = view(weights.get(), n).cwiseProduct(view(errors.get(), n)).cwiseAbs();
    p.limiting_error = weighted.maxCoeff(&p.limiting_component);
  }
  return p;
}

}  // namespace

void validate_integration_input(Eigen::Index size, const Eigen::VectorXd& y0, const Eigen::VectorXd& output_times,
                                const OdeOptions& options, const char* context) {
  options.validate();
  const std::string c(context);
  require(y0.size() == size, c + ".initial_state.size", y0.size(), "the system size " + std::to_string(size));
  require_finite(y0, c + ".initial_state");
  require(output_times.size() >= 1, c + ".output_times.size", output_times.size(), "at least 1 (the initial time)");
  require_finite(output_times, c + ".output_times");
  for (Eigen::Index k = 1; k < output_times.size(); ++k)
    require(output_times(k) > output_times(k - 1), c + ".output_times(" + std::to_string(k) + ")", output_times(k),
            "strictly greater than output_times(" + std::to_string(k - 1) + ") = " + to_display(output_times(k - 1)));
}

Trajectory run_cvode(const CvodeProblem& problem, const Eigen::VectorXd& y0, const Eigen::VectorXd& output_times,
                     const OdeOptions& options) {
  const Eigen::Index n = problem.size;
  Session session;
  session.problem = &problem;
  session.size = n;

  // Declaration order is release order reversed: CVODE memory first, the context last.
  SunContext context;
  SunVector y(N_VNew_Serial(static_cast<sunindextype>(n), context.get()));
  if (!y) throw Error("N_VNew_Serial failed (out of memory)");
  view_mut(y.get(), n) = y0;
  SunMatrix matrix;
  SunLinearSolver solver;
  CvodeMemory memory(CVodeCreate(CV_BDF, context.get()));
  if (!memory) throw Error("CVodeCreate failed (out of memory)");
  void* cv = memory.get();
  check_setup(CVodeSetErrHandlerFn(cv, silence_and_record, &session), "CVodeSetErrHandlerFn");
  check_setup(CVodeInit(cv, rhs_callback, output_times(0), y.get()), "CVodeInit");
  check_setup(CVodeSetUserData(cv, &session), "CVodeSetUserData");
  SunVector tolerances;
  if (options.absolute_tolerances.size() > 0) {
    require(options.absolute_tolerances.size() == n, "OdeOptions.absolute_tolerances.size", options.absolute_tolerances.size(),
            "the state's size " + std::to_string(n) + " (or 0: absolute_tolerance for all)");
    tolerances.reset(N_VNew_Serial(static_cast<sunindextype>(n), context.get()));
    if (!tolerances) throw Error("N_VNew_Serial failed (out of memory)");
    view_mut(tolerances.get(), n) = options.absolute_tolerances;
    check_setup(CVodeSVtolerances(cv, options.relative_tolerance, tolerances.get()), "CVodeSVtolerances");
  } else {
    check_setup(CVodeSStolerances(cv, options.relative_tolerance, options.absolute_tolerance), "CVodeSStolerances");
  }
  if (options.max_step > 0) check_setup(CVodeSetMaxStep(cv, options.max_step), "CVodeSetMaxStep");
  if (options.max_order != 5) check_setup(CVodeSetMaxOrd(cv, options.max_order), "CVodeSetMaxOrd");
  if (options.stability_limit_detection) check_setup(CVodeSetStabLimDet(cv, SUNTRUE), "CVodeSetStabLimDet");
  session.max_wall_seconds = options.max_wall_seconds;

  if (problem.newton) {
    matrix.reset(make_newton_matrix(context.get(), &session));
    solver.reset(make_newton_solver(context.get(), &session));
    check_setup(CVodeSetLinearSolver(cv, solver.get(), matrix.get()), "CVodeSetLinearSolver");
    check_setup(CVodeSetLinSysFn(cv, newton_linear_system), "CVodeSetLinSysFn");
  } else {
    if (n > options.max_dense_size)
      throw Error("integrate: system size N", std::to_string(n),
                  "at most OdeOptions.max_dense_size = " + std::to_string(options.max_dense_size) +
                      " for CVODE's dense Jacobian (" +
                      std::string(problem.dense_jacobian ? "dense_jacobian" : "difference quotients, no Jacobian given") +
                      "); give FirstOrderOde.sparse_jacobian for large systems");
    matrix.reset(SUNDenseMatrix(static_cast<sunindextype>(n), static_cast<sunindextype>(n), context.get()));
    solver.reset(SUNLinSol_Dense(y.get(), matrix.get(), context.get()));
    if (!matrix || !solver) throw Error("dense SUNMatrix/SUNLinearSolver creation failed (out of memory)");
    check_setup(CVodeSetLinearSolver(cv, solver.get(), matrix.get()), "CVodeSetLinearSolver");
    if (problem.dense_jacobian) check_setup(CVodeSetJacFn(cv, dense_jacobian_callback), "CVodeSetJacFn");
  }

  Trajectory trajectory;
  trajectory.times = output_times;
  const bool observe = problem.output.rows() > 0;
  trajectory.states.resize(observe ? problem.output.rows() : n, output_times.size());
  if (observe)
    trajectory.states.col(0) = problem.output * y0;
  else
    trajectory.states.col(0) = y0;
  OdeSummary& summary = trajectory.summary;
  summary.reached_time = output_times(0);
  Eigen::Index completed = 1;
  int flag = CV_SUCCESS;
  for (; completed < output_times.size(); ++completed) {
    // max_steps is a budget for the whole interval; CVODE counts per call.
    long steps = 0;
    CVodeGetNumSteps(cv, &steps);
    if (steps >= options.max_steps) {
      flag = CV_TOO_MUCH_WORK;
      break;
    }
    check_setup(CVodeSetMaxNumSteps(cv, options.max_steps - steps), "CVodeSetMaxNumSteps");
    realtype reached = summary.reached_time;
    flag = CVode(cv, output_times(completed), y.get(), &reached, CV_NORMAL);
    if (session.callback_error) std::rethrow_exception(session.callback_error);
    if (flag < 0) {
      summary.reached_time = reached;
      break;
    }
    summary.reached_time = output_times(completed);
    session.reached = summary.reached_time;
    if (observe)
      trajectory.states.col(completed) = problem.output * view(y.get(), n);
    else
      trajectory.states.col(completed) = view(y.get(), n);
    if (options.progress && !options.progress(progress_of(cv, session, completed, trajectory.states.col(completed), problem, y.get()))) {
      summary.stopped_by_caller = true;
      ++completed;
      break;
    }
  }
  collect_statistics(cv, summary, problem);
  summary.wall_seconds = session.elapsed();
  summary.step_limit = flag == CV_TOO_MUCH_WORK;
  summary.wall_time_limit = session.wall_time_exceeded;
  summary.success = flag >= 0 && !summary.stopped_by_caller;
  if (summary.success) {
    summary.message = "integrated to t = " + to_display(summary.reached_time);
  } else {
    trajectory.times.conservativeResize(completed);
    trajectory.states.conservativeResize(Eigen::NoChange, completed);
    summary.message = "integration stopped at t = " + to_display(summary.reached_time) + ": ";
    if (summary.stopped_by_caller) {
      summary.message += "stopped by the progress callback";
    } else if (summary.wall_time_limit) {
      summary.message += "the wall-time limit OdeOptions.max_wall_seconds = " + to_display(options.max_wall_seconds) +
                         " s was reached after " + std::to_string(summary.steps) + " steps (raise it or loosen the tolerances)";
    } else {
      summary.message += describe_cvode_flag(flag);
      if (!session.note.empty()) summary.message += "; " + session.note;
      if (!session.cvode_message.empty()) summary.message += " [" + session.cvode_message + "]";
    }
  }
  return trajectory;
}

}  // namespace detail
}  // namespace ssmkit
