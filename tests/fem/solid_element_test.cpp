// The solid elements (solid_element.hpp) and the St. Venant-Kirchhoff force (solid_force.hpp):
// quadrature exactness, shape functions, the patch test on distorted meshes, the force against
// finite differences of its energy, the tangent against finite differences of the force, frame
// invariance under rigid rotations, and the quadrature-point composer against the multilinear forms.
#include <ssmkit/core/error.hpp>
#include <ssmkit/core/multi_index_set.hpp>
#include <ssmkit/fem/solid_assembly.hpp>

#include "../../fem/src/gauss_rules.hpp"
#include "composer_check.hpp"

#include <gtest/gtest.h>

#include <Eigen/Dense>

#include <cmath>
#include <complex>
#include <random>
#include <string>

namespace {

using namespace ssmkit;
using namespace ssmkit::fem;
using Complex = std::complex<double>;

const SolidKind kKinds[] = {SolidKind::hex8, SolidKind::hex20, SolidKind::hex27, SolidKind::tet4, SolidKind::tet10};

std::string kind_name(const ::testing::TestParamInfo<SolidKind>& info) { return solid_kind_name(info.param); }

bool is_tet(SolidKind k) { return k == SolidKind::tet4 || k == SolidKind::tet10; }

double factorial(int n) { return std::tgamma(n + 1.0); }

// The rules integrate monomials of the degree they claim exactly: over [-1, 1]^3,
// int x^a y^b z^c = prod (1 - (-1)^(k+1)) / (k + 1); over the unit tetrahedron a! b! c! / (a + b + c + 3)!.
TEST(SolidQuadrature, RulesAreExactForTheirDegree) {
  for (int n = 1; n <= 6; ++n) {
    const auto hex = detail::hexahedron_rule(n);
    const auto tet = detail::tetrahedron_rule(n);
    for (int a = 0; a <= 2 * n - 1; ++a)
      for (int b = 0; b <= 2 * n - 1; ++b)
        for (int c = 0; c <= 2 * n - 1; ++c) {
          const auto one = [](int k) { return k % 2 ? 0.0 : 2.0 / (k + 1); };
          double sum = 0;
          for (std::size_t p = 0; p < hex.points.size(); ++p)
            sum += hex.weights[p] * std::pow(hex.points[p](0), a) * std::pow(hex.points[p](1), b) * std::pow(hex.points[p](2), c);
          EXPECT_NEAR(sum, one(a) * one(b) * one(c), 1e-14) << "hex n = " << n << ": " << a << b << c;
          if (a + b + c > 2 * n - 1) continue;
          double tsum = 0;
          for (std::size_t p = 0; p < tet.points.size(); ++p)
            tsum += tet.weights[p] * std::pow(tet.points[p](0), a) * std::pow(tet.points[p](1), b) * std::pow(tet.points[p](2), c);
          EXPECT_NEAR(tsum, factorial(a) * factorial(b) * factorial(c) / factorial(a + b + c + 3), 1e-15) << "tet n = " << n << ": " << a << b << c;
        }
  }
}

// The 14-point rule of tet10: every monomial of total degree <= 5 exactly (weights > 0, points
// inside), as tetrahedron_rule(3) does with 27.
TEST(SolidQuadrature, FourteenPointTetrahedronRuleIsExactForDegreeFive) {
  const auto rule = detail::tetrahedron_rule_degree5();
  ASSERT_EQ(rule.points.size(), 14u);
  for (std::size_t p = 0; p < rule.points.size(); ++p) {
    EXPECT_GT(rule.weights[p], 0);
    EXPECT_GT(rule.points[p].minCoeff(), 0);
    EXPECT_LT(rule.points[p].sum(), 1);
  }
  for (int a = 0; a <= 5; ++a)
    for (int b = 0; a + b <= 5; ++b)
      for (int c = 0; a + b + c <= 5; ++c) {
        double sum = 0;
        for (std::size_t p = 0; p < rule.points.size(); ++p)
          sum += rule.weights[p] * std::pow(rule.points[p](0), a) * std::pow(rule.points[p](1), b) * std::pow(rule.points[p](2), c);
        EXPECT_NEAR(sum, factorial(a) * factorial(b) * factorial(c) / factorial(a + b + c + 3), 1e-16) << a << b << c;
      }
}

// On an affine tet10 (straight edges, midside nodes at the midpoints) every integrand of M and K is
// a polynomial of degree <= 4: the 14-point rule and the 27-point conical rule give the same
// matrices to rounding.
TEST(SolidQuadrature, FourteenAndTwentySevenPointRulesGiveTheSameTet10Matrices) {
  Eigen::MatrixXd x = solid_reference_nodes(SolidKind::tet10);
  Eigen::Matrix3d A;
  A << 2.0, 0.3, -0.2, 0.1, 1.5, 0.4, -0.3, 0.2, 0.8;
  x = (x * A.transpose()).rowwise() + Eigen::RowVector3d(0.5, -1.0, 2.0);
  const Material m;
  const SolidRule r14 = solid_rule(SolidKind::tet10, false), r27 = solid_rule(SolidKind::tet10, false, 3);
  ASSERT_EQ(r14.points, 14);
  ASSERT_EQ(r27.points, 27);
  const SolidElement e14(SolidKind::tet10, x, m, r14, r14), e27(SolidKind::tet10, x, m, r27, r27);
  EXPECT_LT((e14.mass() - e27.mass()).norm(), 1e-13 * e27.mass().norm());
  EXPECT_LT((e14.stiffness() - e27.stiffness()).norm(), 1e-13 * e27.stiffness().norm());
}

class SolidShape : public ::testing::TestWithParam<SolidKind> {};

// N_a(x_b) = delta_ab; sum N = 1 and sum N x_a = x (linear completeness); dN against central
// differences (step 1e-5: error ~ 1e-10 times the third derivative, at most ~1e-9 here).
TEST_P(SolidShape, InterpolatesAndDifferentiates) {
  const SolidKind kind = GetParam();
  const Eigen::MatrixXd ref = solid_reference_nodes(kind);
  const int n = solid_node_count(kind);
  Eigen::VectorXd N, Np, Nm;
  Eigen::MatrixXd dN, unused;
  for (int b = 0; b < n; ++b) {
    solid_shape(kind, ref.row(b).transpose(), N, dN);
    for (int a = 0; a < n; ++a) EXPECT_NEAR(N(a), a == b ? 1.0 : 0.0, 1e-14);
  }
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> u(is_tet(kind) ? 0.0 : -1.0, is_tet(kind) ? 0.3 : 1.0);
  for (int trial = 0; trial < 5; ++trial) {
    const Eigen::Vector3d xi(u(rng), u(rng), u(rng));
    solid_shape(kind, xi, N, dN);
    EXPECT_NEAR(N.sum(), 1.0, 1e-14);
    EXPECT_LT((ref.transpose() * N - xi).norm(), 1e-14);
    EXPECT_LT((ref.transpose() * dN - Eigen::Matrix3d::Identity()).norm(), 1e-13);
    for (int d = 0; d < 3; ++d) {
      const double h = 1e-5;
      solid_shape(kind, xi + h * Eigen::Vector3d::Unit(d), Np, unused);
      solid_shape(kind, xi - h * Eigen::Vector3d::Unit(d), Nm, unused);
      EXPECT_LT(((Np - Nm) / (2 * h) - dN.col(d)).lpNorm<Eigen::Infinity>(), 1e-9) << "direction " << d;
    }
  }
}

INSTANTIATE_TEST_SUITE_P(Kinds, SolidShape, ::testing::ValuesIn(kKinds), kind_name);

// A 2 x 2 x 2 box whose interior grid nodes are moved: corner-grid nodes at random, the nodes
// of quadratic elements to the midpoints of their (straight) edges, faces and cells, so every
// element stays an isoparametric image of a trilinear map (hexahedra) or affine (tetrahedra).
SolidMesh distorted_box(SolidKind kind, double amount, unsigned seed) {
  BoxMeshOptions o;
  o.size = {2.0, 1.5, 1.0};
  o.cells = {2, 2, 2};
  o.kind = kind;
  SolidMesh mesh = box_mesh(o);
  // the vertex grid: nodes at multiples of the cell size; move the interior one (1, 1, 1)
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(-amount, amount);
  const Eigen::RowVector3d cell(1.0, 0.75, 0.5), centre(1.0, 0.75, 0.5);
  const Eigen::RowVector3d move(u(rng) * cell(0), u(rng) * cell(1), u(rng) * cell(2));
  // every node's displacement: trilinear hat of the centre vertex (1 at the centre, 0 on the boundary)
  for (Eigen::Index i = 0; i < mesh.mesh.node_count(); ++i) {
    double hat = 1;
    for (int d = 0; d < 3; ++d) hat *= std::max(0.0, 1 - std::abs(mesh.mesh.nodes(i, d) - centre(d)) / cell(d));
    mesh.mesh.nodes.row(i) += hat * move;
  }
  if (kind == SolidKind::tet10) {  // straight edges: the midpoints of the moved corners
    const int edges[6][2] = {{0, 1}, {1, 2}, {2, 0}, {0, 3}, {1, 3}, {2, 3}};
    for (Eigen::Index e = 0; e < mesh.mesh.element_count(); ++e)
      for (int k = 0; k < 6; ++k)
        mesh.mesh.nodes.row(mesh.mesh.connectivity(e, 4 + k)) =
            (mesh.mesh.nodes.row(mesh.mesh.connectivity(e, edges[k][0])) + mesh.mesh.nodes.row(mesh.mesh.connectivity(e, edges[k][1]))) / 2;
  }
  return mesh;
}

class SolidPatch : public ::testing::TestWithParam<SolidKind> {};

// Patch test: a linear displacement field u = A X + c is reproduced exactly, so the internal
// force K u vanishes at every node not on the boundary, and the linear rules integrate the
// distorted elements exactly (hexahedra: adj(J) dN of degree <= 4 a direction on hex20/27,
// 2 on hex8; tetrahedra affine): rounding only, 1e-11 of ||K|| ||u||.
TEST_P(SolidPatch, LinearFieldsGiveZeroInteriorForce) {
  const SolidKind kind = GetParam();
  const SolidMesh mesh = distorted_box(kind, 0.3, 11);
  const DofMap dofs(mesh.mesh.node_count(), 3, {});
  Material m;
  m.youngs_modulus = 200.0, m.poisson_ratio = 0.3, m.density = 1.0;
  const SolidAssembly a = assemble_solid(mesh, m, dofs);
  Eigen::Matrix3d A;
  A << 1.0, 0.2, -0.3, 0.4, -0.5, 0.6, 0.1, 0.7, 0.8;
  const Eigen::Vector3d c(0.3, -0.2, 0.1);
  Eigen::VectorXd u(dofs.full_count());
  for (Eigen::Index i = 0; i < mesh.mesh.node_count(); ++i) u.segment<3>(3 * i) = A * mesh.mesh.nodes.row(i).transpose() + c;
  const Eigen::VectorXd f = a.K * u;
  std::vector<bool> boundary(static_cast<std::size_t>(mesh.mesh.node_count()), false);
  for (const NodeGroup& g : mesh.groups)
    for (Eigen::Index i : g.nodes) boundary[static_cast<std::size_t>(i)] = true;
  double interior = 0;
  int count = 0;
  for (Eigen::Index i = 0; i < mesh.mesh.node_count(); ++i)
    if (!boundary[static_cast<std::size_t>(i)]) interior = std::max(interior, f.segment<3>(3 * i).lpNorm<Eigen::Infinity>()), ++count;
  EXPECT_GT(count, 0);
  const double scale = Eigen::MatrixXd(a.K).cwiseAbs().maxCoeff() * u.lpNorm<Eigen::Infinity>();
  EXPECT_LT(interior, 1e-11 * scale);
  // the boundary forces are the constant stress's tractions: they balance (sum zero)
  Eigen::Vector3d total = Eigen::Vector3d::Zero();
  for (Eigen::Index i = 0; i < mesh.mesh.node_count(); ++i) total += f.segment<3>(3 * i);
  EXPECT_LT(total.norm(), 1e-11 * scale);
  // mass: u^T M u of a uniform unit translation is rho times the volume (2 x 1.5 x 1, unchanged by the interior move)
  Eigen::VectorXd t = Eigen::VectorXd::Zero(dofs.full_count());
  for (Eigen::Index i = 0; i < mesh.mesh.node_count(); ++i) t(3 * i) = 1;
  EXPECT_NEAR(t.dot(a.M * t), 3.0, 1e-12);
  EXPECT_NEAR(a.volume, 3.0, 1e-12);
  EXPECT_NEAR(a.body_loads.col(0).sum(), 3.0, 1e-12);
  // the strain operator's K = B^T B
  SolidAssemblyOptions with_b;
  with_b.strain_operator = true;
  const SolidAssembly b = assemble_solid(mesh, m, dofs, with_b);
  EXPECT_LT(Eigen::MatrixXd(b.B.transpose() * b.B - a.K).cwiseAbs().maxCoeff(), 1e-12 * Eigen::MatrixXd(a.K).cwiseAbs().maxCoeff());
}

INSTANTIATE_TEST_SUITE_P(Kinds, SolidPatch, ::testing::ValuesIn(kKinds), kind_name);

struct ForceCase {
  SolidAssembly assembly;
  DofMap dofs;
  SolidMesh mesh;
};

ForceCase force_case(SolidKind kind, bool clamp) {
  SolidMesh mesh = distorted_box(kind, 0.2, 5);
  std::vector<Eigen::Index> fixed;
  if (clamp)
    for (Eigen::Index i : mesh.group("x_min", "test").nodes)
      for (int k = 0; k < 3; ++k) fixed.push_back(3 * i + k);
  DofMap dofs(mesh.mesh.node_count(), 3, fixed);
  Material m;
  m.youngs_modulus = 100.0, m.poisson_ratio = 0.25, m.density = 1.0;
  SolidAssembly a = assemble_solid(mesh, m, dofs);
  return {std::move(a), std::move(dofs), std::move(mesh)};
}

Eigen::VectorXd random_vector(Eigen::Index n, unsigned seed, double scale) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(-scale, scale);
  Eigen::VectorXd v(n);
  for (Eigen::Index i = 0; i < n; ++i) v(i) = u(rng);
  return v;
}

