// Solid assembly (solid_assembly.hpp). The pattern: column (node b, component k) holds the free
// DOF of every node sharing an element with b, all three components; DOF are node-major, so
// sorting the neighbour nodes sorts the rows. Element matrices are added in place (a binary
// search per entry in its column).
#include <ssmkit/fem/solid_assembly.hpp>

#include <ssmkit/core/error.hpp>

#include <Eigen/Geometry>
#include <Eigen/QR>

#include <algorithm>
#include <string>
#include <vector>

namespace ssmkit::fem {

namespace {

using Index = Eigen::Index;

// The compressed column-major pattern on the free DOF, values zero.
Eigen::SparseMatrix<double> node_graph_pattern(const SolidMesh& mesh, const DofMap& dofs) {
  const Index nodes = mesh.mesh.node_count(), n = dofs.free_count();
  const Eigen::MatrixXi& c = mesh.mesh.connectivity;
  std::vector<std::vector<int>> elements_of(static_cast<std::size_t>(nodes));
  for (Index e = 0; e < c.rows(); ++e)
    for (Index a = 0; a < c.cols(); ++a) elements_of[static_cast<std::size_t>(c(e, a))].push_back(static_cast<int>(e));
  std::vector<int> outer(static_cast<std::size_t>(n) + 1, 0);
  std::vector<int> inner;
  std::vector<int> neighbours;
  for (Index b = 0; b < nodes; ++b) {
    neighbours.clear();
    for (int e : elements_of[static_cast<std::size_t>(b)])
      for (Index a = 0; a < c.cols(); ++a) neighbours.push_back(c(e, a));
    std::sort(neighbours.begin(), neighbours.end());
    neighbours.erase(std::unique(neighbours.begin(), neighbours.end()), neighbours.end());
    for (int k = 0; k < 3; ++k) {
      const Index column = dofs.free_index(dofs.full_index(b, k));
      if (column < 0) continue;
      for (int a : neighbours)
        for (int i = 0; i < 3; ++i) {
          const Index row = dofs.free_index(dofs.full_index(a, i));
          if (row >= 0) inner.push_back(static_cast<int>(row));
        }
      outer[static_cast<std::size_t>(column) + 1] = static_cast<int>(inner.size());
    }
  }
  Eigen::SparseMatrix<double> pattern(n, n);
  pattern.resizeNonZeros(static_cast<Index>(inner.size()));
  std::copy(outer.begin(), outer.end(), pattern.outerIndexPtr());
  std::copy(inner.begin(), inner.end(), pattern.innerIndexPtr());
  std::fill_n(pattern.valuePtr(), inner.size(), 0.0);
  return pattern;
}

// a(rows[r], rows[c]) += local(r, c) for free rows/columns; the entries exist in the pattern.
void add_in_place(Eigen::SparseMatrix<double>& a, const std::vector<int>& free, const Eigen::MatrixXd& local) {
  const int* outer = a.outerIndexPtr();
  const int* inner = a.innerIndexPtr();
  double* value = a.valuePtr();
  for (std::size_t c = 0; c < free.size(); ++c) {
    if (free[c] < 0) continue;
    const int* begin = inner + outer[free[c]];
    const int* end = inner + outer[free[c] + 1];
    for (std::size_t r = 0; r < free.size(); ++r) {
      if (free[r] < 0) continue;
      const int* at = std::lower_bound(begin, end, free[r]);
      value[at - inner] += local(static_cast<Index>(r), static_cast<Index>(c));
    }
  }
}

}  // namespace

void SolidAssemblyOptions::validate() const {
  require(force_points_per_direction >= 0 && force_points_per_direction <= 10, "solid force_points_per_direction",
          force_points_per_direction, "need 0 (exact for affine elements) or 1..10");
}

SolidAssembly assemble_solid(const SolidMesh& mesh, const Material& material, const DofMap& dofs, const SolidAssemblyOptions& options) {
  mesh.validate();
  material.validate();
  options.validate();
  require(dofs.dofs_per_node() == 3 && dofs.full_count() == 3 * mesh.mesh.node_count(), mesh.source + ": DOF map",
          std::to_string(dofs.full_count()) + " DOF", "need 3 DOF a node of the " + std::to_string(mesh.mesh.node_count()) + " nodes");
  const SolidKind kind = mesh.kind;
  const int per = solid_node_count(kind), nd = 3 * per;
  const SolidRule linear = solid_rule(kind, false), force_rule = solid_rule(kind, true, options.force_points_per_direction);
  SolidAssembly out;
  out.K = node_graph_pattern(mesh, dofs);
  out.M = out.K;
  const Index n = dofs.free_count(), elements = mesh.mesh.element_count();
  out.body_loads = Eigen::MatrixXd::Zero(n, 3);
  SolidForce::Data data;
  data.kind = kind;
  data.lame = lame_constants(material);
  data.rule = force_rule;
  data.dof = n;
  data.element_dofs.reserve(static_cast<std::size_t>(elements) * nd);
  data.weights.reserve(static_cast<std::size_t>(elements) * force_rule.points);
  data.inverse_jacobians.reserve(static_cast<std::size_t>(elements) * force_rule.points * 9);
  std::vector<Eigen::Triplet<double>> strain;
  Index strain_rows = 0;
  std::vector<int> free(static_cast<std::size_t>(nd));
  Eigen::MatrixXd x(per, 3);
  for (Index e = 0; e < elements; ++e) {
    for (int a = 0; a < per; ++a) {
      const Index node = mesh.mesh.connectivity(e, a);
      x.row(a) = mesh.mesh.nodes.row(node);
      for (int i = 0; i < 3; ++i) free[static_cast<std::size_t>(3 * a + i)] = static_cast<int>(dofs.free_index(dofs.full_index(node, i)));
    }
    try {
      const SolidElement element(kind, x, material, linear, force_rule);
      add_in_place(out.K, free, element.stiffness());
      add_in_place(out.M, free, element.mass());
      for (int d = 0; d < 3; ++d) {
        const Eigen::VectorXd load = element.body_load(Eigen::Vector3d::Unit(d));
        for (int r = 0; r < nd; ++r)
          if (free[static_cast<std::size_t>(r)] >= 0) out.body_loads(free[static_cast<std::size_t>(r)], d) += load(r);
      }
      out.volume += element.volume();
      data.element_dofs.insert(data.element_dofs.end(), free.begin(), free.end());
      data.weights.insert(data.weights.end(), element.force_weights().begin(), element.force_weights().end());
      data.inverse_jacobians.insert(data.inverse_jacobians.end(), element.force_inverse_jacobians().begin(),
                                    element.force_inverse_jacobians().end());
      if (options.strain_operator) {
        const Eigen::MatrixXd rows = element.strain_operator();
        for (Index r = 0; r < rows.rows(); ++r, ++strain_rows)
          for (int c = 0; c < nd; ++c)
            if (free[static_cast<std::size_t>(c)] >= 0 && rows(r, c) != 0)
              strain.emplace_back(static_cast<int>(strain_rows), free[static_cast<std::size_t>(c)], rows(r, c));
      }
    } catch (const Error& error) {
      std::string nodes;
      for (int a = 0; a < per; ++a) nodes += (a ? " " : "") + std::to_string(mesh.mesh.connectivity(e, a));
      const std::string id = mesh.element_ids.empty() ? std::to_string(e) : std::to_string(mesh.element_ids[static_cast<std::size_t>(e)]);
      throw Error(mesh.source + ": element " + id + " (nodes " + nodes + "): " + error.what());
    }
  }
  out.force = std::make_shared<SolidForce>(std::move(data));
  if (options.strain_operator) {
    out.B.resize(strain_rows, n);
    out.B.setFromTriplets(strain.begin(), strain.end());
  }
  return out;
}

void require_solid_rigid_motion_suppressed(const SolidMesh& mesh, const DofMap& dofs) {
  // The rigid motions evaluated at the fixed DOF: u = t + omega x X. A combination vanishing on
  // all of them survives the constraints: rank < 6.
  std::vector<Index> fixed;
  for (Index k = 0; k < dofs.full_count(); ++k)
    if (dofs.free_index(k) < 0) fixed.push_back(k);
  Eigen::MatrixXd R = Eigen::MatrixXd::Zero(static_cast<Index>(fixed.size()), 6);
  const Eigen::RowVector3d centre = mesh.mesh.nodes.colwise().mean();
  const double size = std::max((mesh.mesh.nodes.colwise().maxCoeff() - mesh.mesh.nodes.colwise().minCoeff()).norm(), 1e-300);
  for (std::size_t r = 0; r < fixed.size(); ++r) {
    const Index node = fixed[r] / 3;
    const int i = static_cast<int>(fixed[r] % 3);
    const Eigen::Vector3d X = (mesh.mesh.nodes.row(node) - centre).transpose() / size;
    R(static_cast<Index>(r), i) = 1;
    for (int w = 0; w < 3; ++w) R(static_cast<Index>(r), 3 + w) = Eigen::Vector3d::Unit(w).cross(X)(i);
  }
  Eigen::ColPivHouseholderQR<Eigen::MatrixXd> qr(R);
  qr.setThreshold(1e-10);
  if (fixed.empty() || qr.rank() < 6)
    throw Error("boundary conditions", std::to_string(fixed.size()) + " fixed DOF",
                "need to suppress every rigid-body motion (3 translations, 3 rotations); " +
                    std::to_string(6 - (fixed.empty() ? 0 : qr.rank())) + " remain free");
}

}  // namespace ssmkit::fem
