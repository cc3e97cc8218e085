// The control study's results as JSON and CSV (study.hpp): the one place that names the keys of
// `ssmkit control`'s results.json for the law, the ROMs and the sweep, and its CSV columns.
#include <ssmkit/control/study.hpp>

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include <cmath>
#include <limits>

namespace ssmkit::control {
namespace {

using nlohmann::json;

std::vector<double> values(const Eigen::VectorXd& v) { return {v.data(), v.data() + v.size()}; }

json design_json(const TrackingDesign& d, const PeriodicFeedbackLaw& law) {
  const auto& s = d.fit.summary;
  json coefficients = json::object();
  for (int k = 0; k < law.parameter_count(); ++k) coefficients[law.coefficient_name(k)] = d.fit.coefficients[k];
  json j = {{"status", d.status},
            {"message", d.message},
            {"fit",
             {{"converged", s.converged}, {"message", s.message}, {"termination", s.termination}, {"iterations", s.iterations},
              {"rom_relative_rmse", s.relative_rmse}, {"periodicity_defect", s.periodicity_defect}, {"max_control", s.max_control},
              {"rms_control", s.rms_control}, {"effort_within_bound", s.effort_within_bound}, {"orbit_stable", s.stable},
              {"max_floquet_modulus", s.max_floquet_modulus}, {"seconds", d.fit_seconds}}},
            {"coefficients", d.fitted ? json(values(d.fit.coefficients)) : json(nullptr)},
            {"coefficients_by_name", d.fitted ? coefficients : json(nullptr)},
            {"orbit_start", values(d.fit.initial_state)}};
  const ClosedLoopSummary& run = d.run.summary;
  if (d.fitted)
    j["full_model"] = {{"success", run.success}, {"diverged", run.diverged}, {"message", run.message}, {"reached_time", run.reached_time},
                       {"steps", run.steps}, {"factorizations", run.factorizations}, {"seconds", d.check_seconds}};
  const LoopPerformance& p = d.performance;
  if (d.checked)
    j["full_model"].update({{"rmse", p.rmse}, {"relative_rmse", p.relative_rmse}, {"max_error", p.max_error},
                            {"peak_control", p.peak_control},
                            {"settling_time", std::isfinite(p.settling_time) ? json(p.settling_time) : json(nullptr)}});
  return j;
}

json work_json(const ShiftedSolverStats& w) {
  return {{"factorizations", w.factorizations}, {"solves", w.solves}, {"rhs_columns", w.rhs_columns},
          {"factor_work_s", w.factor_seconds}, {"solve_work_s", w.solve_seconds}};
}

std::string number(double x) { return std::isnan(x) ? std::string("nan") : fmt::format("{:.10g}", x); }

}  // namespace

std::string TrackingDesign::to_json(const PeriodicFeedbackLaw& law) const { return design_json(*this, law).dump(); }

std::string TrackingLaw::to_json() const {
  json names = json::array();
  for (int k = 0; k < law.parameter_count(); ++k) names.push_back(law.coefficient_name(k));
  json j;
  j["master_frequency_rad_s"] = master_frequency;
  j["omega_rad_s"] = omega;
  j["law"] = {{"coefficients", law.parameter_count()}, {"taylor_order", taylor_order}, {"harmonics", harmonics},
              {"outputs", law.outputs}, {"velocity_gain", gain}, {"velocity_gain_index", gain_index},
              {"damping_ratio", damping_ratio}, {"fixed_coefficients", fixed}};
  j["coefficient_names"] = names;
  return j.dump();
}

std::string TrackingRoms::to_json() const {
  json j;
  j["solver"] = {{"ssm", work_json(ssm_work)}, {"eps_part", work_json(eps_work)}};
  j["ssm_rom"] = ssm_rom_name;
  j["parametric_order"] = ssm.parametric_order();
  j["timings"] = {{"linear_rom_s", linear_seconds}, {"ssm_rom_s", ssm_seconds}};
  return j.dump();
}

std::string TrackingSweep::to_json(const PeriodicFeedbackLaw& law) const {
  json amplitudes = json::array(), cases_json = json::array(), rmse_ssm = json::array(), rmse_lin = json::array();
  json coefficients = json::array(), fit_times = json::array(), check_times = json::array();
  const auto rmse = [](const TrackingDesign& d) { return d.checked ? json(d.performance.relative_rmse) : json(nullptr); };
  for (const TrackingCase& c : cases) {
    const json ssm = design_json(c.ssm, law), linear = design_json(c.linear, law);
    amplitudes.push_back(c.amplitude);
    cases_json.push_back({{"reference_amplitude", c.amplitude}, {"ssm", ssm}, {"linear", linear}});
    rmse_ssm.push_back(rmse(c.ssm));
    rmse_lin.push_back(rmse(c.linear));
    coefficients.push_back({{"ssm", ssm["coefficients"]}, {"linear", linear["coefficients"]}});
    fit_times.push_back({{"ssm", c.ssm.fit_seconds}, {"linear", c.linear.fit_seconds}});
    check_times.push_back({{"ssm", c.ssm.check_seconds}, {"linear", c.linear.check_seconds}});
  }
  json j;
  j["reference_amplitude"] = amplitudes;
  j["rmse_rel_ssm"] = rmse_ssm;
  j["rmse_rel_linear"] = rmse_lin;
  j["control_coefficients"] = coefficients;
  j["cases"] = cases_json;
  j["timings"] = {{"fits_s", fit_times}, {"checks_s", check_times}};
  return j.dump();
}

std::string TrackingSweep::sweep_csv() const {
  std::string csv = "reference_amplitude,rmse_rel_ssm,rmse_rel_linear,peak_control_ssm,peak_control_linear,rom_rmse_rel_ssm,"
                    "rom_rmse_rel_linear,checked_ssm,checked_linear\n";
  const double nan = std::numeric_limits<double>::quiet_NaN();
  for (const TrackingCase& c : cases) {
    const TrackingDesign &s = c.ssm, &l = c.linear;
    const double row[] = {c.amplitude,
                          s.checked ? s.performance.relative_rmse : nan,
                          l.checked ? l.performance.relative_rmse : nan,
                          s.checked ? s.performance.peak_control : nan,
                          l.checked ? l.performance.peak_control : nan,
                          s.fitted ? s.fit.summary.relative_rmse : nan,
                          l.fitted ? l.fit.summary.relative_rmse : nan,
                          s.checked ? 1.0 : 0.0,
                          l.checked ? 1.0 : 0.0};
    for (std::size_t k = 0; k < std::size(row); ++k) {
      if (k) csv += ',';
      csv += number(row[k]);
    }
    csv += '\n';
  }
  return csv;
}

std::string TrackingSweep::tracking_csv() const {
  std::string csv = "t,reference,y_ssm,y_linear,u_ssm,u_linear\n";
  if (cases.empty()) return csv;
  const TrackingCase& top = cases.back();
  const TrackingDesign* designs[] = {&top.ssm, &top.linear};
  const PeriodicReference reference(omega, 0.0, Eigen::VectorXd::Constant(1, top.amplitude), Eigen::VectorXd::Zero(1));
  // The longer run's times (a run that stopped early has fewer rows: nan after its end).
  Eigen::Index rows = 0;
  const Eigen::VectorXd* times = nullptr;
  for (const TrackingDesign* d : designs)
    if (d->run.times.size() > rows) rows = d->run.times.size(), times = &d->run.times;
  for (Eigen::Index k = 0; times && k < rows; ++k) {
    const double t = (*times)[k];
    csv += fmt::format("{:.10g},{:.10g}", t, reference.value(t));
    for (int col = 0; col < 2; ++col)
      for (const TrackingDesign* d : designs) {
        const auto& m = col == 0 ? d->run.observed : d->run.control;
        csv += k < m.cols() && m.rows() > 0 ? fmt::format(",{:.10g}", m(0, k)) : std::string(",nan");
      }
    csv += "\n";
  }
  return csv;
}

}  // namespace ssmkit::control
