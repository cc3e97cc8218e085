// The SSM study's stages (study.hpp). The arithmetic is the one `ssmkit ssm` always ran; only
// where it lives changed.
#include <ssmkit/ssm/study.hpp>

#include <ssmkit/core/error.hpp>
#include <ssmkit/core/timing.hpp>
#include <ssmkit/core/ode.hpp>
#include <ssmkit/core/timing.hpp>
#include <ssmkit/ssm/shooting.hpp>
#include <ssmkit/ssm/ssm_response.hpp>

#include "study_amplitude.hpp"
#include "study_forced.hpp"
#include "study_harmonics.hpp"
#include "study_superharmonic.hpp"
#include "study_multimode.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <numbers>
#include <numeric>
#include <utility>

namespace ssmkit::ssm {
namespace {

using cd = std::complex<double>;
void say(const StudyProgress& progress, const std::string& line) {
  if (progress) progress(line);
}

/// The forced part's output row as a smooth function of Omega: Chebyshev interpolation of
/// H w1(Omega) on `nodes` frequencies of [lo, hi] (w1 is analytic there: its near-resonant
/// direction is in R1, the remaining poles are the other eigenvalues, far outside the range).
class ForcedOutputInterpolant {
 public:
  ForcedOutputInterpolant(MechanicalSsmBuilder& builder, const PeriodicLoad& load, const Eigen::SparseMatrix<double>& H, int row,
                          double lo, double hi, double reference, int nodes)
      : lo_(lo), hi_(hi) {
    for (int k = 0; k < nodes; ++k) {
      const double x = std::cos(std::numbers::pi * (k + 0.5) / nodes);
      const double omega = 0.5 * (lo + hi) + 0.5 * (hi - lo) * x;
      const ForcedPart part = builder.forced(load, omega, reference);
      x_.push_back(x);
      values_.push_back(output_coefficients(part, H, row));
      if (k == 0) template_ = part;
    }
  }
  /// A ForcedPart carrying only what orbit_amplitude needs (harmonics, eps) and H w1(Omega).
  std::pair<ForcedPart, Eigen::RowVectorXcd> at(double omega) const {
    const double x = (2 * omega - lo_ - hi_) / (hi_ - lo_);
    Eigen::RowVectorXcd y = Eigen::RowVectorXcd::Zero(values_.front().size());
    // Lagrange form on the Chebyshev nodes (few nodes: direct is fine and exact at the nodes).
    for (std::size_t i = 0; i < x_.size(); ++i) {
      double l = 1;
      for (std::size_t j = 0; j < x_.size(); ++j)
        if (j != i) l *= (x - x_[j]) / (x_[i] - x_[j]);
      y += l * values_[i];
    }
    return {template_, y};
  }

