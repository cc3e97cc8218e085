// `ssmkit ssm CONFIG [--set k=v ...] [--out DIR]` (ssm_job.hpp). The app parses, calls one
// library function per stage and writes files; the mathematics lives in ssm/ and core/.
#include "ssm_job.hpp"

#include "command.hpp"
#include "mpi_launch.hpp"
#include "model_source.hpp"
#include "output_files.hpp"
#include "report_values.hpp"
#include "pendulum_job.hpp"
#include "ssm_config.hpp"
#include "ssm_setup.hpp"

#include <ssmkit/core/error.hpp>
#include <ssmkit/core/mpi_ranks.hpp>
#include <ssmkit/core/ode.hpp>
#include <ssmkit/fem/model.hpp>
#include <ssmkit/fem/model_io.hpp>
#include <ssmkit/ssm/mechanical_spectrum.hpp>
#include <ssmkit/ssm/mechanical_ssm.hpp>
#include <ssmkit/ssm/polar_dynamics.hpp>
#include <ssmkit/ssm/ssm_response.hpp>

#include <fmt/format.h>


#include <algorithm>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <numbers>
#include <sstream>
#include <optional>
#include <limits>
#include <map>

namespace ssmkit::cli {
namespace {

namespace fs = std::filesystem;
using cd = std::complex<double>;
using nlohmann::json;


struct BackbonePoint {
  double rho, amplitude, frequency, damping;
};
struct FrcPoint {
  double omega, rho, psi, amplitude;
  bool stable;
  int branch;
};

/// The forced part's output row as a smooth function of Omega: Chebyshev interpolation of
/// H w1(Omega) on `nodes` frequencies of [lo, hi] (w1 is analytic there: its near-resonant
/// direction is in R1, the remaining poles are the other eigenvalues, far outside the range).
class ForcedOutputInterpolant {
 public:
  ForcedOutputInterpolant(ssm::MechanicalSsmBuilder& builder, const ssm::PeriodicLoad& load, const Eigen::SparseMatrix<double>& H,
                          int row, double lo, double hi, double reference, int nodes)
      : lo_(lo), hi_(hi) {
    for (int k = 0; k < nodes; ++k) {
      const double x = std::cos(std::numbers::pi * (k + 0.5) / nodes);
      const double omega = 0.5 * (lo + hi) + 0.5 * (hi - lo) * x;
      const ssm::ForcedPart part = builder.forced(load, omega, reference);
      x_.push_back(x);
      values_.push_back(ssm::output_coefficients(part, H, row));
      if (k == 0) template_ = part;
    }
  }
  /// A ForcedPart carrying only what orbit_amplitude needs (harmonics, eps) and H w1(Omega).
  std::pair<ssm::ForcedPart, Eigen::RowVectorXcd> at(double omega) const {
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
  ssm::ForcedPart template_;
};

/// The full model under eps g(Omega t) from (x0, v0), output row sampled over the last period;
/// its linear force in strain form when the SSM's is (MechanicalOde::strain: the assembled K's
/// rounding moves a fine cantilever's w_1 by -0.27 % at 10^4 DOF).
struct FullModelRun {
  double amplitude = 0;
  Eigen::VectorXd times, output;
  OdeSummary summary;
  double seconds = 0;
};

FullModelRun integrate_full_model(const MechanicalSystem& s, const StrainForm& strain, const ssm::PeriodicLoad* load,
                                  double omega, const Eigen::VectorXd& x0, const Eigen::VectorXd& v0, double t_end, int samples,
                                  double measure_from, int row) {
  const auto t0 = Clock::now();
  MechanicalOde ode;
  ode.M = s.M;
  ode.C = s.C;
  ode.K = s.K;
  ode.strain = strain;
  if (s.force) {
    const auto force = s.force;
    ode.force = [force](const Eigen::Ref<const Eigen::VectorXd>& x, Eigen::Ref<Eigen::VectorXd> f) { force->evaluate(x, f); };
    ode.force_tangent = [force](const Eigen::Ref<const Eigen::VectorXd>& x) { return force->tangent(x); };
  }
  if (load) {
    ode.external = [load, omega](double t, const Eigen::Ref<const Eigen::VectorXd>&, const Eigen::Ref<const Eigen::VectorXd>&,
                                 Eigen::Ref<Eigen::VectorXd> g) {
      g.setZero();
      for (std::size_t h = 0; h < load->harmonics.size(); ++h) {
        const int k = load->harmonics[h];
        const cd e = std::polar(1.0, k * omega * t);
        g += load->eps * (k == 0 ? 1.0 : 2.0) * (load->coefficients.col(static_cast<Eigen::Index>(h)) * e).real();
      }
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

void write_csv(OutputRecord& record, const std::string& name, const std::string& header, const std::vector<std::vector<double>>& rows) {
  record.write(name, [&](std::ostream& out) {
    out << header << '\n';
    for (const auto& r : rows) {
      for (std::size_t i = 0; i < r.size(); ++i) out << (i ? "," : "") << fmt::format("{:.12g}", r[i]);
      out << '\n';
    }
  });
}

}  // namespace

json run_ssm_job(const SsmJobArguments& args, std::ostream& log) {
  const auto t_start = Clock::now();
  const auto say = [&log](const std::string& line) { log << "ssmkit ssm: " << line << std::endl; };
  const fs::path out = args.out;

  // ---- configuration ---------------------------------------------------------------------
  const fem::ConfigTree config = fem::load_config(args.config, args.overrides);
  const SsmJobConfig cfg = parse_ssm_config(config);
  // Several ranks: every factorisation on MUMPS, re-launched under mpirun before any output.
  // --ranks 0: as mpirun started this program (1 without it).
  const int ranks = args.ranks == 0 ? factorization_ranks() : args.ranks;
  require(ranks == 1 || cfg.solver_backend == FactorizationBackend::automatic || cfg.solver_backend == FactorizationBackend::mumps,
          "--ranks", ranks, "1 with solver.backend = " + to_string(cfg.solver_backend) + " (only MUMPS factorisations span several ranks: set "
          "solver.backend to mumps or auto)");
  run_on_ranks(ranks);
  check_output_folder(out);
  OutputRecord record(out);
  json timings = json::object();

  // ---- model ------------------------------------------------------------------------------
  // A model fem builds, or a user's model read from its files (model_source.hpp).
  fem::BuildOptions build;
  build.check_positive_definite = false;  // the eigen solver factorises K and reports a singular one
  const ModelSource model(config, build);
  say(fmt::format("{} ({})", model.description(), args.config));
  const MechanicalSystem& sys = model.system();
  const Eigen::Index n = sys.dof();
  timings["assembly_s"] = model.setup_seconds();
  say(fmt::format("{} free DOF, nnz(K) = {}", n, sys.K.nonZeros()));
  require(sys.outputs.rows() > 0, args.config + (model.is_user_model() ? ": model.outputs" : ": outputs"), "none",
          "at least one output (the SSM's amplitudes are read there)");
  // A linear model's normal form has no ratio-test radius: the amplitude search needs the scale (below).
  if (!sys.force)
    require(model.amplitude_scale() > 0, args.config + ": model.amplitude_scale", "(not given)",
            "need a typical output amplitude > 0 for a model without a nonlinear force (it bounds the search for the SSM's "
            "trusted domain)");
  const int output_row = cfg.output.empty() ? 0 : index_of_name(sys.output_names, cfg.output, args.config + ": ssm.output", "an output");
  const std::string output_name = sys.output_names.empty() ? "output" : sys.output_names[static_cast<std::size_t>(output_row)];

  // solver.backend: every factorisation of the job (eigen solver and SSM); several ranks mean MUMPS.
  const FactorizationBackend backend = cfg.solver_backend != FactorizationBackend::automatic ? cfg.solver_backend
                                       : ranks > 1 ? FactorizationBackend::mumps
                                                   : FactorizationBackend::automatic;

  // ---- spectrum ---------------------------------------------------------------------------
  const auto t_spec = Clock::now();
  const int max_master = *std::max_element(cfg.master_modes.begin(), cfg.master_modes.end());
  ssm::MechanicalSpectrumOptions so = spectrum_options(model, std::max(cfg.modes, max_master + 1));
  // The eigen solver's shift-invert factorisations on MUMPS too when the SSM's are (its automatic
  // choice, CHOLMOD for an SPD K - sigma M, serves the cholmod and umfpack settings).
  if (backend == FactorizationBackend::mumps) so.backend = backend;
  ssm::MechanicalSpectrum spectrum = compute_spectrum(model, so, say);
  std::vector<int> master_modes;
  if (!cfg.master_frequency_range.empty())
    master_modes = ssm::modes_in_range(spectrum, cfg.master_frequency_range[0], cfg.master_frequency_range[1]);
  else
    for (int m : cfg.master_modes) master_modes.push_back(m - 1);
  require(static_cast<int>(master_modes.size()) <= 8, args.config + ": master modes", master_modes.size(), "at most 8 modes");
  double fastest_master = 0;
  for (int m : master_modes) {
    require(m < spectrum.mode_count(), args.config + ": ssm.master_modes", m + 1,
            "a computed mode 1.." + std::to_string(spectrum.mode_count()) + " (raise ssm.modes)");
    fastest_master = std::max(fastest_master, spectrum.frequencies(m));
  }
  const int P = cfg.max_order();
  cover_spectrum(model, so, spectrum, P, fastest_master, say);
  timings["spectrum_s"] = seconds_since(t_spec);
  say(fmt::format("{} modes, {:.6g} .. {:.6g} rad/s; {}", spectrum.mode_count(), spectrum.frequencies(0),
                  spectrum.frequencies(spectrum.mode_count() - 1), spectrum.fastest_decay_method));
  const std::vector<int> master = ssm::eigenvalues_of_modes(spectrum, master_modes);

  // ---- the SSM ----------------------------------------------------------------------------
  ssm::MechanicalSsmOptions mo;
  mo.order = P;
  mo.style = cfg.style;
  mo.memory_budget_mb = cfg.memory_budget_mb;
  mo.threads = cfg.threads;
  mo.solver.backend = backend;
  mo.progress = say;
  mo.strain = strain_form(model);
  ssm::MechanicalSsmBuilder builder(sys, spectrum, master, mo);
  const ssm::MechanicalResonanceReport resonances = builder.resonance_report();
  say(resonances.summary());
  const auto t_ssm = Clock::now();
  const ssm::MechanicalSsm ssm = builder.compute();
  timings["ssm_s"] = seconds_since(t_ssm);

  json results;
  results["config"] = args.config;
  results["overrides"] = args.overrides;
  results["dof"] = n;
  results["element"] = model.element();
  results["eigenvalues"] = complex_list(spectrum.eigenvalues);
  results["natural_frequencies_rad_s"] = std::vector<double>(spectrum.frequencies.data(), spectrum.frequencies.data() + spectrum.mode_count());
  results["damping_ratios"] = std::vector<double>(spectrum.damping_ratios.data(), spectrum.damping_ratios.data() + spectrum.mode_count());
  results["spectral_quotient"] = {{"value", ssm.spectral_quotient()},
                                  {"ratio", ssm.quotient_ratio()},
                                  {"fastest_decay_bound", spectrum.fastest_decay_bound},
                                  {"method", spectrum.fastest_decay_method}};
  json mm = json::array();
  for (std::size_t j = 0; j < master.size(); ++j)
    mm.push_back({{"mode", master_modes[j / 2] + 1}, {"eigenvalue", complex_json(ssm.master_eigenvalues()(static_cast<Eigen::Index>(j)))}});
  results["master_modes"] = mm;
  results["order"] = P;
  results["orders"] = cfg.orders;
  results["style"] = ssm::to_string(cfg.style);
  json res = json::array();
  for (const auto& i : resonances.outer.items)
    res.push_back({{"kind", "outer"}, {"multi_index", i.multi_index}, {"eigenvalue_index", i.eigenvalue},
                   {"combination", complex_json(i.combination)}, {"eigenvalue", complex_json(i.target)},
                   {"relative_distance", i.relative_distance}, {"small_divisor", std::abs(i.combination - i.target)},
                   {"violation", i.violation}});
  for (const auto& i : resonances.inner)
    res.push_back({{"kind", "inner"}, {"multi_index", i.multi_index}, {"eigenvalue_index", i.eigenvalue},
                   {"combination", complex_json(i.combination)}, {"eigenvalue", complex_json(i.target)},
                   {"relative_distance", i.relative_distance}, {"small_divisor", std::abs(i.combination - i.target)},
                   {"kept_in_reduced_dynamics", cfg.style == ssm::ParametrizationStyle::normal_form}});
  results["resonances"] = {{"items", res},
                           {"outer_check_complete", resonances.complete},
                           {"covered_frequency_rad_s", resonances.covered_frequency},
                           {"needed_frequency_rad_s", resonances.needed_frequency},
                           {"min_outer_relative_distance", resonances.outer.min_relative_distance}};
  json per_order = json::array();
  long factorizations = 0, solves = 0;
  for (const auto& st : ssm.statistics()) {
    factorizations += st.factorizations;
    solves += st.solves;
    per_order.push_back({{"order", st.order}, {"coefficients", st.coefficients}, {"solved", st.solved}, {"shifts", st.shifts},
                         {"factorizations", st.factorizations}, {"solves", st.solves}, {"rhs_columns", st.rhs_columns},
                         {"seconds", st.seconds}, {"factor_s", st.factor_seconds}, {"solve_s", st.solve_seconds},
                         {"nonlinearity_s", st.nonlinearity_seconds}, {"overhead_ratio", st.overhead_ratio()},
                         {"max_backward_error", st.max_backward_error}, {"memory_mb", st.memory_mb}});
  }
  timings["per_order"] = per_order;
  results["factorizations"] = factorizations;
  results["solves"] = solves;
  results["solver"] = {{"backend", to_string(mo.solver.backend)}, {"ranks", factorization_ranks()}};
  // What factorised the shifts (automatic resolves per shift), and automatic's measured choice.
  std::map<std::string, long> used;
  for (const ShiftAccuracy& r : builder.shift_records()) ++used[to_string(r.backend)];
  results["solver"]["shifts_by_backend"] = used;
  json probes = json::array();
  for (const bool complex_shifts : {true, false})
    if (const auto c = builder.solver().auto_choice(complex_shifts))
      probes.push_back({{"complex_shifts", c->complex_shifts}, {"shift", complex_json(c->shift)},
                        {"chosen", to_string(c->backend)}, {"umfpack_s", c->umfpack_seconds}, {"mumps_s", c->mumps_seconds},
                        {"umfpack_cpu_s", c->umfpack_cpu_seconds}, {"mumps_cpu_s", c->mumps_cpu_seconds},
                        {"by_cpu_time", c->by_cpu_time}, {"umfpack_mb", c->umfpack_mb}, {"mumps_mb", c->mumps_mb},
                        {"by_memory", c->by_memory}, {"failure", c->failure}});
  results["solver"]["auto_probes"] = probes;
  json worst = json::array();
  for (const auto& w : ssm.worst_solves())
    worst.push_back({{"shift", complex_json(w.shift)}, {"multi_index", w.multi_index}, {"kept", w.kept},
                     {"backward_error", w.backward_error}, {"schur_rcond", w.schur_rcond}});
  results["worst_solves"] = worst;

  results["complete"] = false;  // rewritten at the end; a run stopped later keeps this much
  record.write("results.json", results.dump(2) + "\n");
  record.checkpoint("the reduced dynamics (backbone, forced response)");

  // ---- reduced dynamics: backbone, forced response, invariance -----------------------------
  const bool polar = ssm.dimension() == 2 && ssm.style() == ssm::ParametrizationStyle::normal_form &&
                     ssm.master_eigenvalues()(0).imag() > 0;
  if (!polar)
    say("backbone and forced response need a 2-D normal-form SSM of a complex pair: skipped (the SSM itself is written)");
  const Eigen::RowVectorXcd Y = ssm::output_coefficients(ssm, sys.outputs, output_row);
  // The SSM's coefficients a run can be compared by: W's at the output row (Y_m = h^T w_m, every
  // multi-index in the order of the SSM's multi-index set) and the normal form's gamma_k.
  results["output_coefficients"] = complex_list(Y.transpose());
  if (polar) {
    const std::vector<cd> gamma = ssm::normal_form_coefficients(ssm, P).gamma;
    results["normal_form_gamma"] = complex_list(Eigen::Map<const Eigen::VectorXcd>(gamma.data(), static_cast<Eigen::Index>(gamma.size())));
  }
  const double w_master = spectrum.frequencies(master_modes.front());
  // rho of a linear output amplitude A: y ~ 2 rho |Y_{e_1}|.
  const auto rho_of_amplitude = [&](double A) { return A / (2 * std::max(1e-300, std::abs(Y(1)))); };
  json backbones = json::object(), frcs = json::object(), residuals = json::array();
  std::vector<std::vector<double>> backbone_rows, frc_rows, backbone_all, frc_all, residual_rows, validation_rows;
  std::optional<ssm::PeriodicLoad> load;
  std::optional<ForcedOutputInterpolant> forced_output;
  cd resonant_forcing = 0;
  ssm::PolarNormalForm top_form;
  double rho_backbone = 0, rho_frc = 0, rho_trusted = 0, rho_convergence = std::numeric_limits<double>::infinity();
  std::optional<ssm::ForcedResponse> top_frc;
  const double lo = cfg.forcing.omega_low * w_master, hi = cfg.forcing.omega_high * w_master;
  if (polar) {
    // Ratio test on the normal-form series a + i b = sum gamma_k rho^{2k}: its radius in rho.
    const ssm::NormalFormCoefficients nf = ssm::normal_form_coefficients(ssm, P);
    for (std::size_t k = 0; k + 1 < nf.gamma.size(); ++k)
      if (std::abs(nf.gamma[k + 1]) > 0) rho_convergence = std::min(rho_convergence, std::sqrt(std::abs(nf.gamma[k]) / std::abs(nf.gamma[k + 1])));
    // The trusted domain: the largest rho (up to the ratio-test radius) where the highest order's
    // invariance residual on the full model is below kTrusted, by bisection in log rho.
    constexpr double kTrusted = 1e-2;
    const auto residual_at = [&](double rho) {
      Eigen::VectorXcd p(2);
      p << std::polar(rho, 0.3), std::polar(rho, -0.3);
      return ssm.invariance_residual(builder, p, P);
    };
    // Without a ratio-test radius the search starts at 10 x the model's typical amplitude (a
    // built model's thickness; a user's model.amplitude_scale).
    if (!std::isfinite(rho_convergence))
      require(model.amplitude_scale() > 0, args.config + ": model.amplitude_scale", "(not given)",
              "need a typical output amplitude > 0: the normal form's series gives no ratio-test radius to bound the "
              "search for the SSM's trusted domain");
    double top = std::isfinite(rho_convergence) ? rho_convergence : rho_of_amplitude(10 * model.amplitude_scale());
    double low = top * 1e-4;
    if (residual_at(top) <= kTrusted) {
      rho_trusted = top;
    } else {
      for (int it = 0; it < 14; ++it) {
        const double mid = std::sqrt(low * top);
        (residual_at(mid) <= kTrusted ? low : top) = mid;
      }
      rho_trusted = low;
    }
    rho_backbone = cfg.backbone.max_amplitude > 0 ? rho_of_amplitude(cfg.backbone.max_amplitude) : rho_trusted;
    rho_frc = std::isfinite(rho_convergence) ? rho_convergence : 4 * rho_backbone;
    say(fmt::format("normal form: ratio-test radius rho = {:.4g}; invariance residual below {:g} up to rho = {:.4g} "
                    "(output amplitude {:.4g}); backbone to rho = {:.4g}", rho_convergence, kTrusted, rho_trusted,
                    ssm::backbone_amplitude(ssm, Y, rho_trusted, P), rho_backbone));
    if (cfg.forcing.enabled) {
      const int a = index_of_name(sys.actuator_names, cfg.forcing.load, args.config + ": ssm.forcing.load", "an actuator");
      load = ssm::PeriodicLoad::cosine(sys.actuators.col(a), cfg.forcing.eps, cfg.forcing.harmonic);
      say(fmt::format("forced part: {} x {} cos({} Omega t), Omega in [{:.6g}, {:.6g}] rad/s", cfg.forcing.eps, cfg.forcing.load,
                      cfg.forcing.harmonic, lo, hi));
      const auto t_forced = Clock::now();
      forced_output.emplace(builder, *load, sys.outputs, output_row, lo, hi, w_master, 7);
      // R1's resonant coefficient (the projection phi_1^T c_1: the same for every order and Omega).
      resonant_forcing = builder.forced(*load, w_master, w_master).R(0, 0);
      timings["forced_part_s"] = seconds_since(t_forced);
    }
  }
  const auto t_rom = Clock::now();
  for (int order : cfg.orders) {
    if (!polar) break;
    const ssm::NormalFormCoefficients nf = ssm::normal_form_coefficients(ssm, order);
    ssm::PolarNormalForm form;
    form.lambda = nf.lambda;
    form.gamma = nf.gamma;
    form.harmonic = cfg.forcing.harmonic;
    json bj = json::array();
    for (const auto& pt : ssm::backbone(form, {rho_backbone, cfg.backbone.points})) {
      const double amp = ssm::backbone_amplitude(ssm, Y, pt.rho, order);
      bj.push_back({{"amplitude", amp}, {"frequency_rad_s", pt.frequency}, {"damping", pt.damping}, {"rho", pt.rho}});
      backbone_all.push_back({static_cast<double>(order), amp, pt.frequency, pt.damping, pt.rho});
      if (order == P) backbone_rows.push_back({amp, pt.frequency, pt.damping, pt.rho});
    }
    backbones[std::to_string(order)] = bj;
    // Invariance residual on the full model at three amplitudes along the backbone.
    for (double fraction : {0.25, 0.5, 1.0}) {
      const double rho = fraction * rho_backbone;
      Eigen::VectorXcd p(2);
      p << std::polar(rho, 0.3), std::polar(rho, -0.3);
      const double r = ssm.invariance_residual(builder, p, order);
      const double amp = ssm::backbone_amplitude(ssm, Y, rho, order);
      residuals.push_back({{"order", order}, {"rho", rho}, {"amplitude", amp}, {"relative_residual", r}});
      residual_rows.push_back({static_cast<double>(order), rho, amp, r});
    }
    if (load) {
      form.forcing = resonant_forcing;
      ssm::ForcedResponseOptions fo;
      fo.epsilon = load->eps;
      fo.omega_min = lo;
      fo.omega_max = hi;
      fo.rho_max = rho_frc;
      fo.rho_points = cfg.forcing.points;
      const ssm::ForcedResponse frc = ssm::forced_response(form, fo);
      if (!frc.summary.message.empty()) say(fmt::format("order {} FRC: {}", order, frc.summary.message));
      json fj = json::array();
      for (std::size_t b = 0; b < frc.branches.size(); ++b)
        for (const auto& pt : frc.branches[b].points) {
          const auto [part, Y1] = forced_output->at(pt.omega);
          const double amp = ssm::orbit_amplitude(ssm, Y, part, Y1, pt.rho, pt.psi, order);
          fj.push_back({{"omega_rad_s", pt.omega}, {"amplitude", amp}, {"stable", pt.stable}, {"branch", b}, {"rho", pt.rho},
                        {"trusted", pt.rho <= rho_trusted}});
          frc_all.push_back({static_cast<double>(order), pt.omega, amp, pt.stable ? 1.0 : 0.0, static_cast<double>(b), pt.rho});
          if (order == P) frc_rows.push_back({pt.omega, amp, pt.stable ? 1.0 : 0.0, static_cast<double>(b), pt.rho});
        }
      frcs[std::to_string(order)] = fj;
      if (order == P) top_frc = frc;
    }
    if (order == P) top_form = form;
  }
  timings["reduced_dynamics_s"] = seconds_since(t_rom);
  results["rho_convergence_estimate"] = rho_convergence;
  results["rho_trusted"] = rho_trusted;
  results["backbone"] = backbones.contains(std::to_string(P)) ? backbones[std::to_string(P)] : json::array();
  results["backbone_by_order"] = backbones;
  results["frc"] = frcs.contains(std::to_string(P)) ? frcs[std::to_string(P)] : json::array();
  results["frc_by_order"] = frcs;
  results["invariance_residual"] = residuals;
  if (polar) {
    write_csv(record, "backbone.csv", "amplitude,frequency_rad_s,damping,rho", backbone_rows);
    write_csv(record, "backbone_by_order.csv", "order,amplitude,frequency_rad_s,damping,rho", backbone_all);
    write_csv(record, "invariance_residual.csv", "order,rho,amplitude,relative_residual", residual_rows);
  }
  if (!frc_rows.empty()) {
    write_csv(record, "frc.csv", "omega_rad_s,amplitude,stable,branch,rho", frc_rows);
    write_csv(record, "frc_by_order.csv", "order,omega_rad_s,amplitude,stable,branch,rho", frc_all);
  }

  results["timings"] = timings;
  record.write("results.json", results.dump(2) + "\n");
  record.checkpoint("the full-model validation");

  // ---- validation on the full model (CVODE, N x N Newton solves) ---------------------------
  json validation = json::object();
  json forced_checks = json::array();
  const auto t_val = Clock::now();
  if (polar && load && top_frc && cfg.validation.frequencies > 0) {
    // Frequencies: the stable response's peak and points spread over where it is above half the peak.
    std::vector<std::pair<double, double>> stable;  // (omega, amplitude)
    for (const auto& r : frc_rows)
      if (r[2] > 0.5) stable.emplace_back(r[0], r[1]);
    std::sort(stable.begin(), stable.end());
    double peak = 0, omega_peak = 0;
    for (const auto& [w, a] : stable)
      if (a > peak) peak = a, omega_peak = w;
    std::vector<double> high;
    for (const auto& [w, a] : stable)
      if (a >= 0.5 * peak) high.push_back(w);
    std::vector<double> omegas;
    if (!high.empty()) {
      omegas.push_back(omega_peak);
      const int extra = cfg.validation.frequencies - 1;
      for (int i = 0; i < extra; ++i) omegas.push_back(high[static_cast<std::size_t>((i + 0.5) / extra * (high.size() - 1))]);
    }
    for (double omega : omegas) {
      // The largest stable fixed point at this Omega.
      std::optional<ssm::FixedPoint> fp;
      for (const auto& f : ssm::fixed_points_at(top_form, load->eps, omega, rho_frc))
        if (f.stable && (!fp || f.rho > fp->rho)) fp = f;
      if (!fp) continue;
      record.checkpoint(fmt::format("the full-model check at Omega = {:.6g} rad/s", omega));
      const ssm::ForcedPart part = builder.forced(*load, omega, w_master);
      const Eigen::RowVectorXcd Y1 = ssm::output_coefficients(part, sys.outputs, output_row);
      const double rom = ssm::orbit_amplitude(ssm, Y, part, Y1, fp->rho, fp->psi, P);
      Eigen::VectorXd x0, v0;
      ssm::orbit_state(ssm, part, fp->rho, fp->psi, P, x0, v0);
      const double period = 2 * std::numbers::pi / omega;
      say(fmt::format("full model: forced steady state at Omega = {:.6g} rad/s from the ROM's orbit, {} periods", omega,
                      cfg.validation.periods));
      const FullModelRun run = integrate_full_model(sys, mo.strain, &*load, omega, x0, v0, cfg.validation.periods * period,
                                                    cfg.validation.periods * 64 + 1, (cfg.validation.periods - 1) * period, output_row);
      const double err = std::abs(run.amplitude - rom) / std::max(1e-300, run.amplitude);
      const bool inside = fp->rho <= rho_trusted;
      say(fmt::format("  amplitude ROM {:.6g}, full model {:.6g}: error {:.3g} % ({:.1f} s, {}){}", rom, run.amplitude, 100 * err,
                      run.seconds, run.summary.success ? "ok" : run.summary.message,
                      inside ? "" : "  [beyond the trusted domain of the SSM]"));
      forced_checks.push_back({{"omega_rad_s", omega}, {"amplitude_rom", rom}, {"amplitude_full", run.amplitude},
                               {"relative_error", err}, {"rho", fp->rho}, {"inside_trusted_domain", inside},
                               {"periods", cfg.validation.periods}, {"seconds", run.seconds},
                               {"integrator_success", run.summary.success}, {"integrator_message", run.summary.message}});
      validation_rows.push_back({omega, rom, run.amplitude, err});
    }
    write_csv(record, "validation.csv", "omega_rad_s,amplitude_rom,amplitude_full,relative_error", validation_rows);
  }
  validation["forced_steady_states"] = forced_checks;
  if (polar && cfg.validation.free_decay) {
    // Free decay from the SSM at half the backbone's amplitude: full model vs the polar ROM.
    const double rho0 = 0.5 * rho_backbone;
    Eigen::VectorXcd p0(2);
    p0 << cd(rho0, 0), cd(rho0, 0);
    const Eigen::VectorXd x0 = ssm.displacement_at(p0).real(), v0 = ssm.velocity_at(p0).real();
    const int periods = 5, per = 64;
    const double T = 2 * std::numbers::pi / w_master;
    say(fmt::format("full model: free decay from the SSM at rho = {:.4g}, {} periods", rho0, periods));
    const FullModelRun run = integrate_full_model(sys, mo.strain, nullptr, w_master, x0, v0, periods * T, periods * per + 1, 0.0, output_row);
    // The ROM: rho' = a(rho), theta' = b(rho) by RK4 on the same grid (10 substeps).
    double rho = rho0, theta = 0, err2 = 0, ref2 = 0;
    const double dt = T / per / 10;
    std::vector<std::vector<double>> decay_rows;
    for (Eigen::Index k = 0; k < run.times.size(); ++k) {
      if (k > 0)
        for (int sub = 0; sub < 10; ++sub) {
          auto f = [&](double r) { return std::array<double, 2>{top_form.a(r), top_form.b(r)}; };
          const auto k1 = f(rho), k2 = f(rho + 0.5 * dt * k1[0]), k3 = f(rho + 0.5 * dt * k2[0]), k4 = f(rho + dt * k3[0]);
          rho += dt / 6 * (k1[0] + 2 * k2[0] + 2 * k3[0] + k4[0]);
          theta += dt / 6 * (k1[1] + 2 * k2[1] + 2 * k3[1] + k4[1]);
        }
      Eigen::VectorXcd p(2);
      p << std::polar(rho, theta), std::polar(rho, -theta);
      const double y_rom = (Y * ssm.monomials(p))(0).real();
      err2 += std::pow(y_rom - run.output(k), 2);
      ref2 += std::pow(run.output(k), 2);
      decay_rows.push_back({run.times(k), run.output(k), y_rom});
    }
    const double rel = std::sqrt(err2 / std::max(ref2, 1e-300));
    say(fmt::format("  free decay: relative RMS difference ROM vs full model {:.3g} % ({:.1f} s)", 100 * rel, run.seconds));
    validation["free_decay"] = {{"rho0", rho0}, {"periods", periods}, {"relative_rms_error", rel}, {"seconds", run.seconds},
                                {"integrator_success", run.summary.success}};
    write_csv(record, "free_decay.csv", "t," + output_name + "_full," + output_name + "_rom", decay_rows);
  }
  timings["validation_s"] = seconds_since(t_val);
  results["validation"] = validation;

  // ---- the SSM's deformation over one period (VTU) -----------------------------------------
  const fem::FemModel* mesh = model.mesh_model();
  if (polar && ssm.dimension() == 2 && !mesh) say("a user's model has no mesh: ssm.vtu (the SSM's deformation) skipped");
  if (polar && ssm.dimension() == 2 && mesh) {
    std::vector<fem::NodalField> fields;
    const double rho = 0.5 * rho_backbone;
    for (int k = 0; k < 16; ++k) {
      const double theta = 2 * std::numbers::pi * k / 16;
      Eigen::VectorXcd p(2);
      p << std::polar(rho, theta), std::polar(rho, -theta);
      fields.push_back({fmt::format("phase_{:02d}", k), mesh->dofs.expand(ssm.displacement_at(p).real())});
    }
    record.write_via_temporary("ssm.vtu", [&](const fs::path& tmp) { fem::write_vtu(tmp.string(), mesh->mesh, mesh->components, fields); });
    results["ssm_deformation"] = {{"file", "ssm.vtu"}, {"fields", "phase_00 .. phase_15"}, {"rho", rho},
                                  {"note", "W(rho e^{i theta}) over one period of the backbone at half its amplitude"}};
  }
  results["timings"] = timings;
  results["peak_rss_mb"] = peak_rss_mb();
  results["wall_time_s"] = seconds_since(t_start);
  results["complete"] = true;
  record.write("results.json", results.dump(2) + "\n");
  if (args.plots && polar && pendulum::run_plot_script({out.string()}, log, "plot_ssm.py")) {
    record.add("backbone.png");
    if (!frc_rows.empty()) record.add("frc.png");
  }
  say(fmt::format("wrote {} (results.json, CSV{}{}) in {:.1f} s", out.string(), args.plots ? ", PNG" : "",
                  results.contains("ssm_deformation") ? ", ssm.vtu" : "", seconds_since(t_start)));
  return results;
}

namespace {

void setup_ssm(CLI::App& app) {
  auto args = std::make_shared<SsmJobArguments>();
  auto* cmd = app.add_subcommand("ssm", "spectral submanifold of a finite-element model: backbone, forced response, full-model check");
  cmd->add_option("config", args->config,
                  "model YAML with an ssm section, e.g. data/configs/ssmtool-vonkarman-beam.yaml, or a user's model "
                  "(model: M, K, C, force files; see ssmkit export)")->required();
  cmd->add_option("--set", args->overrides, "override a config key, e.g. --set mesh.elements=35000 --set ssm.orders=[3,5] (repeatable)");
  cmd->add_option("--out", args->out, "output folder (results.json, CSV, PNG, VTU)")->capture_default_str();
  cmd->add_flag("!--no-plots", args->plots, "skip the PNG plots");
  cmd->add_option("--ranks", args->ranks,
                  "MPI ranks of the MUMPS factorisations: > 1 re-launches under mpirun -np RANKS (rank 0 runs the job, "
                  "the others serve its factorisations; solver.backend mumps or auto); 0: as many as mpirun started "
                  "(1 without mpirun)")->capture_default_str();
  cmd->callback([args] { run_ssm_job(*args, std::cerr); });
}

const bool registered = register_command({"ssm", "SSM of a finite-element model: backbone, FRC, validation", &setup_ssm});

}  // namespace
}  // namespace ssmkit::cli
