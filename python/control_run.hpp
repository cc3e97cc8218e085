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

/// The keys of a config's `control:` section (apps/ssmkit/control_config.hpp), outputs and the
/// actuator by index.
struct ControlArguments {
  int actuator = 0;                          ///< column of the system's loads: the law's input
  std::vector<int> feedback_displacements;   ///< output rows whose displacements the law reads
  std::vector<int> feedback_velocities;      ///< output rows whose velocities it reads
  int tracked = 0;                           ///< the output row that tracks A cos(Omega t)
  std::vector<int> master_modes{1};          ///< 1-based
  int ssm_order = 5;
  int parametric_order = 3;
  int modes = 10;
  int threads = 0;
  double damping_ratio = 0.05;
  double law_frequency = 1.0;                ///< the law's and the reference's Omega / w_1
  int taylor_order = 1;
  std::vector<int> harmonics{0, 1};
  bool fit_gains = false;
  double gain_regularization = 0.01;
  std::vector<double> amplitudes{1e-3};
  control::TrackingFitOptions fit;
  control::TrackingCheckOptions check;       ///< periods, measure_periods, samples_per_period, relative_tolerance, divergence_bound
};

/// The stages' results, kept together (the ROMs refer to the study's builder, the builder to the
/// system and the spectrum).
struct ControlRun {
  std::shared_ptr<const MechanicalSystem> system;
  control::TrackingPorts ports;
  ssm::StudySpectrum spectrum;
  ssm::SsmStudy ssm;
  std::optional<control::TrackingLaw> law;
  std::optional<control::TrackingRoms> roms;
  control::TrackingSweep sweep;
  std::vector<std::string> json;  ///< each stage's to_json(), in order
};

/// Runs the stages with the GIL released; `checkpoint` is called at each stage boundary (it may throw).
std::shared_ptr<ControlRun> run_control_study(std::shared_ptr<const MechanicalSystem> system, const ControlArguments& arguments,
                                              const std::function<void(const std::string&)>& checkpoint);

/// The classes ControlArguments and ControlRun.
void bind_control(py::module_& m);

}  // namespace ssmkit::python