class SolidForceChecks : public ::testing::TestWithParam<SolidKind> {};

// f is the gradient of energy(): along a line the energy is a quartic polynomial in the step,
// so the five-point difference (-E(2h) + 8 E(h) - 8 E(-h) + E(-2h)) / 12h is its exact
// derivative; what remains is rounding, ~ eps |E| / h (h = 1e-2): 1e-10 relative.
TEST_P(SolidForceChecks, ForceIsTheGradientOfTheStrainEnergy) {
  const ForceCase c = force_case(GetParam(), true);
  const SolidForce& f = *c.assembly.force;
  const Eigen::VectorXd x = random_vector(f.dof(), 1, 0.1);
  const Eigen::VectorXd fx = f(x);
  for (unsigned k = 0; k < 3; ++k) {
    const Eigen::VectorXd d = random_vector(f.dof(), 10 + k, 1.0);
    const double h = 1e-2;
    const auto E = [&](double t) { return f.energy(x + t * d); };
    const double fd = (-E(2 * h) + 8 * E(h) - 8 * E(-h) + E(-2 * h)) / (12 * h);
    EXPECT_NEAR(fd, fx.dot(d), 1e-10 * (std::abs(fx.dot(d)) + std::abs(E(h)) / h));
  }
  // the quadratic and cubic parts: f(s x) = s^2 f2(x, x) + s^3 f3(x, x, x) for every s
  Eigen::VectorXcd f2(f.dof()), f3(f.dof());
  const Eigen::VectorXcd xc = x.cast<Complex>();
  f.quadratic(xc, xc, f2);
  f.cubic(xc, xc, xc, f3);
  for (double s : {0.5, -2.0}) {
    const Eigen::VectorXd expected = s * s * f2.real() + s * s * s * f3.real();
    EXPECT_LT((f(s * x) - expected).norm(), 1e-13 * expected.norm());
  }
}

