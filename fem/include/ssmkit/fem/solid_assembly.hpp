// The assembler of solid meshes: SolidElement matrices -> global sparse M, K on the free DOF
// (DofMap with 3 DOF a node: u, v, w), unit body loads, and the SolidForce (solid_force.hpp). It
// owns the DOF maps, the sparsity pattern (from the node graph, so no triplet list of the size
// of all element matrices is held) and the constraints; elements only provide local physics.
#pragma once

#include <ssmkit/fem/dof_map.hpp>
#include <ssmkit/fem/material.hpp>
#include <ssmkit/fem/solid_force.hpp>
#include <ssmkit/fem/solid_mesh.hpp>

#include <Eigen/SparseCore>

#include <memory>

namespace ssmkit::fem {

struct SolidAssemblyOptions {
  /// Gauss points a direction of the force rule (solid_rule): 0 = exact for affine elements
  /// (hex20/hex27: 5, hex8: 3), fewer trade exactness of the cubic force for speed (3 is what
  /// MORFE's benchmark integrates H27 with). 0..10.
  int force_points_per_direction = 0;
  /// Also assemble the strain operator B with K = B^T B (6 rows per linear-rule point).
  bool strain_operator = false;
  void validate() const;
};

struct SolidAssembly {
  Eigen::SparseMatrix<double> M, K;      ///< free x free, symmetric, both with the node-graph pattern
  Eigen::MatrixXd body_loads;            ///< free x 3: consistent loads of a unit body force along x, y, z
  std::shared_ptr<SolidForce> force;     ///< on the free DOF
  Eigen::SparseMatrix<double> B;         ///< strain operator (when asked), else 0 x 0
  double volume = 0;                     ///< of the mesh
};

/// Assembles every element of `mesh` with `material`; fixed DOF (dofs) are eliminated. Throws
/// ssmkit::Error naming the mesh and the element for an inverted or degenerate element, and for
/// a DofMap that is not 3 DOF a node of this mesh.
SolidAssembly assemble_solid(const SolidMesh& mesh, const Material& material, const DofMap& dofs,
                             const SolidAssemblyOptions& options = {});

/// Throws ssmkit::Error when some rigid-body motion (3 translations, 3 rotations) vanishes on
/// every fixed DOF, so the boundary conditions leave K singular.
void require_solid_rigid_motion_suppressed(const SolidMesh& mesh, const DofMap& dofs);

}  // namespace ssmkit::fem
