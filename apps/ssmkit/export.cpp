// `ssmkit export CONFIG [--set key=value ...] [--out DIR] [--damping rayleigh|matrix]`: a model fem
// builds written as a user's model (fem/user_model.hpp), so that users get the files a
// model: config reads and can run every command on them:
//   DIR/M.mtx, DIR/K.mtx        free-DOF mass and stiffness (Matrix Market, 17 significant digits)
//   DIR/C.mtx                   with --damping matrix (default: the config's Rayleigh alpha, beta)
//   DIR/force.coo               the von Karman force as quadratic + cubic COO tensors
//                               (VonKarmanForce::to_tensor_force, %ssmkit-tensor-force 1)
//   DIR/load_<name>.mtx         each actuator spread over several DOF (N x 1); a point actuator
//                               becomes {dof, magnitude} in the config
//   DIR/model.yaml              the model: section naming them (outputs as DOF indices,
//                               amplitude_scale = the thickness) and the config's ssm: section
// `ssmkit ssm DIR/model.yaml` then computes the same SSM as `ssmkit ssm CONFIG` up to rounding
// (tests/apps/user_model.sh); what differs: the nonlinearity is evaluated from its tensors, K is
// factorised by Cholesky instead of in strain form, and no mesh is known (no VTU).
#include "command.hpp"
#include "output_files.hpp"

#include <ssmkit/core/error.hpp>
#include <ssmkit/fem/config_reader.hpp>
#include <ssmkit/fem/model.hpp>
#include <ssmkit/fem/model_config.hpp>
#include <ssmkit/fem/user_model.hpp>

#include <fmt/format.h>
#include <yaml-cpp/yaml.h>

#include <iostream>

namespace {

struct ExportArguments {
  std::string config;
  std::vector<std::string> overrides;
  std::string out = "ssmkit-export";
  std::string damping = "rayleigh";
};

// The header of the generated model.yaml: every key of a user's model (fem/user_model.hpp).
constexpr const char* kKeys =
    "# Overrides: --set KEY.PATH=VALUE for any key below, e.g. --set model.damping.beta=0\n"
    "# Keys of model: (every one is checked; unknown keys are errors; paths relative to this file's folder):\n"
    "#   mass             Matrix Market file of M, N x N symmetric positive definite (required)\n"
    "#   stiffness        Matrix Market file of K, N x N symmetric (required)\n"
    "#   damping          {type: none} | {type: rayleigh, alpha (1/s), beta (s)}: C = alpha M + beta K\n"
    "#                    | {type: matrix, file}: C from a Matrix Market N x N symmetric file\n"
    "#   force            %ssmkit-tensor-force COO file of the quadratic + cubic force, dof N (omit: linear)\n"
    "#   loads            list of {name, file}: Matrix Market N x 1 (dense array or coordinate)\n"
    "#                    or {name, dof (1-based), magnitude}: a force at one DOF\n"
    "#   outputs          list of {name, dof (1-based)}: y = x_dof\n"
    "#   amplitude_scale  a typical output amplitude (> 0; here the thickness): bounds the search for the\n"
    "#                    SSM's trusted domain when the normal form gives no ratio-test radius\n"
    "# The ssm: section is the one of the exported config (apps/ssmkit/ssm_config.hpp documents its keys).\n";

void progress(const std::string& message) { std::cerr << "ssmkit export: " << message << std::endl; }

void run_export(const ExportArguments& args) {
  using namespace ssmkit;
  fem::UserModelExportOptions options;
  const auto damping = fem::named(args.damping, {fem::DampingType::rayleigh, fem::DampingType::matrix});
  require(damping.has_value(), "--damping", args.damping, "rayleigh or matrix");
  options.damping = *damping;
  options.validate();
  cli::check_output_folder(args.out);  // before any computation
  cli::OutputRecord record(args.out);
  const fem::ConfigTree config = fem::load_config(args.config, args.overrides);
  if (config.is_user_model())
    throw Error(args.config + ": model", "(a user's model)", "a config of a model fem builds (element: ...); a user's model is files already");
  fem::BuildOptions build;
  build.check_positive_definite = false;  // as `ssmkit ssm` and `ssmkit modes` build it
  const fem::FemModel model = fem::build_model(fem::read_model_config(config), build);
  progress(fmt::format("{}: {} free DOF, nnz(K) = {}; writing the matrices and the tensor force", model.config.element,
                       model.system.dof(), model.system.K.nonZeros()));
  const fem::UserModelConfig exported = fem::export_user_model(model, args.out, options);

  std::string yaml = "# A user's model written by `ssmkit export` from " + args.config;
  for (const auto& o : args.overrides) yaml += " --set " + o;
  yaml += "\n# Run:       ssmkit ssm " + exported.source + " --out OUT   (or ssmkit modes; no mesh, so no VTU)\n" + kKeys;
  yaml += fem::user_model_yaml(exported);
  const YAML::Node& root = config.root;
  for (const char* section : {"ssm", "solver"}) {
    if (!root[section]) continue;
    YAML::Emitter out;
    out << YAML::BeginMap << YAML::Key << section << YAML::Value << root[section] << YAML::EndMap;
    yaml += std::string(out.c_str()) + "\n";
  }
  // Check that the written config reads back (keys, files, sizes) before reporting success.
  record.write("model.yaml", yaml);
  fem::load_user_model(fem::parse_user_model_config(yaml, exported.source));
  std::string files = exported.mass + ", " + exported.stiffness;
  if (!exported.damping.file.empty()) files += ", " + exported.damping.file;
  if (!exported.force.empty()) files += ", " + exported.force;
  for (const auto& l : exported.loads)
    if (!l.file.empty()) files += ", " + l.file;
  progress(fmt::format("wrote {}/model.yaml and {}", args.out, files));
}

void setup_export(CLI::App& app) {
  auto args = std::make_shared<ExportArguments>();
  auto* cmd = app.add_subcommand("export", "write a built model as a user's model: M, C, K (Matrix Market), force tensors (COO), "
                                           "loads and a model.yaml that `ssmkit ssm` and `ssmkit modes` read");
  cmd->add_option("config", args->config, "model YAML, e.g. data/configs/ssmtool-vonkarman-beam.yaml")->required();
  cmd->add_option("--set", args->overrides, "override a config key, e.g. --set mesh.elements=100 (repeatable)");
  cmd->add_option("--out", args->out, "output folder")->capture_default_str();
  cmd->add_option("--damping", args->damping, "rayleigh: alpha, beta in model.yaml; matrix: C.mtx")
      ->check(CLI::IsMember({"rayleigh", "matrix"}))
      ->capture_default_str();
  cmd->callback([args] { run_export(*args); });
}

const bool registered =
    ssmkit::cli::register_command({"export", "write a built model as files (M, C, K, force tensors) and a user-model config", &setup_export});

}  // namespace
