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
#include "ssm_tables.hpp"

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
  const std::optional<ssm::StudyForcing> forcing = study_forcing(cfg, sys, model.mesh_model(), args.config);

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
  mo.nearby_shift_iterations = cfg.nearby_shift_iterations;
  mo.nearby_held_factors = cfg.nearby_held_factors;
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
  write_reduced_dynamics_tables(record, rd, sys.output_names);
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
  vo.modulation_cycles = cfg.validation.modulation_cycles;
  vo.method = cfg.validation.method;
  vo.progress = say;
  vo.checkpoint = [&record](const std::string& next) { record.checkpoint(next); };
  const ssm::FullModelCheck check = ssm::check_on_full_model(sys, study, rd, vo);
  merge(results, check.to_json());
  write_validation_tables(record, check, output_row, output_name);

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
