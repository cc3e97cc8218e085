// The pieces the model builder needs for a von Kármán plate: the shell-triangle element
// factory and the fixed DOF of a named boundary condition on a rectangle mesh.
#pragma once

#include <ssmkit/fem/assembly.hpp>
#include <ssmkit/fem/material.hpp>
#include <ssmkit/fem/plate_mesh.hpp>
#include <ssmkit/fem/shell_triangle.hpp>
#include <ssmkit/fem/yafec_shell_triangle.hpp>

#include <string>
#include <vector>

namespace ssmkit::fem {

/// ElementFactory for assemble(): a ShellTriangle per mesh triangle. Validates material and
/// options once, here.
ElementFactory shell_triangle_factory(const Material& material, const ShellTriangleOptions& options);
/// The same for SSMTool's element (YafecShellTriangle), thickness in m, > 0.
ElementFactory yafec_shell_triangle_factory(const Material& material, double thickness);

/// Plate boundary condition names: "simply-supported" (u, v, w fixed on every boundary node:
/// immovable edges, rotations free, SSMTool's SSSS), "clamped" (all six DOF of every boundary
/// node), "free" (nothing fixed).
std::vector<std::string> plate_boundary_names();

/// Full DOF indices (node * 6 + component) fixed by `boundary`; throws ssmkit::Error naming
/// `key` for an unknown name.
std::vector<Eigen::Index> plate_fixed_dofs(const RectangleMesh& mesh, const std::string& boundary,
                                           const std::string& key = "boundary");

}  // namespace ssmkit::fem