 private:
  double lo_, hi_;
  std::vector<double> x_;
  std::vector<Eigen::RowVectorXcd> values_;
  ForcedPart template_;
};

/// The full model under eps g(Omega t) from (x0, v0), the output row sampled over the run; its
/// amplitude over t >= measure_from.
struct FullModelRun {
  double amplitude = 0;
  Eigen::VectorXd times, output;
  OdeSummary summary;
  double seconds = 0;
};

FullModelRun integrate_full_model(const MechanicalSystem& s, const PeriodicLoad* load, double omega, const Eigen::VectorXd& x0,
                                  const Eigen::VectorXd& v0, double t_end, int samples, double measure_from, int row) {
  const auto t0 = Clock::now();
  MechanicalOde ode = MechanicalOde::of(s);
  if (load) {
    ode.external = [load, omega](double t, const Eigen::Ref<const Eigen::VectorXd>&, const Eigen::Ref<const Eigen::VectorXd>&,
                                 Eigen::Ref<Eigen::VectorXd> g) {
      g.setZero();
      load->add_at(omega, t, g);
    };
  }
  Eigen::VectorXd times = Eigen::VectorXd::LinSpaced(samples, 0.0, t_end);
  OdeOptions options;
  options.relative_tolerance = 1e-9;
  options.absolute_tolerance = 1e-12 * std::max(1e-300, x0.cwiseAbs().maxCoeff() + v0.cwiseAbs().maxCoeff() / std::max(omega, 1.0));
  const Trajectory tr = integrate(ode, x0, v0, times, options);
  FullModelRun run;
  run.summary = tr.summary;
  const Eigen::RowVectorXd h = Eigen::RowVectorXd(s.outputs.row(row));
  run.times = tr.times;
  run.output = (h * tr.states.topRows(s.dof())).transpose();
  for (Eigen::Index k = 0; k < run.times.size(); ++k)
    if (run.times(k) >= measure_from - 1e-12) run.amplitude = std::max(run.amplitude, std::abs(run.output(k)));
  run.seconds = seconds_since(t0);
  return run;
}

/// p = (rho e^{i theta}, rho e^{-i theta}): a point of a 2-D SSM of a complex pair.
Eigen::VectorXcd pair_point(double rho, double theta) {
  Eigen::VectorXcd p(2);
  p << std::polar(rho, theta), std::polar(rho, -theta);
  return p;
}

}  // namespace

// ---- spectrum ---------------------------------------------------------------------------------

StudySpectrum spectrum_for_order(const MechanicalSystem& system, const SpectrumForOrderOptions& options) {
  const auto t0 = Clock::now();
  const std::string& where = options.where;
  require(options.order >= 1, where + ".order", options.order, ">= 1");
  require(!options.master_modes.empty() || !options.master_frequency_range.empty(), where + ".master_modes", "none",
          "at least one master mode");
  require(options.master_frequency_range.empty() || options.master_frequency_range.size() == 2, where + ".master_frequency_range",
          options.master_frequency_range.size(), "two frequencies [low, high] rad/s");
  for (int m : options.master_modes) require(m >= 0, where + ".master_modes", m + 1, "a mode number >= 1");
  const Eigen::Index n = system.dof();

  MechanicalSpectrumOptions so;
  const int highest = options.master_modes.empty() ? 0 : *std::max_element(options.master_modes.begin(), options.master_modes.end());
  so.count = static_cast<int>(std::min<Eigen::Index>(std::max(options.count, highest + 2), n - 1));
  so.rayleigh = system.rayleigh;
  // The eigen solver's shift-invert factorisations on MUMPS too when the SSM's are (its automatic
  // choice, CHOLMOD for an SPD K - sigma M, serves the cholmod and umfpack settings).
  if (options.backend == FactorizationBackend::mumps) so.backend = options.backend;
  const Eigen::SparseMatrix<double>& strain = system.strain.B;
  say(options.progress, fmt::format("computing the {} slowest modes (shift-invert Lanczos{})", so.count,
                                    strain.rows() ? ", K in strain form" : ""));
  StudySpectrum out;
  out.spectrum = mechanical_spectrum(system, so, strain);
  MechanicalSpectrum& spectrum = out.spectrum;

  if (!options.master_frequency_range.empty())
    out.master_modes = modes_in_range(spectrum, options.master_frequency_range[0], options.master_frequency_range[1]);
  else
    out.master_modes = options.master_modes;
  require(out.master_modes.size() <= 8, where + ".master_modes", out.master_modes.size(), "at most 8 modes");
  double fastest_master = 0;
  for (int m : out.master_modes) {
    require(m < spectrum.mode_count(), where + ".master_modes", m + 1,
            "a computed mode 1.." + std::to_string(spectrum.mode_count()) + " (raise " + where + ".modes)");
    fastest_master = std::max(fastest_master, spectrum.frequencies(m));
  }

  // The outer resonance check of an order-P SSM needs every mode up to P times the fastest master.
  // Growing from where the first solve stopped (2 count, 4 count, ...) gives the spectrum that one
  // call with cover_frequency would give, without repeating the first count's solve.
  const double cover = options.order * fastest_master * 1.1;
  if (spectrum.frequencies(spectrum.mode_count() - 1) < cover) {
    so.cover_frequency = cover;
    so.max_count = static_cast<int>(std::min<Eigen::Index>(options.max_count, n - 1));
    so.count = std::min(so.max_count, 2 * so.count);
    say(options.progress, fmt::format("order {} reaches {:.6g} rad/s: computing modes up to there for the outer resonance check",
                                      options.order, cover));
    spectrum = mechanical_spectrum(system, so, strain);
  }
  out.master = eigenvalues_of_modes(spectrum, out.master_modes);
  out.seconds = seconds_since(t0);
  return out;
}

// ---- the SSM ----------------------------------------------------------------------------------

SsmStudy prepare_ssm(const MechanicalSystem& system, const StudySpectrum& spectrum, MechanicalSsmOptions options) {
  options.strain = system.strain;
  SsmStudy out;
  out.normal_form = options.style == ParametrizationStyle::normal_form;
  out.backend = options.solver.backend;
  const StudyProgress progress = options.progress;
  out.builder = std::make_unique<MechanicalSsmBuilder>(system, spectrum.spectrum, spectrum.master, std::move(options));
  out.resonances = out.builder->resonance_report();
  say(progress, out.resonances.summary());
  return out;
}

void compute_ssm(SsmStudy& study) {
  const auto t0 = Clock::now();
  study.ssm = study.builder->compute();
  study.seconds = seconds_since(t0);
}

SsmStudy study_ssm(const MechanicalSystem& system, const StudySpectrum& spectrum, MechanicalSsmOptions options) {
  SsmStudy out = prepare_ssm(system, spectrum, std::move(options));
  compute_ssm(out);
  return out;
}

// ---- reduced dynamics -------------------------------------------------------------------------

std::string MasterRatio::label() const { return std::to_string(ratio_a) + ":" + std::to_string(ratio_b); }

std::vector<MasterRatio> master_ratios(const MechanicalSpectrum& spectrum, const std::vector<int>& master_modes, double tolerance,
                                       int max_integer) {
  require(tolerance >= 0 && tolerance < 1, "ReducedDynamicsOptions.ratio_tolerance", tolerance, "in [0, 1)");
  require(max_integer >= 1, "ReducedDynamicsOptions.max_ratio_integer", max_integer, ">= 1");
  std::vector<MasterRatio> ratios;
  for (std::size_t i = 0; i < master_modes.size(); ++i)
    for (std::size_t k = i + 1; k < master_modes.size(); ++k) {
      int a = master_modes[i], b = master_modes[k];
      if (spectrum.frequencies(a) > spectrum.frequencies(b)) std::swap(a, b);
      const double wa = spectrum.frequencies(a), wb = spectrum.frequencies(b);
      // The smallest r_b (then r_a) within tolerance: 1:1 before 2:2 (not coprime), 1:3 before 2:5.
      std::optional<MasterRatio> best;
      for (int rb = 1; rb <= max_integer && !best; ++rb)
        for (int ra = 1; ra <= rb && !best; ++ra) {
          if (std::gcd(ra, rb) != 1) continue;
          const double detuning = std::abs(rb * wa - ra * wb) / (ra * wb);
          if (detuning <= tolerance) best = MasterRatio{a + 1, b + 1, ra, rb, detuning};
        }
      if (best) ratios.push_back(*best);
    }
  return ratios;
}

std::vector<ReducedDynamicsStudy::BackbonePoint> ReducedDynamicsStudy::top_backbone() const {
  std::vector<BackbonePoint> top;
  for (const auto& b : backbone)
    if (b.order == order) top.push_back(b);
  return top;
}

std::vector<ReducedDynamicsStudy::FrcPoint> ReducedDynamicsStudy::top_frc() const {
  std::vector<FrcPoint> top;
  for (const auto& f : frc)
    if (f.order == order) top.push_back(f);
  return top;
}

ReducedDynamicsStudy study_reduced_dynamics(const MechanicalSystem& system, const StudySpectrum& spectrum, const SsmStudy& study,
                                            const ReducedDynamicsOptions& options) {
  if (options.forcing && options.forcing->superharmonic != 0) {
    require(options.forcing->amplitude_curves.empty(), options.where + ".forcing.amplitude_curves",
            std::to_string(options.forcing->amplitude_curves.size()) + " curve(s)",
            "none with superharmonic (the curves continue the primary resonance's rotated model in eps)");
    // The superharmonic resonance: the autonomous reduced dynamics as without a load, then the superharmonic model.
    ReducedDynamicsOptions autonomous = options;
    autonomous.forcing.reset();
    ReducedDynamicsStudy r = study_reduced_dynamics(system, spectrum, study, autonomous);
    const auto t0 = Clock::now();
    detail::superharmonic_reduced_dynamics(study, options, r);
    r.seconds += seconds_since(t0);
    return r;
  }
  const std::string& where = options.where;
  const MechanicalSsm& ssm = study.ssm;
  MechanicalSsmBuilder& builder = *study.builder;
  const int P = ssm.order();
  ReducedDynamicsStudy r;
  r.order = P;
  r.orders = options.orders.empty() ? std::vector<int>{P} : options.orders;
  for (int o : r.orders) require(o >= 1 && o <= P, where + ".orders", o, "orders 1.." + std::to_string(P) + " (the SSM's order)");
  require(options.output_row >= 0 && options.output_row < system.outputs.rows(), where + ".output", options.output_row,
          "an output row 0.." + std::to_string(system.outputs.rows() - 1));
  require(options.backbone_points >= 2, where + ".backbone.points", options.backbone_points, ">= 2");
  if (options.forcing) {
    const StudyForcing& f = *options.forcing;
    (void)study_load(f, system, where + ".forcing");  // the load's shapes and harmonics (k >= 1, distinct)
    require(std::isfinite(f.eps) && f.eps > 0, where + (f.base ? ".forcing.base.acceleration" : ".forcing.eps"), f.eps, "> 0");
    require(f.output_harmonics >= -1 && f.output_harmonics <= 64, where + ".forcing.output_harmonics", f.output_harmonics,
            "0..64 (-1: max(3, the load's highest harmonic))");
    require(!detail::absolute_outputs(f) || f.nonautonomous_order != 0, where + ".forcing.base.output", "absolute",
            "relative with nonautonomous_order 0 (the level-set sweep reports relative amplitudes only; omit "
            "nonautonomous_order for the continuation, which reports absolute ones)");
    require(f.omega_low > 0 && f.omega_high > f.omega_low, where + ".forcing.omega_range", f.omega_low,
            "0 < low < high (multiples of the first master's frequency)");
    require(f.interpolation_nodes >= 2 && f.interpolation_nodes <= 64, where + ".forcing.interpolation_nodes", f.interpolation_nodes, "2..64");
    detail::validate_amplitude_curves(f, where + ".forcing");
    const int top = *std::max_element(r.orders.begin(), r.orders.end());
    require(f.nonautonomous_order >= -1 && f.nonautonomous_order <= top - 1, where + ".forcing.nonautonomous_order", f.nonautonomous_order,
            "0.." + std::to_string(top - 1) + " (below the highest reported order " + std::to_string(top) +
                "), or -1 for order - 1 at each reported order");
  }
  r.output_row = options.output_row;
  r.polar = ssm.dimension() == 2 && ssm.style() == ParametrizationStyle::normal_form && ssm.master_eigenvalues()(0).imag() > 0;
  const bool multimode = !r.polar && detail::is_multimode(ssm);
  if (!r.polar && !multimode)
    say(options.progress, "backbone and forced response need a normal-form SSM of complex pairs: skipped (the SSM itself is written)");
  const Eigen::RowVectorXcd& Y = r.output_coefficients = output_coefficients(ssm, system.outputs, options.output_row);
  r.master_frequency = spectrum.spectrum.frequencies(spectrum.master_modes.front());
  for (Eigen::Index m = 0; m < ssm.index_set().size(); ++m)
    for (Eigen::Index j = 0; j < ssm.reduced().rows(); ++j)
      if (ssm.reduced()(j, m) != 0.0)
        r.reduced_dynamics.push_back({static_cast<int>(j), ssm.index_set().multi_index(m), ssm.reduced()(j, m)});
  r.inner_resonances = master_ratios(spectrum.spectrum, spectrum.master_modes, options.ratio_tolerance, options.max_ratio_integer);
  for (const MasterRatio& q : r.inner_resonances)
    say(options.progress, fmt::format("inner resonance {} between modes {} and {} (detuning {:.3g} %): its terms are kept in the "
                                      "reduced dynamics", q.label(), q.mode_a, q.mode_b, 100 * q.detuning));
  r.rho_convergence = std::numeric_limits<double>::infinity();
  if (multimode) {
    const auto t_rom = Clock::now();
    detail::multimode_reduced_dynamics(system, spectrum, study, options, r);
    r.seconds = seconds_since(t_rom);
  }
  if (!r.polar) return r;

  r.gamma = normal_form_coefficients(ssm, P).gamma;
  // rho of a linear output amplitude A: y ~ 2 rho |Y_{e_1}|.
  const auto rho_of_amplitude = [&](double A) { return A / (2 * std::max(1e-300, std::abs(Y(1)))); };
  // Ratio test on the normal-form series a + i b = sum gamma_k rho^{2k}: its radius in rho.
  for (std::size_t k = 0; k + 1 < r.gamma.size(); ++k)
    if (std::abs(r.gamma[k + 1]) > 0) r.rho_convergence = std::min(r.rho_convergence, std::sqrt(std::abs(r.gamma[k]) / std::abs(r.gamma[k + 1])));
  // The trusted domain: the largest rho (up to the ratio-test radius) where the highest order's
  // invariance residual on the full model is below trusted_residual, by bisection in log rho.
  const auto residual_at = [&](double rho) { return ssm.invariance_residual(builder, pair_point(rho, 0.3), P); };
  // Without a ratio-test radius the search starts at 10 x the model's typical amplitude.
  if (!std::isfinite(r.rho_convergence))
    require(system.amplitude_scale > 0, "MechanicalSystem.amplitude_scale (a user's model: model.amplitude_scale)", "(not given)",
            "need a typical output amplitude > 0: the normal form's series gives no ratio-test radius to bound the "
            "search for the SSM's trusted domain");
  double top = std::isfinite(r.rho_convergence) ? r.rho_convergence : rho_of_amplitude(10 * system.amplitude_scale);
  double low = top * 1e-4;
  if (residual_at(top) <= options.trusted_residual) {
    r.rho_trusted = top;
  } else {
    for (int it = 0; it < 14; ++it) {
      const double mid = std::sqrt(low * top);
      (residual_at(mid) <= options.trusted_residual ? low : top) = mid;
    }
    r.rho_trusted = low;
  }
  r.rho_backbone = options.backbone_max_amplitude > 0 ? rho_of_amplitude(options.backbone_max_amplitude) : r.rho_trusted;
  r.rho_frc = std::isfinite(r.rho_convergence) ? r.rho_convergence : 4 * r.rho_backbone;
  say(options.progress, fmt::format("normal form: ratio-test radius rho = {:.4g}; invariance residual below {:g} up to rho = {:.4g} "
                                    "(output amplitude {:.4g}); backbone to rho = {:.4g}",
                                    r.rho_convergence, options.trusted_residual, r.rho_trusted,
                                    backbone_amplitude(ssm, Y, r.rho_trusted, P), r.rho_backbone));

  std::optional<ForcedOutputInterpolant> forced_output;
  cd resonant_forcing = 0;
  const int harmonic = options.forcing && options.forcing->loads.empty() && !options.forcing->base ? options.forcing->harmonic : 1;
  // Nonautonomous order 0: the polar level-set sweep of the p^0 forcing (the forced response of earlier
  // versions, kept for comparison); otherwise the O(eps) part to order K continued in Omega (study_forced.hpp).
  const bool level_set = options.forcing && options.forcing->nonautonomous_order == 0;
  require(!level_set || options.forcing->amplitude_curves.empty(), where + ".forcing.amplitude_curves",
          std::to_string(level_set ? options.forcing->amplitude_curves.size() : 0) + " curve(s)",
          "nonautonomous_order > 0 (or omitted) for a 2-D SSM: the curves continue the rotated model, which the level-set "
          "sweep of nonautonomous_order 0 does not build");
  double lo = 0, hi = 0;
  if (options.forcing) {
    const StudyForcing& f = *options.forcing;
    lo = f.omega_low * r.master_frequency;
    hi = f.omega_high * r.master_frequency;
    r.load = study_load(f, system, where + ".forcing");
    r.forcing = f;
    detail::require_regular_shifts(spectrum, ssm, *r.load, level_set ? 0 : detail::nonautonomous_order_at(f, *std::max_element(r.orders.begin(), r.orders.end())),
                                   lo, hi, where + ".forcing");
    std::string harmonics;
    for (int k : r.load->harmonics) harmonics += (harmonics.empty() ? "" : ", ") + std::to_string(k);
    const std::string what = f.base ? fmt::format("base acceleration {} x a(t) along {} (inertial load -M r a(t); {} outputs)", f.eps,
                                                  f.base->direction, f.base->absolute ? "absolute" : "relative")
                             : f.loads.empty() ? fmt::format("{} x {} cos({} Omega t)", f.eps, f.name, f.harmonic)
                                               : fmt::format("{} x {} load(s)", f.eps, f.loads.size());
    say(options.progress, fmt::format("forced part: {}, harmonics {} of Omega in [{:.6g}, {:.6g}] rad/s", what, harmonics, lo, hi));
  }
  if (level_set) {
    const StudyForcing& f = *options.forcing;
    const auto t_forced = Clock::now();
    const ShiftedSolverStats before = builder.solver_stats();
    forced_output.emplace(builder, *r.load, system.outputs, options.output_row, lo, hi, r.master_frequency, f.interpolation_nodes);
    // R1's resonant coefficient (the projection phi_1^T c_1: the same for every order and Omega).
    // With several harmonics only k = 1 is resonant at p^0 (Lambda_0 + i k Omega = i omega): its column is the one kept.
    const ForcedPart resonant = builder.forced(*r.load, r.master_frequency, r.master_frequency);
    const auto k1 = std::find(resonant.harmonics.begin(), resonant.harmonics.end(), harmonic);
    require(k1 != resonant.harmonics.end(), where + ".forcing.harmonics", "no k = 1",
            "a harmonic k = 1 with nonautonomous_order 0 (the p^0 forcing resonant with the master pair)");
    resonant_forcing = resonant.R(0, k1 - resonant.harmonics.begin());
    r.forced_part_seconds = seconds_since(t_forced);
    const ShiftedSolverStats after = builder.solver_stats();
    ReducedDynamicsStudy::ForcedPartCost cost;
    cost.nonautonomous_orders.assign(r.orders.size(), 0);
    cost.omega_samples = f.interpolation_nodes + 1;
    cost.factorizations = after.factorizations - before.factorizations;
    cost.solves = after.solves - before.solves;
    cost.seconds = r.forced_part_seconds;
    cost.seconds_per_omega = cost.seconds / cost.omega_samples;
    cost.autonomous_ssm_seconds = study.seconds;
    cost.level_set = true;
    r.forced_cost = std::move(cost);
  } else if (options.forcing) {
    const auto t_forced = Clock::now();
    detail::polar_forced_response(study, options, lo, hi, r);
    r.forced_part_seconds = seconds_since(t_forced);
  }

  const auto t_rom = Clock::now();
  for (int order : r.orders) {
    const NormalFormCoefficients nf = normal_form_coefficients(ssm, order);
    PolarNormalForm form;
    form.lambda = nf.lambda;
    form.gamma = nf.gamma;
    form.harmonic = harmonic;
    for (const auto& pt : backbone(form, {r.rho_backbone, options.backbone_points}))
      r.backbone.push_back({order, backbone_amplitude(ssm, Y, pt.rho, order), pt.frequency, pt.damping, pt.rho});
    // Invariance residual on the full model at three amplitudes along the backbone.
    for (double fraction : {0.25, 0.5, 1.0}) {
      const double rho = fraction * r.rho_backbone;
      const double res = ssm.invariance_residual(builder, pair_point(rho, 0.3), order);
      r.residuals.push_back({order, rho, backbone_amplitude(ssm, Y, rho, order), res});
    }
    if (level_set) {
      const auto t_sweep = Clock::now();
      form.forcing = resonant_forcing;
      ForcedResponseOptions fo;
      fo.epsilon = r.load->eps;
      fo.omega_min = lo;
      fo.omega_max = hi;
      fo.rho_max = r.rho_frc;
      fo.rho_points = options.forcing->points;
      const ForcedResponse frc = forced_response(form, fo);
      if (!frc.summary.message.empty()) {
        r.messages.push_back(fmt::format("order {} FRC: {}", order, frc.summary.message));
        say(options.progress, r.messages.back());
      }
      for (std::size_t b = 0; b < frc.branches.size(); ++b)
        for (const auto& pt : frc.branches[b].points) {
          const auto [part, Y1] = forced_output->at(pt.omega);
          const double amp = orbit_amplitude(ssm, Y, part, Y1, pt.rho, pt.psi, order);
          r.frc.push_back({order, pt.omega, amp, pt.stable, static_cast<int>(b), pt.rho, pt.rho <= r.rho_trusted});
        }
      r.forced_cost->sweep_seconds.push_back(seconds_since(t_sweep));
    }
    if (order == P) r.top_form = form;
  }
  r.seconds = seconds_since(t_rom);
  return r;
}

// ---- the full model ---------------------------------------------------------------------------

const char* to_string(SteadyStateMethod method) {
  switch (method) {
    case SteadyStateMethod::automatic: return "auto";
    case SteadyStateMethod::shooting: return "shooting";
    case SteadyStateMethod::periods: return "periods";
  }
  return "?";
}

FullModelCheck check_on_full_model(const MechanicalSystem& system, const SsmStudy& study, const ReducedDynamicsStudy& reduced,
                                   const FullModelCheckOptions& options) {
  require(options.frequencies >= 0, "FullModelCheckOptions.frequencies", options.frequencies, ">= 0");
  require(options.periods >= 2, "FullModelCheckOptions.periods", options.periods, ">= 2");
  require(std::isfinite(options.modulation_cycles) && options.modulation_cycles >= 0 && options.modulation_cycles <= 100,
          "FullModelCheckOptions.modulation_cycles", options.modulation_cycles, "0..100 cycles");
  require(options.shooting_max_dof >= 1, "FullModelCheckOptions.shooting_max_dof", options.shooting_max_dof, ">= 1");
  require(options.periodicity_tolerance > 0 && options.periodicity_tolerance < 1, "FullModelCheckOptions.periodicity_tolerance",
          options.periodicity_tolerance, "in (0, 1)");
  const MechanicalSsm& ssm = study.ssm;
  MechanicalSsmBuilder& builder = *study.builder;
  const int P = reduced.order, row = reduced.output_row;
  const Eigen::RowVectorXcd& Y = reduced.output_coefficients;
  const double w_master = reduced.master_frequency;
  FullModelCheck check;
  const auto t0 = Clock::now();
  check.superharmonic = detail::superharmonic_steady_states(system, study, reduced, options);
  const std::vector<ReducedDynamicsStudy::FrcPoint> top_frc = reduced.top_frc();
  const bool top_order_reported = std::find(reduced.orders.begin(), reduced.orders.end(), P) != reduced.orders.end();
  if (reduced.polar && reduced.load && top_order_reported && options.frequencies > 0) {
    check.forced_checked = true;
    // Frequencies: the stable response's peak and points spread on both sides of it over where it is above a tenth of
    // the peak, each at least 1e-3 w_master from a stability change (a fold: the full model's lies ~1e-5 w_master from
    // the ROM's, and a point beyond it would have no orbit on the same branch) and from the points chosen before it.
    std::vector<double> changes;
    for (std::size_t k = 0; k + 1 < top_frc.size(); ++k)
      if (top_frc[k].branch == top_frc[k + 1].branch && top_frc[k].stable != top_frc[k + 1].stable)
        changes.push_back(0.5 * (top_frc[k].omega + top_frc[k + 1].omega));
    const double gap = 1e-3 * w_master;
    const auto apart = [&](double w, const std::vector<double>& from) {
      return std::none_of(from.begin(), from.end(), [&](double c) { return std::abs(w - c) < gap; });
    };
    std::vector<std::pair<double, double>> stable;  // (omega, amplitude)
    for (const auto& f : top_frc)
      if (f.stable && apart(f.omega, changes)) stable.emplace_back(f.omega, f.amplitude);
    std::sort(stable.begin(), stable.end());
    double peak = 0, omega_peak = 0;
    for (const auto& [w, a] : stable)
      if (a > peak) peak = a, omega_peak = w;
    std::vector<double> below, above;
    for (const auto& [w, a] : stable)
      if (a >= 0.1 * peak && std::abs(w - omega_peak) >= gap) (w < omega_peak ? below : above).push_back(w);
    std::vector<double> omegas;
    if (peak > 0) {
      omegas.push_back(omega_peak);
      const int extra = options.frequencies - 1;
      const int n_above = above.empty() ? 0 : below.empty() ? extra : extra / 2;
      const auto spread = [&](const std::vector<double>& side, int count) {
        for (int i = 0; i < count && !side.empty(); ++i) {
          const double w = side[static_cast<std::size_t>((i + 0.5) / count * (side.size() - 1))];
          if (apart(w, omegas)) omegas.push_back(w);
        }
      };
      spread(below, extra - n_above);
      spread(above, n_above);
    }
    const PeriodicLoad& load = *reduced.load;
    const bool shooting = detail::use_shooting(system, options);
    for (double omega : omegas) {
      // The ROM's orbit there: the largest stable fixed point at this Omega, its output amplitude and the full
      // model's state on it (the polar p^0 model, or the rotated model with the O(eps) part to order K).
      double rom = 0, rho = 0;
      Eigen::VectorXd x0, v0;
      Eigen::VectorXcd harmonics_rom, harmonics_full;
      if (reduced.forced_model) {
        const std::optional<Eigen::VectorXd> x = detail::largest_stable_fixed_point(*reduced.forced_model, reduced, P, omega);
        if (!x) continue;
        Eigen::MatrixXcd C;
        rom = detail::output_amplitude(*reduced.forced_model, *reduced.forcing, system, *x, omega, row, &C);
        harmonics_rom = C.row(row).transpose();
        rho = x->norm();
        reduced.forced_model->full_state(builder, *x, omega, x0, v0);
      } else {
        std::optional<FixedPoint> fp;
        for (const auto& f : fixed_points_at(reduced.top_form, load.eps, omega, reduced.rho_frc))
          if (f.stable && (!fp || f.rho > fp->rho)) fp = f;
        if (!fp) continue;
        const ForcedPart part = builder.forced(load, omega, w_master);
        const Eigen::RowVectorXcd Y1 = output_coefficients(part, system.outputs, row);
        rom = orbit_amplitude(ssm, Y, part, Y1, fp->rho, fp->psi, P);
        rho = fp->rho;
        orbit_state(ssm, part, fp->rho, fp->psi, P, x0, v0);
      }
      if (options.checkpoint) options.checkpoint(fmt::format("the full-model check at Omega = {:.6g} rad/s", omega));
      say(options.progress, shooting ? fmt::format("full model: forced steady state at Omega = {:.6g} rad/s by shooting from the ROM's orbit", omega)
                                     : fmt::format("full model: forced steady state at Omega = {:.6g} rad/s from the ROM's orbit, until periodic "
                                                   "({} to {} periods)", omega, options.periods, std::max(options.periods, 10 * options.periods)));
      const detail::FullModelSteadyState run = detail::full_model_steady_state(system, load, omega, x0, v0, options, shooting);
      double full = run.amplitudes(row);
      if (reduced.forced_model && run.success) {
        // The converged orbit's harmonics (256 samples of one period: every harmonic below 128), the base's
        // displacement added for absolute outputs, whose amplitude is then the maximum of that sum.
        const StudyForcing& f = *reduced.forcing;
        try {
          Eigen::MatrixXcd C = detail::full_model_harmonics(system, load, omega, run.x, run.v, 127, 256);
          if (detail::absolute_outputs(f)) {
            detail::add_base_displacement(C, f, system, omega);
            full = detail::trigonometric_maximum(C.row(row).transpose());
          }
          harmonics_full = C.row(row).head(study_output_harmonics(f) + 1).transpose();
        } catch (const Error& e) {  // a numerical outcome: the point is kept without its harmonics
          say(options.progress, std::string("  the orbit's harmonics: ") + e.what());
          if (detail::absolute_outputs(f)) full = std::numeric_limits<double>::quiet_NaN();
        }
      }
      const double err = std::abs(full - rom) / std::max(1e-300, full);
      const bool inside = rho <= reduced.rho_trusted;
      say(options.progress, fmt::format("  amplitude ROM {:.6g}, full model {:.6g}: error {:.3g} % ({}){}", rom, full, 100 * err, run.summary(),
                                        inside ? "" : "  [beyond the trusted domain of the SSM]"));
      check.forced.push_back({omega, rom, full, err, rho, inside, run.periods, run.seconds, run.success, run.message, run.shooting, run.defect,
                              run.newton_steps, run.krylov_iterations, run.extrapolations, harmonics_rom, harmonics_full});
      if (harmonics_full.size() > 1) {
        std::string line;
        for (Eigen::Index h = 1; h < harmonics_full.size(); ++h)
          line += fmt::format("{}h{} {:.6g} / {:.6g}", h > 1 ? ", " : "", h, std::abs(harmonics_rom(h)), std::abs(harmonics_full(h)));
        say(options.progress, "  harmonics' amplitudes ROM / full model: " + line);
      }
    }
  }
  if (reduced.multimode) detail::multimode_full_model_check(system, study, reduced, options, check);
  if (reduced.polar && options.free_decay) {
    // Free decay from the SSM at half the backbone's amplitude: full model vs the polar ROM.
    FullModelCheck::FreeDecay decay;
    decay.rho0 = 0.5 * reduced.rho_backbone;
    Eigen::VectorXcd p0(2);
    p0 << cd(decay.rho0, 0), cd(decay.rho0, 0);
    const Eigen::VectorXd x0 = ssm.displacement_at(p0).real(), v0 = ssm.velocity_at(p0).real();
    decay.periods = 5;
    const int per = 64;
    const double T = 2 * std::numbers::pi / w_master;
    say(options.progress, fmt::format("full model: free decay from the SSM at rho = {:.4g}, {} periods", decay.rho0, decay.periods));
    const FullModelRun run = integrate_full_model(system, nullptr, w_master, x0, v0, decay.periods * T, decay.periods * per + 1, 0.0, row);
    // The ROM: rho' = a(rho), theta' = b(rho) by RK4 on the same grid (10 substeps).
    const PolarNormalForm& form = reduced.top_form;
    double rho = decay.rho0, theta = 0, err2 = 0, ref2 = 0;
    const double dt = T / per / 10;
    decay.times = run.times;
    decay.full = run.output;
    decay.rom.resize(run.times.size());
    for (Eigen::Index k = 0; k < run.times.size(); ++k) {
      if (k > 0)
        for (int sub = 0; sub < 10; ++sub) {
          auto f = [&](double q) { return std::array<double, 2>{form.a(q), form.b(q)}; };
          const auto k1 = f(rho), k2 = f(rho + 0.5 * dt * k1[0]), k3 = f(rho + 0.5 * dt * k2[0]), k4 = f(rho + dt * k3[0]);
          rho += dt / 6 * (k1[0] + 2 * k2[0] + 2 * k3[0] + k4[0]);
          theta += dt / 6 * (k1[1] + 2 * k2[1] + 2 * k3[1] + k4[1]);
        }
      const double y_rom = (Y * ssm.monomials(pair_point(rho, theta)))(0).real();
      err2 += std::pow(y_rom - run.output(k), 2);
      ref2 += std::pow(run.output(k), 2);
      decay.rom(k) = y_rom;
    }
    decay.relative_rms_error = std::sqrt(err2 / std::max(ref2, 1e-300));
    decay.seconds = run.seconds;
    decay.integrator_success = run.summary.success;
    say(options.progress, fmt::format("  free decay: relative RMS difference ROM vs full model {:.3g} % ({:.1f} s)",
                                      100 * decay.relative_rms_error, run.seconds));
    check.free_decay = std::move(decay);
  }
  check.seconds = seconds_since(t0);
  return check;
}

}  // namespace ssmkit::ssm