// df/dx against differences of f: f along a line is a cubic polynomial, so the five-point
// difference is exact up to rounding (1e-10 relative at h = 1e-2).
TEST_P(SolidForceChecks, TangentMatchesDifferencesOfTheForce) {
  const ForceCase c = force_case(GetParam(), true);
  const SolidForce& f = *c.assembly.force;
  const Eigen::VectorXd x = random_vector(f.dof(), 2, 0.1);
  const Eigen::SparseMatrix<double> t = f.tangent(x);
  EXPECT_LT(Eigen::MatrixXd(t - Eigen::SparseMatrix<double>(t.transpose())).norm(), 1e-13 * Eigen::MatrixXd(t).norm());
  const Eigen::VectorXd d = random_vector(f.dof(), 3, 1.0);
  const double h = 1e-2;
  const auto F = [&](double s) { return Eigen::VectorXd(f(x + s * d)); };
  const Eigen::VectorXd fd = (-F(2 * h) + 8 * F(h) - 8 * F(-h) + F(-2 * h)) / (12 * h);
  EXPECT_LT((t * d - fd).norm(), 1e-10 * (fd.norm() + F(h).norm() / h));
}

// Frame invariance (exact for St. Venant-Kirchhoff): with the deformation X + u rotated by R,
// u' = R (X + u) - X, the total internal force K u + f(u) rotates node by node; a rigid rotation
// (u = 0) gives zero force. Rounding only: 1e-11 relative.
TEST_P(SolidForceChecks, InternalForceIsFrameInvariant) {
  const ForceCase c = force_case(GetParam(), false);
  const SolidForce& f = *c.assembly.force;
  const Eigen::SparseMatrix<double>& K = c.assembly.K;
  const Eigen::Matrix3d R = (Eigen::AngleAxisd(0.9, Eigen::Vector3d(1, 2, -0.5).normalized())).toRotationMatrix();
  const Eigen::Index nodes = c.mesh.mesh.node_count();
  const Eigen::VectorXd u = random_vector(3 * nodes, 7, 0.05);
  Eigen::VectorXd rotated(3 * nodes), rigid(3 * nodes);
  for (Eigen::Index i = 0; i < nodes; ++i) {
    const Eigen::Vector3d X = c.mesh.mesh.nodes.row(i).transpose();
    rotated.segment<3>(3 * i) = R * (X + u.segment<3>(3 * i)) - X;
    rigid.segment<3>(3 * i) = R * X - X;
  }
  const Eigen::VectorXd total = K * u + f(u), total_rotated = K * rotated + f(rotated);
  Eigen::VectorXd expected(3 * nodes);
  for (Eigen::Index i = 0; i < nodes; ++i) expected.segment<3>(3 * i) = R * total.segment<3>(3 * i);
  EXPECT_LT((total_rotated - expected).norm(), 1e-11 * total.norm());
  const Eigen::VectorXd linear_part = K * rigid;
  EXPECT_LT((linear_part + f(rigid)).norm(), 1e-11 * linear_part.norm());  // the nonlinear part cancels K's
}

