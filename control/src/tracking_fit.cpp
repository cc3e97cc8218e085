#include <ssmkit/control/tracking_fit.hpp>

#include "model_kernels.hpp"
#include "model_types.hpp"

#include <ssmkit/core/error.hpp>
#include <ssmkit/core/timing.hpp>

#include <ceres/ceres.h>

#include <algorithm>
#include <limits>
#include <cmath>
#include <numbers>

namespace ssmkit::control {

void TrackingObjective::validate(int full_dimension) const {
  Violations v;
  v.require(initial_state.size() == full_dimension, "TrackingObjective.initial_state.size()", initial_state.size(),
            "the full state size " + std::to_string(full_dimension));
  v.require(initial_state.allFinite(), "TrackingObjective.initial_state", "non-finite", "finite entries");
  v.require(output_index >= 0 && output_index < full_dimension, "TrackingObjective.output_index", output_index,
            "an index into the full state (size " + std::to_string(full_dimension) + ")");
  v.require(std::isfinite(window_begin_periods) && window_begin_periods >= 0, "TrackingObjective.window_begin_periods",
            window_begin_periods, ">= 0 periods");
  v.require(std::isfinite(window_end_periods) && window_end_periods > window_begin_periods,
            "TrackingObjective.window_end_periods", window_end_periods,
            "> window_begin_periods = " + to_display(window_begin_periods));
  v.throw_if_any("TrackingObjective");
}

void FitOptions::validate(int parameter_count) const {
  Violations v;
  v.require(steps_per_period >= 8, "FitOptions.steps_per_period", steps_per_period, ">= 8 RK4 steps");
  v.require(std::isfinite(gain_regularization) && gain_regularization >= 0, "FitOptions.gain_regularization",
            gain_regularization, ">= 0");
  v.require(std::isfinite(stability_margin) && stability_margin >= 0, "FitOptions.stability_margin", stability_margin,
            ">= 0 (1/s)");
  v.require(std::isfinite(stability_weight) && stability_weight >= 0, "FitOptions.stability_weight", stability_weight,
            ">= 0");
  v.require(max_iterations >= 1, "FitOptions.max_iterations", max_iterations, ">= 1");
  v.require(function_tolerance > 0 && gradient_tolerance > 0 && parameter_tolerance > 0, "FitOptions.tolerances",
            std::min({function_tolerance, gradient_tolerance, parameter_tolerance}), "all > 0");
  for (int k : regularized_coefficients)
    v.require(k >= 0 && k < parameter_count, "FitOptions.regularized_coefficients", k,
              "indices below the model's " + std::to_string(parameter_count) + " parameters");
  v.require(initial_coefficients.size() == 0 || initial_coefficients.size() == parameter_count,
            "FitOptions.initial_coefficients.size()", initial_coefficients.size(),
            "empty or the model's " + std::to_string(parameter_count) + " parameters");
  v.require(initial_coefficients.allFinite(), "FitOptions.initial_coefficients", "non-finite", "finite entries");
  v.throw_if_any("FitOptions");
}

namespace {

constexpr int kStride = 6;  // Jet width of one autodiff pass; the paper law's 6 coefficients in one pass

/// Residuals: (y(t_k) - y*(t_k)) / sqrt(n) for the n RK4 grid points t_k in the window, then
/// gain_regularization * D_gain, then the stability hinge. Cost = RMSE^2/2 + regularisation.
template <ReducedModel M>
struct TrackingResiduals {
  const M& model;
  const PeriodicReference& reference;
  const TrackingObjective& objective;
  const FitOptions& options;
  std::vector<int> gains;  // indices of the regularised coefficients (the gains)
  int steps = 0, first_sample = 0, last_period_begin = 0, samples = 0;
  double h = 0, period = 0;

  TrackingResiduals(const M& m, const PeriodicReference& ref, const TrackingObjective& obj, const FitOptions& opt)
      : model(m), reference(ref), objective(obj), options(opt) {
    period = 2 * std::numbers::pi / model.omega();
    h = period / options.steps_per_period;
    steps = static_cast<int>(std::ceil(objective.window_end_periods * options.steps_per_period - 1e-9));
    first_sample = static_cast<int>(std::ceil(objective.window_begin_periods * options.steps_per_period - 1e-9));
    samples = steps - first_sample + 1;
    last_period_begin = std::max(0, steps - options.steps_per_period);
  }
  int residual_count() const {
    return samples + static_cast<int>(gains.size()) + (options.stability_weight > 0 ? 1 : 0);
  }

