// Periodic tracking control from Python (control_run.hpp): the stages of `ssmkit control`
// (control/study.hpp) in its order, and the designs as numpy: coefficients, the ROM's periodic
// orbit and the full model's closed-loop series (views of the run's memory, which they keep alive).
#include "control_run.hpp"

#include "numpy_views.hpp"

#include <ssmkit/core/error.hpp>

#include <pybind11/eigen.h>
#include <pybind11/stl.h>

#include <cmath>
#include <limits>

namespace ssmkit::python {
namespace {

py::dict design_dict(const control::TrackingDesign& d, py::handle owner) {
  py::dict r;
  r["rom"] = d.rom;
  r["status"] = d.status;
  r["message"] = d.message;
  r["fitted"] = d.fitted;
  r["checked"] = d.checked;
  r["coefficients"] = d.fit.coefficients;
  r["orbit_start"] = d.fit.initial_state;
  py::dict fit;
  fit["times"] = view_of(d.fit.times, owner);
  fit["tracked"] = view_of(d.fit.tracked, owner);
  fit["control"] = view_of(d.fit.control, owner);
  fit["converged"] = d.fit.summary.converged;
  fit["rom_relative_rmse"] = d.fit.summary.relative_rmse;
  fit["periodicity_defect"] = d.fit.summary.periodicity_defect;
  r["fit"] = fit;
  py::dict full;
  full["times"] = view_of(d.run.times, owner);
  full["feedback"] = view_of(d.run.feedback, owner);
  full["observed"] = view_of(d.run.observed, owner);
  full["control"] = view_of(d.run.control, owner);
  full["success"] = d.run.summary.success;
  full["diverged"] = d.run.summary.diverged;
  if (d.checked) {
    full["rmse"] = d.performance.rmse;
    full["relative_rmse"] = d.performance.relative_rmse;
    full["max_error"] = d.performance.max_error;
    full["peak_control"] = d.performance.peak_control;
    full["settling_time"] = d.performance.settling_time;
  }
  r["full_model"] = full;
  return r;
}

}  // namespace

std::shared_ptr<ControlRun> run_control_study(std::shared_ptr<const MechanicalSystem> system, ControlArguments arguments,
                                              const std::function<void(const std::string&)>& checkpoint) {
  auto run = std::make_shared<ControlRun>();
  run->system = std::move(system);
  arguments.where = "control_study";
  arguments.checkpoint = checkpoint;
  const py::gil_scoped_release release;
  run->study = control::tracking_study(*run->system, arguments);
  run->json = run->study->json_parts();
  return run;
}

void bind_control(py::module_& m) {
  using A = ControlArguments;
  py::class_<A> c(m, "ControlArguments");
  c.def(py::init<>());
  // Each flat keyword of control_study as a property over the stage option it sets.
  const auto field = [&c]<class T>(const char* name, T& (*part)(A&)) {
    c.def_property(name, [part](A& a) { return part(a); }, [part](A& a, const T& v) { part(a) = v; });
  };
  field("actuator", +[](A& a) -> int& { return a.ports.actuator; });
  field("feedback_displacements", +[](A& a) -> std::vector<int>& { return a.ports.feedback_displacements; });
  field("feedback_velocities", +[](A& a) -> std::vector<int>& { return a.ports.feedback_velocities; });
  field("tracked", +[](A& a) -> int& { return a.ports.tracked; });
  field("ssm_order", +[](A& a) -> int& { return a.spectrum.order; });
  field("modes", +[](A& a) -> int& { return a.spectrum.count; });
  field("threads", +[](A& a) -> int& { return a.ssm.threads; });
  field("parametric_order", +[](A& a) -> int& { return a.roms.parametric_order; });
  field("damping_ratio", +[](A& a) -> double& { return a.law.damping_ratio; });
  field("law_frequency", +[](A& a) -> double& { return a.law.frequency; });
  field("taylor_order", +[](A& a) -> int& { return a.law.taylor_order; });
  field("harmonics", +[](A& a) -> std::vector<int>& { return a.law.harmonics; });
  field("fit_gains", +[](A& a) -> bool& { return a.law.fit_gains; });
  field("gain_regularization", +[](A& a) -> double& { return a.law.gain_regularization; });
  field("amplitudes", +[](A& a) -> std::vector<double>& { return a.sweep.amplitudes; });
  field("fit_steps_per_period", +[](A& a) -> int& { return a.sweep.fit.steps_per_period; });
  field("fit_periodicity_weight", +[](A& a) -> double& { return a.sweep.fit.periodicity_weight; });
  field("fit_effort_bound", +[](A& a) -> double& { return a.sweep.fit.effort_bound; });
  field("fit_effort_weight", +[](A& a) -> double& { return a.sweep.fit.effort_weight; });
  field("fit_max_iterations", +[](A& a) -> int& { return a.sweep.fit.max_iterations; });
  field("check_periods", +[](A& a) -> int& { return a.sweep.check.periods; });
  field("check_measure_periods", +[](A& a) -> int& { return a.sweep.check.measure_periods; });
  field("check_samples_per_period", +[](A& a) -> int& { return a.sweep.check.samples_per_period; });
  field("check_relative_tolerance", +[](A& a) -> double& { return a.sweep.check.relative_tolerance; });
  field("check_divergence_bound", +[](A& a) -> double& { return a.sweep.check.divergence_bound; });
  // 1-based in Python, as in the config; 0-based in the spectrum's options.
  c.def_property(
      "master_modes",
      [](const A& a) {
        std::vector<int> modes;
        for (int m : a.spectrum.master_modes) modes.push_back(m + 1);
        return modes;
      },
      [](A& a, const std::vector<int>& modes) {
        a.spectrum.master_modes.clear();
        for (int m : modes) a.spectrum.master_modes.push_back(m - 1);
      });

  py::class_<ControlRun, std::shared_ptr<ControlRun>>(m, "ControlRun")
      .def_readonly("json", &ControlRun::json)
      .def_property_readonly("dof", [](const ControlRun& r) { return r.system->dof(); })
      .def_property_readonly("nnz", [](const ControlRun& r) { return r.system->K.nonZeros(); })
      .def_property_readonly("spectrum_seconds", [](const ControlRun& r) { return r.study->spectrum.seconds; })
      .def_property_readonly("ssm_seconds", [](const ControlRun& r) { return r.study->ssm.seconds; })
      .def_property_readonly("omega", [](const ControlRun& r) { return r.study->sweep.omega; })
      .def_property_readonly("actuator", [](const ControlRun& r) { return r.study->ports.actuator; })
      .def_property_readonly("cases", [](py::object self) {
        const ControlRun& r = self.cast<const ControlRun&>();
        py::list cases;
        for (const control::TrackingCase& c : r.study->sweep.cases) {
          py::dict d;
          d["reference_amplitude"] = c.amplitude;
          d["ssm"] = design_dict(c.ssm, self);
          d["linear"] = design_dict(c.linear, self);
          cases.append(d);
        }
        return cases;
      })
      .def_property_readonly("sweep", [](const ControlRun& r) {
        // sweep.csv's columns: NaN where a design was not checked (or not fitted, for the ROM's RMSE).
        const auto& c = r.study->sweep.cases;
        const double nan = std::numeric_limits<double>::quiet_NaN();
        py::dict t;
        t["reference_amplitude"] = column(c, [](const auto& k) { return k.amplitude; });
        t["rmse_rel_ssm"] = column(c, [&](const auto& k) { return k.ssm.checked ? k.ssm.performance.relative_rmse : nan; });
        t["rmse_rel_linear"] = column(c, [&](const auto& k) { return k.linear.checked ? k.linear.performance.relative_rmse : nan; });
        t["peak_control_ssm"] = column(c, [&](const auto& k) { return k.ssm.checked ? k.ssm.performance.peak_control : nan; });
        t["peak_control_linear"] = column(c, [&](const auto& k) { return k.linear.checked ? k.linear.performance.peak_control : nan; });
        t["rom_rmse_rel_ssm"] = column(c, [&](const auto& k) { return k.ssm.fitted ? k.ssm.fit.summary.relative_rmse : nan; });
        t["rom_rmse_rel_linear"] = column(c, [&](const auto& k) { return k.linear.fitted ? k.linear.fit.summary.relative_rmse : nan; });
        t["checked_ssm"] = column(c, [](const auto& k) { return k.ssm.checked; });
        t["checked_linear"] = column(c, [](const auto& k) { return k.linear.checked; });
        return t;
      });
}

}  // namespace ssmkit::python
