// The quadrature-point ForceComposer of VonKarmanForce (von_karman_force.hpp, make_composer).
#pragma once

#include <ssmkit/core/force_composer.hpp>

#include <memory>

namespace ssmkit::fem {

class VonKarmanForce;

/// The composer refers to `force`, which must outlive it.
std::unique_ptr<ForceComposer> make_von_karman_composer(const VonKarmanForce& force);

}  // namespace ssmkit::fem
