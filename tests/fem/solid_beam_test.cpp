// Solid elements on a beam: a free-free beam's first bending frequency under refinement (the
// convergence rate each element shows), and a cantilever's tip deflection under a uniform body
// load and its first frequency against beam theory.
#include <ssmkit/core/eigen_solver.hpp>
#include <ssmkit/core/sparse_factorization.hpp>
#include <ssmkit/fem/solid_assembly.hpp>

#include <gtest/gtest.h>

#include <cmath>
#include <string>

namespace {

using namespace ssmkit;
using namespace ssmkit::fem;

// 10 x 1 x 0.8 beam, E = 1000, nu = 0.3, rho = 1: the first bending mode is the one in z.
constexpr double kL = 10, kB = 1, kH = 0.8;
Material beam_material() {
  Material m;
  m.youngs_modulus = 1000, m.poisson_ratio = 0.3, m.density = 1;
  return m;
}
SolidMesh beam_mesh(SolidKind kind, int refinement) {
  return box_mesh(BoxMeshOptions{{kL, kB, kH}, {4 * refinement, refinement, refinement}, kind});
}
double euler_bernoulli(double beta_l) {
  const double I = kB * kH * kH * kH / 12, A = kB * kH;
  return beta_l * beta_l / (kL * kL) * std::sqrt(beam_material().youngs_modulus * I / (beam_material().density * A));
}

// The first elastic frequency of the free beam: 6 rigid motions at 0, shift -1 (K + M is
// positive definite).
double free_free_frequency(SolidKind kind, int refinement) {
  const SolidMesh mesh = beam_mesh(kind, refinement);
  const SolidAssembly a = assemble_solid(mesh, beam_material(), DofMap(mesh.mesh.node_count(), 3, {}));
  SymmetricEigenOptions o;
  o.count = 7, o.shift = -1;
  const SymmetricEigenResult r = symmetric_eigenpairs(a.K, a.M, o);
  EXPECT_TRUE(r.summary.converged) << r.summary.message;
  EXPECT_LT(std::abs(r.eigenvalues(5)), 1e-8 * r.eigenvalues(6));  // the sixth rigid motion
  return std::sqrt(r.eigenvalues(6));
}

struct RateCase {
  SolidKind kind;
  int coarse;      // refinements coarse, 2 coarse, 4 coarse
  double minimum;  // asserted lower bound of the measured rate
};

class SolidFrequencyRate : public ::testing::TestWithParam<RateCase> {};

// A conforming Galerkin method with consistent mass bounds eigenvalues from above and, on nested
// meshes, decreases them monotonically. The free beam has no singularity, so the error of
// omega^2 falls as h^(2p): 4 for the quadratic kinds, 2 for hex8 and tet4. The rate measured from
// three meshes, log2((w_h - w_h/2) / (w_h/2 - w_h/4)), is still pre-asymptotic on these meshes of
// at most 8,019 DOF: hex27 3.56, hex20 3.52, tet10 3.04 (refinements 1, 2, 4); hex8 1.79 and
// tet4 1.42 (2, 4, 8: both lock in bending and approach the rate from below). The bounds hold
// those values with a margin of about 0.3.
TEST_P(SolidFrequencyRate, ConvergesMonotonicallyAtTheElementsRate) {
  const auto [kind, coarse, minimum] = GetParam();
  const double w1 = free_free_frequency(kind, coarse), w2 = free_free_frequency(kind, 2 * coarse),
               w4 = free_free_frequency(kind, 4 * coarse);
  EXPECT_GT(w1, w2);
  EXPECT_GT(w2, w4);
  const double rate = std::log2((w1 - w2) / (w2 - w4));
  EXPECT_GT(rate, minimum) << "w = " << w1 << ", " << w2 << ", " << w4;
  EXPECT_LT(rate, minimum + 1.5);
  // beam theory: Euler-Bernoulli's 4.7300^2 sqrt(EI / rho A) / L^2 = 1.6339 exceeds the solid's
  // 1.598 by the shear and rotary inertia of h / L = 0.08 (Timoshenko: about 2 %); the locking
  // linear kinds are still above it (hex8 1.649, tet4 1.768 at 32 x 8 x 8 cells)
  const double eb = euler_bernoulli(4.730040745);
  const bool linear = kind == SolidKind::hex8 || kind == SolidKind::tet4;
  EXPECT_LT(w4, eb * (linear ? 1.1 : 1.0));
  EXPECT_GT(w4, 0.97 * eb);
}

INSTANTIATE_TEST_SUITE_P(Kinds, SolidFrequencyRate,
                         ::testing::Values(RateCase{SolidKind::hex27, 1, 3.2}, RateCase{SolidKind::hex20, 1, 3.2},
                                           RateCase{SolidKind::tet10, 1, 2.7}, RateCase{SolidKind::hex8, 2, 1.5},
                                           RateCase{SolidKind::tet4, 2, 1.1}),
                         [](const auto& info) { return solid_kind_name(info.param.kind); });

// Cantilever (x_min clamped) under a uniform body load b = 1 in z (q = b A per length): tip
// deflection against Euler-Bernoulli q L^4 / 8 E I = 23.4375 with Timoshenko's shear term
// q L^2 / (2 kappa G A) = 0.153 (0.65 %), and the first frequency against 1.8751^2 sqrt(EI / rho A) / L^2.
// The 3-D clamp (no Poisson contraction at the root) stiffens and its edge singularity slows the
// static convergence (hex27: rate 1.47 from the three meshes, against 4 for smooth solutions),
// so the deflection is checked to approach the beam values from below within 1 %; the frequency
// (an upper bound) to 0.3 % above Euler-Bernoulli.
TEST(SolidCantilever, TipDeflectionAndFrequencyMatchBeamTheory) {
  const double I = kB * kH * kH * kH / 12, A = kB * kH, E = beam_material().youngs_modulus;
  const double q = A, eb = q * std::pow(kL, 4) / (8 * E * I);
  double previous_tip = 0, previous_w = 1e300;
  for (int r : {1, 2, 4}) {
    const SolidMesh mesh = beam_mesh(SolidKind::hex27, r);
    std::vector<Eigen::Index> fixed;
    for (Eigen::Index i : mesh.group("x_min", "test").nodes)
      for (int k = 0; k < 3; ++k) fixed.push_back(3 * i + k);
    const DofMap dofs(mesh.mesh.node_count(), 3, fixed);
    const SolidAssembly a = assemble_solid(mesh, beam_material(), dofs);
    SparseFactorization<double> k(FactorizationBackend::automatic, true);
    k.analyze(a.K);
    k.factorize(a.K);
    const Eigen::VectorXd u = k.solve(a.body_loads.col(2));
    double tip = 0;
    const auto& end = mesh.group("x_max", "test").nodes;
    for (Eigen::Index i : end) tip += u(dofs.free_index(3 * i + 2));
    tip /= static_cast<double>(end.size());
    EXPECT_GT(tip, previous_tip) << "refinement " << r;  // stiffness decreases under refinement
    previous_tip = tip;
    SymmetricEigenOptions o;
    o.count = 1;
    const SymmetricEigenResult e = symmetric_eigenpairs(a.K, a.M, o);
    const double w = std::sqrt(e.eigenvalues(0));
    EXPECT_LT(w, previous_w);
    previous_w = w;
  }
  EXPECT_LT(previous_tip, eb);
  EXPECT_GT(previous_tip, 0.99 * eb);
  const double w_eb = euler_bernoulli(1.875104069);
  EXPECT_GT(previous_w, w_eb);
  EXPECT_LT(previous_w, 1.003 * w_eb);
}

}  // namespace
