// Periodic tracking control designed on a system's SSM from Python: the stages of `ssmkit control`
// as library calls (control/study.hpp), the results as numpy (control_run.cpp binds them).
#pragma once

#include <ssmkit/control/study.hpp>
#include <ssmkit/core/mechanical_system.hpp>
#include <ssmkit/ssm/study.hpp>

#include <pybind11/pybind11.h>

#include <functional>
#include <memory>
#include <string>
#include <vector>

namespace ssmkit::python {

namespace py = pybind11;

/// The keys of a config's `control:` section (apps/ssmkit/control_config.hpp) as the options of
/// control::tracking_study, outputs and the actuator by index; bound to Python as ControlArguments
/// with the flat names of control_study's keywords (master_modes 1-based there).
using ControlArguments = control::TrackingStudyOptions;

/// The study with the system it refers to.
struct ControlRun {
  std::shared_ptr<const MechanicalSystem> system;
  std::unique_ptr<control::TrackingStudy> study;
  std::vector<std::string> json;  ///< each stage's to_json(), in order
};

/// Runs the stages with the GIL released; `checkpoint` is called at each stage boundary (it may throw).
std::shared_ptr<ControlRun> run_control_study(std::shared_ptr<const MechanicalSystem> system, ControlArguments arguments,
                                              const std::function<void(const std::string&)>& checkpoint);

/// The classes ControlArguments and ControlRun.
void bind_control(py::module_& m);

}  // namespace ssmkit::python
