// A finite-element model built from a ModelConfig: mesh, DOF map, assembled MechanicalSystem
// (free DOF), the von Kármán force, and the bookkeeping needed to map results back to nodes.
#pragma once

#include <ssmkit/core/mechanical_system.hpp>
#include <ssmkit/fem/assembly.hpp>
#include <ssmkit/fem/dof_map.hpp>
#include <ssmkit/fem/mesh.hpp>
#include <ssmkit/fem/model_config.hpp>
#include <ssmkit/fem/solid_force.hpp>
#include <ssmkit/fem/von_karman_force.hpp>

#include <memory>
#include <string>
#include <vector>

namespace ssmkit::fem {

struct FemModel {
  ModelConfig config;
  Mesh mesh;
  std::vector<std::string> components;     ///< per-node DOF names (u, w, theta / u, v, w, thx, thy, thz)
  DofMap dofs;
  /// Free DOF; K includes the config's springs; force = the VonKarmanForce (or SolidForce) below;
  /// strain = the free-DOF strain operator with K = B^T B (rounding; a spring is the row
  /// sqrt(k) e_dof^T after the element rows) and the Rayleigh coefficients, when the element
  /// provides B (the beam; not the plate or the solid); rayleigh for Rayleigh damping;
  /// amplitude_scale = the thickness (solid: geometry.thickness, or the mesh's smallest side).
  MechanicalSystem system;
  std::shared_ptr<VonKarmanForce> force;   ///< beams and plates; null for element solid
  Eigen::VectorXd transverse_load;         ///< free DOF, unit uniform transverse load
  double assembly_seconds = 0;
  /// element solid: the St. Venant-Kirchhoff force (also system.force); null otherwise.
  std::shared_ptr<SolidForce> solid_force;
};

struct BuildOptions {
  /// Rigid-body motions left free by the boundary conditions are always rejected (exact, cheap).
  /// This also factorises K once (CHOLMOD) to reject internal mechanisms; costs about one
  /// factorisation (seconds at 10^5 plate DOF).
  bool check_positive_definite = true;
};

/// Validates the config, meshes, assembles, applies boundary conditions, springs, damping,
/// actuators and outputs. Throws ssmkit::Error naming the config key for every bad input (node
/// not found, fixed output or spring DOF, mechanism, ...).
FemModel build_model(const ModelConfig& config, const BuildOptions& options = {});

/// A rigid translation of the whole structure along one direction (a base excitation: the supports move with it).
struct BaseTranslation {
  Eigen::VectorXd field;    ///< free DOF: r, 1 on every free DOF of the direction, 0 elsewhere
  Eigen::VectorXd inertia;  ///< free DOF: (M r) with r on every DOF, fixed ones included (the supports' mass coupling)
};

/// The base translation along `direction` (a translation component of the element: u, w for the beam; u, v, w for
/// the plate). Assembles the unconstrained mass matrix once. Throws ssmkit::Error naming `key` for a direction that
/// is not a translation of the model, one constrained everywhere (r = 0 on the free DOF), one the boundary does not
/// constrain anywhere (no support moves the structure), or element solid.
BaseTranslation base_translation(const FemModel& model, const std::string& direction, const std::string& key);

/// Index of the mesh node at (x, y, 0) within a relative tolerance 1e-9 of the model size, or an
/// ssmkit::Error naming `key`.
Eigen::Index node_at(const Mesh& mesh, double x, double y, const std::string& key);

}  // namespace ssmkit::fem
