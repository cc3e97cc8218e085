// Gmsh meshes (gmsh_mesh.hpp): a transfinite hexahedral beam meshed by the Gmsh SDK from a .geo
// script, written to .msh and read back through a config, is the box generator's mesh (the same
// eigenvalues); tetrahedra generated from geometry; physical groups by name and tag; a traction on
// a physical surface of an unstructured tetrahedral mesh (patch test); bad files.
#include <ssmkit/core/eigen_solver.hpp>
#include <ssmkit/core/error.hpp>
#include <ssmkit/fem/gmsh_mesh.hpp>
#include <ssmkit/fem/model.hpp>
#include <ssmkit/fem/solid_assembly.hpp>
#include <ssmkit/fem/solid_force.hpp>

#include "../error_message.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <Eigen/SparseCholesky>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

namespace ssmkit::fem {
namespace {

using ::testing::AllOf;
using ::testing::HasSubstr;
using ssmkit::testing::error_of;
namespace fs = std::filesystem;

fs::path folder() {
  const fs::path f = fs::path(SSMKIT_TEST_OUTPUT_DIR) / "gmsh";
  fs::create_directories(f);
  return f;
}

std::string write(const std::string& name, const std::string& text) {
  const fs::path p = folder() / name;
  std::ofstream(p) << text;
  return p.string();
}

// A 1000 x 10 x 24 beam, 10 x 2 x 2 cells: a transfinite rectangle extruded in 2 layers, both
// recombined, so Gmsh's hexahedra sit on the box generator's grid. Extrude's list: [top, volume,
// the sides from lines 1..4], the x = 0 side from line 4, the x = L side from line 2.
std::string beam_geo(bool hexahedra) {
  return std::string("L = 1000; W = 10; H = 24;\n"
                     "Point(1) = {0, 0, 0}; Point(2) = {L, 0, 0}; Point(3) = {L, W, 0}; Point(4) = {0, W, 0};\n"
                     "Line(1) = {1, 2}; Line(2) = {2, 3}; Line(3) = {3, 4}; Line(4) = {4, 1};\n"
                     "Curve Loop(1) = {1, 2, 3, 4}; Plane Surface(1) = {1};\n") +
         (hexahedra ? "Transfinite Curve{1, 3} = 11; Transfinite Curve{2, 4} = 3; Transfinite Surface{1}; Recombine Surface{1};\n"
                      "out[] = Extrude {0, 0, H} { Surface{1}; Layers{2}; Recombine; };\n"
                    : "Mesh.MeshSizeMax = 60;\nout[] = Extrude {0, 0, H} { Surface{1}; };\n") +
         "Physical Volume(\"Volume\", 7) = {out[1]};\n"
         "Physical Surface(\"Dirichlet\", 8) = {out[5], out[3]};\n"
         "Physical Surface(\"Top\", 9) = {out[0]};\n";
}

std::string solid_config(const std::string& mesh) {
  return "element: solid\n"
         "mesh: " + mesh + "\n"
         "material: {youngs_modulus: 160.0e3, poisson_ratio: 0.22, density: 2.32e-3}\n"
         "dirichlet:\n  - {group: Dirichlet}\n"
         "outputs:\n  - {name: mid_v, x: 500.0, y: 5.0, z: 12.0, direction: v}\n";
}

Eigen::VectorXd frequencies(const FemModel& model, int count) {
  SymmetricEigenOptions o;
  o.count = count;
  const SymmetricEigenResult r = symmetric_eigenpairs(model.system.K, model.system.M, o);
  EXPECT_TRUE(r.summary.converged);
  return r.eigenvalues.cwiseSqrt();
}

// The same nodes and elements in another order give the same K and M up to a permutation, so
// the same eigenvalues to the solver's tolerance (1e-10 on Ritz values: 1e-9 relative on omega).
TEST(GmshMesh, HexahedraFromGmshAreTheBoxGeneratorsMesh) {
  ASSERT_TRUE(gmsh_available());
  const std::string geo = write("beam_h27.geo", beam_geo(true)), msh = (folder() / "beam_h27.msh").string();
  write_gmsh_mesh(geo, msh, 2);
  const SolidMesh mesh = read_gmsh_mesh(msh);
  EXPECT_EQ(mesh.kind, SolidKind::hex27);
  EXPECT_EQ(mesh.mesh.element_count(), 40);
  EXPECT_EQ(mesh.mesh.node_count(), 21 * 5 * 5);
  EXPECT_EQ(mesh.group("Dirichlet", "k").nodes.size(), 50u);
  EXPECT_EQ(&mesh.group("9", "k"), &mesh.group("Top", "k"));
  const std::string config = write("beam_h27.yaml", solid_config("{file: beam_h27.msh}"));
  const FemModel gmsh = build_model(load_model_config(config));
  EXPECT_EQ(gmsh.system.dof(), 1425);  // MORFE's beam_h27_10x2x2
  const FemModel box = build_model(parse_model_config(solid_config("{box: [1000.0, 10.0, 24.0], cells: [10, 2, 2], element: h27}") +
                                                          "", "box.yaml", {"dirichlet=[{group: x_min}, {group: x_max}]"}));
  const Eigen::VectorXd a = frequencies(gmsh, 4), b = frequencies(box, 4);
  EXPECT_LT(((a - b).array() / b.array()).abs().maxCoeff(), 1e-9) << a.transpose() << " vs " << b.transpose();
}

// Tetrahedra Gmsh generates from the geometry, raised to tet10: the flat-faced tetrahedra fill the
// box exactly (volume to rounding), and the first frequency lies above the converged hex27 value
// (conforming: an upper bound) within the discretisation error of this coarse mesh (2 %).
TEST(GmshMesh, TetrahedraGeneratedFromGeometry) {
  const std::string geo = write("beam_tet.geo", beam_geo(false));
  const SolidMesh mesh = read_gmsh_mesh(geo, "mesh.file", 2);
  EXPECT_EQ(mesh.kind, SolidKind::tet10);
  const SolidAssembly a = assemble_solid(mesh, Material{160e3, 0.22, 2.32e-3}, DofMap(mesh.mesh.node_count(), 3, {}));
  EXPECT_NEAR(a.volume, 1000.0 * 10 * 24, 1e-9 * 240000);
  const FemModel tets = build_model(load_model_config(write("beam_tet.yaml", solid_config("{file: beam_tet.geo, order: 2}"))));
  const FemModel fine = build_model(parse_model_config(solid_config("{box: [1000.0, 10.0, 24.0], cells: [40, 2, 2], element: h27}"), "box.yaml",
                                                       {"dirichlet=[{group: x_min}, {group: x_max}]"}));
  const double w = frequencies(tets, 1)(0), reference = frequencies(fine, 1)(0);
  EXPECT_GT(w, reference * (1 - 1e-9));
  EXPECT_LT(w, 1.02 * reference);
}

// Patch test on an unstructured Gmsh mesh: a 2 x 1.5 x 0.8 box meshed in tetrahedra from its
// geometry (raised to tet10), its faces as physical surfaces. The symmetry planes x = 0, y = 0,
// z = 0 hold u, v, w; a uniform traction s along u on the physical surface "Load" (x = Lx) makes
// the homogeneous stress sigma_xx = s, u = s x / E, v = -nu s y / E, w = -nu s z / E: linear, so
// every tetrahedron reproduces it when the load on the surface triangles is consistent, and K u = f
// holds to rounding, eps cond(K): 1e-10 allows cond(K) ~1e6, far above that of these 982
// well-shaped tet10 of size ~L/4 (the error came out 1.2e-14). The load's
// resultant is s times the face's area exactly (the triangles tile the face). The group named by
// its tag (12) is the same load.
TEST(GmshMesh, TractionOnAPhysicalSurfaceGivesTheExactHomogeneousStress) {
  ASSERT_TRUE(gmsh_available());
  const double Lx = 2.0, Ly = 1.5, Lz = 0.8, E = 210.0, nu = 0.3, s = 0.7;
  const std::string geo = write("traction_box.geo",
                                "Lx = 2.0; Ly = 1.5; Lz = 0.8; Mesh.MeshSizeMax = 0.45;\n"
                                "Point(1) = {0, 0, 0}; Point(2) = {Lx, 0, 0}; Point(3) = {Lx, Ly, 0}; Point(4) = {0, Ly, 0};\n"
                                "Line(1) = {1, 2}; Line(2) = {2, 3}; Line(3) = {3, 4}; Line(4) = {4, 1};\n"
                                "Curve Loop(1) = {1, 2, 3, 4}; Plane Surface(1) = {1};\n"
                                "out[] = Extrude {0, 0, Lz} { Surface{1}; };\n"
                                "Physical Volume(\"Box\", 1) = {out[1]};\n"
                                "Physical Surface(\"SymX\", 10) = {out[5]};\n"
                                "Physical Surface(\"SymY\", 11) = {out[2]};\n"
                                "Physical Surface(\"SymZ\", 13) = {1};\n"
                                "Physical Surface(\"Load\", 12) = {out[3]};\n");
  const std::string msh = (folder() / "traction_box.msh").string();
  write_gmsh_mesh(geo, msh, 2);
  const auto config = [&](const std::string& group) {
    std::ostringstream yaml;
    yaml.precision(17);
    yaml << "element: solid\nmesh: {file: traction_box.msh}\n"
         << "material: {youngs_modulus: " << E << ", poisson_ratio: " << nu << ", density: 1.0}\n"
         << "dirichlet:\n  - {group: SymX, components: [u]}\n  - {group: SymY, components: [v]}\n  - {group: SymZ, components: [w]}\n"
         << "actuators:\n  - {name: pull, type: traction, group: " << group << ", direction: u, magnitude: " << s << "}\n"
         << "outputs:\n  - {name: end_u, x: " << Lx << ", y: 0, z: 0, direction: u}\n";
    return write("traction_box_" + group + ".yaml", yaml.str());
  };
  const FemModel model = build_model(load_model_config(config("Load")));
  ASSERT_TRUE(model.solid_force);
  EXPECT_EQ(model.solid_force->data().kind, SolidKind::tet10);
  const MechanicalSystem& sys = model.system;
  const Eigen::VectorXd f = sys.actuators.col(0);
  EXPECT_NEAR(f.sum(), s * Ly * Lz, 1e-13 * s * Ly * Lz);  // every nonzero is a u component: the resultant along u
  const FemModel by_tag = build_model(load_model_config(config("12")));
  EXPECT_EQ((by_tag.system.actuators.col(0) - f).norm(), 0.0);
  Eigen::SimplicialLDLT<Eigen::SparseMatrix<double>> ldlt(sys.K);
  ASSERT_EQ(ldlt.info(), Eigen::Success);
  const Eigen::VectorXd u = ldlt.solve(f);
  Eigen::VectorXd exact(u.size());
  for (Eigen::Index k = 0; k < u.size(); ++k) {
    const Eigen::Index full = model.dofs.full_index(k), node = full / 3;
    const int c = static_cast<int>(full % 3);
    exact(k) = (c == 0 ? s / E : -nu * s / E) * model.mesh.nodes(node, c);
  }
  EXPECT_LT((u - exact).norm(), 1e-10 * exact.norm());
}

TEST(GmshMesh, BadFilesAndGroupsAreNamed) {
  const auto error = [](const std::string& mesh, const std::vector<std::string>& overrides = {}) {
    const std::string config = write("bad.yaml", solid_config(mesh));
    return error_of([&] { (void)build_model(load_model_config(config, overrides)); });
  };
  EXPECT_THAT(error("{file: missing.msh}"), AllOf(HasSubstr("mesh.file"), HasSubstr("missing.msh"), HasSubstr("no such mesh file")));
  write("garbage.msh", "this is not a mesh\n");
  EXPECT_THAT(error("{file: garbage.msh}"), AllOf(HasSubstr("garbage.msh"), HasSubstr("$MeshFormat")));
  // prisms: a triangulated rectangle extruded in recombined layers
  write("prisms.geo",
        "Point(1) = {0, 0, 0}; Point(2) = {1, 0, 0}; Point(3) = {1, 1, 0}; Point(4) = {0, 1, 0};\n"
        "Line(1) = {1, 2}; Line(2) = {2, 3}; Line(3) = {3, 4}; Line(4) = {4, 1};\n"
        "Curve Loop(1) = {1, 2, 3, 4}; Plane Surface(1) = {1};\n"
        "out[] = Extrude {0, 0, 1} { Surface{1}; Layers{2}; Recombine; };\nPhysical Surface(\"Dirichlet\") = {out[5]};\n");
  EXPECT_THAT(error("{file: prisms.geo}"), AllOf(HasSubstr("prisms.geo"), HasSubstr("Prism")));
  write("beam_h27.geo", beam_geo(true));
  EXPECT_THAT(error("{file: beam_h27.geo, order: 2}", {"dirichlet=[{group: Clamp}]"}),
              AllOf(HasSubstr("dirichlet[0].group = Clamp"), HasSubstr("Dirichlet [tag 8]")));
  EXPECT_THAT(error("{file: beam_h27.geo, order: 3}"), HasSubstr("mesh.order = 3"));
  EXPECT_THAT(error("{file: beam_h27.geo, element: h27}"), HasSubstr("mesh.element"));
}

// The shipped 10^6-DOF stretch case's geometry (data/configs/mems-string-tet10.geo and .yaml) at a test's
// size through mesh.parameters, the script's DefineConstant[] cell counts: nx x 3 x 2 structured cells of six
// tetrahedra raised to tet10, so (2 nx + 1) x 7 x 5 nodes, 35 of them in each clamped end face. The first
// bending frequency (in z, the thin side) against Euler-Bernoulli's clamped-clamped 22.3733 / L^2 sqrt(E t^2 /
// (12 rho)): the conforming mesh is stiffer (an upper bound of its own model) and the 3-D solid adds little at
// t / L = 4e-4, so within 1 % above (measured +0.44 % at nx = 40: the elongated cells, 25 x 0.2 x 0.2 um).
TEST(GmshMesh, ParametersOfAGeometryScriptSetItsMesh) {
  ASSERT_TRUE(gmsh_available());
  const std::string config = std::string(SSMKIT_SOURCE_DIR) + "/data/configs/mems-string-tet10.yaml";
  for (const int nx : {20, 40}) {
    const FemModel model = build_model(load_model_config(config, {"mesh.parameters={nx: " + std::to_string(nx) + "}"}));
    EXPECT_EQ(model.system.dof(), 3 * ((2 * nx + 1) * 35 - 2 * 35)) << "nx = " << nx;
    if (nx != 40) continue;
    const double L = 1e-3, t = 0.4e-6, E = 160e9, rho = 2330;
    const double euler_bernoulli = 22.3733 / (L * L) * std::sqrt(E * t * t / (12 * rho));
    const double w = frequencies(model, 1)(0);
    EXPECT_GT(w, euler_bernoulli);
    EXPECT_LT(w, 1.01 * euler_bernoulli) << w << " rad/s against " << euler_bernoulli;
  }
  // A name the script does not define, parameters of a file that is no .geo script, and of the box.
  const auto error = [](const std::string& mesh) {
    const std::string cfg = write("params.yaml", solid_config(mesh));
    return error_of([&] { (void)build_model(load_model_config(cfg)); });
  };
  write("params.geo", "DefineConstant[ n = {2, Name \"Parameters/n\"} ];\n" + beam_geo(false));
  EXPECT_THAT(error("{file: params.geo, order: 2, parameters: {m: 3}}"),
              AllOf(HasSubstr("mesh.file parameter m"), HasSubstr("Parameters/m")));
  write("params.msh", "$MeshFormat\n4.1 0 8\n$EndMeshFormat\n");
  EXPECT_THAT(error("{file: params.msh, parameters: {n: 3}}"), HasSubstr("a .geo script"));
  EXPECT_THAT(error("{box: [1.0, 1.0, 1.0], cells: [1, 1, 1], element: h27, parameters: {n: 3}}"), HasSubstr("mesh.parameters"));
}

}  // namespace
}  // namespace ssmkit::fem