// The quadrature-point composer against the generic composer (quadratic() and cubic() per
// unordered pair and triple) to order 5 in 2 variables, random complex coefficients: the same
// finite sums grouped differently, rounding only (1e-12 relative); add_conjugate against add.
TEST_P(SolidForceChecks, ComposerAgreesWithTheMultilinearForms) {
  const ForceCase c = force_case(GetParam(), true);
  const SolidForce& force = *c.assembly.force;
  const Eigen::Index n = force.dof();
  unsigned seed = 100;
  fem::testing::expect_composer_agrees_with_the_generic_one(force, MultiIndexSet(2, 5), [&] {
    const Eigen::VectorXcd x = random_vector(n, seed, 1.0).cast<Complex>() + Complex(0, 1) * random_vector(n, seed + 1, 1.0).cast<Complex>();
    seed += 2;
    return x;
  });
  seed = 300;
  fem::testing::expect_conjugates_agree_with_the_generic_one(force, 5, [&] {
    const Eigen::VectorXcd x = random_vector(n, seed, 1.0).cast<Complex>() + Complex(0, 1) * random_vector(n, seed + 1, 1.0).cast<Complex>();
    seed += 2;
    return x;
  });
  // conjugates: index 2 = conj(index 1) data; its pair with itself composes like the generic one
  const auto a = force.make_composer();
  const auto b = force.NonlinearForce::make_composer();
  Eigen::VectorXcd expected(n), got(n);
  const Eigen::VectorXcd x1 = random_vector(n, 1, 1.0).cast<Complex>() + Complex(0, 1) * random_vector(n, 2, 1.0).cast<Complex>();
  a->add(0, x1), b->add(0, x1);
  a->add_conjugate(1, 0, x1.conjugate(), {}, {});
  b->add(1, x1.conjugate());
  const std::array<Eigen::Index, 2> pairs[] = {{0, 1}, {1, 0}};
  a->compose(2, pairs, {}, got);
  b->compose(2, pairs, {}, expected);
  EXPECT_LT((got - expected).norm(), 1e-12 * expected.norm());
  // A conjugate stores nothing of its own (it reads index 0's values); the conjugate of a
  // conjugate (index 3 = x1 again) reads them unconjugated; both sides conjugated in one pair.
  const std::size_t one_index = a->bytes_per_index();
  EXPECT_EQ(a->bytes(), 2 * one_index);  // index 0 and the composed index 2
  a->add_conjugate(3, 1, x1, {}, {});
  b->add(3, x1);
  EXPECT_EQ(a->bytes(), 2 * one_index);
  const std::array<Eigen::Index, 2> both[] = {{1, 1}, {1, 3}, {3, 1}};
  a->compose(4, both, {}, got);
  b->compose(4, both, {}, expected);
  EXPECT_LT((got - expected).norm(), 1e-12 * expected.norm());
}

