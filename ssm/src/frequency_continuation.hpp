// The continuation in Omega of a rotating model's fixed points (continuation.hpp), as the forced response
// (forced_dynamics.cpp), the parametric response (parametric_dynamics.cpp) and the superharmonic response
// (superharmonic.cpp) run it: on x = U u and F / (Omega_ref U), so that unknowns and residuals are O(1) whatever
// the model's units, with the range [lo, hi] one unit of arclength, as the linear peak is.
#pragma once

#include <ssmkit/ssm/continuation.hpp>
#include <ssmkit/ssm/rotating_dynamics.hpp>

#include <Eigen/Core>

namespace ssmkit::ssm::detail {

/// F(u, Omega) = f(U u, Omega, eps) / (reference U) and its Jacobian [F_u | F_Omega].
inline ContinuationProblem scaled_frequency_problem(const RotatingDynamics& f, double U, double eps, double reference) {
  ContinuationProblem problem;
  problem.residual = [f, U, eps, reference](const Eigen::VectorXd& u, double omega) {
    return Eigen::VectorXd(f.vector_field(U * u, omega, eps) / (reference * U));
  };
  problem.jacobian = [f, U, eps, reference](const Eigen::VectorXd& u, double omega) {
    Eigen::MatrixXd j(u.size(), u.size() + 1);
    const Eigen::VectorXd x = U * u;
    j.leftCols(u.size()) = f.jacobian(x, omega, eps) / reference;
    j.col(u.size()) = f.d_omega(x, omega, eps) / (reference * U);
    return j;
  };
  return problem;
}

/// Omega in [lo, hi] with weight 1 / (hi - lo); steps of at most max_step (the first a quarter of it, the shortest
/// 1e-7 of it) in the scaled variables; residual and step tolerances 1e-10 (of the O(1) scaled residual).
inline ContinuationOptions frequency_continuation_options(double lo, double hi, double max_step, int max_points = ContinuationOptions{}.max_points) {
  ContinuationOptions co;
  co.mu_min = lo;
  co.mu_max = hi;
  co.parameter_weight = 1 / (hi - lo);
  co.max_step = max_step;
  co.initial_step = max_step / 4;
  co.min_step = 1e-7 * max_step;
  co.max_points = max_points;
  co.residual_tolerance = 1e-10;
  co.step_tolerance = 1e-10;
  return co;
}

}  // namespace ssmkit::ssm::detail
