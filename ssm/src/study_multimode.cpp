// The multimode path of study_reduced_dynamics (study_multimode.hpp): one ForcedDynamics at the highest
// reported order, truncated per order; frequency_sweep per order; every point's amplitudes at every output
// and per master pair.
#include "study_multimode.hpp"

#include "study_amplitude.hpp"
#include "study_forced.hpp"
#include "study_harmonics.hpp"

#include <ssmkit/core/error.hpp>
#include <ssmkit/core/ode.hpp>
#include <ssmkit/core/timing.hpp>

#include <fmt/format.h>

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <Eigen/LU>

#include <algorithm>
#include <optional>
#include <cmath>
#include <limits>
#include <numbers>

namespace ssmkit::ssm::detail {

bool is_multimode(const MechanicalSsm& ssm) {
  if (ssm.style() != ParametrizationStyle::normal_form || ssm.dimension() < 4 || ssm.dimension() % 2) return false;
  for (int c = 0; c < ssm.dimension(); ++c)
    if (ssm.conjugate_coordinate()[static_cast<std::size_t>(c)] == c) return false;
  return true;
}

namespace {

void say(const StudyProgress& progress, const std::string& line) {
  if (progress) progress(line);
}

/// The vertex of the parabola through (-1, a), (0, b), (1, c) where b is the largest of the three: its abscissa
/// (in [-1/2, 1/2]) and its value; (0, b) when the three are level.
struct ParabolaVertex {
  double offset, value;
};
ParabolaVertex parabola_vertex(double a, double b, double c) {
  const double curvature = a - 2 * b + c;
  if (!(curvature < 0)) return {0.0, b};
  return {0.5 * (a - c) / curvature, b - 0.125 * (a - c) * (a - c) / curvature};
}

/// The ROM's modulated response at Omega past a Hopf point: its rotating field integrated (classical RK4, at
/// least 64 steps a forcing period and 20 per unit of the Jacobian's spectral radius, its fastest rate) from the
/// unstable fixed point x* pushed 1e-3 of its size along its fastest-growing direction (growth rate sigma), for
/// 30 / sigma to leave it, then until the distance r = |x - x*| repeats: the last two of its maxima (refined by a
/// parabola through the steps around each) each within 1e-5 of the one q = 1..4 maxima before, and the time since
/// alike to 1e-4 (a limit cycle of the rotating field with q maxima of r, a torus of the physical frame). The cycle is the states at the
/// forcing periods between the last two maxima (the load's phase 0, where ForcedDynamics::full_state starts the full
/// model), starting at its largest output amplitude (ForcedDynamics::amplitudes, the costly part, evaluated there
/// alone). None (with what happened in `message`) when the trajectory settles on a fixed point, leaves (10 x |x*|),
/// or has not repeated within max_periods.
struct RomModulation {
  std::vector<Eigen::VectorXd> states;  ///< one modulation cycle, a state a forcing period, from its largest amplitude
  std::vector<double> amplitudes;       ///< the output row's amplitude at those states
  double period = 0;                    ///< s
};

std::optional<RomModulation> rom_modulation(const ForcedDynamics& model, const Eigen::VectorXd& fixed, double omega,
                                            Eigen::Index row, int max_periods, std::string& message) {
  const RotatingDynamics& f = model.dynamics();
  const double eps = model.eps();
  const Eigen::EigenSolver<Eigen::MatrixXd> es(f.jacobian(fixed, omega, eps));
  Eigen::Index fastest = 0;
  const double sigma = es.eigenvalues().real().maxCoeff(&fastest);
  if (!(sigma > 0)) {
    message = "the fixed point has no growing direction";
    return std::nullopt;
  }
  Eigen::VectorXd direction = es.eigenvectors().col(fastest).real();
  if (direction.norm() < 1e-8) direction = es.eigenvectors().col(fastest).imag();
  const double size = std::max(fixed.norm(), 1e-300);
  Eigen::VectorXd x = fixed + 1e-3 * size * direction.normalized();
  const double period = 2 * std::numbers::pi / omega;
  const double radius = es.eigenvalues().cwiseAbs().maxCoeff();
  const int steps = std::max(64, static_cast<int>(std::ceil(20 * radius * period)));
  const double h = period / steps;
  const auto field = [&](const Eigen::VectorXd& y) { return f.vector_field(y, omega, eps); };
  const long settle = std::min<long>(max_periods / 2, static_cast<long>(std::ceil(30 / sigma / period)));
  std::vector<Eigen::VectorXd> states;  // at each forcing period from `settle` on
  std::vector<double> peak_time, peak_r;
  double r2 = -1, r1 = -1;              // r two steps and one step back
  for (long k = 0, step = 0; k <= max_periods; ++k) {
    if (!x.allFinite() || x.norm() > 10 * size) {
      message = fmt::format("the ROM's trajectory left (|x| > 10 x the fixed point's) after {} periods", k);
      return std::nullopt;
    }
    if (k >= settle) states.push_back(x);
    for (int s = 0; s < steps; ++s, ++step) {
      const Eigen::VectorXd k1 = field(x), k2 = field(x + 0.5 * h * k1), k3 = field(x + 0.5 * h * k2), k4 = field(x + h * k3);
      x += h / 6 * (k1 + 2 * k2 + 2 * k3 + k4);
      if (k < settle) continue;
      const double r = (x - fixed).norm();
      if (r2 >= 0 && r1 > r2 && r1 >= r) {
        const ParabolaVertex peak = parabola_vertex(r2, r1, r);
        peak_time.push_back((static_cast<double>(step) + peak.offset) * h);  // r1 is r at t = step h
        peak_r.push_back(peak.value);
        // The cycle holds q = 1..4 maxima of r: the last maximum repeats the one q before, as the one before it
        // repeats its own q before, both in value and in the time since.
        const std::size_t j = peak_time.size();
        for (std::size_t q = 1; q <= 4 && j >= 2 * q + 1; ++q) {
          const double d1 = peak_time[j - 1] - peak_time[j - 1 - q], d2 = peak_time[j - 2] - peak_time[j - 2 - q];
          if (std::abs(peak_r[j - 1] - peak_r[j - 1 - q]) > 1e-5 * peak_r[j - 1] ||
              std::abs(peak_r[j - 2] - peak_r[j - 2 - q]) > 1e-5 * peak_r[j - 1] || std::abs(d1 - d2) > 1e-4 * d1)
            continue;
          if (peak_r[j - 1] <= 1e-6 * size) {
            message = fmt::format("the ROM's trajectory settled on a fixed point after {} periods", k);
            return std::nullopt;
          }
          RomModulation out;
          const auto first = static_cast<long>(std::ceil(peak_time[j - 1 - q] / period));
          const auto last = static_cast<long>(std::ceil(peak_time[j - 1] / period));
          for (long i = first; i < last; ++i) {
            out.states.push_back(states[static_cast<std::size_t>(i - settle)]);
            out.amplitudes.push_back(model.amplitudes(out.states.back(), omega)(row));
          }
          if (out.states.size() < 2) {
            message = fmt::format("the ROM's limit cycle is shorter than two forcing periods ({:.3g} s)", d1);
            return std::nullopt;
          }
          const auto top = std::max_element(out.amplitudes.begin(), out.amplitudes.end()) - out.amplitudes.begin();
          std::rotate(out.states.begin(), out.states.begin() + top, out.states.end());
          std::rotate(out.amplitudes.begin(), out.amplitudes.begin() + top, out.amplitudes.end());
          out.period = d1;
          return out;
        }
      }
      r2 = r1;
      r1 = r;
    }
  }
  message = fmt::format("the ROM's trajectory did not repeat within {} periods", max_periods);
  return std::nullopt;
}

/// The backbones' amplitude range: `given` when > 0, else where the fastest-shifting pair's frequency moves by
/// 10 % (|gamma_kk| a^2 = 0.1 omega_k for its self-cubic term q_k^2 conj q_k), 1 without cubic terms.
double backbone_amplitude(const ForcedDynamics& model, double given) {
  if (given > 0) return given;
  const int m = model.modes();
  double a = std::numeric_limits<double>::infinity();
  for (const ResonantMonomial& t : model.form().monomials) {
    std::vector<int> cubic(static_cast<std::size_t>(2 * m), 0);
    cubic[static_cast<std::size_t>(2 * t.row)] = 2;
    cubic[static_cast<std::size_t>(2 * t.row + 1)] = 1;
    if (t.exponents == cubic && std::abs(t.coefficient) > 0)
      a = std::min(a, std::sqrt(0.1 * model.pair_frequencies()(t.row) / std::abs(t.coefficient)));
  }
  return std::isfinite(a) ? a : 1.0;
}

/// Backbone families per reported order, with every output's amplitude (the autonomous rows) per point.
void study_backbones(const ForcedDynamics& top, double amplitude, const ReducedDynamicsOptions& options, ReducedDynamicsStudy& r) {
  for (int order : r.orders) {
    const ForcedDynamics model = order == top.order() ? top : top.truncated(order);
    BackboneFamilyOptions bo;
    bo.max_amplitude = amplitude;
    const BackboneFamilies families = backbone_families(model, bo);
    for (const std::string& w : families.warnings) {
      r.messages.push_back(fmt::format("order {} backbones: {}", order, w));
      say(options.progress, r.messages.back());
    }
    const auto o = static_cast<Eigen::Index>(r.output_names.size());
    std::string names;
    for (std::size_t b = 0; b < families.branches.size(); ++b) {
      const BackboneFamily& family = families.branches[b];
      std::string label = family.family;
      if (label.rfind("pair ", 0) == 0) label = "mode " + std::to_string(r.pair_modes[static_cast<std::size_t>(std::stoi(label.substr(5)) - 1)]);
      names += (b ? ", " : "") + label;
      for (const BackboneFamilyPoint& p : family.points) {
        ReducedDynamicsStudy::MultiBackbonePoint q;
        q.order = order;
        q.branch = static_cast<int>(b);
        q.frequency = p.omega;
        q.outputs = model.amplitudes(p.state, p.omega, false).head(o);
        q.masters = model.dynamics().amplitudes(p.state);
        q.family = label;
        r.multi_backbone.push_back(std::move(q));
      }
    }
    say(options.progress, fmt::format("order {} backbones: {} branches ({}) up to |w| = {:.4g}", order, families.branches.size(), names,
                                      amplitude));
  }
}

}  // namespace

void multimode_reduced_dynamics(const MechanicalSystem& system, const StudySpectrum& spectrum, const SsmStudy& study,
                                const ReducedDynamicsOptions& options, ReducedDynamicsStudy& r) {
  const MechanicalSsm& ssm = study.ssm;
  r.multimode = true;
  for (Eigen::Index k = 0; k < system.outputs.rows(); ++k)
    r.output_names.push_back(static_cast<std::size_t>(k) < system.output_names.size() ? system.output_names[static_cast<std::size_t>(k)]
                                                                                       : "output " + std::to_string(k + 1));
  for (int c = 0; c < ssm.dimension(); ++c)
    if (ssm.master_eigenvalues()(c).imag() > 0)
      r.pair_modes.push_back(spectrum.spectrum.mode_of[static_cast<std::size_t>(ssm.master_indices()[static_cast<std::size_t>(c)])] + 1);
  if (!options.forcing) {
    ForcedDynamicsOptions fo;
    fo.omega_low = 0.9 * r.master_frequency;
    fo.omega_high = 1.1 * r.master_frequency;
    fo.omega_reference = r.master_frequency;
    fo.order = *std::max_element(r.orders.begin(), r.orders.end());
    fo.where = options.where;
    const ForcedDynamics model = unforced_dynamics(ssm, system, fo);
    study_backbones(model, backbone_amplitude(model, 0), options, r);
    return;
  }

  const StudyForcing& f = *options.forcing;
  const double lo = f.omega_low * r.master_frequency, hi = f.omega_high * r.master_frequency;
  r.load = study_load(f, system, options.where + ".forcing");
  r.forcing = f;
  require_regular_shifts(spectrum, ssm, *r.load, nonautonomous_order_at(f, *std::max_element(r.orders.begin(), r.orders.end())), lo, hi,
                         options.where + ".forcing");
  {
    std::string harmonics;
    for (int k : r.load->harmonics) harmonics += (harmonics.empty() ? "" : ", ") + std::to_string(k);
    say(options.progress, fmt::format("forced part: {} x {}, harmonics {} of Omega in [{:.6g}, {:.6g}] rad/s, {} master pairs", f.eps,
                                      f.base ? "the base's inertial load -M r a(t) along " + f.base->direction
                                      : f.loads.empty() ? f.name : std::to_string(f.loads.size()) + " load(s)",
                                      harmonics, lo, hi, r.pair_modes.size()));
  }
  const auto t_forced = Clock::now();
  std::shared_ptr<ForcedDynamics> top = study_forced_model(study, f, *r.load, lo, hi, r.master_frequency, options.where + ".forcing", r);
  r.forced_part_seconds = seconds_since(t_forced);
  {
    std::string ratios;
    for (std::size_t j = 0; j < top->form().ratios.size(); ++j)
      ratios += fmt::format("{}mode {} at {} Omega", j ? ", " : "", r.pair_modes[j], top->form().ratios[j]);
    say(options.progress, kept_forcing_terms(*top));
  say(options.progress, fmt::format("phase-rotated reduced dynamics: {}; {} kept monomials, {} forcing terms (O(eps) part to p^{} at {} "
                                      "Omega samples: {} factorisations, {:.3g} s; the autonomous SSM {:.3g} s)",
                                      ratios, top->form().monomials.size(), top->form().forcing.size(), top->nonautonomous_order(),
                                      r.forced_cost->omega_samples, r.forced_cost->factorizations, r.forced_cost->seconds, study.seconds));
  }
  const int o = static_cast<int>(system.outputs.rows());
  const int m = top->modes();
  for (int order : r.orders) {
    const auto t_sweep = Clock::now();
    const ForcedDynamics model = model_at_order(*top, f, order);
    FrequencySweepOptions so;
    const FrequencySweep sweep = frequency_sweep(model, so);
    for (const std::string& w : sweep.warnings) {
      r.messages.push_back(fmt::format("order {} FRC: {}", order, w));
      say(options.progress, r.messages.back());
    }
    int folds = 0, hopfs = 0, bps = 0, points = 0;
    for (std::size_t b = 0; b < sweep.branches.size(); ++b) {
      const ContinuationBranch& branch = sweep.branches[b];
      for (const ContinuationPoint& p : branch.points) {
        ReducedDynamicsStudy::MultiFrcPoint q;
        const Eigen::VectorXd a = output_amplitudes(model, f, system, p.u, p.mu, &q.harmonics);
        q.order = order;
        q.omega = p.mu;
        q.branch = static_cast<int>(b);
        q.stable = p.stable;
        q.outputs = a.head(o);
        q.modal = a.tail(m);
        q.masters = model.dynamics().amplitudes(p.u);
        q.state = p.u;
        // The continuation's F is the field over Omega_ref (frequency_sweep's scaling): its eigenvalues times Omega_ref.
        q.decay = p.eigenvalues.size() ? -p.eigenvalues.real().maxCoeff() * model.omega_reference() : 0.0;
        r.multi_frc.push_back(std::move(q));
        ++points;
      }
      for (const Bifurcation& e : branch.bifurcations) {
        const Eigen::VectorXd a = output_amplitudes(model, f, system, e.u, e.mu, nullptr);
        r.bifurcations.push_back({e.type, order, static_cast<int>(b), e.segment, e.mu, a(options.output_row), e.frequency, e.u});
        (e.type == BifurcationType::fold ? folds : e.type == BifurcationType::hopf ? hopfs : bps)++;
      }
    }
    r.forced_cost->sweep_seconds.push_back(seconds_since(t_sweep));
    say(options.progress, fmt::format("order {} forced response: {} branches, {} points, {} folds, {} Hopf points, {} branch points "
                                      "(seeds: {} tried, {} new branches{})",
                                      order, sweep.branches.size(), points, folds, hopfs, bps, sweep.seeds.tried, sweep.seeds.branches,
                                      sweep.dropped ? fmt::format(", {} far beyond the linear response dropped", sweep.dropped) : ""));
  }
  amplitude_response(system, options, *top, r);
  // The backbones up to 1.5 x the forced response's largest pair amplitude (where the forced response lives).
  double largest = 0;
  for (const auto& q : r.multi_frc) largest = std::max(largest, q.masters.maxCoeff());
  study_backbones(*top, backbone_amplitude(*top, 1.5 * largest), options, r);
  r.forced_model = std::move(top);
}

}  // namespace ssmkit::ssm::detail

