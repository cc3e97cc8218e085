// The study's forced response from ForcedDynamics and the full model's converged steady states
// (study_forced.hpp).
#include "study_forced.hpp"
#include "study_amplitude.hpp"
#include "study_harmonics.hpp"

#include <ssmkit/core/error.hpp>
#include <ssmkit/core/ode.hpp>
#include <ssmkit/core/timing.hpp>
#include <ssmkit/ssm/shooting.hpp>

#include <fmt/format.h>

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <Eigen/LU>

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>

namespace ssmkit::ssm::detail {

namespace {

void say(const StudyProgress& progress, const std::string& line) {
  if (progress) progress(line);
}

bool stable_at(const ForcedDynamics& model, const Eigen::VectorXd& x, double omega) {
  const Eigen::VectorXcd ev = model.dynamics().jacobian(x, omega, model.eps()).eigenvalues();
  return ev.real().maxCoeff() < 0;
}

}  // namespace

int nonautonomous_order_at(const StudyForcing& forcing, int order) {
  return forcing.nonautonomous_order < 0 ? order - 1 : std::min(forcing.nonautonomous_order, order - 1);
}

std::shared_ptr<ForcedDynamics> study_forced_model(const SsmStudy& study, const StudyForcing& forcing, const PeriodicLoad& load,
                                                   double lo, double hi, double reference, const std::string& where,
                                                   ReducedDynamicsStudy& r) {
  const int top = *std::max_element(r.orders.begin(), r.orders.end());
  ForcedDynamicsOptions fo;
  fo.omega_low = lo;
  fo.omega_high = hi;
  fo.nodes = forcing.interpolation_nodes;
  fo.order = top;
  fo.nonautonomous_order = nonautonomous_order_at(forcing, top);
  fo.omega_reference = reference;
  fo.where = where;
  MechanicalSsmBuilder& builder = *study.builder;
  const ShiftedSolverStats before = builder.solver_stats();
  const NonlinearForce* force = builder.system().force.get();
  const std::optional<long> calls_before = force ? force->evaluation_count() : std::nullopt;
  const auto t0 = Clock::now();
  auto model = std::make_shared<ForcedDynamics>(forced_dynamics(study.ssm, builder, load, fo));
  ReducedDynamicsStudy::ForcedPartCost cost;
  cost.seconds = seconds_since(t0);
  const ShiftedSolverStats after = builder.solver_stats();
  for (int o : r.orders) cost.nonautonomous_orders.push_back(nonautonomous_order_at(forcing, o));
  cost.omega_samples = fo.nodes;
  cost.factorizations = after.factorizations - before.factorizations;
  cost.solves = after.solves - before.solves;
  cost.nearby_solves = model->statistics().nearby_solves;
  cost.nearby_iterations = model->statistics().nearby_iterations;
  cost.nearby_fallbacks = model->statistics().nearby_fallbacks;
  if (calls_before) cost.force_calls = *force->evaluation_count() - *calls_before;
  cost.seconds_per_omega = cost.seconds / fo.nodes;
  cost.autonomous_ssm_seconds = study.seconds;
  cost.forcing_tail = model->statistics().forcing_tail;
  cost.output_tail = model->statistics().output_tail;
  r.forced_cost = std::move(cost);
  return model;
}

ForcedDynamics model_at_order(const ForcedDynamics& top, const StudyForcing& forcing, int order) {
  const int K = nonautonomous_order_at(forcing, order);
  if (order == top.order() && K == top.nonautonomous_order()) return top;
  return top.truncated(order, K);
}

ForcedDynamics model_at_order(const ForcedDynamics& top, const ReducedDynamicsStudy& r, int order) {
  int K = std::min(top.nonautonomous_order(), order - 1);
  const auto at = std::find(r.orders.begin(), r.orders.end(), order);
  if (r.forced_cost && at != r.orders.end())
    K = r.forced_cost->nonautonomous_orders.at(static_cast<std::size_t>(at - r.orders.begin()));
  if (order == top.order() && K == top.nonautonomous_order()) return top;
  return top.truncated(order, K);
}

Eigen::VectorXd output_amplitudes(const ForcedDynamics& model, const StudyForcing& forcing, const MechanicalSystem& system,
                                  const Eigen::VectorXd& x, double omega, Eigen::MatrixXcd* harmonics) {
  const int H = study_output_harmonics(forcing);
  if (!absolute_outputs(forcing)) {
    if (harmonics) *harmonics = rom_harmonics(model, x, omega, H);
    return model.amplitudes(x, omega);
  }
  // Every harmonic of the orbit (below half the samples), the base's displacement added, the maximum of the sum;
  // the modal rows stay relative (a rigid translation has no modal part: phi^T M r is the mode's participation, not
  // its deformation).
  Eigen::MatrixXcd C = rom_harmonics(model, x, omega, model.samples_per_period() / 2 - 1);
  add_base_displacement(C, forcing, system, omega);
  if (harmonics) *harmonics = C.leftCols(std::min<Eigen::Index>(H + 1, C.cols()));
  Eigen::VectorXd a = model.amplitudes(x, omega);
  for (Eigen::Index r = 0; r < C.rows(); ++r) a(r) = trigonometric_maximum(C.row(r).transpose());
  return a;
}

double output_amplitude(const ForcedDynamics& model, const StudyForcing& forcing, const MechanicalSystem& system, const Eigen::VectorXd& x,
                        double omega, int row, Eigen::MatrixXcd* harmonics) {
  if (!absolute_outputs(forcing)) {
    if (harmonics) *harmonics = rom_harmonics(model, x, omega, study_output_harmonics(forcing));
    return model.amplitudes(x, omega)(row);
  }
  const int H = study_output_harmonics(forcing);
  Eigen::MatrixXcd C = rom_harmonics(model, x, omega, model.samples_per_period() / 2 - 1);
  add_base_displacement(C, forcing, system, omega);
  if (harmonics) *harmonics = C.leftCols(std::min<Eigen::Index>(H + 1, C.cols()));
  return trigonometric_maximum(C.row(row).transpose());
}

std::string kept_forcing_terms(const ForcedDynamics& model) {
  std::string kept;
  for (const ForcingMonomial& t : model.form().forcing) {
    std::string mono;
    for (std::size_t l = 0; l < t.exponents.size(); ++l)
      if (t.exponents[l]) mono += fmt::format("{}{}{}", l % 2 ? "conj(q" : "q", l / 2 + 1, l % 2 ? ")" : "") + (t.exponents[l] > 1 ? fmt::format("^{}", t.exponents[l]) : "");
    kept += fmt::format("{}[pair {}] {} e^{{{}i Omega t}}", kept.empty() ? "" : ", ", t.row + 1, mono.empty() ? "1" : mono, t.harmonic);
  }
  std::string harmonics;
  for (int k : model.load_harmonics()) {
    const bool in_r = std::any_of(model.form().forcing.begin(), model.form().forcing.end(),
                                  [&](const ForcingMonomial& t) { return std::abs(t.harmonic) == k; });
    harmonics += fmt::format("{}{}{}", harmonics.empty() ? "" : ", ", k, in_r ? "" : " (W1 only)");
  }
  return fmt::format("O(eps) terms kept in the reduced dynamics (autonomous in the rotating frame): {}; load harmonics {}", kept, harmonics);
}

void polar_forced_response(const SsmStudy& study, const ReducedDynamicsOptions& options, double lo, double hi,
                           ReducedDynamicsStudy& r) {
  const StudyForcing& f = *options.forcing;
  const std::shared_ptr<ForcedDynamics> top = study_forced_model(study, f, *r.load, lo, hi, r.master_frequency, options.where + ".forcing", r);
  say(options.progress, fmt::format("O(eps) part to p^{} at {} Omega samples: {} factorisations, {} shifts by GMRES against a nearby "
                                    "factor ({} iterations, {} missed), {:.3g} s ({:.3g} s per Omega; the autonomous SSM {:.3g} s)",
                                    top->nonautonomous_order(), r.forced_cost->omega_samples, r.forced_cost->factorizations,
                                    r.forced_cost->nearby_solves, r.forced_cost->nearby_iterations, r.forced_cost->nearby_fallbacks,
                                    r.forced_cost->seconds, r.forced_cost->seconds_per_omega, study.seconds));
  say(options.progress, kept_forcing_terms(*top));
  const MechanicalSystem& system = study.builder->system();
  for (int order : r.orders) {
    const auto t0 = Clock::now();
    const ForcedDynamics model = model_at_order(*top, f, order);
    FrequencySweepOptions so;
    so.max_step = 0.005;  // ~300 points over the range: the curve drawn smoothly (folds are bisected whatever the step)
    const FrequencySweep sweep = frequency_sweep(model, so);
    for (const std::string& w : sweep.warnings) {
      r.messages.push_back(fmt::format("order {} FRC: {}", order, w));
      say(options.progress, r.messages.back());
    }
    int folds = 0, others = 0, points = 0;
    for (std::size_t b = 0; b < sweep.branches.size(); ++b) {
      const ContinuationBranch& branch = sweep.branches[b];
      for (const ContinuationPoint& p : branch.points) {
        Eigen::MatrixXcd harmonics;
        const double amplitude = output_amplitude(model, f, system, p.u, p.mu, options.output_row, &harmonics);
        const double rho = p.u.norm();  // |w| = |q| on the orbit
        r.frc.push_back({order, p.mu, amplitude, p.stable, static_cast<int>(b), rho, rho <= r.rho_trusted, p.u, std::move(harmonics)});
        ++points;
      }
      for (const Bifurcation& e : branch.bifurcations) {
        const double amplitude = output_amplitude(model, f, system, e.u, e.mu, options.output_row, nullptr);
        r.bifurcations.push_back({e.type, order, static_cast<int>(b), e.segment, e.mu, amplitude, e.frequency, e.u});
        (e.type == BifurcationType::fold ? folds : others)++;
      }
    }
    r.forced_cost->sweep_seconds.push_back(seconds_since(t0));
    say(options.progress, fmt::format("order {} forced response (O(eps) part to p^{}): {} branches, {} points, {} folds{} ({:.2f} s)", order,
                                      model.nonautonomous_order(), sweep.branches.size(), points, folds,
                                      others ? fmt::format(", {} Hopf or branch points", others) : "", r.forced_cost->sweep_seconds.back()));
  }
  amplitude_response(system, options, *top, r);
  r.forced_model = top;
}

std::optional<Eigen::VectorXd> fixed_point(const ForcedDynamics& model, Eigen::VectorXd x, double omega) {
  const RotatingDynamics& f = model.dynamics();
  const double eps = model.eps();
  Eigen::VectorXd r = f.vector_field(x, omega, eps);
  const double scale = omega * std::max(x.norm(), 1e-300);
  for (int it = 0; it < 40; ++it) {
    if (r.norm() <= 1e-12 * scale) return x;
    const Eigen::VectorXd dx = f.jacobian(x, omega, eps).partialPivLu().solve(r);
    double step = 1;
    for (int half = 0; half < 30; ++half, step /= 2) {
      const Eigen::VectorXd y = x - step * dx;
      const Eigen::VectorXd ry = f.vector_field(y, omega, eps);
      if (ry.allFinite() && ry.norm() < r.norm()) {
        x = y;
        r = ry;
        break;
      }
    }
    if (step < 1e-8) break;
  }
  if (r.norm() <= 1e-9 * scale) return x;
  return std::nullopt;
}

std::optional<Eigen::VectorXd> largest_stable_fixed_point(const ForcedDynamics& model, const ReducedDynamicsStudy& r, int order,
                                                          double omega) {
  // Guesses: the chords of the order's segments bracketing Omega, and the points and folds within 5 % of the range
  // of it (a step of the continuation may jump from the upper branch over a fold: no chord of the upper branch
  // then brackets an Omega just below it).
  std::vector<Eigen::VectorXd> guesses;
  const double near = 0.05 * (model.omega_high() - model.omega_low());
  for (std::size_t k = 0; k < r.frc.size(); ++k) {
    const auto& a = r.frc[k];
    if (a.order != order || a.state.size() == 0) continue;
    if (std::abs(a.omega - omega) <= near) guesses.push_back(a.state);
    if (k + 1 == r.frc.size()) continue;
    const auto& b = r.frc[k + 1];
    if (b.order != order || b.branch != a.branch || (a.omega - omega) * (b.omega - omega) > 0) continue;
    const double s = a.omega == b.omega ? 0.5 : (omega - a.omega) / (b.omega - a.omega);
    guesses.push_back(a.state + s * (b.state - a.state));
  }
  for (const auto& e : r.bifurcations)
    if (e.order == order && std::abs(e.omega - omega) <= near) guesses.push_back(e.state);
  std::optional<Eigen::VectorXd> best;
  for (const Eigen::VectorXd& g : guesses) {
    const std::optional<Eigen::VectorXd> x = fixed_point(model, g, omega);
    if (x && stable_at(model, *x, omega) && (!best || x->norm() > best->norm())) best = x;
  }
  return best;
}

// ---- the full model -----------------------------------------------------------------------------

std::string FullModelSteadyState::summary() const {
  if (shooting)
    return fmt::format("periodicity defect {:.1e}, {} Newton steps, {} GMRES iterations, {:.1f} s{}", defect, newton_steps,
                       krylov_iterations, seconds, success ? "" : ": " + message);
  return fmt::format("{} periods, {} extrapolations, periodicity defect {:.2g}, {:.1f} s, {}", periods, extrapolations, defect, seconds,
                     success ? "ok" : message);
}

bool use_shooting(const MechanicalSystem& system, const FullModelCheckOptions& options) {
  switch (options.method) {
    case SteadyStateMethod::periods: return false;
    case SteadyStateMethod::automatic: return static_cast<long>(system.dof()) <= options.shooting_max_dof;
    case SteadyStateMethod::shooting: return true;
  }
  return false;
}

FullModelSteadyState full_model_steady_state(const MechanicalSystem& system, const PeriodicLoad& load, double omega,
                                             const Eigen::VectorXd& x0, const Eigen::VectorXd& v0, const FullModelCheckOptions& options,
                                             bool shooting) {
  FullModelSteadyState out;
  out.shooting = shooting;
  const Eigen::Index rows = system.outputs.rows();
  if (shooting) {
    ShootingOptions so;
    so.solver = ShootingSolver::krylov;  // the check needs the orbit, not every multiplier: GMRES costs the slow modes only
    // Periodic to 1e-8 (or stalled below 1e-6 at the runs' accuracy, as on the 298-DOF beam: ~2e-7): the amplitude
    // is then within ~defect / |1 - mu| < 1e-5 of the orbit's, far below the ROM errors the check measures.
    so.defect_tolerance = 1e-8;
    const FullModelShooting shooter(system, load, so);
    const FullModelOrbit orbit = shooter.orbit(x0, v0, omega, 0);
    out.amplitudes.resize(rows);
    Eigen::VectorXd z(2 * system.dof());
    z << orbit.x0, orbit.v0;
    for (Eigen::Index r = 0; r < rows; ++r) out.amplitudes(r) = r == 0 ? orbit.amplitude : shooter.amplitude(z, omega, static_cast<int>(r));
    out.x = orbit.x0;
    out.v = orbit.v0;
    out.defect = orbit.defect;
    out.newton_steps = orbit.iterations;
    out.krylov_iterations = orbit.krylov_iterations;
    out.success = orbit.converged;
    out.message = orbit.message;
    out.seconds = orbit.seconds;
    return out;
  }
  const int max_periods = std::max(options.periods, 10 * options.periods);
  const PeriodicRun run = run_periods(system, load, omega, x0, v0, options.periods, max_periods, options.periodicity_tolerance, true);
  out.amplitudes = run.last_maxima.size() ? run.last_maxima : Eigen::VectorXd::Constant(rows, std::numeric_limits<double>::quiet_NaN());
  out.x = run.x;
  out.v = run.v;
  out.defect = run.defect;
  out.periods = run.periods;
  out.extrapolations = run.extrapolations;
  out.success = run.success;
  out.message = run.message;
  out.seconds = run.seconds;
  return out;
}

/// One forcing period at a time (CVODE restarted per period, so only the output rows and a few period-start
/// states are kept: N-sized memory whatever the run's length). With `extrapolate`, every 7 periods the
/// period-start states z_0..z_6 (z = (x, v / Omega)) are combined by reduced rank extrapolation,
/// z* = sum gamma_j z_j with sum gamma_j = 1 minimising ||sum gamma_j (z_{j+1} - z_j)||: the slow transients of a
/// lightly damped structure (Floquet multipliers e^{lambda_j T} of the master modes, |.| ~ 1 - 2 pi zeta) are a few
/// directions, which the extrapolation removes; the run goes on from z*, and the reported periodicity defect is
/// always that of a period actually integrated.
PeriodicRun run_periods(const MechanicalSystem& s, const PeriodicLoad& load, double omega, Eigen::VectorXd x, Eigen::VectorXd v,
                        int min_periods, int max_periods, double defect_target, bool extrapolate) {
  const auto t0 = Clock::now();
  MechanicalOde ode = MechanicalOde::of(s);
  ode.external = [&load, omega](double t, const Eigen::Ref<const Eigen::VectorXd>&, const Eigen::Ref<const Eigen::VectorXd>&,
                                Eigen::Ref<Eigen::VectorXd> g) {
    g.setZero();
    load.add_at(omega, t, g);
  };
  const double T = 2 * std::numbers::pi / omega;
  const Eigen::Index n = s.dof();
  const Eigen::MatrixXd H(s.outputs);
  constexpr int samples = 256, window = 7;
  PeriodicRun run;
  OdeOptions options;
  options.relative_tolerance = 1e-9;
  const auto stack = [&](const Eigen::VectorXd& a, const Eigen::VectorXd& b) {
    Eigen::VectorXd z(2 * n);
    z << a, b / omega;
    return z;
  };
  std::vector<Eigen::VectorXd> starts{stack(x, v)};
  for (int p = 0; p < max_periods; ++p) {
    options.absolute_tolerance = 1e-12 * std::max(1e-300, x.cwiseAbs().maxCoeff() + v.cwiseAbs().maxCoeff() / omega);
    // The load is periodic: every period starts at t = 0.
    const Trajectory tr = integrate(ode, x, v, Eigen::VectorXd::LinSpaced(samples + 1, 0.0, T), options);
    if (!tr.summary.success) {
      run.success = false;
      run.message = tr.summary.message;
      break;
    }
    Eigen::VectorXd maxima = Eigen::VectorXd::Zero(H.rows());
    for (Eigen::Index k = 0; k < tr.states.cols(); ++k) maxima = maxima.cwiseMax((H * tr.states.col(k).head(n)).cwiseAbs());
    x = tr.states.col(tr.states.cols() - 1).head(n);
    v = tr.states.col(tr.states.cols() - 1).tail(n);
    const Eigen::VectorXd z = stack(x, v);
    run.x = x;
    run.v = v;
    run.defect = (z - starts.back()).norm() / std::max(z.norm(), 1e-300);
    run.period_maxima.push_back(maxima);
    run.periods = p + 1;
    if (run.periods >= min_periods && run.defect <= defect_target) break;
    starts.push_back(z);
    if (extrapolate && static_cast<int>(starts.size()) == window + 1) {
      Eigen::MatrixXd U(2 * n, window);
      for (int j = 0; j < window; ++j) U.col(j) = starts[static_cast<std::size_t>(j + 1)] - starts[static_cast<std::size_t>(j)];
      Eigen::MatrixXd G = U.transpose() * U;
      G.diagonal().array() += 1e-14 * G.trace();
      const Eigen::VectorXd y = G.ldlt().solve(Eigen::VectorXd::Ones(window));
      const Eigen::VectorXd gamma = y / y.sum();
      Eigen::VectorXd extrapolated = Eigen::VectorXd::Zero(2 * n);
      for (int j = 0; j < window; ++j) extrapolated += gamma(j) * starts[static_cast<std::size_t>(j)];
      if (extrapolated.allFinite()) {
        x = extrapolated.head(n);
        v = omega * extrapolated.tail(n);
        ++run.extrapolations;
      }
      starts.assign(1, stack(x, v));
    }
  }
  if (!run.period_maxima.empty()) run.last_maxima = run.period_maxima.back();
  run.seconds = seconds_since(t0);
  return run;
}

}  // namespace ssmkit::ssm::detail
