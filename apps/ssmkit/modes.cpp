// `ssmkit modes CONFIG [--set key=value ...] [--count K] [--out DIR]`: assemble a finite-element
// model, compute its slowest eigenpairs by shift-invert Lanczos, print a table and write
// DIR/results.json and DIR/modes.vtu (mode shapes, each scaled to unit largest translation).
// The config may also be a user's model (model: M, K, C files, user_model.hpp): it has no mesh,
// so modes.vtu is skipped (a line says so).
//
// When the model provides a strain operator B (K = B^T B; the beam) the eigen solver factors K in
// strain form (QR of B, accurate to eps sqrt(cond K)); otherwise it factors K by Cholesky.
//
// Damped eigenvalues assume proportional damping (docs/ARCHITECTURE.md, Spectrum): for mass-normalised
// phi, 2 zeta w = phi^T C phi and lambda = -zeta w ± i w sqrt(1 - zeta^2) (overdamped modes:
// two real values -zeta w ± w sqrt(zeta^2 - 1)).
#include "command.hpp"
#include "report_values.hpp"
#include "model_source.hpp"
#include "output_files.hpp"

#include <ssmkit/core/eigen_solver.hpp>
#include <ssmkit/core/timing.hpp>
#include <ssmkit/fem/model.hpp>
#include <ssmkit/fem/model_io.hpp>

#include <fmt/format.h>
#include <nlohmann/json.hpp>


#include <cmath>
#include <complex>
#include <filesystem>
#include <fstream>
#include <iostream>

