// The CSV tables of `ssmkit ssm` (ssm_job.hpp): what the study's results hold, one row per point, beside
// results.json (which holds the same values by key).
#pragma once

#include "output_files.hpp"

#include <ssmkit/ssm/study.hpp>

#include <string>
#include <vector>

namespace ssmkit::cli {

/// The reduced dynamics' tables: a 2-D normal form's backbone.csv, backbone_by_order.csv, invariance_residual.csv,
/// frc.csv and frc_by_order.csv (with the output harmonics' columns NAME_hK on the continuation paths); a 2m-D SSM's
/// backbones, forced response and bifurcations.csv; amplitude_curve_K.csv per response-vs-amplitude curve; superharmonic.csv. `output_names`: the system's output rows.
void write_reduced_dynamics_tables(OutputRecord& record, const ssm::ReducedDynamicsStudy& rd, const std::vector<std::string>& output_names);

/// The full-model check's tables: validation.csv (the forced steady states: per order and output for a 2m-D SSM; per
/// harmonic on the continuation paths), superharmonic_validation.csv and free_decay.csv (`output_name`'s row,
/// `output_row` of the system's outputs).
void write_validation_tables(OutputRecord& record, const ssm::FullModelCheck& check, int output_row, const std::string& output_name);

}  // namespace ssmkit::cli
