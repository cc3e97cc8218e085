// Private: the study's superharmonic resonance (study.hpp StudyForcing::superharmonic; superharmonic.hpp).
#pragma once

#include <ssmkit/ssm/study.hpp>

#include <vector>

namespace ssmkit::ssm::detail {

/// The model at the SSM's order on the range, its response curve, the peak and the SSM's residual there, into r.
void superharmonic_reduced_dynamics(const SsmStudy& study, const ReducedDynamicsOptions& options, ReducedDynamicsStudy& r);

/// Converged full-model orbits (shooting from the ROM's state) at the peak and on both sides of it (where harmonic k
/// is half the peak's), options.frequencies of them.
std::vector<FullModelCheck::SuperharmonicSteadyState> superharmonic_steady_states(const MechanicalSystem& system, const SsmStudy& study,
                                                                                   const ReducedDynamicsStudy& reduced,
                                                                                   const FullModelCheckOptions& options);

}  // namespace ssmkit::ssm::detail
