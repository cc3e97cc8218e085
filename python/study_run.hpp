// The SSM study of one system as the Python package runs it (ssm/study.hpp, stage by stage as
// `ssmkit ssm` does) and its results as numpy (study_run.cpp binds them: tables of the reduced
// dynamics, the SSM's coefficients as views of the study's own memory).
#pragma once

#include <ssmkit/core/mechanical_system.hpp>
#include <ssmkit/ssm/study.hpp>

#include <pybind11/pybind11.h>

#include <memory>
#include <optional>
#include <string>
#include <vector>

namespace ssmkit::python {

namespace py = pybind11;

/// The study's stages on one system, kept together: the builder refers to the system and the spectrum.
struct StudyRun {
  std::shared_ptr<const MechanicalSystem> system;
  ssm::StudySpectrum spectrum;
  ssm::SsmStudy ssm;
  std::optional<ssm::ReducedDynamicsStudy> reduced;
  std::optional<ssm::FullModelCheck> check;
  std::vector<std::string> json;  ///< each stage's to_json(), in order
};

/// What ssm_study passes on: the keys of the `ssm:` section of a config (apps/ssmkit/ssm_config.hpp).
struct StudyArguments {
  std::vector<int> master_modes{1};  ///< 1-based
  std::vector<double> master_frequency_range;  ///< rad/s [low, high]: every computed mode in it (empty: master_modes)
  std::vector<int> orders{3, 5, 7};
  int modes = 10;
  std::string style = "normal_form";
  int output = 0;                    ///< row of system.outputs
  std::optional<py::dict> forcing;   ///< {"load", "eps", "harmonic", "omega_range", "points", "nonautonomous_order"}
  int backbone_points = 60;
  double backbone_max_amplitude = 0;  ///< output amplitude; 0: the trusted domain's edge
  int check_frequencies = 3;
  int check_periods = 10;
  std::string check_method = "auto";  ///< auto | shooting | periods (FullModelCheckOptions::method)
  bool free_decay = true;
  double modulation_cycles = 5;       ///< FullModelCheckOptions::modulation_cycles
};

/// A stage boundary of a library call (it holds no GIL): Python's pending signals are handled there,
/// so that Ctrl-C raises KeyboardInterrupt (thrown on as py::error_already_set) before the next stage.
void stage_checkpoint(const std::string& next_stage);

/// Runs the stages with the GIL released (the force's Python callable takes it back per call).
std::shared_ptr<StudyRun> run_study(std::shared_ptr<const MechanicalSystem> system, const StudyArguments& arguments);

/// The class StudyRun and the module's _study_system.
void bind_study(py::module_& m);

}  // namespace ssmkit::python
