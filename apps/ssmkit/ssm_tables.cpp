// The CSV tables of `ssmkit ssm` (ssm_tables.hpp).
#include "ssm_tables.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <map>

namespace ssmkit::cli {
namespace {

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
  record.write_csv("backbone.csv", "amplitude,frequency_rad_s,damping,rho", top);
  record.write_csv("backbone_by_order.csv", "order,amplitude,frequency_rad_s,damping,rho", all);
  record.write_csv("invariance_residual.csv", "order,rho,amplitude,relative_residual", residuals);
  if (!frc_top.empty()) {
    record.write_csv("frc.csv", "omega_rad_s,amplitude,stable,branch,rho" + hc, frc_top);
    record.write_csv("frc_by_order.csv", "order,omega_rad_s,amplitude,stable,branch,rho" + hc, frc_all);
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
    record.write_csv("backbone.csv", "frequency_rad_s,amplitude,branch" + columns("backbone"), bb_top);
    record.write_csv("backbone_by_order.csv", "order,frequency_rad_s,amplitude,branch" + columns("backbone"), bb_all);
  }
  if (!frc_top.empty()) {
    record.write_csv("frc.csv", "omega_rad_s,amplitude,stable,branch" + columns("frc"), frc_top);
    record.write_csv("frc_by_order.csv", "order,omega_rad_s,amplitude,stable,branch" + columns("frc"), frc_all);
    record.write_csv("bifurcations.csv", "order,type,omega_rad_s,amplitude,branch", bif);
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
  for (const auto& [k, r] : rows) record.write_csv(fmt::format("amplitude_curve_{}.csv", k), headers[k], r);
}

}  // namespace

void write_reduced_dynamics_tables(OutputRecord& record, const ssm::ReducedDynamicsStudy& rd, const std::vector<std::string>& output_names) {
  if (rd.polar) write_reduced_dynamics_csv(record, rd, output_names);
  if (rd.multimode) write_multimode_csv(record, rd);
  write_amplitude_curves_csv(record, rd, output_names);
  if (rd.superharmonic) {
    std::vector<std::vector<double>> rows;
    for (const auto& p : rd.superharmonic->points) rows.push_back({p.omega, p.harmonic, p.amplitude, p.q, p.stable ? 1.0 : 0.0});
    record.write_csv("superharmonic.csv", fmt::format("omega_rad_s,harmonic_{},amplitude,q,stable", rd.superharmonic->k), rows);
  }
}

void write_validation_tables(OutputRecord& record, const ssm::FullModelCheck& check, int output_row, const std::string& output_name) {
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
    record.write_csv("validation.csv", header, rows);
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
    record.write_csv("validation.csv", header, rows);
  }
  if (!check.superharmonic.empty()) {
    std::vector<std::vector<double>> rows;
    for (const auto& c : check.superharmonic)
      rows.push_back({c.omega, c.harmonic_rom, c.harmonic_full, c.relative_error, c.periodicity_defect, c.converged ? 1.0 : 0.0});
    record.write_csv("superharmonic_validation.csv", "omega_rad_s,harmonic_rom,harmonic_full,relative_error,periodicity_defect,converged", rows);
  }
  if (check.free_decay) {
    const auto& d = *check.free_decay;
    std::vector<std::vector<double>> rows;
    for (Eigen::Index k = 0; k < d.times.size(); ++k) rows.push_back({d.times(k), d.full(k), d.rom(k)});
    record.write_csv("free_decay.csv", "t," + output_name + "_full," + output_name + "_rom", rows);
  }
}

}  // namespace ssmkit::cli
