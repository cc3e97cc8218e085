// SSMTool's shell triangle (element_variant: yafec_trishell): the shipped plate config reproduces
// SSMTool's published frequencies, the element passes the membrane and bending patch tests, its
// lumped mass and load conserve mass and load, and bad variant keys are named.
#include <ssmkit/core/error.hpp>
#include <ssmkit/fem/assembly.hpp>
#include <ssmkit/fem/model.hpp>
#include <ssmkit/fem/plate_model.hpp>
#include <ssmkit/fem/shell_triangle.hpp>
#include <ssmkit/fem/von_karman_force.hpp>
#include <ssmkit/fem/yafec_shell_triangle.hpp>

#include "../error_message.hpp"

#include <Eigen/Dense>
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <complex>
#include <random>

namespace ssmkit::fem {
namespace {

using ::testing::AllOf;
using ::testing::HasSubstr;
using ssmkit::testing::error_of;

const std::string kPlateFile = std::string(SSMKIT_SOURCE_DIR) + "/data/configs/ssmtool-vonkarman-plate.yaml";
const Material kAluminium{70e9, 0.33, 2700};
constexpr double kThickness = 0.01;

int dof(int node, int component) { return 6 * node + component; }

// A general triangle, not aligned with the axes, in the plane z = 0.3.
Eigen::Matrix3d skew_triangle() {
  Eigen::Matrix3d p;
  p << 0.11, 0.07, 0.3, 0.29, 0.12, 0.3, 0.16, 0.31, 0.3;
  return p;
}

TEST(YafecShellTriangle, ShippedPlateReproducesSsmtoolFrequencies) {
  // SSMTool examples/vonKarmanPlate (build_model.m prints the first five circular frequencies,
  // eigs(K, M, 5, 'SM')). The same discrete model: agreement to the rounding of the quoted
  // digits, half a unit of the last digit, i.e. <= 1.7e-6 relative for 306.689.
  const FemModel model = build_model(load_model_config(kPlateFile));
  ASSERT_EQ(model.config.element_variant, "yafec_trishell");
  ASSERT_EQ(model.system.dof(), 606);
  const Eigen::MatrixXd k(model.system.K), m(model.system.M);
  Eigen::GeneralizedSelfAdjointEigenSolver<Eigen::MatrixXd> eig(k, m);
  ASSERT_EQ(eig.info(), Eigen::Success);
  const double ssmtool[5] = {306.689, 763.594, 767.750, 1218.769, 1531.145};
  for (int i = 0; i < 5; ++i) {
    const double omega = std::sqrt(eig.eigenvalues()(i));
    std::printf("[yafec_trishell] omega_%d = %.6f rad/s, SSMTool %.3f, relative difference %.2e\n", i + 1, omega,
                ssmtool[i], omega / ssmtool[i] - 1);
    EXPECT_NEAR(omega, ssmtool[i], 0.5e-3 + 1e-9 * ssmtool[i]) << "mode " << i + 1;
  }
}

TEST(YafecShellTriangle, UniformLoadIsAThirdOfTheAreaPerNodeAndSumsToTheTotalLoad) {
  const YafecShellTriangle e(skew_triangle(), kAluminium, kThickness);
  const Eigen::VectorXd f = e.transverse_load(250.0);
  for (int i = 0; i < 3; ++i) {
    EXPECT_NEAR(f(dof(i, 2)), 250.0 * e.area() / 3, 1e-15 * 250.0);
    for (int c : {0, 1, 3, 4, 5}) EXPECT_EQ(f(dof(i, c)), 0.0);
  }
  // Assembled on a free 3 x 2 m plate: the nodal loads add up to area x magnitude.
  RectangleMeshOptions mo;
  mo.length_x = 3.0, mo.length_y = 2.0, mo.cells_x = 6, mo.cells_y = 4;
  const RectangleMesh mesh = rectangle_triangle_mesh(mo);
  const DofMap dofs(mesh.mesh.node_count(), 6, {});
  const Assembly a = assemble(mesh.mesh, yafec_shell_triangle_factory(kAluminium, kThickness), dofs);
  double total = 0;
  for (Eigen::Index n = 0; n < mesh.mesh.node_count(); ++n) total += a.transverse_load(dofs.free_index(dofs.full_index(n, 2)));
  EXPECT_NEAR(total, 6.0, 1e-14 * 6.0);
}

TEST(YafecShellTriangle, LumpedMassIsSymmetricPositiveDefiniteAndConservesMass) {
  const YafecShellTriangle e(skew_triangle(), kAluminium, kThickness);
  const Eigen::MatrixXd m = e.mass();
  EXPECT_LT((m - m.transpose()).norm(), 1e-15 * m.norm());
  Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eig(m);
  EXPECT_GT(eig.eigenvalues().minCoeff(), 0);
  const double total = kAluminium.density * kThickness * e.area();
  // Rigid translations along the element normal and the in-plane axis e_y of the element frame
  // carry exactly the element's mass (the HRZ scaling fixes the w and v diagonal sums).
  const Eigen::MatrixXd& t = e.rotation();
  for (int axis : {1, 2}) {
    Eigen::VectorXd local = Eigen::VectorXd::Zero(18);
    for (int i = 0; i < 3; ++i) local(dof(i, axis)) = 1;
    const Eigen::VectorXd global = t.transpose() * local;
    EXPECT_NEAR(global.dot(m * global), total, 1e-14 * total) << "axis " << axis;
  }
  // The lumped local mass is diagonal.
  const Eigen::MatrixXd ml = e.local_mass();
  EXPECT_EQ((ml - Eigen::MatrixXd(ml.diagonal().asDiagonal())).norm(), 0.0);
}

TEST(YafecShellTriangle, BendingPassesThePatchTestForEveryQuadraticDeflection) {
  // w = a X^2 + b XY + c Y^2 + linear in the element frame: the hybrid element's boundary field
  // is exact, so the element energy is the exact energy ∫ kappa^T Db kappa (constant kappa).
  const YafecShellTriangle e(skew_triangle(), kAluminium, kThickness);
  const Eigen::MatrixXd kb = e.local_bending_stiffness();
  const Eigen::Matrix3d local_nodes = skew_triangle() * e.rotation().block<3, 3>(0, 0).transpose();
  const double h = kThickness, nu = kAluminium.poisson_ratio;
  const double d = kAluminium.youngs_modulus * h * h * h / (12 * (1 - nu * nu));
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> u(-1, 1);
  for (int trial = 0; trial < 5; ++trial) {
    const double a = u(rng), b = u(rng), c = u(rng), l0 = u(rng), lx = u(rng), ly = u(rng);
    Eigen::VectorXd q = Eigen::VectorXd::Zero(18);
    for (int i = 0; i < 3; ++i) {
      const double x = local_nodes(i, 0), y = local_nodes(i, 1);
      q(dof(i, 2)) = a * x * x + b * x * y + c * y * y + l0 + lx * x + ly * y;
      const double wx = 2 * a * x + b * y + lx, wy = b * x + 2 * c * y + ly;
      q(dof(i, 3)) = wy;   // thx = w_y
      q(dof(i, 4)) = -wx;  // thy = -w_x
    }
    const double kxx = 2 * a, kyy = 2 * c, kxy2 = 2 * b;
    const double exact = e.area() * d * (kxx * kxx + kyy * kyy + 2 * nu * kxx * kyy + (1 - nu) / 2 * kxy2 * kxy2);
    EXPECT_NEAR(q.dot(kb * q), exact, 1e-10 * exact) << "trial " << trial;
  }
}

TEST(YafecShellTriangle, MembranePassesThePatchTestAndHasOnlyRigidZeroModes) {
  // u, v linear with thz the rigid rotation 1/2 (v_x - u_y): constant strain, exact energy.
  const YafecShellTriangle e(skew_triangle(), kAluminium, kThickness);
  const Eigen::MatrixXd km = e.local_membrane_stiffness();
  const Eigen::Matrix3d local_nodes = skew_triangle() * e.rotation().block<3, 3>(0, 0).transpose();
  const double nu = kAluminium.poisson_ratio, em = kAluminium.youngs_modulus * kThickness / (1 - nu * nu);
  std::mt19937 rng(9);
  std::uniform_real_distribution<double> u(-1, 1);
  for (int trial = 0; trial < 5; ++trial) {
    const double ux = u(rng), uy = u(rng), vx = u(rng), vy = u(rng), u0 = u(rng), v0 = u(rng);
    Eigen::VectorXd q = Eigen::VectorXd::Zero(18);
    for (int i = 0; i < 3; ++i) {
      const double x = local_nodes(i, 0), y = local_nodes(i, 1);
      q(dof(i, 0)) = u0 + ux * x + uy * y;
      q(dof(i, 1)) = v0 + vx * x + vy * y;
      q(dof(i, 5)) = 0.5 * (vx - uy);
    }
    const double exx = ux, eyy = vy, gxy = uy + vx;
    const double exact = e.area() * em * (exx * exx + eyy * eyy + 2 * nu * exx * eyy + (1 - nu) / 2 * gxy * gxy);
    EXPECT_NEAR(q.dot(km * q), exact, 1e-10 * exact) << "trial " << trial;
  }
  // membrane (u, v, thz) block: exactly 3 zero modes (two translations, one rotation)
  const int idx[9] = {0, 1, 5, 6, 7, 11, 12, 13, 17};
  Eigen::MatrixXd block(9, 9);
  for (int i = 0; i < 9; ++i)
    for (int j = 0; j < 9; ++j) block(i, j) = km(idx[i], idx[j]);
  Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eig(block);
  const double top = eig.eigenvalues().maxCoeff();
  EXPECT_LT(std::abs(eig.eigenvalues()(2)), 1e-12 * top);
  EXPECT_GT(eig.eigenvalues()(3), 1e-6 * top);
}

TEST(YafecShellTriangle, VonKarmanEnergyIsTriShellElementsStrainEnergy) {
  // One free element: the assembled force's energy equals A/2 (eps^T Am eps - a^T Am a) with
  // eps = a + 1/2 [w_x^2, w_y^2, 2 w_x w_y + 2 (u_x u_y + v_x v_y)], all gradients of the
  // linear interpolation in the element frame, computed here from the nodal values directly;
  // u, v linear with thz their rotation, so a is their exact constant strain.
  Mesh mesh;
  mesh.nodes = skew_triangle();
  mesh.connectivity = (Eigen::MatrixXi(1, 3) << 0, 1, 2).finished();
  const DofMap dofs(3, 6, {});
  const Assembly assembly = assemble(mesh, yafec_shell_triangle_factory(kAluminium, kThickness), dofs);
  ASSERT_EQ(assembly.force->kind(), VonKarmanKind::plate_with_inplane_shear);
  const YafecShellTriangle e(skew_triangle(), kAluminium, kThickness);
  const Eigen::MatrixXd& t = e.rotation();
  const Eigen::Matrix3d local_nodes = skew_triangle() * t.block<3, 3>(0, 0).transpose();
  Eigen::Matrix2d edges;  // rows: node 1 - node 0, node 2 - node 0
  edges << local_nodes(1, 0) - local_nodes(0, 0), local_nodes(1, 1) - local_nodes(0, 1), local_nodes(2, 0) - local_nodes(0, 0),
      local_nodes(2, 1) - local_nodes(0, 1);
  const double nu = kAluminium.poisson_ratio, em = kAluminium.youngs_modulus * kThickness / (1 - nu * nu);
  Eigen::Matrix3d am;
  am << 1, nu, 0, nu, 1, 0, 0, 0, (1 - nu) / 2;
  am *= em;
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> u(-1e-2, 1e-2);
  for (int trial = 0; trial < 3; ++trial) {
    const double ux = u(rng), uy = u(rng), vx = u(rng), vy = u(rng);
    Eigen::VectorXd q = Eigen::VectorXd::Zero(18);
    for (int i = 0; i < 3; ++i) {
      const double x = local_nodes(i, 0), y = local_nodes(i, 1);
      q(dof(i, 0)) = ux * x + uy * y;
      q(dof(i, 1)) = vx * x + vy * y;
      q(dof(i, 2)) = u(rng);
      q(dof(i, 3)) = u(rng), q(dof(i, 4)) = u(rng);
      q(dof(i, 5)) = 0.5 * (vx - uy);
    }
    const Eigen::Vector2d dw = edges.partialPivLu().solve(Eigen::Vector2d(q(dof(1, 2)) - q(dof(0, 2)), q(dof(2, 2)) - q(dof(0, 2))));
    const Eigen::Vector3d a(ux, vy, uy + vx);
    const Eigen::Vector3d eps = a + 0.5 * Eigen::Vector3d(dw.x() * dw.x(), dw.y() * dw.y(), 2 * dw.x() * dw.y() + 2 * (ux * uy + vx * vy));
    const double expected = 0.5 * e.area() * (eps.dot(am * eps) - a.dot(am * a));
    const Eigen::VectorXd x = t.transpose() * q;  // global DOF (all free, node-major)
    EXPECT_NEAR(assembly.force->energy(x), expected, 1e-12 * std::abs(expected)) << "trial " << trial;
  }
}

TEST(YafecShellTriangle, InplaneShearForceIsTheGradientOfItsEnergyInEveryForm) {
  // The plate_with_inplane_shear kind: f = grad energy by central differences (E is quartic:
  // truncation (h/|x|)^2 ~ 1e-10 and rounding eps |x| / h ~ 1e-11 relative at h = 1e-7), and the
  // multilinear, tensor and tangent forms agree with f (the same sums reordered: rounding).
  const FemModel model = build_model(load_model_config(kPlateFile, {"mesh.nx=4", "mesh.ny=2"}));
  const VonKarmanForce& force = *model.force;
  ASSERT_EQ(force.kind(), VonKarmanKind::plate_with_inplane_shear);
  const Eigen::Index n = model.system.dof();
  std::mt19937 rng(21);
  std::uniform_real_distribution<double> u(-1e-2, 1e-2);
  Eigen::VectorXd x(n);
  for (auto& v : x) v = u(rng);
  const Eigen::VectorXd f = force(x);
  for (Eigen::Index j = 0; j < n; ++j) {
    const double h = 1e-7;
    Eigen::VectorXd xp = x, xm = x;
    xp[j] += h, xm[j] -= h;
    EXPECT_NEAR((force.energy(xp) - force.energy(xm)) / (2 * h), f[j], 1e-8 * f.norm()) << "DOF " << j;
  }
  const Eigen::VectorXcd xc = x.cast<std::complex<double>>();
  Eigen::VectorXcd f2(n), f3(n);
  force.quadratic(xc, xc, f2);
  force.cubic(xc, xc, xc, f3);
  EXPECT_LT((f2 + f3 - f.cast<std::complex<double>>()).norm(), 1e-12 * f.norm());
  const TensorForce tensors = force.to_tensor_force();
  EXPECT_LT((tensors(x) - f).norm(), 1e-12 * f.norm());
  const Eigen::VectorXcd p = 1e-2 * Eigen::VectorXcd::Random(n), q = 1e-2 * Eigen::VectorXcd::Random(n),
                         r = 1e-2 * Eigen::VectorXcd::Random(n);
  Eigen::VectorXcd qa(n), qb(n), ca(n), cb(n);
  force.quadratic(p, q, qa);
  tensors.quadratic(p, q, qb);
  force.cubic(p, q, r, ca);
  tensors.cubic(p, q, r, cb);
  EXPECT_LT((qa - qb).norm(), 1e-12 * qa.norm());
  EXPECT_LT((ca - cb).norm(), 1e-12 * ca.norm());
  const Eigen::MatrixXd ta(force.tangent(x)), tb(tensors.tangent(x));
  EXPECT_LT((ta - tb).norm(), 1e-12 * ta.norm());
}

TEST(YafecShellTriangle, VonKarmanStrainIsShellTrianglesPlusTheInplaneShearTerm) {
  // The basic strain (alpha_b = 1) is Allman's mean strain, ShellTriangle's centroid point, and
  // the slopes are the same linear-w slopes: TriShellElement's von Kármán strain is ssmkit's
  // plus the u_x u_y + v_x v_y term. Compared on a triangle whose first edge is along +x
  // (element frame = global frame).
  Eigen::Matrix3d nodes;
  nodes << 0.1, 0.2, 0.0, 0.37, 0.2, 0.0, 0.18, 0.43, 0.0;
  const YafecShellTriangle yafec(nodes, kAluminium, kThickness);
  ShellTriangleOptions options;
  options.thickness = kThickness;
  const ShellTriangle allman(nodes, kAluminium, options);
  const VonKarmanPoint a = yafec.von_karman_points().at(0), b = allman.von_karman_points().at(0);
  EXPECT_NEAR(a.weight, b.weight, 1e-15);
  EXPECT_LT((a.Bm - b.Bm).norm(), 1e-12 * b.Bm.norm());
  EXPECT_LT((a.G.topRows(2) - b.G).norm(), 1e-12 * b.G.norm());  // [w_x, w_y]; rows 2..5: u_x, u_y, v_x, v_y
  EXPECT_LT((a.Dm - b.Dm).norm(), 1e-12 * b.Dm.norm());
}

TEST(YafecShellTriangle, BadVariantKeysAreNamed) {
  EXPECT_THAT(error_of([] { load_model_config(kPlateFile, {"element_variant=lumped"}); }),
              AllOf(HasSubstr(kPlateFile), HasSubstr("element_variant = lumped"), HasSubstr("consistent"),
                    HasSubstr("yafec_trishell")));
  const std::string beam = std::string(SSMKIT_SOURCE_DIR) + "/data/configs/ssmtool-vonkarman-beam.yaml";
  EXPECT_THAT(error_of([&] { load_model_config(beam, {"element_variant=yafec_trishell"}); }),
              AllOf(HasSubstr("element_variant"), HasSubstr("von_karman_plate")));
  EXPECT_THAT(error_of([] { YafecShellTriangle(Eigen::Matrix3d::Zero(), kAluminium, kThickness); }),
              HasSubstr("yafec_trishell.nodes"));
  EXPECT_THAT(error_of([] { YafecShellTriangle(skew_triangle(), kAluminium, -1.0); }),
              HasSubstr("yafec_trishell.thickness = -1"));
  // the default stays the consistent element
  EXPECT_EQ(load_model_config(kPlateFile, {"element_variant=consistent"}).element_variant, "consistent");
  EXPECT_EQ(ModelConfig{}.element_variant, "consistent");
}

}  // namespace
}  // namespace ssmkit::fem
