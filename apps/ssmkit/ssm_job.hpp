// `ssmkit ssm CONFIG`: the large-scale SSM of a finite-element model end to end (ssmkit/ssm/study.hpp):
// model -> slow spectrum -> resonance report -> SSM to the highest order -> per reported order:
// invariance residual on the full model, backbone, forced response (polar normal form) ->
// full-model validation (CVODE: forced steady states started on the ROM's orbit, a free decay
// started on the SSM) -> results.json, CSV, PNG, VTU in the output folder.
#pragma once

#include <nlohmann/json.hpp>

#include <iosfwd>
#include <string>
#include <vector>

namespace ssmkit::cli {

struct SsmJobArguments {
  std::string config;
  std::vector<std::string> overrides;
  std::string out = "ssmkit-ssm";
  bool plots = true;
  /// MPI ranks of the MUMPS factorisations (> 1: re-launched under mpirun, mpi_launch.hpp;
  /// solver.backend auto then means mumps, and cholmod / umfpack are refused). 0: as many as
  /// mpirun started this program (1 without mpirun).
  int ranks = 0;
};

/// Runs the job; progress on `log`; returns results.json's content (also written).
nlohmann::json run_ssm_job(const SsmJobArguments& args, std::ostream& log);

}  // namespace ssmkit::cli
