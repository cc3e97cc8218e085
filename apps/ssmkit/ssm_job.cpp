// `ssmkit ssm CONFIG [--set k=v ...] [--out DIR]` (ssm_job.hpp): parse the config, call the
// study's stages (ssmkit/ssm/study.hpp), write results.json, CSV, PNG and VTU.
#include "ssm_job.hpp"

#include "command.hpp"
#include "model_source.hpp"
#include "mpi_launch.hpp"
#include "output_files.hpp"
#include "pendulum_job.hpp"
#include "report_values.hpp"
#include "ssm_config.hpp"
#include "ssm_parametric.hpp"
#include "ssm_setup.hpp"

#include <ssmkit/core/error.hpp>
#include <ssmkit/core/mpi_ranks.hpp>
#include <ssmkit/fem/model.hpp>
#include <ssmkit/fem/model_io.hpp>
#include <ssmkit/ssm/study.hpp>

#include <fmt/format.h>

#include <algorithm>
#include <filesystem>
#include <iostream>
#include <map>
#include <set>
#include <numbers>

namespace ssmkit::cli {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

void write_csv(OutputRecord& record, const std::string& name, const std::string& header, const std::vector<std::vector<double>>& rows) {
  record.write(name, [&](std::ostream& out) {
    out << header << '\n';
    for (const auto& r : rows) {
      for (std::size_t i = 0; i < r.size(); ++i) out << (i ? "," : "") << fmt::format("{:.12g}", r[i]);
      out << '\n';
    }
  });
}

/// The FRC CSV's harmonic columns: ",NAME_hK" per output row and harmonic 0..H (amplitudes |C(r, h)|), from the
/// first point that carries harmonics (all of them do on the continuation paths; none on the level-set sweep).
std::string harmonic_columns(const std::vector<std::string>& names, Eigen::Index rows, Eigen::Index harmonics) {
  std::string h;
  for (Eigen::Index r = 0; r < rows; ++r)
    for (Eigen::Index k = 0; k < harmonics; ++k)
      h += fmt::format(",{}_h{}", static_cast<std::size_t>(r) < names.size() && !names[static_cast<std::size_t>(r)].empty()
                                      ? names[static_cast<std::size_t>(r)] : fmt::format("output{}", r + 1), k);
  return h;
}

void append_harmonics(std::vector<double>& row, const Eigen::MatrixXcd& C) {
  for (Eigen::Index r = 0; r < C.rows(); ++r)
    for (Eigen::Index k = 0; k < C.cols(); ++k) row.push_back(std::abs(C(r, k)));
}

/// The CSV files of the reduced dynamics (2-D normal form only).
void write_reduced_dynamics_csv(OutputRecord& record, const ssm::ReducedDynamicsStudy& rd, const std::vector<std::string>& output_names) {
  std::vector<std::vector<double>> top, all, residuals, frc_top, frc_all;
  for (const auto& b : rd.backbone) {
    all.push_back({static_cast<double>(b.order), b.amplitude, b.frequency, b.damping, b.rho});
    if (b.order == rd.order) top.push_back({b.amplitude, b.frequency, b.damping, b.rho});
  }
  for (const auto& r : rd.residuals) residuals.push_back({static_cast<double>(r.order), r.rho, r.amplitude, r.relative_residual});
  for (const auto& f : rd.frc) {
    const double stable = f.stable ? 1.0 : 0.0, branch = static_cast<double>(f.branch);
    frc_all.push_back({static_cast<double>(f.order), f.omega, f.amplitude, stable, branch, f.rho});
    append_harmonics(frc_all.back(), f.harmonics);
    if (f.order == rd.order) frc_top.push_back({frc_all.back().begin() + 1, frc_all.back().end()});
  }
  const std::string hc = rd.frc.empty() || rd.frc.front().harmonics.size() == 0
                             ? ""
                             : harmonic_columns(output_names, rd.frc.front().harmonics.rows(), rd.frc.front().harmonics.cols());
  write_csv(record, "backbone.csv", "amplitude,frequency_rad_s,damping,rho", top);
  write_csv(record, "backbone_by_order.csv", "order,amplitude,frequency_rad_s,damping,rho", all);
  write_csv(record, "invariance_residual.csv", "order,rho,amplitude,relative_residual", residuals);
  if (!frc_top.empty()) {
    write_csv(record, "frc.csv", "omega_rad_s,amplitude,stable,branch,rho" + hc, frc_top);
    write_csv(record, "frc_by_order.csv", "order,omega_rad_s,amplitude,stable,branch,rho" + hc, frc_all);
  }
}

/// The CSV files of a 2m-D SSM's backbones and forced response: every output row and master pair per point.
void write_multimode_csv(OutputRecord& record, const ssm::ReducedDynamicsStudy& rd) {
  const auto columns = [&](const char* what) {
    std::string h;
    for (const auto& name : rd.output_names) h += "," + name;
    for (int mode : rd.pair_modes) h += fmt::format(",w_abs_mode{}", mode);
    if (std::string(what) == "frc") {
      for (int mode : rd.pair_modes) h += fmt::format(",modal_mode{}", mode);
      if (!rd.multi_frc.empty() && rd.multi_frc.front().harmonics.size())
        h += harmonic_columns(rd.output_names, rd.multi_frc.front().harmonics.rows(), rd.multi_frc.front().harmonics.cols());
    }
    return h;
  };
  const auto append = [](std::vector<double>& row, const Eigen::VectorXd& v) { row.insert(row.end(), v.data(), v.data() + v.size()); };
  const int top = *std::max_element(rd.orders.begin(), rd.orders.end());
  std::vector<std::vector<double>> frc_top, frc_all, bb_top, bb_all, bif;
  for (const auto& f : rd.multi_frc) {
    std::vector<double> row{f.omega, f.outputs(rd.output_row), f.stable ? 1.0 : 0.0, static_cast<double>(f.branch)};
    append(row, f.outputs);
    append(row, f.masters);
    append(row, f.modal);
    append_harmonics(row, f.harmonics);
    if (f.order == top) frc_top.push_back(row);
    row.insert(row.begin(), static_cast<double>(f.order));
    frc_all.push_back(row);
  }
  for (const auto& b : rd.multi_backbone) {
    std::vector<double> row{b.frequency, b.outputs(rd.output_row), static_cast<double>(b.branch)};
    append(row, b.outputs);
    append(row, b.masters);
    if (b.order == top) bb_top.push_back(row);
    row.insert(row.begin(), static_cast<double>(b.order));
    bb_all.push_back(row);
  }
  // type: 0 fold, 1 hopf, 2 branch point (the bifurcations in results.json name them).
  for (const auto& b : rd.bifurcations)
    bif.push_back({static_cast<double>(b.order), static_cast<double>(static_cast<int>(b.type)), b.omega, b.amplitude, static_cast<double>(b.branch)});
  if (!bb_top.empty()) {
    write_csv(record, "backbone.csv", "frequency_rad_s,amplitude,branch" + columns("backbone"), bb_top);
    write_csv(record, "backbone_by_order.csv", "order,frequency_rad_s,amplitude,branch" + columns("backbone"), bb_all);
  }
  if (!frc_top.empty()) {
    write_csv(record, "frc.csv", "omega_rad_s,amplitude,stable,branch" + columns("frc"), frc_top);
    write_csv(record, "frc_by_order.csv", "order,omega_rad_s,amplitude,stable,branch" + columns("frc"), frc_all);
    write_csv(record, "bifurcations.csv", "order,type,omega_rad_s,amplitude,branch", bif);
  }
}

/// One CSV per response-vs-amplitude curve, amplitude_curve_K.csv (K = the curve's index in the config): every
/// reported order's points, the output row's amplitude, every output and each master pair's |w| and modal amplitude.
void write_amplitude_curves_csv(OutputRecord& record, const ssm::ReducedDynamicsStudy& rd, const std::vector<std::string>& output_names) {
  if (rd.amplitude_curves.empty()) return;
  const auto append = [](std::vector<double>& row, const Eigen::VectorXd& v) { row.insert(row.end(), v.data(), v.data() + v.size()); };
  std::map<int, std::vector<std::vector<double>>> rows;
  std::map<int, std::string> headers;
  for (const auto& c : rd.amplitude_curves) {
    if (c.points.empty()) continue;
    if (!headers.count(c.curve)) {
      std::string h = "order,omega_rad_s,eps,amplitude,stable,branch,decay_rate";
      const auto& p = c.points.front();
      for (Eigen::Index r = 0; r < p.outputs.size(); ++r)
        h += "," + (static_cast<std::size_t>(r) < output_names.size() && !output_names[static_cast<std::size_t>(r)].empty()
                        ? output_names[static_cast<std::size_t>(r)] : fmt::format("output{}", r + 1));
      for (const char* what : {"w_abs", "modal"})
        for (Eigen::Index j = 0; j < p.masters.size(); ++j)
          h += static_cast<std::size_t>(j) < rd.pair_modes.size() ? fmt::format(",{}_mode{}", what, rd.pair_modes[static_cast<std::size_t>(j)])
                                                                  : fmt::format(",{}", what);
      headers[c.curve] = h;
    }
    for (const auto& p : c.points) {
      std::vector<double> row{static_cast<double>(c.order), c.omega, p.eps, p.outputs.size() > rd.output_row ? p.outputs(rd.output_row) : 0.0,
                              p.stable ? 1.0 : 0.0, static_cast<double>(p.branch), p.decay};
      append(row, p.outputs);
      append(row, p.masters);
      append(row, p.modal);
      rows[c.curve].push_back(std::move(row));
    }
  }
  for (const auto& [k, r] : rows) write_csv(record, fmt::format("amplitude_curve_{}.csv", k), headers[k], r);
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

  // ---- model ------------------------------------------------------------------------------
  // A model fem builds, or a user's model read from its files (model_source.hpp).
  fem::BuildOptions build;
  build.check_positive_definite = false;  // the eigen solver factorises K and reports a singular one
  const ModelSource model(config, build);
  say(fmt::format("{} ({})", model.description(), args.config));
  const MechanicalSystem& sys = model.system();
  say(fmt::format("{} free DOF, nnz(K) = {}", sys.dof(), sys.K.nonZeros()));
  require(sys.outputs.rows() > 0, args.config + (model.is_user_model() ? ": model.outputs" : ": outputs"), "none",
          "at least one output (the SSM's amplitudes are read there)");
  // A linear model's normal form has no ratio-test radius: the amplitude search needs the scale.
  if (!sys.force)
    require(sys.amplitude_scale > 0, args.config + ": model.amplitude_scale", "(not given)",
            "need a typical output amplitude > 0 for a model without a nonlinear force (it bounds the search for the SSM's "
            "trusted domain)");
  const int output_row = cfg.output.empty() ? 0 : index_of_name(sys.output_names, cfg.output, args.config + ": ssm.output", "an output");
  const bool parametric = cfg.forcing.enabled && cfg.forcing.type == "parametric";
  if (parametric) (void)parametric_stiffness(cfg, sys, args.config);  // bad input before the SSM is computed
  const std::string output_name = sys.output_names.empty() ? "output" : sys.output_names[static_cast<std::size_t>(output_row)];
  // solver.backend: every factorisation of the job (eigen solver and SSM); several ranks mean MUMPS.
  const FactorizationBackend backend = cfg.solver_backend != FactorizationBackend::automatic ? cfg.solver_backend
                                       : ranks > 1 ? FactorizationBackend::mumps
                                                   : FactorizationBackend::automatic;

  // The forcing's loads and base translation from the model, before any computation (a bad name or direction
  // stops the job here).
  std::optional<ssm::StudyForcing> forcing;
  if (cfg.forcing.enabled && !parametric) {
    const auto& f = cfg.forcing;
    forcing = ssm::StudyForcing{};
    ssm::StudyForcing& sf = *forcing;
    sf.eps = f.eps;
    sf.harmonic = f.harmonic;
    sf.omega_low = f.omega_low;
    sf.omega_high = f.omega_high;
    sf.points = f.points;
    sf.nonautonomous_order = f.nonautonomous_order;
    sf.output_harmonics = f.output_harmonics;
    sf.amplitude_curves = f.amplitude_curves;
    sf.superharmonic = f.superharmonic;
    sf.order_in_eps = f.order_in_eps;
    const std::vector<ssm::LoadHarmonic> harmonics = !f.harmonics.empty() ? f.harmonics : std::vector<ssm::LoadHarmonic>{{f.harmonic, 1.0, 0.0}};
    if (f.type == "base") {
      const fem::FemModel* mesh = model.mesh_model();
      require(mesh != nullptr, args.config + ": ssm.forcing.type", "base",
              "a model built from the config (a user's model has no mesh to translate: give the inertial load -M r as a load)");
      const fem::BaseTranslation r = fem::base_translation(*mesh, f.base.direction, args.config + ": ssm.forcing.base.direction");
      sf.eps = f.base.acceleration;
      sf.base = ssm::StudyBase{r.field, r.inertia, harmonics, f.base.direction, f.base.absolute};
    } else if (!f.loads.empty()) {
      for (std::size_t i = 0; i < f.loads.size(); ++i) {
        const int a = index_of_name(sys.actuator_names, f.loads[i].load, args.config + ": ssm.forcing.loads[" + std::to_string(i) + "].load",
                                    "an actuator");
        sf.loads.push_back({sys.actuators.col(a), f.loads[i].load, f.loads[i].harmonics});
      }
    } else {
      const int a = index_of_name(sys.actuator_names, f.load, args.config + ": ssm.forcing.load", "an actuator");
      sf.shape = sys.actuators.col(a);
      sf.name = f.load;
      if (!f.harmonics.empty()) sf.loads.push_back({sf.shape, f.load, f.harmonics});
    }
  }

  // ---- spectrum and SSM ----------------------------------------------------------------------
  ssm::SpectrumForOrderOptions so;
  so.order = cfg.max_order();
  so.count = cfg.modes;
  so.master_modes.clear();
  for (int m : cfg.master_modes) so.master_modes.push_back(m - 1);
  so.master_frequency_range = cfg.master_frequency_range;
  so.backend = backend;
  so.where = args.config + ": ssm";
  so.progress = say;
  const ssm::StudySpectrum spectrum = ssm::spectrum_for_order(sys, so);
  const ssm::MechanicalSpectrum& sp = spectrum.spectrum;
  say(fmt::format("{} modes, {:.6g} .. {:.6g} rad/s; {}", sp.mode_count(), sp.frequencies(0), sp.frequencies(sp.mode_count() - 1),
                  sp.fastest_decay_method));

  ssm::MechanicalSsmOptions mo;
  mo.order = cfg.max_order();
  mo.style = cfg.style;
  mo.memory_budget_mb = cfg.memory_budget_mb;
  mo.threads = cfg.threads;
  mo.solver.backend = backend;
  mo.solver.factorization_memory_mb = cfg.factorization_memory_mb;
  mo.progress = say;
  const ssm::SsmStudy study = ssm::study_ssm(sys, spectrum, mo);

  json results;
  results["config"] = args.config;
  results["overrides"] = args.overrides;
  results["dof"] = sys.dof();
  results["element"] = model.element();
  results["orders"] = cfg.orders;
  results["style"] = ssm::to_string(cfg.style);
  results["timings"] = {{"assembly_s", model.setup_seconds()}};
  merge(results, spectrum.to_json());
  merge(results, study.to_json(spectrum));
  results["complete"] = false;  // rewritten at the end; a run stopped later keeps this much
  record.write("results.json", results.dump(2) + "\n");
  record.checkpoint("the reduced dynamics (backbone, forced response)");

  // ---- reduced dynamics: backbone, forced response, invariance -----------------------------
  ssm::ReducedDynamicsOptions ro;
  ro.orders = cfg.orders;
  ro.output_row = output_row;
  ro.backbone_max_amplitude = cfg.backbone.max_amplitude;
  ro.backbone_points = cfg.backbone.points;
  ro.forcing = forcing;
  ro.where = args.config + ": ssm";
  ro.progress = say;
  const ssm::ReducedDynamicsStudy rd = ssm::study_reduced_dynamics(sys, spectrum, study, ro);
  merge(results, rd.to_json());
  if (rd.polar) write_reduced_dynamics_csv(record, rd, sys.output_names);
  if (rd.multimode) write_multimode_csv(record, rd);
  write_amplitude_curves_csv(record, rd, sys.output_names);
  if (rd.superharmonic) {
    std::vector<std::vector<double>> rows;
    for (const auto& p : rd.superharmonic->points) rows.push_back({p.omega, p.harmonic, p.amplitude, p.q, p.stable ? 1.0 : 0.0});
    write_csv(record, "superharmonic.csv", fmt::format("omega_rad_s,harmonic_{},amplitude,q,stable", rd.superharmonic->k), rows);
  }
  record.write("results.json", results.dump(2) + "\n");
  if (parametric) {
    record.checkpoint("the parametric resonance");
    run_parametric_stage(cfg, args.config, sys, spectrum, study, output_row, std::isfinite(rd.rho_trusted) ? rd.rho_trusted : 0.0, record,
                         results, say);
    record.write("results.json", results.dump(2) + "\n");
  }
  record.checkpoint("the full-model validation");

  // ---- validation on the full model (CVODE, N x N Newton solves) ---------------------------
  ssm::FullModelCheckOptions vo;
  vo.frequencies = cfg.validation.frequencies;
  vo.periods = cfg.validation.periods;
  vo.free_decay = cfg.validation.free_decay;
  vo.method = cfg.validation.method;
  vo.progress = say;
  vo.checkpoint = [&record](const std::string& next) { record.checkpoint(next); };
  const ssm::FullModelCheck check = ssm::check_on_full_model(sys, study, rd, vo);
  merge(results, check.to_json());
  if (check.forced_checked && !check.multi_forced.empty()) {
    // Per point: the output row's ROM at each order and the full model, then every output's full amplitude.
    std::string header = "omega_rad_s,branch,amplitude_full,periods,periodicity_defect";
    for (int o : check.multi_forced.front().orders) header += fmt::format(",amplitude_rom_o{},relative_error_o{}", o, o);
    for (const auto& name : check.output_names) header += ",full_" + name;
    header += ",amplitude_rom";
    std::vector<std::vector<double>> rows;
    for (const auto& f : check.multi_forced) {
      std::vector<double> r{f.omega, static_cast<double>(f.branch), f.amplitude_full(output_row), static_cast<double>(f.periods),
                            f.periodicity_defect};
      for (Eigen::Index k = 0; k < f.amplitude_rom.cols(); ++k) r.insert(r.end(), {f.amplitude_rom(output_row, k), f.relative_error(output_row, k)});
      r.insert(r.end(), f.amplitude_full.data(), f.amplitude_full.data() + f.amplitude_full.size());
      r.push_back(f.amplitude_rom(output_row, f.amplitude_rom.cols() - 1));
      rows.push_back(std::move(r));
    }
    write_csv(record, "validation.csv", header, rows);
  } else if (check.forced_checked) {
    std::vector<std::vector<double>> rows;
    // With harmonics (the continuation paths): |C_h| of the output row, ROM and full model, per harmonic.
    const Eigen::Index nh = check.forced.empty() ? 0 : check.forced.front().harmonics_rom.size();
    std::string header = "omega_rad_s,amplitude_rom,amplitude_full,relative_error";
    for (Eigen::Index h = 0; h < nh; ++h) header += fmt::format(",rom_h{},full_h{}", h, h);
    for (const auto& f : check.forced) {
      rows.push_back({f.omega, f.amplitude_rom, f.amplitude_full, f.relative_error});
      for (Eigen::Index h = 0; h < nh; ++h)
        rows.back().insert(rows.back().end(), {h < f.harmonics_rom.size() ? std::abs(f.harmonics_rom(h)) : std::nan(""),
                                               h < f.harmonics_full.size() ? std::abs(f.harmonics_full(h)) : std::nan("")});
    }
    write_csv(record, "validation.csv", header, rows);
  }
  if (!check.superharmonic.empty()) {
    std::vector<std::vector<double>> rows;
    for (const auto& c : check.superharmonic)
      rows.push_back({c.omega, c.harmonic_rom, c.harmonic_full, c.relative_error, c.periodicity_defect, c.converged ? 1.0 : 0.0});
    write_csv(record, "superharmonic_validation.csv", "omega_rad_s,harmonic_rom,harmonic_full,relative_error,periodicity_defect,converged", rows);
  }
  if (check.free_decay) {
    const auto& d = *check.free_decay;
    std::vector<std::vector<double>> rows;
    for (Eigen::Index k = 0; k < d.times.size(); ++k) rows.push_back({d.times(k), d.full(k), d.rom(k)});
    write_csv(record, "free_decay.csv", "t," + output_name + "_full," + output_name + "_rom", rows);
  }

  // ---- the SSM's deformation over one period (VTU) -----------------------------------------
  const fem::FemModel* mesh = model.mesh_model();
  if (rd.polar && !mesh) say("a user's model has no mesh: ssm.vtu (the SSM's deformation) skipped");
  if (rd.polar && mesh) {
    std::vector<fem::NodalField> fields;
    const double rho = 0.5 * rd.rho_backbone;
    for (int k = 0; k < 16; ++k) {
      const double theta = 2 * std::numbers::pi * k / 16;
      Eigen::VectorXcd p(2);
      p << std::polar(rho, theta), std::polar(rho, -theta);
      fields.push_back({fmt::format("phase_{:02d}", k), mesh->dofs.expand(study.ssm.displacement_at(p).real())});
    }
    record.write_via_temporary("ssm.vtu", [&](const fs::path& tmp) { fem::write_vtu(tmp.string(), mesh->mesh, mesh->components, fields); });
    results["ssm_deformation"] = {{"file", "ssm.vtu"}, {"fields", "phase_00 .. phase_15"}, {"rho", rho},
                                  {"note", "W(rho e^{i theta}) over one period of the backbone at half its amplitude"}};
  }
  results["peak_rss_mb"] = peak_rss_mb();
  results["wall_time_s"] = seconds_since(t_start);
  results["complete"] = true;
  record.write("results.json", results.dump(2) + "\n");
  if (args.plots && (rd.polar || rd.multimode) && pendulum::run_plot_script({out.string()}, log, "plot_ssm.py")) {
    if (rd.polar || !rd.multi_backbone.empty()) record.add("backbone.png");
    if (!rd.top_frc().empty() || !rd.multi_frc.empty()) record.add("frc.png");
    std::set<int> curves;
    for (const auto& c : rd.amplitude_curves)
      if (!c.points.empty()) curves.insert(c.curve);
    for (int k : curves) record.add(fmt::format("amplitude_curve_{}.png", k));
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
