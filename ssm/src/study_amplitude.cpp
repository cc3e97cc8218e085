// Response-vs-amplitude curves of the study (study_amplitude.hpp). The rotated field is linear in eps (its O(eps)
// coefficients are per unit eps, RotatingDynamics::vector_field takes eps), so the model built for the study's eps
// serves every eps: the field at the continuation's eps, and the outputs (whose O(eps) terms follow the model's
// eps) from ForcedDynamics::with_eps. The continuation runs on u = x / U and eps, U the linear response's |w| at
// eps_max, the residual F / (Omega_ref U), with the arclength weight 1 / eps_max: O(1) variables as in
// frequency_sweep. Branches: the one from (x = 0, eps = 0) forward (x = 0 is the fixed point of the unforced
// model, its Jacobian the damped linear part, regular), the other branch through every located branch point, and
// every Omega-response's fixed point at this Omega (the study's eps) that lies on no branch yet, continued both ways
// (an isola in eps that the first branch misses but the Omega-response crosses).
#include "study_amplitude.hpp"
#include "frequency_continuation.hpp"

#include "study_forced.hpp"

#include <ssmkit/core/error.hpp>

#include <fmt/format.h>

#include <Eigen/Eigenvalues>
#include <Eigen/LU>

#include <algorithm>
#include <cmath>
#include <limits>

