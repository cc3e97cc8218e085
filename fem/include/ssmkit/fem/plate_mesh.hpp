// Structured triangle meshes of a rectangle [0, length_x] x [0, length_y] in the plane z = 0.
//
// Nodes are numbered row by row from y = 0: node (i, j) = j (cells_x + 1) + i, i along x.
// Each cell is split into two counter-clockwise triangles along one diagonal:
//   falling:     (i, j+1)-(i+1, j), the diagonal of SSMTool's RectangularMesh (YetAnotherFEcode),
//                with its node order: both triangles start at (i, j+1), which fixes the element
//                frame of YafecShellTriangle;
//   rising:      (i, j)-(i+1, j+1);
//   alternating: falling and rising in a checkerboard, which keeps the mesh symmetric about the
//                midlines for even cell counts.
#pragma once

#include <ssmkit/fem/mesh.hpp>

#include <string>
#include <vector>

namespace ssmkit::fem {

enum class Diagonal { falling, rising, alternating };

/// "falling" | "rising" | "alternating", the names configs use (model_config.hpp reads them).
std::string to_string(Diagonal diagonal);

struct RectangleMeshOptions {
  double length_x = 1.0;               ///< m, > 0
  double length_y = 1.0;               ///< m, > 0
  int cells_x = 10;                    ///< >= 1
  int cells_y = 10;                    ///< >= 1
  Diagonal diagonal = Diagonal::falling;
  /// Throws ssmkit::Error naming every field out of range.
  void validate() const;
};

struct RectangleMesh {
  Mesh mesh;                  ///< (cells_x+1)(cells_y+1) nodes, 2 cells_x cells_y triangles
  std::vector<int> left;      ///< x = 0, ascending y
  std::vector<int> right;     ///< x = length_x, ascending y
  std::vector<int> bottom;    ///< y = 0, ascending x
  std::vector<int> top;       ///< y = length_y, ascending x
  std::vector<int> boundary;  ///< union of the four edges, sorted, each node once
};

RectangleMesh rectangle_triangle_mesh(const RectangleMeshOptions& options = {});

}  // namespace ssmkit::fem
