// A solid mesh: one element kind (solid_element.hpp), nodes, connectivity in the kind's node
// order, and named node groups (faces of a box; physical groups of a Gmsh file) that boundary
// conditions, loads and outputs refer to.
#pragma once

#include <ssmkit/fem/mesh.hpp>
#include <ssmkit/fem/solid_element.hpp>

#include <Eigen/Core>

#include <array>
#include <string>
#include <vector>

namespace ssmkit::fem {

struct NodeGroup {
  std::string name;                  ///< may be empty (a Gmsh physical group without a name)
  int dimension = -1;                ///< 0 points, 1 curves, 2 surfaces, 3 volumes (-1: not given)
  int tag = -1;                      ///< Gmsh physical tag (box faces: 1..6)
  std::vector<Eigen::Index> nodes;   ///< sorted, unique; may be empty (a group of no mesh node)
};

struct SolidMesh {
  SolidKind kind = SolidKind::hex27;
  Mesh mesh;                         ///< connectivity: element_count x solid_node_count(kind)
  std::vector<NodeGroup> groups;
  std::string source = "<built-in>"; ///< the file (or "box") for messages
  std::vector<long> element_ids;     ///< the file's element tags (messages); empty: 0-based indices

  /// The group named `name_or_tag`, or the one whose tag it spells (a decimal integer: "3").
  /// Throws ssmkit::Error naming `key`, the value and the groups the mesh has, also for a group
  /// without nodes.
  const NodeGroup& group(const std::string& name_or_tag, const std::string& key) const;
  /// Throws ssmkit::Error for a bad connectivity width or out-of-range indices.
  void validate() const;
};

struct BoxMeshOptions {
  std::array<double, 3> size{1, 1, 1};  ///< side lengths Lx, Ly, Lz (length unit of the model), > 0
  std::array<int, 3> cells{1, 1, 1};    ///< cells along x, y, z, >= 1 (tetrahedra: 6 per cell)
  SolidKind kind = SolidKind::hex27;
  void validate() const;                ///< throws ssmkit::Error naming every field out of range
};

/// A structured mesh of [0, Lx] x [0, Ly] x [0, Lz]: hexahedra on the cells, or tetrahedra by
/// splitting each cell into 6 along its (0,0,0)-(1,1,1) diagonal (conforming). Quadratic kinds
/// take their nodes on the grid of half cells; nodes no element uses are dropped. Groups x_min,
/// x_max, y_min, y_max, z_min, z_max (dimension 2, tags 1..6): the nodes on each face.
SolidMesh box_mesh(const BoxMeshOptions& options);

/// The index of the node nearest to `point` (ties: the lowest index).
Eigen::Index nearest_node(const Mesh& mesh, const Eigen::Vector3d& point);

}  // namespace ssmkit::fem
