// The quadrature-point ForceComposer of SolidForce (solid_force.hpp, make_composer).
#pragma once

#include <ssmkit/core/force_composer.hpp>

#include <memory>

namespace ssmkit::fem {

class SolidForce;

/// The composer refers to `force`, which must outlive it.
std::unique_ptr<ForceComposer> make_solid_composer(const SolidForce& force);

}  // namespace ssmkit::fem
