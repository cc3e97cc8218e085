// `ssmkit control CONFIG [--set k=v ...] [--out DIR]` and `ssmkit run [--out DIR]` (the embedded
// default, data/configs/vonkarman-beam-control.yaml): periodic tracking control of a finite-element
// structure designed on its SSM ROM and, as the baseline, on the linear modal ROM of the same
// dimension, each design checked on the full model. The job parses the config and calls the
// stages of ssmkit/ssm/study.hpp and ssmkit/control/study.hpp:
//   model -> slow spectrum -> autonomous SSM -> the law (velocity gain by the modal formula) ->
//   the two ROMs -> per reference amplitude: the fit on each ROM -> the full model in closed loop
//   from rest (CVODE) -> tracking RMSE after the transient ->
//   summary table, results.json, sweep.csv, tracking.csv (largest amplitude), PNG plots.
// A fit that does not converge, a full-model loop that diverges or fails is reported as such
// (status, message) and its numbers are not printed as results (null in results.json).
#pragma once

#include <nlohmann/json.hpp>

#include <iosfwd>
#include <string>
#include <vector>

namespace ssmkit::cli {

struct ControlJobArguments {
  std::string config;  ///< a YAML file; empty: the embedded default
  std::vector<std::string> overrides;
  std::string out = "ssmkit-control";
  bool plots = true;
};

/// The embedded default config (the text of data/configs/vonkarman-beam-control.yaml).
const char* default_control_config();

/// Runs the job; progress on `log`, the summary table on `table`; returns results.json's content (also written).
nlohmann::json run_control_job(const ControlJobArguments& args, std::ostream& log, std::ostream& table);

}  // namespace ssmkit::cli
