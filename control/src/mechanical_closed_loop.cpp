#include <ssmkit/control/mechanical_closed_loop.hpp>

#include <ssmkit/core/error.hpp>
#include <ssmkit/core/ode.hpp>

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <utility>

namespace ssmkit::control {

using Sparse = Eigen::SparseMatrix<double>;

void MechanicalLoop::validate(const PeriodicFeedbackLaw& law) const {
  const int n = static_cast<int>(plant.dof());
  require(n >= 1 && plant.M.cols() == n, "MechanicalLoop.plant.M.size",
          std::to_string(plant.M.rows()) + "x" + std::to_string(plant.M.cols()), "a square matrix of size >= 1");
  require(!plant.external && !plant.external_tangent && plant.output.size() == 0, "MechanicalLoop.plant (external, output)",
          "set", "empty: the loop supplies the feedback force and the stored outputs");
  if (plant.force && !plant.force_tangent)
    throw Error("MechanicalLoop.plant.force_tangent", "empty", "df/dx whenever a force f(x) is given");
  law.validate();
  Violations v;
  v.require(static_cast<int>(actuators.size()) == law.inputs, "MechanicalLoop.actuators.size()", actuators.size(),
            "one actuator per law input (" + std::to_string(law.inputs) + ")");
  v.require(feedback.rows() == law.outputs, "MechanicalLoop.feedback rows", feedback.rows(),
            "one fed-back output per law output (" + std::to_string(law.outputs) + ")");
  v.throw_if_any("MechanicalLoop");
  for (std::size_t i = 0; i < actuators.size(); ++i)
    actuators[i].validate(n, "MechanicalLoop.actuators[" + std::to_string(i) + "] (" + actuators[i].name + ")");
  feedback.validate(n, "MechanicalLoop.feedback");
  observed.validate(n, "MechanicalLoop.observed");
}

void MechanicalClosedLoopOptions::validate() const {
  Violations v;
  v.require(relative_tolerance > 0 && relative_tolerance < 1, "MechanicalClosedLoopOptions.relative_tolerance",
            relative_tolerance, "in (0, 1)");
  v.require(absolute_tolerance > 0, "MechanicalClosedLoopOptions.absolute_tolerance", absolute_tolerance, "> 0");
  v.require(max_step >= 0, "MechanicalClosedLoopOptions.max_step", max_step, ">= 0 (0: unbounded)");
  v.require(max_steps >= 1, "MechanicalClosedLoopOptions.max_steps", max_steps, ">= 1");
  v.require(divergence_bound > 0, "MechanicalClosedLoopOptions.divergence_bound", divergence_bound, "> 0");
  v.require(std::isfinite(displacement_scale) && displacement_scale >= 0, "MechanicalClosedLoopOptions.displacement_scale",
            displacement_scale, ">= 0 (0: absolute_tolerance for every component)");
  v.require(std::isfinite(frequency_scale) && frequency_scale >= 0, "MechanicalClosedLoopOptions.frequency_scale",
            frequency_scale, ">= 0 (0: the law's Omega)");
  v.require(max_order >= 1 && max_order <= 5, "MechanicalClosedLoopOptions.max_order", max_order, "1..5");
  v.require(std::isfinite(max_wall_seconds) && max_wall_seconds >= 0, "MechanicalClosedLoopOptions.max_wall_seconds",
            max_wall_seconds, ">= 0 (0: no limit)");
  v.require(std::isfinite(progress_interval) && progress_interval >= 0, "MechanicalClosedLoopOptions.progress_interval",
            progress_interval, ">= 0 (0: one law period)");
  v.throw_if_any("MechanicalClosedLoopOptions");
}

std::string progress_line(const OdeProgress& p, int dofs) {
  std::string line = "t = " + to_display(p.time) + ": " + std::to_string(p.steps) + " steps, " +
                     std::to_string(p.factorizations) + " factorisations, " + std::to_string(p.error_test_failures) +
                     " error-test failures, " + to_display(p.wall_seconds) + " s; BDF order " + std::to_string(p.order) +
                     ", step " + to_display(p.last_step);
  if (p.limiting_component >= 0) {
    const bool velocity = p.limiting_component >= dofs;
    line += ", limited by " + std::string(velocity ? "v[" : "x[") +
            std::to_string(velocity ? p.limiting_component - dofs : p.limiting_component) + "] (" +
            to_display(p.limiting_error) + " of its tolerance)";
  }
  return line;
}

MechanicalClosedLoopResult simulate_mechanical_closed_loop(const MechanicalLoop& loop, const PeriodicFeedbackLaw& law,
                                                           const Eigen::VectorXd& D, const Eigen::VectorXd& x0,
                                                           const Eigen::VectorXd& v0, const Eigen::VectorXd& times,
                                                           const MechanicalClosedLoopOptions& options) {
  loop.validate(law);
  law.check(D);
  options.validate();
  const int n = static_cast<int>(loop.plant.dof()), m = law.inputs, o = law.outputs;
  require(x0.size() == n, "closed loop x0.size()", x0.size(), "the model's " + std::to_string(n) + " DOFs");
  require(v0.size() == n, "closed loop v0.size()", v0.size(), "the model's " + std::to_string(n) + " DOFs");
  require(times.size() >= 2, "times.size()", times.size(), ">= 2 output times");
  require_finite(times, "times");
  for (Eigen::Index k = 1; k < times.size(); ++k)
    require(times[k] > times[k - 1], "times(" + std::to_string(k) + ")", times[k], "strictly increasing output times");

  const Sparse Hx = loop.feedback.displacement.size() ? loop.feedback.displacement : Sparse(o, n);
  const Sparse Hv = loop.feedback.velocity.size() ? loop.feedback.velocity : Sparse(o, n);

  // Fixed pattern of the rank-<=min(m, o) tangents B J Hx, B J Hv: one entry per (b_i nonzero,
  // H_r nonzero), zeros kept so the Newton matrix's sparsity pattern never changes.
  struct Entry {
    int row, col, input, output;
    double weight;  // b_i(row) * H(output, col)
  };
  auto pattern = [&](const Sparse& H) {
    std::vector<Entry> entries;
    for (int i = 0; i < m; ++i)
      for (Eigen::SparseVector<double>::InnerIterator b(loop.actuators[static_cast<std::size_t>(i)].load); b; ++b)
        for (int k = 0; k < H.outerSize(); ++k)
          for (Sparse::InnerIterator h(H, k); h; ++h)
            entries.push_back({static_cast<int>(b.index()), static_cast<int>(h.col()), i, static_cast<int>(h.row()),
                               b.value() * h.value()});
    return entries;
  };
  const std::vector<Entry> px = pattern(Hx), pv = pattern(Hv);
  auto tangent = [&](const std::vector<Entry>& entries, const Eigen::MatrixXd& J) {
    if (entries.empty()) return Sparse();
    std::vector<Eigen::Triplet<double>> t;
    t.reserve(entries.size());
    for (const auto& e : entries) t.emplace_back(e.row, e.col, e.weight * J(e.input, e.output));
    Sparse S(n, n);
    S.setFromTriplets(t.begin(), t.end());
    return S;
  };

  MechanicalOde ode = loop.plant;
  ode.compensated_linear_force = options.compensated_linear_force;
  Eigen::VectorXd y(o), u(m);
  ode.external = [&](double t, const Eigen::Ref<const Eigen::VectorXd>& x, const Eigen::Ref<const Eigen::VectorXd>& v,
                     Eigen::Ref<Eigen::VectorXd> g) {
    y = Hx * x + Hv * v;
    law.evaluate<double>(y.data(), law.phase(t), D.data(), u.data());
    for (int i = 0; i < m; ++i)
      for (Eigen::SparseVector<double>::InnerIterator b(loop.actuators[static_cast<std::size_t>(i)].load); b; ++b)
        g[b.index()] += b.value() * u[i];
  };
  if (options.feedback_tangent && !law.gain_indices().empty())
    ode.external_tangent = [&](double t, const Eigen::Ref<const Eigen::VectorXd>& x, const Eigen::Ref<const Eigen::VectorXd>& v) {
      const Eigen::VectorXd yt = Hx * x + Hv * v;
      const Eigen::MatrixXd J = law.output_jacobian(yt, law.phase(t), D);
      return std::pair<Sparse, Sparse>(tangent(px, J), tangent(pv, J));
    };
  // Output-only storage: [feedback; observed] rows on [x; v].
  const Sparse Sf = loop.feedback.on_state(n);
  const int r = loop.observed.rows();
  {
    std::vector<Eigen::Triplet<double>> t;
    for (int k = 0; k < Sf.outerSize(); ++k)
      for (Sparse::InnerIterator it(Sf, k); it; ++it) t.emplace_back(static_cast<int>(it.row()), static_cast<int>(it.col()), it.value());
    if (r > 0) {
      const Sparse So = loop.observed.on_state(n);
      for (int k = 0; k < So.outerSize(); ++k)
        for (Sparse::InnerIterator it(So, k); it; ++it)
          t.emplace_back(o + static_cast<int>(it.row()), static_cast<int>(it.col()), it.value());
    }
    ode.output.resize(o + r, 2 * n);
    ode.output.setFromTriplets(t.begin(), t.end());
  }

  OdeOptions ode_options;
  ode_options.relative_tolerance = options.relative_tolerance;
  ode_options.absolute_tolerance = options.absolute_tolerance;
  if (options.displacement_scale > 0) {
    const double W = options.frequency_scale > 0 ? options.frequency_scale : (law.omega > 0 ? law.omega : 1.0);
    const double atol_x = options.relative_tolerance * options.displacement_scale;
    ode_options.absolute_tolerances.resize(2 * n);
    ode_options.absolute_tolerances.head(n).setConstant(atol_x);
    ode_options.absolute_tolerances.tail(n).setConstant(atol_x * W);
  }
  ode_options.max_step = options.max_step;
  ode_options.max_steps = options.max_steps;
  ode_options.max_order = options.max_order;
  ode_options.stability_limit_detection = options.stability_limit_detection;
  ode_options.max_wall_seconds = options.max_wall_seconds;
  // Every output time: stop at the first stored output beyond the divergence bound (a
  // diverging loop must not grind CVODE to a halt), and report progress when due.
  const double bound = options.divergence_bound;
  const double interval =
      options.progress_interval > 0 ? options.progress_interval : (law.omega > 0 ? 2 * std::numbers::pi / law.omega : 0.0);
  double next_report = times[0] + interval;
  bool diverged = false;
  ode_options.progress = [&](const OdeProgress& p) {
    if (!p.stored.allFinite() || (p.stored.size() > 0 && p.stored.cwiseAbs().maxCoeff() >= bound)) {
      diverged = true;
      if (options.progress) options.progress(p);
      return false;
    }
    if (options.progress && (interval == 0 || p.time >= next_report - 1e-12 * std::abs(next_report))) {
      options.progress(p);
      while (interval > 0 && next_report <= p.time + 1e-12 * std::abs(next_report)) next_report += interval;
    }
    return true;
  };
  Trajectory trajectory = integrate(ode, x0, v0, times, ode_options);

  MechanicalClosedLoopResult result;
  ClosedLoopSummary& summary = result.summary;
  const OdeSummary& ode_summary = trajectory.summary;
  summary.integrator = "cvode-bdf";
  summary.message = ode_summary.message;
  summary.steps = ode_summary.steps;
  summary.rhs_evaluations = ode_summary.rhs_evaluations;
  summary.factorizations = ode_summary.factorizations;
  summary.reached_time = ode_summary.reached_time;
  summary.nonlinear_iterations = ode_summary.nonlinear_iterations;
  summary.nonlinear_failures = ode_summary.nonlinear_failures;
  summary.error_test_failures = ode_summary.error_test_failures;
  summary.jacobian_evaluations = ode_summary.jacobian_evaluations;
  summary.step_limit = ode_summary.step_limit;
  summary.wall_time_limit = ode_summary.wall_time_limit;
  summary.wall_seconds = ode_summary.wall_seconds;
  summary.success = ode_summary.success;
  result.times = trajectory.times;
  const Eigen::Index samples = result.times.size();
  result.feedback = trajectory.states.topRows(o);
  result.observed = trajectory.states.bottomRows(r);
  result.control.resize(m, samples);
  for (Eigen::Index k = 0; k < samples; ++k) {
    const Eigen::VectorXd yk = result.feedback.col(k);
    law.evaluate<double>(yk.data(), law.phase(result.times[k]), D.data(), u.data());
    result.control.col(k) = u;
  }
  // A failed integration whose last stored outputs are non-finite diverged as well.
  if (!diverged && samples > 0) {
    const auto last = trajectory.states.col(samples - 1);
    diverged = !last.allFinite() || (last.size() > 0 && last.cwiseAbs().maxCoeff() >= bound);
  }
  if (diverged) {
    summary.diverged = true;
    summary.success = false;
    summary.message = "the closed loop diverged: a stored output reached |y| >= divergence_bound = " + to_display(bound) +
                      " at t = " + to_display(summary.reached_time) + " (after " + std::to_string(summary.steps) +
                      " steps; the law destabilises the plant or the bound is too low)";
  } else if (!summary.success) {
    summary.message = "the closed-loop integration failed: " + ode_summary.message;
  }
  return result;
}

LoopPerformance loop_performance(const MechanicalClosedLoopResult& result, const PeriodicReference& reference, int row,
                                 double t_begin, double settle_fraction, bool from_feedback) {
  if (result.summary.diverged)
    throw Error("closed loop", "unstable", "a stable closed loop: " + result.summary.message);
  if (!result.summary.success)
    throw Error("closed loop", "failed", "a closed loop integrated to its last time: " + result.summary.message);
  const Eigen::MatrixXd& signals = from_feedback ? result.feedback : result.observed;
  require(row >= 0 && row < signals.rows(), from_feedback ? "feedback output row" : "observed output row", row,
          "a row in 0.." + std::to_string(signals.rows() - 1));
  require(std::isfinite(settle_fraction) && settle_fraction > 0, "settle_fraction", settle_fraction, "> 0");
  // Reference amplitude: max |y* - mean| over one period, sampled finely.
  double amplitude = 0;
  for (int k = 0; k < 512; ++k)
    amplitude = std::max(amplitude, std::abs(reference.value(reference.period() * k / 512.0) - reference.mean()));
  LoopPerformance p;
  double sum = 0;
  const double tolerance = settle_fraction * amplitude;
  Eigen::Index last_outside = -1;
  for (Eigen::Index k = 0; k < result.times.size(); ++k) {
    const double t = result.times[k];
    const double e = signals(row, k) - reference.value(t);
    if (std::abs(e) > tolerance) last_outside = k;
    if (result.control.size()) p.peak_control = std::max(p.peak_control, result.control.col(k).cwiseAbs().maxCoeff());
    if (t < t_begin - 1e-12) continue;
    sum += e * e;
    p.max_error = std::max(p.max_error, std::abs(e));
    ++p.samples;
  }
  require(p.samples > 0, "tracking window start", t_begin, "a window holding at least one output time");
  p.rmse = std::sqrt(sum / p.samples);
  p.relative_rmse = amplitude > 0 ? p.rmse / amplitude : std::numeric_limits<double>::infinity();
  const Eigen::Index n = result.times.size();
  p.settling_time = last_outside < 0 ? result.times[0]
                    : last_outside + 1 < n ? result.times[last_outside + 1]
                                           : std::numeric_limits<double>::quiet_NaN();
  return p;
}

}  // namespace ssmkit::control
