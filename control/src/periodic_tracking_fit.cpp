#include <ssmkit/control/periodic_tracking_fit.hpp>

#include "model_kernels.hpp"
#include "model_types.hpp"

#include <ssmkit/core/error.hpp>
#include <ssmkit/core/timing.hpp>

#include <ceres/ceres.h>
#include <ceres/manifold.h>

#include <algorithm>
#include <cmath>
#include <memory>
#include <numbers>
#include <set>

namespace ssmkit::control {

void PeriodicTrackingOptions::validate(int dimension, int parameter_count, int full_dimension) const {
  Violations v;
  v.require(tracked_row >= 0 && tracked_row < full_dimension, "PeriodicTrackingOptions.tracked_row", tracked_row,
            "a row of the model's full state 0.." + std::to_string(full_dimension - 1));
  v.require(steps_per_period >= 8, "PeriodicTrackingOptions.steps_per_period", steps_per_period, ">= 8 RK4 steps");
  v.require(std::isfinite(periodicity_weight) && periodicity_weight > 0, "PeriodicTrackingOptions.periodicity_weight",
            periodicity_weight, "> 0");
  v.require(std::isfinite(periodicity_tolerance) && periodicity_tolerance > 0, "PeriodicTrackingOptions.periodicity_tolerance",
            periodicity_tolerance, "> 0");
  v.require(std::isfinite(effort_bound) && effort_bound >= 0, "PeriodicTrackingOptions.effort_bound", effort_bound,
            ">= 0 (0: no bound)");
  v.require(std::isfinite(effort_weight) && effort_weight >= 0, "PeriodicTrackingOptions.effort_weight", effort_weight, ">= 0");
  v.require(std::isfinite(effort_rms_weight) && effort_rms_weight >= 0, "PeriodicTrackingOptions.effort_rms_weight",
            effort_rms_weight, ">= 0");
  std::set<int> seen;
  for (int k : fixed_coefficients) {
    v.require(k >= 0 && k < parameter_count, "PeriodicTrackingOptions.fixed_coefficients", k,
              "indices below the model's " + std::to_string(parameter_count) + " coefficients");
    v.require(seen.insert(k).second, "PeriodicTrackingOptions.fixed_coefficients", k, "distinct indices");
  }
  v.require(std::isfinite(gain_regularization) && gain_regularization >= 0, "PeriodicTrackingOptions.gain_regularization",
            gain_regularization, ">= 0");
  for (int k : regularized_coefficients)
    v.require(k >= 0 && k < parameter_count, "PeriodicTrackingOptions.regularized_coefficients", k,
              "indices below the model's " + std::to_string(parameter_count) + " coefficients");
  v.require(initial_coefficients.size() == 0 || initial_coefficients.size() == parameter_count,
            "PeriodicTrackingOptions.initial_coefficients.size()", initial_coefficients.size(),
            "empty or the model's " + std::to_string(parameter_count) + " coefficients");
  v.require(initial_coefficients.allFinite(), "PeriodicTrackingOptions.initial_coefficients", "non-finite", "finite entries");
  v.require(initial_state.size() == 0 || initial_state.size() == dimension, "PeriodicTrackingOptions.initial_state.size()",
            initial_state.size(), "empty or the model's dimension " + std::to_string(dimension));
  v.require(initial_state.allFinite(), "PeriodicTrackingOptions.initial_state", "non-finite", "finite entries");
  v.require(max_iterations >= 1, "PeriodicTrackingOptions.max_iterations", max_iterations, ">= 1");
  v.require(function_tolerance > 0 && gradient_tolerance > 0 && parameter_tolerance > 0, "PeriodicTrackingOptions.tolerances",
            std::min({function_tolerance, gradient_tolerance, parameter_tolerance}), "all > 0");
  v.throw_if_any("PeriodicTrackingOptions");
}

namespace {

constexpr int kStride = 8;  // Jet width of one autodiff pass

/// Residuals over one period from p0 (see the header): tracking, effort hinge, RMS effort, periodicity.
template <ReducedModel M>
struct PeriodResiduals {
  const M& model;
  const PeriodicFeedbackLaw& law;
  const PeriodicReference& reference;
  const PeriodicTrackingOptions& options;
  int steps = 0, d = 0, N = 0;
  double h = 0, amplitude = 1, sensitivity = 1;

  int regularized() const {
    return options.gain_regularization > 0 ? static_cast<int>(options.regularized_coefficients.size()) : 0;
  }
  int residual_count() const {
    const int per_step = 1 + (options.effort_bound > 0 && options.effort_weight > 0 ? law.inputs : 0) +
                         (options.effort_rms_weight > 0 ? law.inputs : 0);
    return steps * per_step + regularized() + d;
  }

