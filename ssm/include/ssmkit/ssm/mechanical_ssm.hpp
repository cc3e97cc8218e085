// Spectral submanifolds of large second-order systems M x'' + C x' + K x + f(x) = eps g(Omega t)
// (docs/ARCHITECTURE.md, Autonomous SSM): everything of the large-scale SSM in one include, one
// header a concern:
//   mechanical_ssm_options.hpp   MechanicalSsmOptions (order, style, tolerances, budget, threads)
//   mechanical_ssm_result.hpp    MechanicalSsm (the coefficient tables), OrderStatistics, ShiftReport,
//                                SsmMemoryEstimate
//   mechanical_resonance.hpp     MechanicalResonanceReport, check_mechanical_resonance
//   mechanical_forcing.hpp       PeriodicLoad, ParametricForcing and the O(eps) parts (ForcedPart,
//                                ParametricPart, ForcedExpansion)
//   mechanical_ssm_builder.hpp   MechanicalSsmBuilder (the recursion and its equations)
#pragma once

#include <ssmkit/ssm/mechanical_forcing.hpp>
#include <ssmkit/ssm/mechanical_resonance.hpp>
#include <ssmkit/ssm/mechanical_ssm_builder.hpp>
#include <ssmkit/ssm/mechanical_ssm_options.hpp>
#include <ssmkit/ssm/mechanical_ssm_result.hpp>