  template <class T>
  bool operator()(T const* const* parameters, T* residuals) const {
    const T* D = parameters[0];
    const int d = model.dimension(), N = full_dimension_of(model);
    std::vector<T> p = detail::initial_reduced_state(model, objective.initial_state, D);
    std::vector<T> z(N), scratch(d), plus(d), minus(d);
    detail::Rk4Workspace<T> w(d);
    const double scale = 1.0 / std::sqrt(static_cast<double>(samples));
    T div_integral(0.0), div_previous(0.0);
    int r = 0;
    for (int k = 0; k <= steps; ++k) {
      const double t = k * h, phi = model.omega() * t;
      if (k >= first_sample) {
        model.full_state(p.data(), phi, D, z.data());
        residuals[r++] = (z[objective.output_index] - reference.value(t)) * scale;
      }
      if (options.stability_weight > 0 && k >= last_period_begin) {  // trapezoid of tr dR/dp
        const T div = detail::divergence(model, p, phi, D, scratch, plus, minus);
        if (k > last_period_begin) div_integral += 0.5 * h * (div + div_previous);
        div_previous = div;
      }
      if (k < steps) detail::rk4_step(model, t, h, D, p, w);
      if (!std::isfinite(detail::value_of(p[0]))) return false;  // escaped: Ceres shrinks the step
    }
    for (int g : gains) residuals[r++] = options.gain_regularization * D[g];
    if (options.stability_weight > 0) {
      const T excess = div_integral / ((steps - last_period_begin) * h) + options.stability_margin;
      residuals[r++] = detail::value_of(excess) > 0 ? options.stability_weight * excess : T(0.0);
    }
    for (int i = 0; i < r; ++i)
      if (!std::isfinite(detail::value_of(residuals[i]))) return false;
    return true;
  }
};

}  // namespace

template <ReducedModel M>
FitResult fit_tracking_law(const M& model, const PeriodicReference& reference, const TrackingObjective& objective,
                           const FitOptions& options) {
  const auto start = Clock::now();
  const int np = model.parameter_count();
  require(np >= 1, "model.parameter_count()", np, ">= 1 control coefficient to fit");
  objective.validate(full_dimension_of(model));
  options.validate(np);
  const double period = 2 * std::numbers::pi / model.omega();
  require(std::abs(reference.period() - period) <= 1e-12 * period, "reference.period()", reference.period(),
          "the model's forcing period 2 pi / omega = " + to_display(period) + " s");

  auto* functor = new TrackingResiduals<M>(model, reference, objective, options);
  if (options.gain_regularization > 0) functor->gains = options.regularized_coefficients;
  const int residual_count = functor->residual_count();

  FitResult result;
  result.coefficients = options.initial_coefficients.size() ? options.initial_coefficients : Eigen::VectorXd::Zero(np);
  ceres::Problem problem;
  auto* cost = new ceres::DynamicAutoDiffCostFunction<TrackingResiduals<M>, kStride>(functor);
  cost->AddParameterBlock(np);
  cost->SetNumResiduals(residual_count);
  problem.AddResidualBlock(cost, nullptr, result.coefficients.data());

  const ceres::Solver::Options solver = detail::fit_solver_options(options);
  ceres::Solver::Summary summary;
  ceres::Solve(solver, &problem, &summary);

  result.summary.converged = summary.termination_type == ceres::CONVERGENCE;
  result.summary.termination = summary.message;
  result.summary.iterations = static_cast<int>(summary.iterations.size());
  result.summary.initial_cost = summary.initial_cost;
  result.summary.final_cost = summary.final_cost;

  // The model's RMSE and mean divergence at the optimum (same discretisation as the fit).
  std::vector<double> res(residual_count);
  const double* parameters[] = {result.coefficients.data()};
  if ((*functor)(parameters, res.data())) {
    double sum = 0;
    for (int i = 0; i < functor->samples; ++i) sum += res[i] * res[i];
    result.summary.model_rmse = std::sqrt(sum);  // residuals carry 1/sqrt(n)
  } else {
    result.summary.model_rmse = std::numeric_limits<double>::infinity();
    result.summary.converged = false;
  }
  {
    // The mean divergence over the last period, reported with its sign (the hinge only sees excess).
    const TrackingResiduals<M>& probe = *functor;
    const int d = model.dimension();
    std::vector<double> p = detail::initial_reduced_state(model, objective.initial_state, result.coefficients.data());
    std::vector<double> scratch(d), plus(d), minus(d);
    detail::Rk4Workspace<double> w(d);
    double integral = 0, previous = 0;
    for (int k = 0; k <= probe.steps; ++k) {
      const double t = k * probe.h;
      if (k >= probe.last_period_begin) {
        const double div = detail::divergence(model, p, model.omega() * t, result.coefficients.data(), scratch, plus, minus);
        if (k > probe.last_period_begin) integral += 0.5 * probe.h * (div + previous);
        previous = div;
      }
      if (k < probe.steps) detail::rk4_step(model, t, probe.h, result.coefficients.data(), p, w);
    }
    result.summary.mean_divergence = integral / ((probe.steps - probe.last_period_begin) * probe.h);
  }
  result.summary.seconds = seconds_since(start);
  return result;
}

#define SSMKIT_INSTANTIATE(Model)                                                                              \
  template FitResult fit_tracking_law<Model>(const Model&, const PeriodicReference&, const TrackingObjective&, \
                                             const FitOptions&);
SSMKIT_CONTROL_FOR_EACH_MODEL(SSMKIT_INSTANTIATE)
#undef SSMKIT_INSTANTIATE

}  // namespace ssmkit::control
