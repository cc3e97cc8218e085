// The study's response-vs-amplitude curves (study.hpp, StudyForcing::amplitude_curves): the forced response model's
// fixed points at a fixed Omega continued in eps (docs/ARCHITECTURE.md, "Response against the forcing amplitude").
#pragma once

#include <ssmkit/ssm/study.hpp>

#include <string>

namespace ssmkit::ssm::detail {

/// Throws ssmkit::Error naming `where`.amplitude_curves[k].<field> for an Omega outside [omega_low, omega_high] (the
/// range the O(eps) part is interpolated over), eps_max <= 0, max_step <= 0, max_points < 1 or a non-finite value.
void validate_amplitude_curves(const StudyForcing& forcing, const std::string& where);

/// Every curve of options.forcing at every reported order into r.amplitude_curves, from `top` (the study's forced
/// model at the highest order) truncated per order, after the Omega-response (r.frc or r.multi_frc) is known: its
/// fixed points at the curve's Omega seed the branches the one from eps = 0 does not reach.
void amplitude_response(const MechanicalSystem& system, const ReducedDynamicsOptions& options, const ForcedDynamics& top,
                        ReducedDynamicsStudy& r);

}  // namespace ssmkit::ssm::detail