namespace ssmkit::ssm::detail {

void validate_amplitude_curves(const StudyForcing& f, const std::string& where) {
  for (std::size_t k = 0; k < f.amplitude_curves.size(); ++k) {
    const AmplitudeCurve& c = f.amplitude_curves[k];
    const std::string key = fmt::format("{}.amplitude_curves[{}]", where, k);
    require(std::isfinite(c.omega) && c.omega >= f.omega_low && c.omega <= f.omega_high, key + ".omega", c.omega,
            fmt::format("inside the forcing's omega_range [{:.6g}, {:.6g}] (multiples of the first master's frequency: the "
                        "O(eps) part is interpolated over that range only)",
                        f.omega_low, f.omega_high));
    require(std::isfinite(c.eps_max) && c.eps_max > 0, key + ".eps_max", c.eps_max, "> 0, finite (the curve's largest eps)");
    require(std::isfinite(c.max_step) && c.max_step > 0, key + ".max_step", c.max_step, "> 0, finite");
    require(c.max_points >= 1, key + ".max_points", c.max_points, ">= 1");
  }
}

namespace {

using AmplitudePoint = ReducedDynamicsStudy::AmplitudePoint;

void say(const StudyProgress& progress, const std::string& line) {
  if (progress) progress(line);
}

/// The Omega-response's fixed points of `order` at Omega: Newton at the study's eps from the chord of every
/// segment of a branch that brackets Omega (2-D: r.frc, 2m-D: r.multi_frc), duplicates dropped.
std::vector<Eigen::VectorXd> omega_response_at(const ForcedDynamics& model, const ReducedDynamicsStudy& r, int order, double omega) {
  struct P {
    int branch;
    double omega;
    const Eigen::VectorXd* state;
  };
  std::vector<P> points;
  for (const auto& q : r.frc)
    if (q.order == order && q.state.size()) points.push_back({q.branch, q.omega, &q.state});
  for (const auto& q : r.multi_frc)
    if (q.order == order) points.push_back({q.branch, q.omega, &q.state});
  std::vector<Eigen::VectorXd> out;
  for (std::size_t k = 0; k + 1 < points.size(); ++k) {
    const P &a = points[k], &b = points[k + 1];
    if (a.branch != b.branch || (a.omega - omega) * (b.omega - omega) > 0) continue;
    const double s = a.omega == b.omega ? 0.5 : (omega - a.omega) / (b.omega - a.omega);
    const std::optional<Eigen::VectorXd> x = fixed_point(model, *a.state + s * (*b.state - *a.state), omega);
    if (!x) continue;
    const double scale = std::max(x->norm(), 1e-300);
    if (std::none_of(out.begin(), out.end(), [&](const Eigen::VectorXd& y) { return (y - *x).norm() <= 1e-8 * scale; }))
      out.push_back(*x);
  }
  return out;
}

std::string leg_warning(const ContinuationLeg& leg, const char* name, int branch) {
  if (leg.stop == ContinuationStop::step_too_small || leg.stop == ContinuationStop::max_points)
    return fmt::format("branch {} {} leg stopped early ({}): {}; its points so far are kept", branch, name, to_string(leg.stop), leg.message);
  return {};
}

}  // namespace

void amplitude_response(const MechanicalSystem& system, const ReducedDynamicsOptions& options, const ForcedDynamics& top,
                        ReducedDynamicsStudy& r) {
  const StudyForcing& f = *options.forcing;
  const auto outputs = static_cast<Eigen::Index>(system.outputs.rows());
  for (int order : r.orders) {
    const ForcedDynamics model = model_at_order(top, f, order);
    const RotatingDynamics field = model.dynamics();
    const double reference = model.omega_reference();
    const int n = 2 * model.modes();
    for (std::size_t c = 0; c < f.amplitude_curves.size(); ++c) {
      const AmplitudeCurve& curve = f.amplitude_curves[c];
      ReducedDynamicsStudy::AmplitudeResponse out;
      out.order = order;
      out.curve = static_cast<int>(c);
      out.omega = curve.omega * r.master_frequency;
      out.eps_max = curve.eps_max;
      const double omega = out.omega, eps_max = curve.eps_max;
      const double linear = model.with_eps(eps_max).linear_scale();
      const double U = linear > 0 ? linear : 1.0;
      const ContinuationProblem problem = detail::scaled_problem(field, U, reference, detail::ContinuedIn::eps, omega);
      ContinuationOptions co;
      co.mu_min = 0;
      co.mu_max = eps_max;
      co.parameter_weight = 1 / eps_max;  // eps over [0, eps_max] spans one unit of arclength, as x does up to U
      co.max_step = curve.max_step;
      co.initial_step = curve.max_step / 4;
      co.min_step = 1e-7 * curve.max_step;
      co.max_points = curve.max_points;
      co.residual_tolerance = 1e-10;
      co.step_tolerance = 1e-10;
      co.direction = ContinuationDirection::forward;
      std::vector<ContinuationBranch> branches;
      const auto keep = [&](ContinuationBranch b) {
        for (const auto& [leg, name] : {std::pair{&b.summary.forward, "forward"}, std::pair{&b.summary.backward, "backward"}}) {
          const std::string w = leg_warning(*leg, name, static_cast<int>(branches.size()));
          if (!w.empty()) out.warnings.push_back(w);
        }
        branches.push_back(std::move(b));
      };
      {
        ContinuationBranch b = continue_branch(problem, Eigen::VectorXd::Zero(n), 0.0, co);
        if (b.summary.start_converged)
          keep(std::move(b));
        else
          out.warnings.push_back("the curve cannot start from the linear response at eps = 0: " + b.summary.message);
      }
      co.direction = ContinuationDirection::both;
      // The Omega-response's fixed points at this Omega that no branch reached yet.
      if (f.eps <= eps_max) {
        std::vector<Eigen::VectorXd> guesses;
        for (const Eigen::VectorXd& x : omega_response_at(model, r, order, omega))
          if (!detail::on_branches(x / U, f.eps, co.parameter_weight, branches)) guesses.push_back(x / U);
        if (!guesses.empty()) {
          SeedOptions so;
          so.parameters = {f.eps};
          so.guesses = guesses;
          SeededBranches s = seed_branches(problem, co, so, branches);
          for (ContinuationBranch& b : s.branches) keep(std::move(b));
        }
      }
      // The other branch through every located branch point, until no new one appears (at most 16 branches).
      for (std::size_t b = 0; b < branches.size() && branches.size() < 16; ++b)
        for (std::size_t e = 0; e < branches[b].bifurcations.size() && branches.size() < 16; ++e) {
          const Bifurcation bp = branches[b].bifurcations[e];
          if (bp.type != BifurcationType::branch_point || !bp.located) continue;
          ContinuationBranch other = continue_from_branch_point(problem, bp, co);
          const std::size_t s = static_cast<std::size_t>(other.start_index);
          bool known = other.points.size() < 2;
          for (std::size_t k : {s + 3, s >= 3 ? s - 3 : other.points.size()})
            if (k < other.points.size() && detail::on_branches(other.points[k].u, other.points[k].mu, co.parameter_weight, branches)) known = true;
          if (!known) keep(std::move(other));
        }

      // Back to physical units, with every output and each pair's amplitudes.
      const auto point_at = [&](const Eigen::VectorXd& x, double eps, int branch, const Eigen::VectorXcd& scaled_eigenvalues) {
        StudyForcing at = f;
        at.eps = eps;
        const ForcedDynamics m = model.with_eps(eps);
        const Eigen::VectorXd a = output_amplitudes(m, at, system, x, omega, nullptr);
        AmplitudePoint p;
        p.branch = branch;
        p.eps = eps;
        p.outputs = a.head(outputs);
        p.modal = a.tail(model.modes());
        p.masters = field.amplitudes(x);
        p.state = x;
        // The continuation's F is the field over Omega_ref: its eigenvalues times Omega_ref.
        const Eigen::VectorXcd ev = scaled_eigenvalues.size() ? Eigen::VectorXcd(scaled_eigenvalues * reference)
                                                             : Eigen::VectorXcd(field.jacobian(x, omega, eps).eigenvalues());
        p.decay = -ev.real().maxCoeff();
        p.stable = p.decay > 0;
        return p;
      };
      for (std::size_t b = 0; b < branches.size(); ++b) {
        const ContinuationBranch& branch = branches[b];
        for (const ContinuationPoint& q : branch.points) out.points.push_back(point_at(U * q.u, q.mu, static_cast<int>(b), q.eigenvalues));
        for (const Bifurcation& e : branch.bifurcations) {
          const AmplitudePoint p = point_at(U * e.u, e.mu, static_cast<int>(b), {});
          out.bifurcations.push_back({e.type, static_cast<int>(b), e.segment, e.mu, p.outputs.size() > options.output_row
                                                                                        ? p.outputs(options.output_row) : 0.0,
                                      e.frequency * reference, e.located, U * e.u});  // F's time is 1 / reference
        }
        // Crossings of the study's eps: Newton at (Omega, eps) from the crossing segment's chord.
        if (f.eps > eps_max) continue;
        const std::size_t np = branch.points.size();
        const std::size_t segments = branch.closed ? np : (np ? np - 1 : 0);
        for (std::size_t k = 0; k < segments; ++k) {
          const ContinuationPoint& a = branch.points[k];
          const ContinuationPoint& z = branch.points[(k + 1) % np];
          if ((a.mu - f.eps) * (z.mu - f.eps) > 0 || a.mu == z.mu) continue;
          const double s = (f.eps - a.mu) / (z.mu - a.mu);
          const std::optional<Eigen::VectorXd> x = fixed_point(model, U * (a.u + s * (z.u - a.u)), omega);
          if (!x) {
            out.warnings.push_back(fmt::format("branch {}: Newton at the study's eps = {:.6g} failed near its segment {}", b, f.eps, k));
            continue;
          }
          const double scale = std::max(x->norm(), 1e-300);
          if (std::any_of(out.at_study_eps.begin(), out.at_study_eps.end(),
                          [&](const AmplitudePoint& p) { return (p.state - *x).norm() <= 1e-8 * scale; }))
            continue;  // a point exactly at eps ends one segment and starts the next
          out.at_study_eps.push_back(point_at(*x, f.eps, static_cast<int>(b), {}));
        }
      }
      int folds = 0, others = 0;
      for (const auto& e : out.bifurcations) (e.type == BifurcationType::fold ? folds : others)++;
      for (const std::string& w : out.warnings) {
        r.messages.push_back(fmt::format("order {} amplitude curve {} (Omega = {:.6g} rad/s): {}", order, c, omega, w));
        say(options.progress, r.messages.back());
      }
      say(options.progress, fmt::format("order {} amplitude curve {} at Omega = {:.6g} rad/s, eps up to {:.6g}: {} branches, {} points, "
                                        "{} folds{}; {} fixed points at the study's eps",
                                        order, c, omega, eps_max, branches.size(), out.points.size(), folds,
                                        others ? fmt::format(", {} Hopf or branch points", others) : "", out.at_study_eps.size()));
      r.amplitude_curves.push_back(std::move(out));
    }
  }
}

}  // namespace ssmkit::ssm::detail