  /// Integrates one period; optionally records the tracked output and u.
  template <class T>
  bool run(const T* D, const T* p0, T* residuals, Eigen::VectorXd* tracked, Eigen::MatrixXd* control) const {
    std::vector<T> p(p0, p0 + d), z(static_cast<std::size_t>(N)), u(static_cast<std::size_t>(law.inputs));
    detail::Rk4Workspace<T> w(d);
    const double scale = 1.0 / std::sqrt(static_cast<double>(steps));
    const bool hinge = options.effort_bound > 0 && options.effort_weight > 0, rms = options.effort_rms_weight > 0;
    int r = 0;
    for (int k = 0; k < steps; ++k) {
      const double t = k * h, phi = model.omega() * t;
      model.full_state(p.data(), phi, D, z.data());
      law.evaluate(z.data(), phi, D, u.data());
      residuals[r++] = (z[static_cast<std::size_t>(options.tracked_row)] - reference.value(t)) * (scale / amplitude);
      if (tracked) (*tracked)[k] = detail::value_of(z[static_cast<std::size_t>(options.tracked_row)]);
      for (int i = 0; i < law.inputs; ++i) {
        const T& ui = u[static_cast<std::size_t>(i)];
        if (control) (*control)(i, k) = detail::value_of(ui);
        if (hinge) {
          const T excess = (detail::value_of(ui) >= 0 ? ui : -ui) - options.effort_bound;
          residuals[r++] = detail::value_of(excess) > 0 ? excess * (options.effort_weight * scale / options.effort_bound) : T(0.0);
        }
        if (rms) residuals[r++] = ui * (options.effort_rms_weight * scale);
      }
      detail::rk4_step(model, t, h, D, p, w);
      if (!std::isfinite(detail::value_of(p[0]))) return false;  // escaped: Ceres shrinks the step
    }
    if (regularized() > 0)
      for (int q : options.regularized_coefficients) residuals[r++] = options.gain_regularization * D[q];
    for (int i = 0; i < d; ++i) residuals[r++] = (p[static_cast<std::size_t>(i)] - p0[i]) * (options.periodicity_weight * sensitivity / amplitude);
    for (int i = 0; i < r; ++i)
      if (!std::isfinite(detail::value_of(residuals[i]))) return false;
    return true;
  }

