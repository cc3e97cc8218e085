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

std::shared_ptr<ControlRun> run_control_study(std::shared_ptr<const MechanicalSystem> system, const ControlArguments& a,
                                              const std::function<void(const std::string&)>& checkpoint) {
  auto run = std::make_shared<ControlRun>();
  run->system = std::move(system);
  const MechanicalSystem& sys = *run->system;
  const std::string where = "control_study";
  const py::gil_scoped_release release;
  control::TrackingPortsOptions po;
  po.actuator = a.actuator;
  po.feedback_displacements = a.feedback_displacements;
  po.feedback_velocities = a.feedback_velocities;
  po.tracked = a.tracked;
  po.where = where;
  run->ports = control::tracking_ports(sys, po);

  checkpoint("the spectrum");
  ssm::SpectrumForOrderOptions so;
  so.order = a.ssm_order;
  so.count = a.modes;
  so.master_modes.clear();
  for (int m : a.master_modes) so.master_modes.push_back(m - 1);
  so.where = where;
  run->spectrum = ssm::spectrum_for_order(sys, so);

  checkpoint("the SSM");
  ssm::MechanicalSsmOptions mo;
  mo.order = a.ssm_order;
  mo.threads = a.threads;
  run->ssm = ssm::study_ssm(sys, run->spectrum, mo);

  control::TrackingLawOptions lo;
  lo.frequency = a.law_frequency;
  lo.taylor_order = a.taylor_order;
  lo.harmonics = a.harmonics;
  lo.fit_gains = a.fit_gains;
  lo.gain_regularization = a.gain_regularization;
  lo.damping_ratio = a.damping_ratio;
  lo.where = where;
  run->law = control::tracking_law(run->spectrum, run->ports, lo);

  checkpoint("the reduced models");
  control::TrackingRomsOptions ro;
  ro.parametric_order = a.parametric_order;
  run->roms = control::tracking_roms(run->spectrum, run->ssm, *run->law, run->ports, ro);

  control::TrackingSweepOptions wo;
  wo.amplitudes = a.amplitudes;
  wo.fit = a.fit;
  wo.check = a.check;
  wo.check.where = where + ": check";
  wo.where = where;
  wo.checkpoint = checkpoint;
  run->sweep = control::sweep_tracking(sys, run->ports, *run->law, *run->roms, wo);
  run->json = {run->law->to_json(), run->roms->to_json(), run->sweep.to_json(run->law->law)};
  return run;
}

void bind_control(py::module_& m) {
  using A = ControlArguments;
  py::class_<A>(m, "ControlArguments")
      .def(py::init<>())
      .def_readwrite("actuator", &A::actuator)
      .def_readwrite("feedback_displacements", &A::feedback_displacements)
      .def_readwrite("feedback_velocities", &A::feedback_velocities)
      .def_readwrite("tracked", &A::tracked)
      .def_readwrite("master_modes", &A::master_modes)
      .def_readwrite("ssm_order", &A::ssm_order)
      .def_readwrite("parametric_order", &A::parametric_order)
      .def_readwrite("modes", &A::modes)
      .def_readwrite("threads", &A::threads)
      .def_readwrite("damping_ratio", &A::damping_ratio)
      .def_readwrite("law_frequency", &A::law_frequency)
      .def_readwrite("taylor_order", &A::taylor_order)
      .def_readwrite("harmonics", &A::harmonics)
      .def_readwrite("fit_gains", &A::fit_gains)
      .def_readwrite("gain_regularization", &A::gain_regularization)
      .def_readwrite("amplitudes", &A::amplitudes)
      .def_property("fit_steps_per_period", [](const A& a) { return a.fit.steps_per_period; }, [](A& a, int v) { a.fit.steps_per_period = v; })
      .def_property("fit_periodicity_weight", [](const A& a) { return a.fit.periodicity_weight; },
                    [](A& a, double v) { a.fit.periodicity_weight = v; })
      .def_property("fit_effort_bound", [](const A& a) { return a.fit.effort_bound; }, [](A& a, double v) { a.fit.effort_bound = v; })
      .def_property("fit_effort_weight", [](const A& a) { return a.fit.effort_weight; }, [](A& a, double v) { a.fit.effort_weight = v; })
      .def_property("fit_max_iterations", [](const A& a) { return a.fit.max_iterations; }, [](A& a, int v) { a.fit.max_iterations = v; })
      .def_property("check_periods", [](const A& a) { return a.check.periods; }, [](A& a, int v) { a.check.periods = v; })
      .def_property("check_measure_periods", [](const A& a) { return a.check.measure_periods; },
                    [](A& a, int v) { a.check.measure_periods = v; })
      .def_property("check_samples_per_period", [](const A& a) { return a.check.samples_per_period; },
                    [](A& a, int v) { a.check.samples_per_period = v; })
      .def_property("check_relative_tolerance", [](const A& a) { return a.check.relative_tolerance; },
                    [](A& a, double v) { a.check.relative_tolerance = v; })
      .def_property("check_divergence_bound", [](const A& a) { return a.check.divergence_bound; },
                    [](A& a, double v) { a.check.divergence_bound = v; });

  py::class_<ControlRun, std::shared_ptr<ControlRun>>(m, "ControlRun")
      .def_readonly("json", &ControlRun::json)
      .def_property_readonly("dof", [](const ControlRun& r) { return r.system->dof(); })
      .def_property_readonly("nnz", [](const ControlRun& r) { return r.system->K.nonZeros(); })
      .def_property_readonly("spectrum_seconds", [](const ControlRun& r) { return r.spectrum.seconds; })
      .def_property_readonly("ssm_seconds", [](const ControlRun& r) { return r.ssm.seconds; })
      .def_property_readonly("omega", [](const ControlRun& r) { return r.sweep.omega; })
      .def_property_readonly("actuator", [](const ControlRun& r) { return r.ports.actuator; })
      .def_property_readonly("cases", [](py::object self) {
        const ControlRun& r = self.cast<const ControlRun&>();
        py::list cases;
        for (const control::TrackingCase& c : r.sweep.cases) {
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
        const auto& c = r.sweep.cases;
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
