// The parametric stage of `ssmkit ssm` (ssm_parametric.hpp).
#include "ssm_parametric.hpp"

#include "report_values.hpp"

#include <ssmkit/core/error.hpp>
#include <ssmkit/fem/model_io.hpp>

#include <fmt/format.h>

#include <filesystem>
#include <vector>

namespace ssmkit::cli {

namespace {

void write_rows(OutputRecord& record, const std::string& name, const std::string& header, const std::vector<std::vector<double>>& rows) {
  record.write(name, [&](std::ostream& out) {
    out << header << '\n';
    for (const auto& r : rows) {
      for (std::size_t i = 0; i < r.size(); ++i) out << (i ? "," : "") << fmt::format("{:.12g}", r[i]);
      out << '\n';
    }
  });
}

}  // namespace

Eigen::SparseMatrix<double> parametric_stiffness(const SsmJobConfig& config, const MechanicalSystem& system, const std::string& config_path) {
  const auto& p = config.forcing.parametric;
  const std::string key = config_path + ": ssm.forcing.parametric";
  const Eigen::Index n = system.dof();
  if (!p.matrix.empty()) {
    std::filesystem::path path(p.matrix);
    if (path.is_relative()) path = std::filesystem::path(config_path).parent_path() / path;
    Eigen::SparseMatrix<double> k = fem::read_matrix_market(path.string());
    ssm::PeriodicStiffness{k, config.forcing.eps, 1}.validate(n, key);
    return k;
  }
  if (p.dof >= 0) return ssm::point_stiffness(n, p.dof, p.stiffness, key);
  const int a = index_of_name(system.actuator_names, p.axial_load, key + ".axial_load", "an actuator");
  return ssm::geometric_stiffness(system, system.actuators.col(a), key + ".axial_load (" + p.axial_load + ")");
}

void run_parametric_stage(const SsmJobConfig& config, const std::string& config_path, const MechanicalSystem& system,
                          const ssm::StudySpectrum& spectrum, const ssm::SsmStudy& study, int output_row, double scale,
                          OutputRecord& record, nlohmann::json& results, const Progress& say) {
  const auto& f = config.forcing;
  ssm::ParametricStudyOptions o;
  o.stiffness = parametric_stiffness(config, system, config_path);
  o.source = !f.parametric.matrix.empty() ? "matrix" : f.parametric.dof >= 0 ? "dof" : "axial_load";
  o.eps = f.eps;
  o.orders.clear();
  for (int order : config.orders)
    if (order >= 2) o.orders.push_back(order);
  o.output_row = output_row;
  o.omega_low = f.omega_low;
  o.omega_high = f.omega_high;
  o.nodes = f.parametric.nodes;
  o.nonautonomous_order = f.nonautonomous_order;
  o.tongue_points = f.parametric.tongue_points;
  o.scale = scale;
  o.full_model = config.validation.frequencies > 0;
  o.where = config_path + ": ssm.forcing";
  o.progress = say;
  const ssm::ParametricStudy ps = ssm::study_parametric(system, spectrum, study, o);
  merge(results, ps.to_json());
  std::vector<std::vector<double>> tongue, branches, validation;
  for (std::size_t k = 0; k < ps.tongue.size(); ++k) tongue.push_back({ps.tongue[k].omega, ps.tongue[k].eps, ps.tongue_leading_order[k]});
  write_rows(record, "parametric_tongue.csv", "omega_rad_s,eps_boundary,eps_boundary_leading_order", tongue);
  for (const auto& b : ps.branches)
    branches.push_back({static_cast<double>(b.order), static_cast<double>(b.branch), b.omega, b.amplitude, b.rho, b.stable ? 1.0 : 0.0,
                        b.trivial ? 1.0 : 0.0});
  write_rows(record, "parametric_branches.csv", "order,branch,omega_rad_s,amplitude,rho,stable,trivial", branches);
  if (!ps.orbit_checks.empty()) {
    std::string header = "omega_rad_s,stable_rom,stable_full,amplitude_full,periodicity_defect";
    for (int order : ps.orders) header += fmt::format(",amplitude_rom_o{},relative_error_o{}", order, order);
    for (const auto& c : ps.orbit_checks) {
      std::vector<double> r{c.omega, c.stable_rom ? 1.0 : 0.0, c.stable_full ? 1.0 : 0.0, c.amplitude_full, c.periodicity_defect};
      for (std::size_t k = 0; k < c.amplitude_rom.size(); ++k) r.insert(r.end(), {c.amplitude_rom[k], c.relative_error[k]});
      validation.push_back(std::move(r));
    }
    write_rows(record, "parametric_validation.csv", header, validation);
  }
  for (const auto& t : ps.trivial_checks)
    say(fmt::format("parametric: trivial response at Omega = {:.6g} rad/s: exponent ROM {:.4e} 1/s, full model {:.4e} 1/s ({})", t.omega,
                    t.exponent_rom, t.exponent_full, t.inside ? "inside the tongue: grows" : "outside: decays"));
  for (const auto& c : ps.orbit_checks)
    say(fmt::format("parametric: orbit at Omega = {:.6g} rad/s ({}): full {:.6g} (defect {:.1e}), ROM top order {:.6g}, error {:.2e}",
                    c.omega, c.stable_rom ? "stable" : "unstable", c.amplitude_full, c.periodicity_defect,
                    c.amplitude_rom.empty() ? 0.0 : c.amplitude_rom.back(), c.relative_error.empty() ? 0.0 : c.relative_error.back()));
}

}  // namespace ssmkit::cli
