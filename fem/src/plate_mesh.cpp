#include <ssmkit/fem/plate_mesh.hpp>

#include <ssmkit/core/error.hpp>

#include <algorithm>
#include <cmath>
#include <limits>

namespace ssmkit::fem {

std::string to_string(Diagonal diagonal) {
  switch (diagonal) {
    case Diagonal::falling: return "falling";
    case Diagonal::rising: return "rising";
    case Diagonal::alternating: return "alternating";
  }
  return "unknown";
}

void RectangleMeshOptions::validate() const {
  Violations v;
  v.require(std::isfinite(length_x) && length_x > 0, "mesh.length_x", length_x, "need a finite length > 0 (m)");
  v.require(std::isfinite(length_y) && length_y > 0, "mesh.length_y", length_y, "need a finite length > 0 (m)");
  // 2 nx ny triangles and (nx+1)(ny+1) nodes must fit an int index.
  constexpr long kMaxCells = std::numeric_limits<int>::max() / 4;
  v.require(cells_x >= 1, "mesh.cells_x", cells_x, "need at least 1 cell");
  v.require(cells_y >= 1, "mesh.cells_y", cells_y, "need at least 1 cell");
  v.require(long(cells_x) * long(cells_y) <= kMaxCells, "mesh.cells_x * mesh.cells_y", long(cells_x) * long(cells_y),
            "need at most " + std::to_string(kMaxCells) + " cells");
  v.require(diagonal == Diagonal::falling || diagonal == Diagonal::rising || diagonal == Diagonal::alternating,
            "mesh.diagonal", static_cast<int>(diagonal), "need falling, rising or alternating");
  v.throw_if_any("RectangleMeshOptions");
}

RectangleMesh rectangle_triangle_mesh(const RectangleMeshOptions& options) {
  options.validate();
  const int nx = options.cells_x, ny = options.cells_y;
  const auto node = [nx](int i, int j) { return j * (nx + 1) + i; };
  RectangleMesh out;
  out.mesh.nodes.resize((nx + 1) * (ny + 1), 3);
  for (int j = 0; j <= ny; ++j)
    for (int i = 0; i <= nx; ++i)
      out.mesh.nodes.row(node(i, j)) << options.length_x * i / nx, options.length_y * j / ny, 0.0;
  out.mesh.connectivity.resize(2 * nx * ny, 3);
  int e = 0;
  for (int j = 0; j < ny; ++j)
    for (int i = 0; i < nx; ++i) {
      const int a = node(i, j), b = node(i + 1, j), c = node(i + 1, j + 1), d = node(i, j + 1);
      const bool rising = options.diagonal == Diagonal::rising ||
                          (options.diagonal == Diagonal::alternating && (i + j) % 2 == 0);
      if (rising) {  // diagonal a-c
        out.mesh.connectivity.row(e++) << a, b, c;
        out.mesh.connectivity.row(e++) << a, c, d;
      } else {  // diagonal b-d; both start at d like SSMTool's RectangularMesh (YafecShellTriangle's frame)
        out.mesh.connectivity.row(e++) << d, a, b;
        out.mesh.connectivity.row(e++) << d, b, c;
      }
    }
  for (int j = 0; j <= ny; ++j) {
    out.left.push_back(node(0, j));
    out.right.push_back(node(nx, j));
  }
  for (int i = 0; i <= nx; ++i) {
    out.bottom.push_back(node(i, 0));
    out.top.push_back(node(i, ny));
  }
  for (const auto* edge : {&out.left, &out.right, &out.bottom, &out.top})
    out.boundary.insert(out.boundary.end(), edge->begin(), edge->end());
  std::sort(out.boundary.begin(), out.boundary.end());
  out.boundary.erase(std::unique(out.boundary.begin(), out.boundary.end()), out.boundary.end());
  return out;
}

}  // namespace ssmkit::fem
