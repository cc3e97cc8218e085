// Private: the scalar-templated integrator kernels shared by shooting, the fit and model
// simulation. T is double or a ceres::Jet; the model's reduced_rhs/full_state are templated too.
#pragma once

#include <ssmkit/control/reduced_model.hpp>

#include <ceres/jet.h>
#include <ceres/solver.h>

#include <cmath>
#include <vector>

namespace ssmkit::control::detail {

inline double value_of(double x) { return x; }
template <int N>
double value_of(const ceres::Jet<double, N>& x) { return x.a; }

template <class T>
bool all_finite(const std::vector<T>& x) {
  for (const auto& v : x)
    if (!std::isfinite(value_of(v))) return false;
  return true;
}

/// Scratch space of one RK4 step, sized once.
template <class T>
struct Rk4Workspace {
  explicit Rk4Workspace(int d) : k1(d), k2(d), k3(d), k4(d), tmp(d) {}
  std::vector<T> k1, k2, k3, k4, tmp;
};

/// p <- p + RK4 step of p' = R(p, Omega t; D) from t to t + h.
template <ReducedModel M, class T>
void rk4_step(const M& model, double t, double h, const T* D, std::vector<T>& p, Rk4Workspace<T>& w) {
  const double omega = model.omega();
  const std::size_t d = p.size();
  model.reduced_rhs(p.data(), omega * t, D, w.k1.data());
  for (std::size_t i = 0; i < d; ++i) w.tmp[i] = p[i] + (0.5 * h) * w.k1[i];
  model.reduced_rhs(w.tmp.data(), omega * (t + 0.5 * h), D, w.k2.data());
  for (std::size_t i = 0; i < d; ++i) w.tmp[i] = p[i] + (0.5 * h) * w.k2[i];
  model.reduced_rhs(w.tmp.data(), omega * (t + 0.5 * h), D, w.k3.data());
  for (std::size_t i = 0; i < d; ++i) w.tmp[i] = p[i] + h * w.k3[i];
  model.reduced_rhs(w.tmp.data(), omega * (t + h), D, w.k4.data());
  for (std::size_t i = 0; i < d; ++i) p[i] += (h / 6.0) * (w.k1[i] + 2.0 * w.k2[i] + 2.0 * w.k3[i] + w.k4[i]);
}

/// tr dR/dp at (p, phi) by central differences (the step keeps the O(delta^2) error ~1e-10).
template <ReducedModel M, class T>
T divergence(const M& model, const std::vector<T>& p, double phi, const T* D, std::vector<T>& scratch,
             std::vector<T>& plus, std::vector<T>& minus) {
  T trace(0.0);
  for (std::size_t i = 0; i < p.size(); ++i) {
    const double delta = 1e-5 * (1.0 + std::abs(value_of(p[i])));
    scratch = p;
    scratch[i] = p[i] + delta;
    model.reduced_rhs(scratch.data(), phi, D, plus.data());
    scratch[i] = p[i] - delta;
    model.reduced_rhs(scratch.data(), phi, D, minus.data());
    trace += (plus[i] - minus[i]) / (2.0 * delta);
  }
  return trace;
}

/// p0 = reduce(z0, 0; D) as a function of D. reduce() is double-only (ReducedModel,
/// reduced_model.hpp), so for Jets the derivative dp0/dD is added from central differences:
/// p0_T = p0 + (dp0/dD) (D_T - D).
template <ReducedModel M, class T>
std::vector<T> initial_reduced_state(const M& model, const Eigen::VectorXd& z0, const T* D_T) {
  const int np = model.parameter_count();
  Eigen::VectorXd D(np);
  for (int k = 0; k < np; ++k) D[k] = value_of(D_T[k]);
  const Eigen::VectorXd p0 = model.reduce(z0, 0.0, D);
  std::vector<T> p(p0.size());
  for (Eigen::Index i = 0; i < p0.size(); ++i) p[i] = T(p0[i]);
  if constexpr (!std::is_same_v<T, double>) {
    for (int k = 0; k < np; ++k) {
      const double delta = 1e-6 * (1.0 + std::abs(D[k]));
      Eigen::VectorXd Dp = D, Dm = D;
      Dp[k] += delta;
      Dm[k] -= delta;
      const Eigen::VectorXd dp = (model.reduce(z0, 0.0, Dp) - model.reduce(z0, 0.0, Dm)) / (2.0 * delta);
      for (Eigen::Index i = 0; i < p0.size(); ++i)
        if (dp[i] != 0.0) p[i] += dp[i] * (D_T[k] - D[k]);
    }
  }
  return p;
}

/// The Ceres settings of both tracking fits (fit_tracking_law, fit_periodic_tracking): dense QR
/// (a few dozen unknowns), silent, one thread; the iteration limit and the tolerances from the
/// fit's options (FitOptions or PeriodicTrackingOptions: the same four fields).
template <class Options>
ceres::Solver::Options fit_solver_options(const Options& options) {
  ceres::Solver::Options solver;
  solver.linear_solver_type = ceres::DENSE_QR;
  solver.max_num_iterations = options.max_iterations;
  solver.function_tolerance = options.function_tolerance;
  solver.gradient_tolerance = options.gradient_tolerance;
  solver.parameter_tolerance = options.parameter_tolerance;
  solver.logging_type = ceres::SILENT;
  solver.minimizer_progress_to_stdout = false;
  solver.num_threads = 1;
  return solver;
}

}  // namespace ssmkit::control::detail