namespace ssmkit::ssm::detail {
namespace {

void say(const FullModelCheckOptions& o, const std::string& line) {
  if (o.progress) o.progress(line);
}

}  // namespace

void multimode_full_model_check(const MechanicalSystem& system, const SsmStudy& study, const ReducedDynamicsStudy& reduced,
                                const FullModelCheckOptions& options, FullModelCheck& check) {
  if (!reduced.forced_model || !reduced.load || options.frequencies == 0) return;
  check.forced_checked = true;
  check.output_names = reduced.output_names;
  const ForcedDynamics& top = *reduced.forced_model;
  std::vector<int> orders = reduced.orders;
  std::sort(orders.begin(), orders.end());
  const int top_order = orders.back();
  const int row = reduced.output_row;
  // Stable points whose transients die at >= 90 % of the slowest linear rate (a complex pair of eigenvalues, away
  // from folds and Hopf points, where the full model would take ever longer to settle).
  double linear_rate = std::numeric_limits<double>::infinity();
  for (const ResonantMonomial& t : top.form().monomials) {
    std::vector<int> linear(t.exponents.size(), 0);
    linear[static_cast<std::size_t>(2 * t.row)] = 1;
    if (t.exponents == linear) linear_rate = std::min(linear_rate, -t.coefficient.real());
  }
  // Per run of stable points of a branch (a stable piece between folds or bifurcations), its largest point.
  struct Candidate {
    const ReducedDynamicsStudy::MultiFrcPoint* point;
    double amplitude;
  };
  std::vector<Candidate> best_of_runs, all;
  const ReducedDynamicsStudy::MultiFrcPoint* previous = nullptr;
  std::optional<Candidate> run_best;
  const auto close_run = [&] {
    if (run_best) best_of_runs.push_back(*run_best);
    run_best.reset();
  };
  for (const auto& q : reduced.multi_frc) {
    if (q.order != top_order) continue;
    if (previous && (previous->branch != q.branch || !q.stable)) close_run();
    previous = &q;
    if (!q.stable || q.decay < 0.9 * linear_rate) continue;
    const Candidate c{&q, q.outputs(row)};
    all.push_back(c);
    if (!run_best || c.amplitude > run_best->amplitude) run_best = c;
  }
  close_run();
  std::sort(best_of_runs.begin(), best_of_runs.end(), [](const Candidate& a, const Candidate& b) { return a.amplitude > b.amplitude; });
  std::vector<const ReducedDynamicsStudy::MultiFrcPoint*> chosen;
  for (const Candidate& c : best_of_runs)
    if (static_cast<int>(chosen.size()) < options.frequencies) chosen.push_back(c.point);
  // Fewer pieces than asked: points spread in Omega over where the response is above half the peak.
  if (!all.empty() && static_cast<int>(chosen.size()) < options.frequencies) {
    const double peak = std::max_element(all.begin(), all.end(), [](const Candidate& a, const Candidate& b) { return a.amplitude < b.amplitude; })->amplitude;
    std::vector<const ReducedDynamicsStudy::MultiFrcPoint*> high;
    for (const Candidate& c : all)
      if (c.amplitude >= 0.5 * peak && std::find(chosen.begin(), chosen.end(), c.point) == chosen.end()) high.push_back(c.point);
    std::sort(high.begin(), high.end(), [](auto* a, auto* b) { return a->omega < b->omega; });
    const int extra = std::min<int>(options.frequencies - static_cast<int>(chosen.size()), static_cast<int>(high.size()));
    for (int i = 0; i < extra; ++i) chosen.push_back(high[static_cast<std::size_t>((i + 0.5) / extra * (high.size() - 1))]);
  }
  std::vector<ForcedDynamics> models;
  for (int o : orders) models.push_back(model_at_order(top, reduced, o));
  const Eigen::Index no = system.outputs.rows();
  const int max_periods = std::max(options.periods, 10 * options.periods);
  const bool shooting = use_shooting(system, options);
  for (const auto* q : chosen) {
    if (options.checkpoint) options.checkpoint(fmt::format("the full-model check at Omega = {:.6g} rad/s", q->omega));
    FullModelCheck::MultiSteadyState st;
    st.omega = q->omega;
    st.branch = q->branch;
    st.orders = orders;
    st.decay = q->decay;
    st.amplitude_rom = Eigen::MatrixXd::Constant(no, static_cast<Eigen::Index>(orders.size()), std::numeric_limits<double>::quiet_NaN());
    for (std::size_t k = 0; k < orders.size(); ++k) {
      // The lower orders' fixed point at the same Omega, continued from the top order's by Newton.
      const auto x = orders[k] == top_order ? std::optional<Eigen::VectorXd>(q->state) : fixed_point(models[k], q->state, q->omega);
      if (x)
        st.amplitude_rom.col(static_cast<Eigen::Index>(k)) = output_amplitudes(models[k], *reduced.forcing, system, *x, q->omega, nullptr).head(no);
    }
    Eigen::VectorXd x0, v0;
    top.full_state(*study.builder, q->state, q->omega, x0, v0);
    say(options, shooting ? fmt::format("full model: forced steady state at Omega = {:.6g} rad/s (branch {}) by shooting from the ROM's orbit",
                                        q->omega, q->branch)
                          : fmt::format("full model: forced steady state at Omega = {:.6g} rad/s (branch {}) from the ROM's orbit, until "
                                        "periodic ({} to {} periods)", q->omega, q->branch, options.periods, max_periods));
    const FullModelSteadyState run = full_model_steady_state(system, *reduced.load, q->omega, x0, v0, options, shooting);
    st.periods = run.periods;
    st.shooting = run.shooting;
    st.newton_steps = run.newton_steps;
    st.gmres_iterations = run.krylov_iterations;
    st.periodicity_defect = run.defect;
    st.seconds = run.seconds;
    st.integrator_success = run.success;
    st.integrator_message = run.message;
    st.amplitude_full = run.amplitudes;
    if (absolute_outputs(*reduced.forcing) && run.success) {
      // Absolute outputs: the converged orbit's harmonics with the base's displacement added, their sum's maximum.
      try {
        Eigen::MatrixXcd C = full_model_harmonics(system, *reduced.load, q->omega, run.x, run.v, 127, 256);
        add_base_displacement(C, *reduced.forcing, system, q->omega);
        for (Eigen::Index r = 0; r < no; ++r) st.amplitude_full(r) = trigonometric_maximum(C.row(r).transpose());
      } catch (const Error& e) {  // a numerical outcome: the point is kept, its absolute amplitudes unknown
        say(options, std::string("  the orbit's harmonics: ") + e.what());
        st.amplitude_full.setConstant(std::numeric_limits<double>::quiet_NaN());
      }
    }
    st.relative_error = st.amplitude_rom;
    for (Eigen::Index k = 0; k < st.relative_error.cols(); ++k)
      for (Eigen::Index r = 0; r < no; ++r)
        st.relative_error(r, k) = std::abs(st.amplitude_rom(r, k) - st.amplitude_full(r)) / std::max(st.amplitude_full(r), 1e-300);
    std::string errors;
    for (std::size_t k = 0; k < orders.size(); ++k)
      errors += fmt::format("{}O({}) {:.3g} %", k ? ", " : "", orders[k], 100 * st.relative_error(row, static_cast<Eigen::Index>(k)));
    say(options, fmt::format("  amplitude ROM {:.6g}, full model {:.6g} ({}): error {}",
                             st.amplitude_rom(row, static_cast<Eigen::Index>(orders.size()) - 1), st.amplitude_full(row), run.summary(),
                             errors));
    check.multi_forced.push_back(std::move(st));
  }
  // Past a Hopf point: midway to the branch's next Hopf point (else a little beyond it), on the ROM's limit cycle there.
  const auto hopf_of = [&](const ReducedDynamicsStudy::FrcBifurcation& b) { return b.order == top_order && b.type == BifurcationType::hopf; };
  for (const auto& b : reduced.bifurcations) {
    if (!hopf_of(b)) continue;
    const ReducedDynamicsStudy::FrcBifurcation* next = nullptr;
    for (const auto& c : reduced.bifurcations)
      if (hopf_of(c) && c.branch == b.branch && c.omega > b.omega && (!next || c.omega < next->omega)) next = &c;
    const double target = next ? 0.5 * (b.omega + next->omega) : std::numeric_limits<double>::quiet_NaN();
    const ReducedDynamicsStudy::MultiFrcPoint* beyond = nullptr;
    double distance = std::numeric_limits<double>::infinity();
    const double offset = 0.01 * (top.omega_high() - top.omega_low());
    for (const auto& q : reduced.multi_frc)
      if (q.order == top_order && q.branch == b.branch && !q.stable) {
        if (next && (q.omega < b.omega || q.omega > next->omega)) continue;  // between the two Hopf points only
        const double d = next ? std::abs(q.omega - target)
                              : std::abs(std::abs(q.omega - b.omega) - offset) + (q.state - b.state).norm() / std::max(b.state.norm(), 1e-300);
        if (d < distance) distance = d, beyond = &q;
      }
    if (!beyond) continue;
    if (options.checkpoint) options.checkpoint(fmt::format("the full-model run past the Hopf point at Omega = {:.6g} rad/s", b.omega));
    FullModelCheck::ModulatedResponse mr;
    mr.omega = beyond->omega;
    mr.hopf_omega = b.omega;
    mr.modulation_frequency = b.frequency;
    mr.rom_fixed_point_amplitude = beyond->outputs(row);
    const double period = 2 * std::numbers::pi / mr.omega;
    std::optional<RomModulation> cycle;
    if (options.modulation_cycles > 0) {
      // 200 modulation periods of the Hopf frequency (its cycles lengthen away from the Hopf point), 20,000 forcing
      // periods at least: the ROM's few unknowns cost ~1 ms a forcing period.
      const int rom_periods = static_cast<int>(std::clamp(200 * mr.omega / std::max(b.frequency, 1e-12), 2e4, 2e6));
      cycle = rom_modulation(top, beyond->state, mr.omega, row, rom_periods, mr.rom_message);
    }
    Eigen::VectorXd x0, v0;
    int periods = max_periods;
    if (cycle) {
      mr.rom_cycle = true;
      mr.rom_modulation_period = cycle->period;
      const auto [lo, hi] = std::minmax_element(cycle->amplitudes.begin(), cycle->amplitudes.end());
      mr.rom_amplitude_min = *lo;
      mr.rom_amplitude_max = *hi;
      top.full_state(*study.builder, cycle->states.front(), mr.omega, x0, v0);
      periods = static_cast<int>(std::ceil(options.modulation_cycles * static_cast<double>(cycle->states.size())));
      say(options, fmt::format("full model: past the Hopf point at {:.6g} rad/s, at Omega = {:.6g} rad/s on the ROM's limit cycle "
                               "(amplitude {:.6g} .. {:.6g}, modulation period {:.4g} s), {} periods",
                               b.omega, mr.omega, mr.rom_amplitude_min, mr.rom_amplitude_max, mr.rom_modulation_period, periods));
    } else {
      top.full_state(*study.builder, beyond->state, mr.omega, x0, v0);
      say(options, fmt::format("full model: past the Hopf point at {:.6g} rad/s, at Omega = {:.6g} rad/s on the unstable orbit{}, {} periods",
                               b.omega, mr.omega, mr.rom_message.empty() ? "" : " (" + mr.rom_message + ")", periods));
    }
    const PeriodicRun run = run_periods(system, *reduced.load, mr.omega, x0, v0, periods, periods, 0, false);
    mr.periods = run.periods;
    mr.seconds = run.seconds;
    mr.integrator_success = run.success;
    // The envelope over the last half (from the unstable orbit), or over the last two of the ROM's cycles (the start's
    // transient, the ROM's error, decays before), and the full model's modulation period: the refined maxima of
    // the envelope nearest each whole cycle j L on (the run starts at the cycle's largest amplitude), their mean spacing.
    const std::size_t P = run.period_maxima.size(), L = cycle ? cycle->states.size() : 0;
    const auto y = [&](std::size_t k) { return run.period_maxima[k](row); };
    mr.amplitude_min = std::numeric_limits<double>::infinity();
    for (std::size_t k = cycle ? (P > 2 * L ? P - 2 * L : 0) : P / 2; k < P; ++k) {
      mr.amplitude_min = std::min(mr.amplitude_min, y(k));
      mr.amplitude_max = std::max(mr.amplitude_max, y(k));
    }
    if (cycle && L >= 4) {
      std::vector<double> peaks;
      for (std::size_t j = 1; j * L + L / 2 <= P; ++j) {
        std::size_t best = j * L - L / 2;
        for (std::size_t k = best; k < std::min(P, j * L + L / 2); ++k)
          if (y(k) > y(best)) best = k;
        if (best == 0 || best + 1 >= P) continue;
        peaks.push_back(static_cast<double>(best) + parabola_vertex(y(best - 1), y(best), y(best + 1)).offset);
      }
      if (peaks.size() >= 2) mr.modulation_period = (peaks.back() - peaks.front()) / static_cast<double>(peaks.size() - 1) * period;
    }
    if (cycle)
      say(options, fmt::format("  per-period maxima over the last two cycles: {:.6g} .. {:.6g} (the ROM's cycle {:.6g} .. {:.6g}), "
                               "modulation period {:.4g} s "
                               "(the ROM's {:.4g} s; {:.1f} s)",
                               mr.amplitude_min, mr.amplitude_max, mr.rom_amplitude_min, mr.rom_amplitude_max, mr.modulation_period,
                               mr.rom_modulation_period, mr.seconds));
    else
      say(options, fmt::format("  per-period maxima over the last half: {:.6g} .. {:.6g} (the unstable fixed point: {:.6g}; {:.1f} s)",
                               mr.amplitude_min, mr.amplitude_max, mr.rom_fixed_point_amplitude, mr.seconds));
    check.modulated = mr;
    break;
  }
}

}  // namespace ssmkit::ssm::detail
