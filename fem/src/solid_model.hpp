// build_model for element: solid (model.hpp, model_config.hpp): mesh (a box, or a Gmsh file),
// Dirichlet conditions on mesh groups, assembly, damping, loads and outputs (private header).
#pragma once

#include <ssmkit/fem/model.hpp>

namespace ssmkit::fem::detail {

FemModel build_solid_model(const ModelConfig& config, const BuildOptions& options);

}  // namespace ssmkit::fem::detail
