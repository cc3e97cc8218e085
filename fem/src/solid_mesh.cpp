#include <ssmkit/fem/solid_mesh.hpp>

#include <ssmkit/core/error.hpp>

#include <Eigen/Geometry>

#include <algorithm>
#include <array>
#include <cmath>
#include <string>

namespace ssmkit::fem {

namespace {

std::string group_list(const std::vector<NodeGroup>& groups) {
  std::string s;
  for (const NodeGroup& g : groups) {
    if (!s.empty()) s += ", ";
    s += (g.name.empty() ? "(unnamed)" : g.name) + (g.tag >= 0 ? " [tag " + std::to_string(g.tag) + "]" : "");
  }
  return s.empty() ? "none" : s;
}

// Corner offsets of the 6 Kuhn tetrahedra of the unit cube (one per permutation of the axes).
std::array<std::array<std::array<int, 3>, 4>, 6> kuhn_tetrahedra() {
  std::array<std::array<std::array<int, 3>, 4>, 6> tets{};
  std::array<int, 3> axes{0, 1, 2};
  int t = 0;
  do {
    std::array<int, 3> v{0, 0, 0};
    tets[t][0] = v;
    for (int k = 0; k < 3; ++k) {
      v[axes[k]] = 1;
      tets[t][k + 1] = v;
    }
    ++t;
  } while (std::next_permutation(axes.begin(), axes.end()));
  return tets;
}

}  // namespace

const NodeGroup& SolidMesh::group(const std::string& name_or_tag, const std::string& key) const {
  const auto nonempty = [&](const NodeGroup& g) -> const NodeGroup& {
    if (g.nodes.empty()) throw Error(key, name_or_tag, "a group with nodes; " + source + "'s group has none of the mesh's nodes");
    return g;
  };
  for (const NodeGroup& g : groups)
    if (!g.name.empty() && g.name == name_or_tag) return nonempty(g);
  const bool digits = !name_or_tag.empty() && std::all_of(name_or_tag.begin(), name_or_tag.end(), [](char c) { return c >= '0' && c <= '9'; });
  if (digits && name_or_tag.size() < 10) {
    const int tag = std::stoi(name_or_tag);
    const NodeGroup* found = nullptr;
    for (const NodeGroup& g : groups)
      if (g.tag == tag) {
        if (found)
          throw Error(key, name_or_tag, "ambiguous: tag " + name_or_tag + " is a physical group of several dimensions in " + source +
                                            "; name the group instead (groups: " + group_list(groups) + ")");
        found = &g;
      }
    if (found) return nonempty(*found);
  }
  throw Error(key, name_or_tag, "no such group in the mesh " + source + " (groups: " + group_list(groups) + ")");
}

void SolidMesh::validate() const {
  mesh.validate();
  require(mesh.connectivity.cols() == solid_node_count(kind), source + ": connectivity width", mesh.connectivity.cols(),
          "need " + std::to_string(solid_node_count(kind)) + " nodes per " + solid_kind_name(kind));
  require(element_ids.empty() || static_cast<Eigen::Index>(element_ids.size()) == mesh.element_count(), source + ": element ids",
          element_ids.size(), "need one per element (or none)");
  for (const NodeGroup& g : groups) {
    for (Eigen::Index n : g.nodes) require(n >= 0 && n < mesh.node_count(), source + ": group " + g.name + " node", n, "need a mesh node");
  }
}

void BoxMeshOptions::validate() const {
  Violations v;
  const char* axis[3] = {"x", "y", "z"};
  for (int d = 0; d < 3; ++d) {
    v.require(std::isfinite(size[d]) && size[d] > 0, std::string("mesh.box[") + std::to_string(d) + "]", size[d],
              std::string("need a side length along ") + axis[d] + " > 0");
    v.require(cells[d] >= 1 && cells[d] <= 100000, std::string("mesh.cells[") + std::to_string(d) + "]", cells[d],
              std::string("need 1..100000 cells along ") + axis[d]);
  }
  v.throw_if_any("box mesh");
}

SolidMesh box_mesh(const BoxMeshOptions& options) {
  options.validate();
  const SolidKind kind = options.kind;
  const bool tet = kind == SolidKind::tet4 || kind == SolidKind::tet10;
  const int order = kind == SolidKind::hex8 || kind == SolidKind::tet4 ? 1 : 2;
  const int gx = order * options.cells[0] + 1, gy = order * options.cells[1] + 1, gz = order * options.cells[2] + 1;
  const auto id = [&](int i, int j, int k) { return static_cast<Eigen::Index>(i) + gx * (static_cast<Eigen::Index>(j) + gy * static_cast<Eigen::Index>(k)); };
  const Eigen::Index grid_nodes = static_cast<Eigen::Index>(gx) * gy * gz;
  const int per = solid_node_count(kind);
  const Eigen::Index cells = static_cast<Eigen::Index>(options.cells[0]) * options.cells[1] * options.cells[2];
  Eigen::MatrixXi connectivity(cells * (tet ? 6 : 1), per);
  const Eigen::MatrixXd reference = solid_reference_nodes(kind);
  Eigen::Index element = 0;
  const auto tets = kuhn_tetrahedra();
  for (int cz = 0; cz < options.cells[2]; ++cz)
    for (int cy = 0; cy < options.cells[1]; ++cy)
      for (int cx = 0; cx < options.cells[0]; ++cx) {
        const std::array<int, 3> base{order * cx, order * cy, order * cz};
        if (!tet) {
          for (int a = 0; a < per; ++a) {
            std::array<int, 3> o{};
            for (int d = 0; d < 3; ++d) o[d] = base[d] + static_cast<int>(std::lround((reference(a, d) + 1) / 2 * order));
            connectivity(element, a) = static_cast<int>(id(o[0], o[1], o[2]));
          }
          ++element;
          continue;
        }
        for (auto corners : tets) {
          // positive orientation: (v1 - v0) . ((v2 - v0) x (v3 - v0)) > 0, else swap v1 and v2
          const auto diff = [&](int i) {
            return Eigen::Vector3d(corners[i][0] - corners[0][0], corners[i][1] - corners[0][1], corners[i][2] - corners[0][2]);
          };
          if (diff(1).dot(diff(2).cross(diff(3))) < 0) std::swap(corners[1], corners[2]);
          // node a of the element at reference coordinates r: the barycentric combination of the corners
          for (int a = 0; a < per; ++a) {
            const double l[4] = {1 - reference(a, 0) - reference(a, 1) - reference(a, 2), reference(a, 0), reference(a, 1), reference(a, 2)};
            std::array<int, 3> o{};
            for (int d = 0; d < 3; ++d) {
              double s = 0;
              for (int c = 0; c < 4; ++c) s += l[c] * corners[c][d] * order;
              o[d] = base[d] + static_cast<int>(std::lround(s));
            }
            connectivity(element, a) = static_cast<int>(id(o[0], o[1], o[2]));
          }
          ++element;
        }
      }
  // keep the nodes some element uses, in grid order
  std::vector<int> renumber(static_cast<std::size_t>(grid_nodes), -1);
  for (Eigen::Index e = 0; e < connectivity.rows(); ++e)
    for (int a = 0; a < per; ++a) renumber[static_cast<std::size_t>(connectivity(e, a))] = 0;
  int used = 0;
  for (int& r : renumber)
    if (r == 0) r = used++;
  SolidMesh out;
  out.kind = kind;
  out.source = "box";
  out.mesh.nodes.resize(used, 3);
  const double h[3] = {options.size[0] / (gx - 1), options.size[1] / (gy - 1), options.size[2] / (gz - 1)};
  for (int k = 0; k < gz; ++k)
    for (int j = 0; j < gy; ++j)
      for (int i = 0; i < gx; ++i) {
        const int r = renumber[static_cast<std::size_t>(id(i, j, k))];
        if (r >= 0) out.mesh.nodes.row(r) << i * h[0], j * h[1], k * h[2];
      }
  for (Eigen::Index e = 0; e < connectivity.rows(); ++e)
    for (int a = 0; a < per; ++a) connectivity(e, a) = renumber[static_cast<std::size_t>(connectivity(e, a))];
  out.mesh.connectivity = std::move(connectivity);
  const char* names[6] = {"x_min", "x_max", "y_min", "y_max", "z_min", "z_max"};
  for (int f = 0; f < 6; ++f) {
    NodeGroup g;
    g.name = names[f];
    g.dimension = 2;
    g.tag = f + 1;
    const int d = f / 2;
    const double target = f % 2 ? options.size[d] : 0.0, tolerance = 1e-9 * options.size[d];
    for (Eigen::Index n = 0; n < out.mesh.node_count(); ++n)
      if (std::abs(out.mesh.nodes(n, d) - target) <= tolerance) g.nodes.push_back(n);
    out.groups.push_back(std::move(g));
  }
  out.validate();
  return out;
}

Eigen::Index nearest_node(const Mesh& mesh, const Eigen::Vector3d& point) {
  Eigen::Index best = 0;
  (mesh.nodes.rowwise() - point.transpose()).rowwise().squaredNorm().minCoeff(&best);
  return best;
}

}  // namespace ssmkit::fem