namespace {

struct ModesArguments {
  std::string config;
  std::vector<std::string> overrides;
  int count = 10;
  std::string out = "ssmkit-modes";
};

using ssmkit::Clock;
using ssmkit::seconds_since;
using ssmkit::cli::peak_rss_mb;

void progress(const std::string& message) { std::cerr << "ssmkit modes: " << message << std::endl; }

void run_modes(const ModesArguments& args) {
  using ssmkit::Error;
  ssmkit::require(args.count >= 1, "--count", args.count, "need at least 1 mode");
  ssmkit::cli::check_output_folder(args.out);  // before any computation
  ssmkit::cli::OutputRecord record(args.out);
  ssmkit::fem::BuildOptions build;
  build.check_positive_definite = false;  // the eigen solver factorises K anyway and reports a singular K
  const ssmkit::cli::ModelSource source(ssmkit::fem::load_config(args.config, args.overrides), build);
  const ssmkit::fem::FemModel* model = source.mesh_model();  // null for a user's model
  const auto& s = source.system();
  progress(fmt::format("{} ({}): {} free DOF, nnz(K) = {}, {} in {:.3f} s", source.description(), args.config, s.dof(), s.K.nonZeros(),
                       model ? "assembled" : "read", source.setup_seconds()));
  ssmkit::require(args.count < s.dof(), "--count", args.count, fmt::format("need fewer modes than the {} free DOF", s.dof()));
  record.checkpoint("the eigen solve");

  ssmkit::SymmetricEigenOptions options;
  options.count = args.count;
  const Eigen::SparseMatrix<double>& strain_operator = s.strain.B;
  const bool strain_form = strain_operator.rows() > 0;
  const std::string factorization = strain_form ? "strain-form QR" : "cholesky";
  progress(fmt::format("computing the {} slowest eigenpairs (shift-invert Lanczos about 0, K factorised by {})", args.count,
                       factorization));
  const auto start = Clock::now();
  const ssmkit::SymmetricEigenResult eig = strain_form
                                               ? ssmkit::symmetric_eigenpairs_strain_form(strain_operator, s.M, options)
                                               : ssmkit::symmetric_eigenpairs(s.K, s.M, options);
  const double eigen_seconds = seconds_since(start);
  progress(fmt::format("{} ({} of {} converged, {} solves, max relative residual {:.2e}) in {:.3f} s",
                       eig.summary.converged ? "converged" : "NOT converged", eig.summary.converged_count,
                       eig.summary.requested, eig.summary.solves, eig.summary.max_relative_residual, eigen_seconds));

  if (eig.summary.max_relative_residual > 1e-6)
    progress(fmt::format("warning: eigen residual {:.1e} is large: the pencil is too ill-conditioned for double precision "
                         "with a {} factorisation of K", eig.summary.max_relative_residual, factorization));
  const Eigen::Index modes = eig.eigenvalues.size();
  nlohmann::json eigenvalues = nlohmann::json::array(), omegas = nlohmann::json::array(), zetas = nlohmann::json::array();
  std::vector<ssmkit::fem::NodalField> fields;
  std::cout << fmt::format("{:>4}  {:>16}  {:>14}  {:>12}  {:>26}\n", "mode", "omega (rad/s)", "f (Hz)", "zeta", "lambda");
  for (Eigen::Index k = 0; k < modes; ++k) {
    const double omega = std::sqrt(std::max(eig.eigenvalues[k], 0.0));
    const Eigen::VectorXd phi = eig.vectors.col(k);
    // phi^T C phi. Rayleigh damping: alpha + beta phi^T K phi with phi^T K phi = ||B phi||^2 in
    // strain form (phi^T (K phi) from the assembled K loses eps lambda_max ||phi||^2 to rounding,
    // more than lambda_1 itself at 10^4 beam elements).
    double c = 0;
    if (s.rayleigh)
      c = s.rayleigh->alpha * phi.dot(s.M * phi) +
          s.rayleigh->beta * (strain_form ? (strain_operator * phi).squaredNorm() : phi.dot(s.K * phi));
    else if (s.C.rows())
      c = phi.dot(s.C * phi);
    const double zeta = omega > 0 ? c / (2 * omega) : 0.0;
    std::complex<double> l1, l2;
    if (zeta < 1) l1 = {-zeta * omega, omega * std::sqrt(1 - zeta * zeta)}, l2 = std::conj(l1);
    else l1 = -zeta * omega + omega * std::sqrt(zeta * zeta - 1), l2 = -zeta * omega - omega * std::sqrt(zeta * zeta - 1);
    for (const auto& l : {l1, l2}) eigenvalues.push_back({{"re", l.real()}, {"im", l.imag()}});
    omegas.push_back(omega);
    zetas.push_back(zeta);
    std::cout << fmt::format("{:>4}  {:>16.8g}  {:>14.8g}  {:>12.4e}  {:>12.5g} {:+.5g}i\n", k + 1, omega, omega / (2 * M_PI), zeta,
                             l1.real(), l1.imag());
    if (!model) continue;
    Eigen::VectorXd full = model->dofs.expand(phi);
    double largest = 0;  // scale to unit largest translation for viewing
    for (Eigen::Index n = 0; n < model->mesh.node_count(); ++n)
      for (std::size_t c2 = 0; c2 < model->components.size(); ++c2)
        if (model->components[c2] == "u" || model->components[c2] == "v" || model->components[c2] == "w")
          largest = std::max(largest, std::abs(full[n * model->components.size() + c2]));
    if (largest > 0) full /= largest;
    fields.push_back({"mode_" + std::to_string(k + 1), full});
  }
  record.checkpoint(model ? "writing modes.vtu and results.json" : "writing results.json");
  const std::string vtu = (std::filesystem::path(args.out) / "modes.vtu").string();
  if (model)
    record.write_via_temporary("modes.vtu", [&](const std::filesystem::path& temporary) {
      ssmkit::fem::write_vtu(temporary.string(), model->mesh, model->components, fields);
    });
  else
    progress("a user's model has no mesh: modes.vtu (the mode shapes) skipped");
  nlohmann::json results = {
      {"config", args.config},
      {"overrides", args.overrides},
      {"element", source.element()},
      {"element_variant", model ? model->config.element_variant : ""},
      {"dof", s.dof()},
      {"eigenvalues", eigenvalues},
      {"natural_frequencies_rad_s", omegas},
      {"damping_ratios", zetas},
      {"assembly_time_s", source.setup_seconds()},
      {"eigen_time_s", eigen_seconds},
      {"stiffness_factorization", factorization},
      {"peak_rss_mb", peak_rss_mb()},
      {"nonlinear_force_bytes_per_dof", s.force ? static_cast<double>(s.force->memory_bytes()) / s.dof() : 0.0},
      {"eigen_summary",
       {{"converged", eig.summary.converged},
        {"converged_count", eig.summary.converged_count},
        {"solves", eig.summary.solves},
        {"max_relative_residual", eig.summary.max_relative_residual},
        {"accurate", eig.summary.converged && eig.summary.max_relative_residual <= 1e-6},
        {"message", eig.summary.message}}},
  };
  if (model)
    results["mode_shapes"] = {{"file", "modes.vtu"}, {"fields", "mode_1 .. mode_" + std::to_string(modes)},
                              {"scaling", "unit largest translation"}};
  record.write("results.json", results.dump(2) + "\n");
  progress(model ? fmt::format("wrote {}/results.json and {}", args.out, vtu) : fmt::format("wrote {}/results.json", args.out));
  if (!eig.summary.converged) throw std::runtime_error("eigen solver did not converge: " + eig.summary.message);
}

void setup_modes(CLI::App& app) {
  auto args = std::make_shared<ModesArguments>();
  auto* cmd = app.add_subcommand("modes", "slowest eigenpairs of a finite-element model (table, results.json, modes.vtu)");
  cmd->add_option("config", args->config, "model YAML, e.g. data/configs/ssmtool-vonkarman-beam.yaml, or a user's model (model: M, K, C files)")->required();
  cmd->add_option("--set", args->overrides, "override a config key, e.g. --set mesh.elements=35000 (repeatable)");
  cmd->add_option("--count", args->count, "number of modes (default 10)");
  cmd->add_option("--out", args->out, "output directory (default ssmkit-modes)");
  cmd->callback([args] { run_modes(*args); });
}

const bool registered = ssmkit::cli::register_command({"modes", "eigenfrequencies of a finite-element model", &setup_modes});

}  // namespace
