// The parametric-resonance stage of the study (study_parametric.hpp): the tongue, the branches per order by
// continuation of the rotated model, and the full-model checks.
#include <ssmkit/ssm/study_parametric.hpp>

#include <ssmkit/core/error.hpp>
#include <ssmkit/core/timing.hpp>
#include <ssmkit/ssm/shooting.hpp>

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include <Eigen/Eigenvalues>
#include <Eigen/LU>

#include <algorithm>
#include <cmath>
#include <numbers>

namespace ssmkit::ssm {

namespace {

using cd = std::complex<double>;

/// Newton on the rotated field at fixed (nu, eps) from x: the same fixed point in a model of another order.
Eigen::VectorXd fixed_point(const ForcedDynamics& model, Eigen::VectorXd x, double nu, double eps, bool& converged) {
  converged = false;
  for (int it = 0; it < 30; ++it) {
    const Eigen::VectorXd F = model.dynamics().vector_field(x, nu, eps);
    const Eigen::VectorXd dx = model.dynamics().jacobian(x, nu, eps).partialPivLu().solve(F);
    x -= dx;
    if (!x.allFinite()) return x;
    if (dx.norm() <= 1e-13 * x.norm()) {
      converged = true;
      break;
    }
  }
  return x;
}

}  // namespace

// The spectrum is not read (the SSM holds its masters); the parameter keeps the signature of the other study calls.
ParametricStudy study_parametric(const MechanicalSystem& system, const StudySpectrum& /*spectrum*/, const SsmStudy& study,
                                 const ParametricStudyOptions& options) {
  const auto t_start = Clock::now();
  const std::string& where = options.where;
  const MechanicalSsm& ssm = study.ssm;
  MechanicalSsmBuilder& builder = *study.builder;
  const int P = ssm.order();
  require(ssm.dimension() == 2, where + ": master modes", ssm.dimension() / 2,
          "one master pair: parametric resonance is studied on a 2-D SSM");
  Violations v;
  v.require(std::isfinite(options.eps) && options.eps != 0, where + ".eps", options.eps, "a finite nonzero amplitude factor");
  v.require(options.omega_low > 0 && options.omega_high > options.omega_low, where + ".omega_range",
            fmt::format("[{}, {}]", options.omega_low, options.omega_high), "[low, high] with 0 < low < high (multiples of 2 omega)");
  v.require(std::abs(0.5 * (options.omega_low + options.omega_high) - 1) <= 0.05 && options.omega_high - options.omega_low <= 0.2,
            where + ".omega_range", fmt::format("[{}, {}]", options.omega_low, options.omega_high),
            "a range around 1 (multiples of 2 omega: the principal parametric resonance Omega ~ 2 omega), its middle within 0.05 "
            "of 1 and at most 0.2 wide, e.g. [0.97, 1.03]");
  v.require(options.nodes >= 2 && options.nodes <= 64, where + ".nodes", options.nodes, "2..64");
  v.require(options.tongue_points >= 2, where + ".tongue_points", options.tongue_points, ">= 2");
  v.require(options.output_row >= 0 && options.output_row < system.outputs.rows(), where + ".output", options.output_row,
            "an output row 0.." + std::to_string(system.outputs.rows() - 1));
  v.require(options.nonautonomous_order == -1 || (options.nonautonomous_order >= 1 && options.nonautonomous_order <= P - 1),
            where + ".nonautonomous_order", options.nonautonomous_order,
            "1.." + std::to_string(P - 1) + " (the forcing -K_p W0(p) starts at p^1), or omitted: order - 1");
  v.require(std::isfinite(options.scale) && options.scale >= 0, where + ".scale", options.scale, ">= 0");
  std::vector<int> orders = options.orders.empty() ? std::vector<int>{P} : options.orders;
  std::sort(orders.begin(), orders.end());
  for (int o : orders) v.require(o >= 2 && o <= P, where + ".orders", o, "2.." + std::to_string(P) + " (K >= 1 needs order >= 2)");
  v.throw_if_any(where);
  PeriodicStiffness stiffness{options.stiffness, options.eps, 2};
  stiffness.validate(system.dof(), where + ".stiffness");

  ParametricStudy out;
  out.source = options.source;
  out.eps = options.eps;
  out.orders = orders;
  const int q = ssm.master_eigenvalues()(0).imag() > 0 ? 0 : 1;
  const cd lambda = ssm.master_eigenvalues()(q);
  const double wd = lambda.imag();
  out.master_frequency = wd;
  {
    const Eigen::VectorXcd phi = ssm.master_vectors().col(q);
    Eigen::Index k = 0;
    phi.cwiseAbs().maxCoeff(&k);
    Eigen::VectorXd s = (phi * std::polar(1.0, -std::arg(phi(k)))).real();
    s /= std::sqrt(s.dot(system.M * s));
    out.modal_stiffness = s.dot(options.stiffness * s);
  }
  require(out.modal_stiffness != 0, where + ".stiffness", "phi^T K_p phi = 0",
          "a stiffness that acts on the master mode (its modal stiffness is zero: no principal parametric resonance)");
  out.eps_min = leading_order_tongue(lambda, out.modal_stiffness, 2 * wd);
  out.tongue_half_width = std::abs(options.eps * out.modal_stiffness) / (2 * wd);

  const int top = orders.back();
  const int K = options.nonautonomous_order == -1 ? top - 1 : std::min(options.nonautonomous_order, top - 1);
  ForcedDynamicsOptions fo;
  fo.omega_low = options.omega_low * wd;  // nu = Omega / 2
  fo.omega_high = options.omega_high * wd;
  fo.nodes = options.nodes;
  fo.order = top;
  fo.nonautonomous_order = K;
  fo.where = where;
  if (options.progress) options.progress(fmt::format("parametric: O(eps) part to p^{} at {} nodes of Omega in [{:.6g}, {:.6g}] rad/s", K,
                                                     options.nodes, 2 * fo.omega_low, 2 * fo.omega_high));
  const ForcedDynamics model = parametric_dynamics(ssm, builder, stiffness, fo);

  for (const TonguePoint& p : instability_tongue(model, options.tongue_points)) {
    out.tongue.push_back(p);
    out.tongue_leading_order.push_back(leading_order_tongue(lambda, out.modal_stiffness, p.omega));
  }

  // The branches per order.
  const double y1 = std::abs(cd((system.outputs.row(options.output_row) * ssm.master_vectors().col(q))(0)));
  double scale = options.scale;
  if (!(scale > 0)) scale = y1 > 0 ? (system.amplitude_scale > 0 ? system.amplitude_scale : 1e-3) / y1 : 1.0;
  std::vector<std::pair<int, ForcedDynamics>> models;
  for (int o : orders) {
    const int k = options.nonautonomous_order == -1 ? o - 1 : std::min(options.nonautonomous_order, o - 1);
    out.nonautonomous_orders.push_back(k);
    models.emplace_back(o, model.truncated(o, std::min(k, K)));
  }
  std::vector<ContinuationPoint> top_points;  // the top order's non-trivial points, for the full-model orbits
  for (const auto& [o, m] : models) {
    const FrequencySweep sweep = parametric_sweep(m, scale);
    for (const std::string& w : sweep.warnings) out.warnings.push_back(fmt::format("order {}: {}", o, w));
    for (std::size_t b = 0; b < sweep.branches.size(); ++b) {
      const ContinuationBranch& br = sweep.branches[b];
      bool trivial = true;
      for (const ContinuationPoint& p : br.points) trivial = trivial && p.u.norm() <= 1e-12 * scale;
      for (const ContinuationPoint& p : br.points) {
        out.branches.push_back({o, static_cast<int>(b), 2 * p.mu, m.amplitudes(p.u, p.mu)(options.output_row), p.u.norm(), p.stable,
                                trivial});
        if (o == top && !trivial) top_points.push_back(p);
      }
      for (const Bifurcation& e : br.bifurcations)
        out.bifurcations.push_back({e.type, o, static_cast<int>(b), 2 * e.mu, m.amplitudes(e.u, e.mu)(options.output_row)});
    }
  }
  if (options.progress)
    options.progress(fmt::format("parametric: tongue tip eps_min = {:.6g} (leading order), half-width {:.4g} rad/s at eps = {:.6g}; "
                                 "{} branch points, {} warnings",
                                 out.eps_min, out.tongue_half_width, options.eps, out.bifurcations.size(), out.warnings.size()));

  // The full model.
  if (options.full_model) {
    const auto t_full = Clock::now();
    const Eigen::Index N = system.dof();
    const PeriodicLoad none = PeriodicLoad::cosine(Eigen::VectorXd::Zero(N), 0.0);
    if (N * (1 + 2 * N) <= 200000) {
      ShootingOptions dense;
      dense.solver = ShootingSolver::dense;
      dense.monodromy_tolerance = 1e-9;
      const FullModelShooting linear(system, none, stiffness, dense);
      const double half = std::abs(options.eps * out.modal_stiffness) / (4 * wd);  // in nu
      for (double nu : {wd, std::min(wd + 3 * half, fo.omega_high)}) {
        ParametricStudy::TrivialCheck t;
        t.omega = 2 * nu;
        const Eigen::VectorXcd mu = trivial_exponents(model, nu, options.eps);
        t.exponent_rom = std::max(mu(0).real(), mu(1).real());
        Eigen::MatrixXd phi;
        (void)linear.flow(Eigen::VectorXd::Zero(2 * N), nu, &phi);
        t.exponent_full = std::log(phi.eigenvalues().cwiseAbs().maxCoeff()) * nu / (2 * std::numbers::pi);
        t.inside = t.exponent_rom > 0;
        out.trivial_checks.push_back(t);
      }
    } else {
      out.warnings.push_back(fmt::format("the trivial orbit's Floquet multipliers need the dense monodromy, N (1 + 2N) = {} > 2e5: skipped",
                                         N * (1 + 2 * N)));
    }
    // Non-trivial orbits of the top order: the stable and the unstable point nearest the middle between the tongue's
    // upper boundary and the highest nu the non-trivial branches reach (their fold, or the range's end): away from the
    // fold, where shooting's Newton matrix Phi - I is nearly singular.
    const ForcedDynamics& top_model = models.back().second;
    double upper = wd, reach = wd;
    for (const ParametricStudy::Event& e : out.bifurcations)
      if (e.order == top && e.type == BifurcationType::branch_point && e.amplitude == 0) upper = std::max(upper, e.omega / 2);
    for (const ContinuationPoint& p : top_points) reach = std::max(reach, p.mu);
    const double target = 0.5 * (upper + reach);
    // GMRES shooting: each iteration one variational direction (2N DOF), the dense monodromy's N (1 + 2N) per Newton step
    // is what the trivial orbit's exact multipliers need, not these.
    ShootingOptions krylov;
    krylov.solver = ShootingSolver::krylov;
    const FullModelShooting full(system, none, stiffness, krylov);
    for (bool stable : {true, false}) {
      const ContinuationPoint* best = nullptr;
      for (const ContinuationPoint& p : top_points)
        if (p.stable == stable && (!best || std::abs(p.mu - target) < std::abs(best->mu - target))) best = &p;
      if (!best) continue;
      const double nu = best->mu;
      Eigen::VectorXd x = best->u;
      ParametricStudy::OrbitCheck c;
      c.omega = 2 * nu;
      c.stable_rom = stable;
      bool ok = false;
      x = fixed_point(top_model, x, nu, options.eps, ok);
      if (!ok) continue;
      Eigen::VectorXd x0, v0;
      top_model.full_state(builder, x, nu, x0, v0);
      if (options.progress) options.progress(fmt::format("parametric: full-model orbit by shooting at Omega = {:.6g} rad/s ({})", 2 * nu,
                                                         stable ? "stable" : "unstable"));
      const FullModelOrbit orbit = full.orbit(x0, v0, nu, options.output_row);
      c.converged = orbit.converged;
      c.stable_full = orbit.stable;
      c.amplitude_full = orbit.amplitude;
      c.periodicity_defect = orbit.defect;
      c.newton_steps = orbit.iterations;
      c.seconds = orbit.seconds;
      for (const auto& [o, m] : models) {
        bool conv = false;
        const Eigen::VectorXd xo = fixed_point(m, x, nu, options.eps, conv);
        const double a = conv ? m.amplitudes(xo, nu)(options.output_row) : std::nan("");
        c.amplitude_rom.push_back(a);
        c.relative_error.push_back(std::abs(a - orbit.amplitude) / orbit.amplitude);
      }
      out.orbit_checks.push_back(std::move(c));
    }
    out.full_model_seconds = seconds_since(t_full);
  }
  out.seconds = seconds_since(t_start);
  return out;
}

std::string ParametricStudy::to_json() const {
  using nlohmann::json;
  json p;
  p["source"] = source;
  p["eps"] = eps;
  p["master_frequency_rad_s"] = master_frequency;
  p["modal_stiffness"] = modal_stiffness;
  p["eps_min_leading_order"] = eps_min;
  p["tongue_half_width_rad_s"] = tongue_half_width;
  p["orders"] = orders;
  p["nonautonomous_order_by_order"] = nonautonomous_orders;
  json tongue_json = json::array();
  for (std::size_t k = 0; k < tongue.size(); ++k)
    tongue_json.push_back({{"omega_rad_s", tongue[k].omega},
                           {"eps", std::isfinite(tongue[k].eps) ? json(tongue[k].eps) : json(nullptr)},
                           {"eps_leading_order", tongue_leading_order[k]}});
  p["tongue"] = tongue_json;
  json br = json::array();
  for (const BranchPoint& b : branches)
    br.push_back({{"order", b.order}, {"branch", b.branch}, {"omega_rad_s", b.omega}, {"amplitude", b.amplitude}, {"rho", b.rho},
                  {"stable", b.stable}, {"trivial", b.trivial}});
  p["branches"] = br;
  json ev = json::array();
  for (const Event& e : bifurcations)
    ev.push_back({{"type", to_string(e.type)}, {"order", e.order}, {"branch", e.branch}, {"omega_rad_s", e.omega}, {"amplitude", e.amplitude}});
  p["bifurcations"] = ev;
  p["warnings"] = warnings;
  json tv = json::array();
  for (const TrivialCheck& t : trivial_checks)
    tv.push_back({{"omega_rad_s", t.omega}, {"exponent_rom", t.exponent_rom}, {"exponent_full", t.exponent_full}, {"inside_tongue", t.inside}});
  json ov = json::array();
  for (const OrbitCheck& c : orbit_checks)
    ov.push_back({{"omega_rad_s", c.omega}, {"stable_rom", c.stable_rom}, {"stable_full", c.stable_full}, {"converged", c.converged},
                  {"amplitude_full", c.amplitude_full}, {"periodicity_defect", c.periodicity_defect}, {"newton_steps", c.newton_steps},
                  {"seconds", c.seconds}, {"amplitude_rom_by_order", c.amplitude_rom}, {"relative_error_by_order", c.relative_error}});
  p["validation"] = {{"trivial", tv}, {"orbits", ov}};
  p["timings"] = {{"parametric_s", seconds}, {"full_model_s", full_model_seconds}};
  json root;
  root["parametric"] = p;
  return root.dump();
}

}  // namespace ssmkit::ssm
