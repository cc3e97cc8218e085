// The study's superharmonic resonance (study_superharmonic.hpp): superharmonic.hpp's model at the SSM's order over
// the configured range, continued in Omega; the full model's converged orbits near its peak.
#include "study_superharmonic.hpp"

#include <ssmkit/core/error.hpp>
#include <ssmkit/core/timing.hpp>
#include <ssmkit/ssm/shooting.hpp>

#include <fmt/format.h>

#include <algorithm>
#include <cmath>

namespace ssmkit::ssm::detail {

void superharmonic_reduced_dynamics(const SsmStudy& study, const ReducedDynamicsOptions& options, ReducedDynamicsStudy& r) {
  const StudyForcing& f = *options.forcing;
  const std::string where = options.where + ".forcing.superharmonic";
  require(r.polar, where, "an SSM that is not a 2-D normal form of a complex pair",
          "a 2-D normal-form SSM (master_modes: one mode, style: normal_form)");
  const auto t0 = Clock::now();
  const double w = r.master_frequency;
  SuperharmonicOptions o;
  o.omega_low = f.omega_low * w;
  o.omega_high = f.omega_high * w;
  o.ratio = f.superharmonic;
  o.eps_order = f.order_in_eps;
  o.nodes = f.interpolation_nodes;
  o.omega_reference = w / f.superharmonic;
  // The range's middle must lie near omega / k (a range about omega / k chosen elsewhere is a mistake, not a choice).
  require(std::abs(0.5 * (f.omega_low + f.omega_high) * f.superharmonic - 1) <= o.ratio_tolerance, options.where + ".forcing.omega_range",
          fmt::format("[{:g}, {:g}] (middle {:.4g} omega)", f.omega_low, f.omega_high, 0.5 * (f.omega_low + f.omega_high)),
          fmt::format("a range of multiples of the master frequency around 1/k = {:.4g} (within {:g} %) for superharmonic k = {}",
                      1.0 / f.superharmonic, 100 * o.ratio_tolerance, f.superharmonic));
  o.where = where;
  const PeriodicLoad load = PeriodicLoad::cosine(f.shape, f.eps, 1);
  auto model = std::make_shared<SuperharmonicDynamics>(superharmonic_dynamics(study.ssm, *study.builder, load, o));
  ReducedDynamicsStudy::SuperharmonicResponse s;
  s.k = o.ratio;
  s.order_in_eps = model->eps_order();
  s.order = study.ssm.order();
  s.statistics = model->statistics();
  const auto t_sweep = Clock::now();
  const ContinuationBranch branch = superharmonic_sweep(*model);
  s.message = branch.summary.message;
  const int row = options.output_row;
  for (const ContinuationPoint& p : branch.points) {
    ReducedDynamicsStudy::SuperharmonicPoint q;
    q.omega = p.mu;
    q.harmonic = model->harmonic_amplitudes(p.u, p.mu, s.k)(row);
    q.amplitude = model->amplitudes(p.u, p.mu)(row);
    q.q = std::hypot(p.u(0), p.u(1));
    q.stable = p.stable;
    q.state = p.u;
    if (q.harmonic > s.peak_harmonic) {
      s.peak_harmonic = q.harmonic;
      s.peak_omega = q.omega;
      s.residual_at_peak = study.ssm.invariance_residual(*study.builder, model->coordinates(p.u, p.mu, 0.0), s.order);
    }
    s.points.push_back(q);
  }
  s.sweep_seconds = seconds_since(t_sweep);
  if (options.progress)
    options.progress(fmt::format("superharmonic 1:{} (eps^{} in the load): peak of harmonic {} = {:.6g} at Omega = {:.7g} rad/s "
                                 "(omega / {} = {:.7g}); SSM residual there {:.2e}; {} Omega nodes, {} factorisations, {:.2f} s",
                                 s.k, s.order_in_eps, s.k, s.peak_harmonic, s.peak_omega, s.k, w / s.k, s.residual_at_peak,
                                 s.statistics.nodes, s.statistics.factorizations, seconds_since(t0)));
  s.model = model;
  r.superharmonic = std::move(s);
}

std::vector<FullModelCheck::SuperharmonicSteadyState> superharmonic_steady_states(const MechanicalSystem& system, const SsmStudy& study,
                                                                                   const ReducedDynamicsStudy& reduced,
                                                                                   const FullModelCheckOptions& options) {
  std::vector<FullModelCheck::SuperharmonicSteadyState> out;
  if (!reduced.superharmonic || options.frequencies <= 0) return out;
  const auto& s = *reduced.superharmonic;
  const SuperharmonicDynamics& model = *s.model;
  const auto& pts = s.points;
  if (pts.empty()) return out;
  // The peak, then points on both sides where harmonic k is half of it, then a quarter, ...
  std::size_t top = 0;
  for (std::size_t i = 0; i < pts.size(); ++i)
    if (pts[i].harmonic > pts[top].harmonic) top = i;
  std::vector<std::size_t> chosen{top};
  for (double level = 0.5; static_cast<int>(chosen.size()) < options.frequencies && level > 1e-3; level *= 0.5)
    for (const int side : {-1, 1}) {
      if (static_cast<int>(chosen.size()) >= options.frequencies) break;
      std::size_t best = top;
      for (std::size_t i = 0; i < pts.size(); ++i)
        if ((side < 0 ? i < top : i > top) && pts[i].stable &&
            std::abs(pts[i].harmonic - level * pts[top].harmonic) < std::abs(pts[best].harmonic - level * pts[top].harmonic))
          best = i;
      if (best != top && std::find(chosen.begin(), chosen.end(), best) == chosen.end()) chosen.push_back(best);
    }
  std::sort(chosen.begin(), chosen.end());
  // Newton's steps by GMRES, as the study's other forced checks (shooting.hpp: its cost is the slow modes, not N).
  ShootingOptions so;
  so.solver = ShootingSolver::krylov;
  FullModelShooting shooting(system, model.load(), so);
  const int row = reduced.output_row;
  for (const std::size_t i : chosen) {
    if (options.checkpoint) options.checkpoint(fmt::format("superharmonic full-model orbit at Omega = {:.7g} rad/s", pts[i].omega));
    const auto t0 = Clock::now();
    FullModelCheck::SuperharmonicSteadyState c;
    c.omega = pts[i].omega;
    const Eigen::VectorXd& x = pts[i].state;  // the ROM's fixed point there
    c.harmonic_rom = model.harmonic_amplitudes(x, c.omega, s.k)(row);
    Eigen::VectorXd x0, v0;
    model.full_state(*study.builder, x, c.omega, x0, v0);
    const FullModelOrbit orbit = shooting.orbit(x0, v0, c.omega, row);
    Eigen::VectorXd z(2 * x0.size());
    z << orbit.x0, orbit.v0;
    c.harmonic_full = shooting.harmonic_amplitude(z, c.omega, row, s.k);
    c.relative_error = std::abs(c.harmonic_rom - c.harmonic_full) / c.harmonic_full;
    c.periodicity_defect = orbit.defect;
    c.converged = orbit.converged;
    c.newton_steps = orbit.iterations;
    c.message = orbit.message;
    c.seconds = seconds_since(t0);
    if (options.progress)
      options.progress(fmt::format("superharmonic check Omega = {:.7g} rad/s: harmonic {} full {:.6g}, ROM {:.6g} (relative error {:.2e}); "
                                   "shooting defect {:.1e} ({} Newton steps, {:.1f} s)",
                                   c.omega, s.k, c.harmonic_full, c.harmonic_rom, c.relative_error, c.periodicity_defect, c.newton_steps,
                                   c.seconds));
    out.push_back(std::move(c));
  }
  return out;
}

}  // namespace ssmkit::ssm::detail
