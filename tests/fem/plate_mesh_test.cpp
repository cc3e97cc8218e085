// Structured rectangle meshes: counts, orientation, total area, edge node sets, the DOF count
// of SSMTool's vonKarmanPlate example, and bad input.
#include <ssmkit/fem/config_reader.hpp>
#include <ssmkit/fem/plate_mesh.hpp>
#include <ssmkit/fem/plate_model.hpp>

#include <ssmkit/core/error.hpp>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <map>
#include <set>

namespace ssmkit::fem {
namespace {

using ::testing::HasSubstr;

double signed_area(const Mesh& m, Eigen::Index e) {
  const Eigen::Vector3d a = m.nodes.row(m.connectivity(e, 0)), b = m.nodes.row(m.connectivity(e, 1)),
                        c = m.nodes.row(m.connectivity(e, 2));
  return 0.5 * ((b.x() - a.x()) * (c.y() - a.y()) - (c.x() - a.x()) * (b.y() - a.y()));
}

TEST(PlateMesh, CountsAreaOrientationAndEdgesForEveryDiagonalPattern) {
  for (Diagonal d : {Diagonal::falling, Diagonal::rising, Diagonal::alternating}) {
    RectangleMeshOptions o;
    o.length_x = 1.5;
    o.length_y = 0.7;
    o.cells_x = 5;
    o.cells_y = 3;
    o.diagonal = d;
    const RectangleMesh r = rectangle_triangle_mesh(o);
    EXPECT_NO_THROW(r.mesh.validate());
    EXPECT_EQ(r.mesh.node_count(), 6 * 4);
    EXPECT_EQ(r.mesh.element_count(), 2 * 5 * 3);
    double total = 0;
    for (Eigen::Index e = 0; e < r.mesh.element_count(); ++e) {
      const double a = signed_area(r.mesh, e);
      EXPECT_NEAR(a, 0.5 * 0.3 * (0.7 / 3), 1e-15) << "element " << e << " of " << to_string(d);
      total += a;
    }
    EXPECT_NEAR(total, 1.5 * 0.7, 1e-14);
    EXPECT_EQ(r.left.size(), 4u);
    EXPECT_EQ(r.bottom.size(), 6u);
    for (int n : r.left) EXPECT_EQ(r.mesh.nodes(n, 0), 0.0);
    for (int n : r.right) EXPECT_DOUBLE_EQ(r.mesh.nodes(n, 0), 1.5);
    for (int n : r.bottom) EXPECT_EQ(r.mesh.nodes(n, 1), 0.0);
    for (int n : r.top) EXPECT_DOUBLE_EQ(r.mesh.nodes(n, 1), 0.7);
    EXPECT_EQ(r.boundary.size(), 2u * (5 + 3));
    // every interior edge is shared by exactly two triangles, boundary edges by one
    std::map<std::pair<int, int>, int> edges;
    for (Eigen::Index e = 0; e < r.mesh.element_count(); ++e)
      for (int k = 0; k < 3; ++k) {
        int a = r.mesh.connectivity(e, k), b = r.mesh.connectivity(e, (k + 1) % 3);
        ++edges[{std::min(a, b), std::max(a, b)}];
      }
    int boundary_edges = 0;
    for (const auto& [edge, count] : edges) {
      EXPECT_LE(count, 2);
      boundary_edges += count == 1;
    }
    EXPECT_EQ(boundary_edges, 2 * (5 + 3));
  }
}

TEST(PlateMesh, FallingDiagonalIsSsmtoolsAndAlternatingIsACheckerboard) {
  RectangleMeshOptions o;
  o.cells_x = o.cells_y = 2;
  const auto nodes_of = [](const RectangleMesh& r, int e) {
    return std::set<int>{r.mesh.connectivity(e, 0), r.mesh.connectivity(e, 1), r.mesh.connectivity(e, 2)};
  };
  o.diagonal = Diagonal::falling;  // cell (0, 0): nodes 0, 1 | 3, 4; diagonal 1-3
  EXPECT_EQ(nodes_of(rectangle_triangle_mesh(o), 0), (std::set<int>{0, 1, 3}));
  o.diagonal = Diagonal::rising;  // diagonal 0-4
  EXPECT_EQ(nodes_of(rectangle_triangle_mesh(o), 0), (std::set<int>{0, 1, 4}));
  o.diagonal = Diagonal::alternating;  // cell (1, 0) falls: nodes 1, 2 | 4, 5; diagonal 2-4
  const RectangleMesh r = rectangle_triangle_mesh(o);
  EXPECT_EQ(nodes_of(r, 2),
            (std::set<int>{1, 2, 4}));
}

TEST(PlateMesh, SsmtoolPlateHas606FreeDofWithImmovableSimplySupportedEdges) {
  const RectangleMesh r = rectangle_triangle_mesh({});  // 1 m x 1 m, 10 x 10
  ASSERT_EQ(r.mesh.node_count(), 121);
  ASSERT_EQ(r.boundary.size(), 40u);
  // u, v, w fixed on the boundary, rotations free
  EXPECT_EQ(6 * r.mesh.node_count() - 3 * static_cast<Eigen::Index>(r.boundary.size()), 606);
}

TEST(PlateMesh, BoundaryConditionsFixTheNamedComponentsOfEveryEdgeNode) {
  const RectangleMesh r = rectangle_triangle_mesh({});
  const std::vector<Eigen::Index> ss = plate_fixed_dofs(r, "simply-supported");
  ASSERT_EQ(ss.size(), 3 * r.boundary.size());
  for (Eigen::Index d : ss) {
    EXPECT_LT(d % 6, 3);  // u, v, w only: immovable edges, rotations free
    EXPECT_TRUE(std::binary_search(r.boundary.begin(), r.boundary.end(), int(d / 6)));
  }
  EXPECT_EQ(plate_fixed_dofs(r, "clamped").size(), 6 * r.boundary.size());
  EXPECT_TRUE(plate_fixed_dofs(r, "free").empty());
  try {
    plate_fixed_dofs(r, "pinned", "plate.yaml: boundary");
    ADD_FAILURE() << "no error";
  } catch (const Error& e) {
    EXPECT_THAT(e.what(), HasSubstr("plate.yaml: boundary = \"pinned\": expected one of simply-supported, clamped, free"));
  }
  ShellTriangleOptions bad;
  bad.thickness = -0.01;
  EXPECT_THROW(shell_triangle_factory({70e9, 0.33, 2700}, bad), Error);
  const ElementFactory factory = shell_triangle_factory({70e9, 0.33, 2700}, {});
  EXPECT_THROW(factory(0, Eigen::MatrixXd::Zero(2, 3)), Error);
}

TEST(PlateMesh, BadInputNamesTheFieldAndTheExpectation) {
  const auto message = [](const RectangleMeshOptions& o) {
    try {
      rectangle_triangle_mesh(o);
    } catch (const Error& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  RectangleMeshOptions o;
  o.cells_x = 0;
  EXPECT_THAT(message(o), HasSubstr("mesh.cells_x = 0: need at least 1 cell"));
  o = {};
  o.length_y = -1;
  EXPECT_THAT(message(o), HasSubstr("mesh.length_y = -1"));
  o = {};
  o.cells_x = o.cells_y = 100000;
  EXPECT_THAT(message(o), HasSubstr("mesh.cells_x * mesh.cells_y = 10000000000"));
  o = {};
  o.length_x = 0;
  o.cells_y = -2;
  EXPECT_THAT(message(o), HasSubstr("2 problems"));
  // the names a config gives (read by the config reader, which names the alternatives of a bad one)
  const auto diagonals = {Diagonal::falling, Diagonal::rising, Diagonal::alternating};
  for (const Diagonal d : diagonals) EXPECT_EQ(named(to_string(d), diagonals), d);
  EXPECT_FALSE(named("zigzag", diagonals).has_value());
}

}  // namespace
}  // namespace ssmkit::fem