  template <class T>
  bool operator()(T const* const* parameters, T* residuals) const {
    return run(parameters[0], parameters[1], residuals, nullptr, nullptr);
  }
};

}  // namespace

template <ReducedModel M>
PeriodicTrackingResult fit_periodic_tracking(const M& model, const PeriodicFeedbackLaw& law, const PeriodicReference& reference,
                                             const PeriodicTrackingOptions& options) {
  const auto start = Clock::now();
  const int d = model.dimension(), np = model.parameter_count(), N = full_dimension_of(model);
  law.validate();
  require(np >= 1, "model.parameter_count()", np, ">= 1 control coefficient");
  require(law.parameter_count() == np, "law.parameter_count()", law.parameter_count(),
          "the model's " + std::to_string(np) + " coefficients (the law the model was built for)");
  require(law.outputs <= N, "law.outputs", law.outputs,
          "at most the model's " + std::to_string(N) + " stored outputs (the law reads the first rows of [y; observed])");
  require(std::abs(law.omega - model.omega()) <= 1e-12 * model.omega(), "law.omega", law.omega,
          "the model's Omega = " + to_display(model.omega()) + " rad/s");
  options.validate(d, np, N);
  const double period = 2 * std::numbers::pi / law.omega;
  require(std::abs(reference.period() - period) <= 1e-9 * period, "reference period", reference.period(),
          "the law's period 2 pi / Omega = " + to_display(period) + " s (a reference of another period cannot be tracked by this law)");
  const int free = np - static_cast<int>(options.fixed_coefficients.size()) + d;
  require(free <= options.steps_per_period, "free unknowns (coefficients + orbit start)", free,
          "at most the " + std::to_string(options.steps_per_period) + " tracking samples (raise steps_per_period or fix coefficients)");

  // Owned here until Ceres takes it: a throw below (a flat reference, a failing orbit guess)
  // must not leak it.
  auto owned = std::make_unique<PeriodResiduals<M>>(PeriodResiduals<M>{model, law, reference, options});
  PeriodResiduals<M>* functor = owned.get();
  functor->steps = options.steps_per_period;
  functor->d = d;
  functor->N = N;
  functor->h = period / options.steps_per_period;
  double amplitude = 0;
  for (int k = 0; k < options.steps_per_period; ++k)
    amplitude = std::max(amplitude, std::abs(reference.value(k * functor->h) - reference.mean()));
  require(amplitude > 0 && std::isfinite(amplitude), "reference amplitude", amplitude, "> 0 (a periodic reference with a nonzero oscillation)");
  functor->amplitude = amplitude;

  PeriodicTrackingResult result;
  result.coefficients = options.initial_coefficients.size() ? options.initial_coefficients : Eigen::VectorXd::Zero(np);
  {
    // s = |d y_row / dp| at p = 0 (central differences; exact for a linear output map).
    std::vector<double> zp(static_cast<std::size_t>(N)), zm(static_cast<std::size_t>(N));
    double s2 = 0;
    for (int i = 0; i < d; ++i) {
      std::vector<double> pp(static_cast<std::size_t>(d), 0.0), pm(static_cast<std::size_t>(d), 0.0);
      const double delta = 1e-6 * amplitude / std::max(1.0, amplitude);
      pp[static_cast<std::size_t>(i)] = delta;
      pm[static_cast<std::size_t>(i)] = -delta;
      model.full_state(pp.data(), 0.0, result.coefficients.data(), zp.data());
      model.full_state(pm.data(), 0.0, result.coefficients.data(), zm.data());
      const double g = (zp[static_cast<std::size_t>(options.tracked_row)] - zm[static_cast<std::size_t>(options.tracked_row)]) / (2 * delta);
      s2 += g * g;
    }
    functor->sensitivity = s2 > 0 && std::isfinite(s2) ? std::sqrt(s2) : 1.0;
  }
  if (options.initial_state.size()) {
    result.initial_state = options.initial_state;
  } else {
    PeriodicOrbitOptions po = options.orbit;
    po.steps_per_period = options.steps_per_period;
    po.initial_guess.resize(0);
    const PeriodicOrbit guess = periodic_orbit(model, result.coefficients, po);
    result.initial_state = guess.converged ? guess.initial_point : Eigen::VectorXd::Zero(d);
  }

  const int residual_count = functor->residual_count();
  ceres::Problem problem;
  auto* cost = new ceres::DynamicAutoDiffCostFunction<PeriodResiduals<M>, kStride>(owned.release());
  cost->AddParameterBlock(np);
  cost->AddParameterBlock(d);
  cost->SetNumResiduals(residual_count);
  problem.AddResidualBlock(cost, nullptr, result.coefficients.data(), result.initial_state.data());
  if (static_cast<int>(options.fixed_coefficients.size()) == np)
    problem.SetParameterBlockConstant(result.coefficients.data());
  else if (!options.fixed_coefficients.empty())
    problem.SetManifold(result.coefficients.data(), new ceres::SubsetManifold(np, options.fixed_coefficients));

  const ceres::Solver::Options solver = detail::fit_solver_options(options);
  ceres::Solver::Summary summary;
  ceres::Solve(solver, &problem, &summary);

  PeriodicTrackingSummary& s = result.summary;
  s.termination = summary.message;
  s.iterations = static_cast<int>(summary.iterations.size());
  s.initial_cost = summary.initial_cost;
  s.final_cost = summary.final_cost;
  const bool ceres_converged = summary.termination_type == ceres::CONVERGENCE;

  // The orbit at the optimum, on the fit's own discretisation.
  std::vector<double> res(static_cast<std::size_t>(residual_count));
  result.times = Eigen::VectorXd::LinSpaced(options.steps_per_period, 0.0, period - functor->h);
  result.tracked.resize(options.steps_per_period);
  result.control.resize(law.inputs, options.steps_per_period);
  const bool finite = functor->run(result.coefficients.data(), result.initial_state.data(), res.data(), &result.tracked, &result.control);
  if (finite) {
    double sum = 0;
    for (int k = 0; k < options.steps_per_period; ++k) sum += std::pow(result.tracked[k] - reference.value(result.times[k]), 2);
    s.rmse = std::sqrt(sum / options.steps_per_period);
    s.relative_rmse = s.rmse / amplitude;
    double defect2 = 0;
    for (int i = residual_count - d; i < residual_count; ++i) defect2 += res[static_cast<std::size_t>(i)] * res[static_cast<std::size_t>(i)];
    s.periodicity_defect = std::sqrt(defect2) / options.periodicity_weight;
    s.max_control = result.control.cwiseAbs().maxCoeff();
    s.rms_control = std::sqrt(result.control.squaredNorm() / static_cast<double>(result.control.size()));
    s.effort_within_bound = options.effort_bound <= 0 || s.max_control <= options.effort_bound * (1 + 1e-3);
  }
  s.converged = ceres_converged && finite && s.periodicity_defect <= options.periodicity_tolerance;
  if (!ceres_converged)
    s.message = "the least-squares solver did not converge: " + summary.message;
  else if (!finite)
    s.message = "the model's orbit is not finite at the optimum";
  else if (!s.converged)
    s.message = "the orbit does not close: periodicity defect " + to_display(s.periodicity_defect) + " > tolerance " +
                to_display(options.periodicity_tolerance);

  if (finite) {
    PeriodicOrbitOptions po = options.orbit;
    po.steps_per_period = options.steps_per_period;
    po.warmup_periods = 0;
    po.initial_guess = result.initial_state;
    const PeriodicOrbit orbit = periodic_orbit(model, result.coefficients, po);
    s.orbit_converged = orbit.converged;
    s.stable = orbit.converged && orbit.stable;
    s.max_floquet_modulus = orbit.max_floquet_modulus;
  }
  s.seconds = seconds_since(start);
  return result;
}

#define SSMKIT_INSTANTIATE(Model)                                                                                    \
  template PeriodicTrackingResult fit_periodic_tracking<Model>(const Model&, const PeriodicFeedbackLaw&,             \
                                                               const PeriodicReference&, const PeriodicTrackingOptions&);
SSMKIT_CONTROL_FOR_EACH_MODEL(SSMKIT_INSTANTIATE)
#undef SSMKIT_INSTANTIATE

}  // namespace ssmkit::control