INSTANTIATE_TEST_SUITE_P(Kinds, SolidForceChecks, ::testing::ValuesIn(kKinds), kind_name);

TEST(SolidElementErrors, InvertedElementIsNamed) {
  SolidMesh mesh = box_mesh(BoxMeshOptions{{1, 1, 1}, {2, 1, 1}, SolidKind::hex8});
  std::swap(mesh.mesh.connectivity(1, 0), mesh.mesh.connectivity(1, 4));  // element 1 turned inside out
  const DofMap dofs(mesh.mesh.node_count(), 3, {});
  try {
    assemble_solid(mesh, Material{}, dofs);
    FAIL() << "no error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("element 1"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("det J"), std::string::npos) << e.what();
  }
}

TEST(SolidElementErrors, RigidMotionsMustBeSuppressed) {
  const SolidMesh mesh = box_mesh(BoxMeshOptions{{4, 1, 1}, {4, 1, 1}, SolidKind::hex8});
  // fixing only u on x_min leaves v, w translations and a rotation free
  std::vector<Eigen::Index> fixed;
  for (Eigen::Index i : mesh.group("x_min", "test").nodes) fixed.push_back(3 * i);
  EXPECT_THROW(require_solid_rigid_motion_suppressed(mesh, DofMap(mesh.mesh.node_count(), 3, fixed)), Error);
  for (Eigen::Index i : mesh.group("x_min", "test").nodes) fixed.push_back(3 * i + 1), fixed.push_back(3 * i + 2);
  EXPECT_NO_THROW(require_solid_rigid_motion_suppressed(mesh, DofMap(mesh.mesh.node_count(), 3, fixed)));
  EXPECT_THROW(mesh.group("top", "dirichlet[0].group"), Error);
  EXPECT_EQ(&mesh.group("2", "key"), &mesh.group("x_max", "key"));
}

}  // namespace
