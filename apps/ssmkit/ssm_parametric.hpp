// `ssmkit ssm` with ssm.forcing.type = parametric (ssm_config.hpp): K_p from the config, the parametric stage of
// the study (ssm/study_parametric.hpp), its results.json keys and CSV files.
#pragma once

#include "output_files.hpp"
#include "ssm_config.hpp"
#include "ssm_setup.hpp"

#include <ssmkit/ssm/study_parametric.hpp>

#include <nlohmann/json.hpp>

#include <Eigen/SparseCore>

#include <string>

namespace ssmkit::cli {

/// K_p of ssm.forcing.parametric over the system's free DOF: a Matrix Market file (relative to the config's folder), a
/// point stiffness at a DOF, or the geometric stiffness of an actuator's static load. Throws ssmkit::Error naming the key.
Eigen::SparseMatrix<double> parametric_stiffness(const SsmJobConfig& config, const MechanicalSystem& system, const std::string& config_path);

/// Runs study_parametric (amplitude scale: `scale` in |w|, 0 for its default), merges its keys into `results` and writes
/// parametric_tongue.csv, parametric_branches.csv and (with the full-model checks) parametric_validation.csv.
void run_parametric_stage(const SsmJobConfig& config, const std::string& config_path, const MechanicalSystem& system,
                          const ssm::StudySpectrum& spectrum, const ssm::SsmStudy& study, int output_row, double scale,
                          OutputRecord& record, nlohmann::json& results, const Progress& say);

}  // namespace ssmkit::cli
