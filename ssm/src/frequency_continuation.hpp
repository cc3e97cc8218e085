// The continuation in Omega of a rotating model's fixed points (continuation.hpp), as the forced response
// (forced_dynamics.cpp), the parametric response (parametric_dynamics.cpp) and the superharmonic response
// (superharmonic.cpp) run it: on x = U u and F / (Omega_ref U), so that unknowns and residuals are O(1) whatever
// the model's units, with the range [lo, hi] one unit of arclength, as the linear peak is; and what those sweeps share
// (study_amplitude.cpp's curves in eps too): a point's test against the branches found, the way back to physical units.
#pragma once

#include <ssmkit/ssm/continuation.hpp>
#include <ssmkit/ssm/rotating_dynamics.hpp>

#include <Eigen/Core>

#include <algorithm>
#include <cmath>
#include <utility>
#include <vector>

namespace ssmkit::ssm::detail {

/// F(u, mu) = f(U u, Omega, eps) / (reference U) and its Jacobian [F_u | F_mu], continued in
/// mu = Omega at a fixed eps (`fixed`) or in mu = eps at a fixed Omega.
enum class ContinuedIn { omega, eps };

inline ContinuationProblem scaled_problem(const RotatingDynamics& f, double U, double reference, ContinuedIn in, double fixed) {
  const auto omega_eps = [in, fixed](double mu) { return in == ContinuedIn::omega ? std::pair{mu, fixed} : std::pair{fixed, mu}; };
  ContinuationProblem problem;
  problem.residual = [f, U, reference, omega_eps](const Eigen::VectorXd& u, double mu) {
    const auto [omega, eps] = omega_eps(mu);
    return Eigen::VectorXd(f.vector_field(U * u, omega, eps) / (reference * U));
  };
  problem.jacobian = [f, U, reference, omega_eps, in](const Eigen::VectorXd& u, double mu) {
    const auto [omega, eps] = omega_eps(mu);
    Eigen::MatrixXd j(u.size(), u.size() + 1);
    const Eigen::VectorXd x = U * u;
    j.leftCols(u.size()) = f.jacobian(x, omega, eps) / reference;
    j.col(u.size()) = (in == ContinuedIn::omega ? f.d_omega(x, omega, eps) : f.d_epsilon(x, omega)) / (reference * U);
    return j;
  };
  return problem;
}

/// The forced response's problem: continued in Omega at amplitude eps.
inline ContinuationProblem scaled_frequency_problem(const RotatingDynamics& f, double U, double eps, double reference) {
  return scaled_problem(f, U, reference, ContinuedIn::omega, eps);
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

/// Back to physical units: u (points and bifurcations) times U, and a Hopf point's frequency (Im of the critical
/// eigenvalue of F = f / (reference U), time in units of 1 / reference) times reference, in rad/s. The points'
/// eigenvalues stay F's (their users scale them: decay rates are reference times their real parts).
inline void unscale(ContinuationBranch& b, double U, double reference) {
  for (ContinuationPoint& p : b.points) p.u *= U;
  for (Bifurcation& e : b.bifurcations) {
    e.u *= U;
    e.frequency *= reference;
  }
}

/// Whether the scaled point (u, mu) lies on one of `branches`: within the chord of a segment bracketing mu, or within
/// 1e-6 of it (the chord's interpolation error is below its length for the continuation's turn-limited steps).
inline bool on_branches(const Eigen::VectorXd& u, double mu, double weight, const std::vector<ContinuationBranch>& branches) {
  for (const ContinuationBranch& b : branches) {
    const std::size_t n = b.points.size();
    const std::size_t segments = b.closed ? n : (n ? n - 1 : 0);
    for (std::size_t k = 0; k < segments; ++k) {
      const ContinuationPoint& a = b.points[k];
      const ContinuationPoint& c = b.points[(k + 1) % n];
      if ((a.mu - mu) * (c.mu - mu) > 0) continue;
      const double sigma = a.mu == c.mu ? 0.5 : (mu - a.mu) / (c.mu - a.mu);
      const double chord = std::hypot((c.u - a.u).norm(), weight * (c.mu - a.mu));
      if ((a.u + sigma * (c.u - a.u) - u).norm() <= std::max(chord, 1e-6)) return true;
    }
  }
  return false;
}

}  // namespace ssmkit::ssm::detail
