// The von Kármán beam element and the VonKarmanForce against independent computations.
#include "beam_fixture.hpp"

#include <ssmkit/core/multi_index_set.hpp>
#include <ssmkit/core/splittings.hpp>
#include <ssmkit/core/tensor_force.hpp>
#include <ssmkit/fem/assembly.hpp>
#include <ssmkit/fem/beam_element.hpp>
#include <ssmkit/fem/beam_mesh.hpp>

#include <gtest/gtest.h>

#include <Eigen/Dense>

#include <cmath>
#include <random>

namespace ssmkit::fem {
namespace {

const Material kMaterial{70e9, 0.3, 2700};
const BeamSection kSection{1e-3, 1.0};

// Strain energy of one element written out from its definition
// ∫ [EA/2 (u' + w'^2/2)^2 + EI/2 w''^2] dx with the shape functions differentiated by hand and
// a composite Simpson rule (2000 panels: error ~ (l/2000)^4 relative, far below the checks).
double independent_energy(const Eigen::VectorXd& q, double l) {
  const double ea = kMaterial.youngs_modulus * kSection.area(), ei = kMaterial.youngs_modulus * kSection.second_moment();
  const auto integrand = [&](double x) {
    const double s = x / l;
    const double du = (q[3] - q[0]) / l;
    const double dw = q[1] * (-6 * s + 6 * s * s) / l + q[2] * (1 - 4 * s + 3 * s * s) + q[4] * (6 * s - 6 * s * s) / l +
                      q[5] * (-2 * s + 3 * s * s);
    const double ddw = q[1] * (-6 + 12 * s) / (l * l) + q[2] * (-4 + 6 * s) / l + q[4] * (6 - 12 * s) / (l * l) + q[5] * (-2 + 6 * s) / l;
    const double eps = du + 0.5 * dw * dw;
    return 0.5 * ea * eps * eps + 0.5 * ei * ddw * ddw;
  };
  const int panels = 2000;
  const double h = l / panels;
  double sum = integrand(0) + integrand(l);
  for (int i = 1; i < panels; ++i) sum += (i % 2 ? 4.0 : 2.0) * integrand(i * h);
  return sum * h / 3;
}

// One free element assembled as a model (no boundary conditions): K q + f(q) is the element's force.
struct SingleElement {
  Mesh mesh = beam_mesh(0.1, 1);
  DofMap dofs{2, 3, {}};
  Assembly assembly = assemble(mesh, [](Eigen::Index, const Eigen::MatrixXd& xyz) {
    return std::make_unique<VonKarmanBeamElement>(xyz(0, 0), xyz(1, 0), kMaterial, kSection);
  }, dofs);
};

Eigen::VectorXd sample_state(int n, std::mt19937& rng, double w_scale) {
  std::uniform_real_distribution<double> unit(-1, 1);
  Eigen::VectorXd x(n);
  for (int i = 0; i < n; ++i) x[i] = unit(rng) * (i % 3 == 0 ? 1e-2 * w_scale * w_scale : i % 3 == 1 ? w_scale : 10 * w_scale);
  return x;
}

TEST(VonKarmanBeamElement, EnergyMatchesIndependentIntegration) {
  SingleElement e;
  std::mt19937 rng(1);
  for (int trial = 0; trial < 5; ++trial) {
    const Eigen::VectorXd q = sample_state(6, rng, 5e-3);
    const double ours = 0.5 * q.dot(e.assembly.K * q) + e.assembly.force->energy(q);
    // exact 5-point Gauss vs Simpson(2000): agreement to ~1e-12 relative
    EXPECT_NEAR(ours, independent_energy(q, 0.1), 1e-10 * std::abs(ours));
  }
}

TEST(VonKarmanBeamElement, InternalForceIsGradientOfStrainEnergy) {
  SingleElement e;
  std::mt19937 rng(2);
  for (int trial = 0; trial < 5; ++trial) {
    const Eigen::VectorXd q = sample_state(6, rng, 5e-3);
    const Eigen::VectorXd force = e.assembly.K * q + (*e.assembly.force)(q);
    for (int i = 0; i < 6; ++i) {
      // central differences: truncation O(h^2 E''') with h = 1e-4 |q_i| -> ~1e-8 relative
      const double h = 1e-4 * std::max(std::abs(q[i]), 1e-6);
      Eigen::VectorXd qp = q, qm = q;
      qp[i] += h, qm[i] -= h;
      const double fd = (independent_energy(qp, 0.1) - independent_energy(qm, 0.1)) / (2 * h);
      EXPECT_NEAR(force[i], fd, 1e-6 * force.cwiseAbs().maxCoeff()) << "component " << i;
    }
  }
}

TEST(VonKarmanBeamElement, MatricesAgainstClosedForm) {
  const VonKarmanBeamElement e(0.0, 0.25, kMaterial, kSection);
  const Eigen::MatrixXd m = e.mass();
  // rigid translation in w carries the element's mass rho A l; in u as well
  Eigen::VectorXd tw = Eigen::VectorXd::Zero(6), tu = Eigen::VectorXd::Zero(6);
  tw[1] = tw[4] = 1;
  tu[0] = tu[3] = 1;
  const double mass = 2700 * 1e-3 * 0.25;
  EXPECT_NEAR(tw.dot(m * tw), mass, 1e-12 * mass);
  EXPECT_NEAR(tu.dot(m * tu), mass, 1e-12 * mass);
  // rigid motions are in the null space of K: translations and the rotation w = x, theta = 1
  Eigen::VectorXd rot = Eigen::VectorXd::Zero(6);
  rot[2] = rot[5] = 1, rot[4] = 0.25;
  const Eigen::MatrixXd k = e.stiffness();
  for (const auto* v : {&tw, &tu, &rot}) EXPECT_LT((k * *v).norm(), 1e-12 * k.norm());
  // the linear membrane part equals sum_p w Bm^T Dm Bm
  Eigen::MatrixXd membrane = Eigen::MatrixXd::Zero(6, 6);
  for (const auto& p : e.von_karman_points()) membrane += p.weight * p.Bm.transpose() * p.Dm * p.Bm;
  EXPECT_NEAR(membrane(0, 0), k(0, 0), 1e-12 * k(0, 0));
  EXPECT_NEAR(membrane(0, 3), k(0, 3), 1e-12 * k(0, 0));
  // the consistent load of q = 1 integrates to the element length
  EXPECT_NEAR(e.transverse_load(1.0)[1] + e.transverse_load(1.0)[4], 0.25, 1e-15);
}

TEST(VonKarmanForce, TangentMatchesFiniteDifferencesAndIsSymmetric) {
  const FemModel model = build_model(testing::beam_config(8));
  std::mt19937 rng(3);
  const Eigen::VectorXd x = sample_state(static_cast<int>(model.dofs.free_count()), rng, 2e-2);
  const Eigen::MatrixXd kt = Eigen::MatrixXd(model.force->tangent(x));
  EXPECT_LT((kt - kt.transpose()).norm(), 1e-12 * kt.norm());
  for (Eigen::Index j = 0; j < x.size(); ++j) {
    const double h = 1e-6 * std::max(std::abs(x[j]), 1e-4);
    Eigen::VectorXd xp = x, xm = x;
    xp[j] += h, xm[j] -= h;
    const Eigen::VectorXd fd = ((*model.force)(xp) - (*model.force)(xm)) / (2 * h);
    // f is cubic: central differences are exact up to h^2 f''' and rounding ~1e-9 relative
    EXPECT_LT((fd - kt.col(j)).norm(), 1e-6 * kt.norm()) << "column " << j;
  }
}

TEST(VonKarmanForce, MultilinearFormsReproduceTheForce) {
  const FemModel model = build_model(testing::beam_config(6));
  std::mt19937 rng(4);
  const Eigen::VectorXd x = sample_state(static_cast<int>(model.dofs.free_count()), rng, 2e-2);
  const Eigen::VectorXcd xc = x.cast<std::complex<double>>();
  Eigen::VectorXcd f2(x.size()), f3(x.size());
  model.force->quadratic(xc, xc, f2);
  model.force->cubic(xc, xc, xc, f3);
  const Eigen::VectorXd f = (*model.force)(x);
  EXPECT_LT((f2 + f3 - f.cast<std::complex<double>>()).norm(), 1e-12 * f.norm());
  // homogeneity: f(2x) = 4 f2(x, x) + 8 f3(x, x, x)
  const Eigen::VectorXd f_twice = (*model.force)(2 * x);
  EXPECT_LT((f_twice.cast<std::complex<double>>() - 4.0 * f2 - 8.0 * f3).norm(), 1e-12 * f_twice.norm());
}

TEST(VonKarmanForce, TensorFormAgreesWithQuadratureForm) {
  const FemModel model = build_model(testing::beam_config(5, "clamped-clamped"));
  const TensorForce tensors = model.force->to_tensor_force();
  std::mt19937 rng(5);
  const Eigen::Index n = model.dofs.free_count();
  for (int trial = 0; trial < 3; ++trial) {
    const Eigen::VectorXd x = sample_state(static_cast<int>(n), rng, 1e-2);
    const Eigen::VectorXd a = (*model.force)(x), b = tensors(x);
    EXPECT_LT((a - b).norm(), 1e-12 * a.norm());
    const Eigen::MatrixXd ta = Eigen::MatrixXd(model.force->tangent(x)), tb = Eigen::MatrixXd(tensors.tangent(x));
    EXPECT_LT((ta - tb).norm(), 1e-12 * ta.norm());
    Eigen::VectorXcd p = Eigen::VectorXcd::Random(n), q = Eigen::VectorXcd::Random(n), r = Eigen::VectorXcd::Random(n);
    p *= 1e-2, q *= 1e-2, r *= 1e-2;
    Eigen::VectorXcd qa(n), qb(n), ca(n), cb(n);
    model.force->quadratic(p, q, qa);
    tensors.quadratic(p, q, qb);
    model.force->cubic(p, q, r, ca);
    tensors.cubic(p, q, r, cb);
    EXPECT_LT((qa - qb).norm(), 1e-12 * qa.norm());
    EXPECT_LT((ca - cb).norm(), 1e-12 * ca.norm());
    // symmetry of the forms in their arguments
    Eigen::VectorXcd swapped(n);
    model.force->cubic(r, p, q, swapped);
    EXPECT_LT((swapped - ca).norm(), 1e-12 * ca.norm());
  }
}

TEST(NonlinearForce, CompositionCoefficientMatchesPolynomialExpansion) {
  // x(p) = X1 p + X2 p^2: f(x(p)) is a degree-6 polynomial in p; its p^3 coefficient is
  // 2 f2(X1, X2) + f3(X1, X1, X1), recovered here by exact interpolation at 7 Chebyshev points.
  const FemModel model = build_model(testing::beam_config(4));
  const Eigen::Index n = model.dofs.free_count();
  std::mt19937 rng(6);
  Eigen::MatrixXcd coefficients(n, 2);
  coefficients.col(0) = sample_state(static_cast<int>(n), rng, 1e-2).cast<std::complex<double>>();
  coefficients.col(1) = sample_state(static_cast<int>(n), rng, 1e-2).cast<std::complex<double>>();
  const std::array<std::array<int, 2>, 2> pairs{{{0, 1}, {1, 0}}};
  const std::array<std::array<int, 3>, 1> triples{{{0, 0, 0}}};
  const Eigen::VectorXcd composed = composition_coefficient(*model.force, coefficients, pairs, triples);
  Eigen::MatrixXd vandermonde(7, 7), values(7, n);
  for (int k = 0; k < 7; ++k) {
    const double p = std::cos(M_PI * (k + 0.5) / 7);
    for (int d = 0; d < 7; ++d) vandermonde(k, d) = std::pow(p, d);
    const Eigen::VectorXd x = coefficients.col(0).real() * p + coefficients.col(1).real() * p * p;
    values.row(k) = (*model.force)(x).transpose();
  }
  const Eigen::MatrixXd poly = vandermonde.partialPivLu().solve(values);
  // interpolation is exact; the Vandermonde solve loses ~cond(V) ~ 1e2 times rounding
  EXPECT_LT((poly.row(3).transpose() - composed.real()).norm(), 1e-10 * poly.row(3).norm());
  EXPECT_LT(composed.imag().norm(), 1e-14 * composed.real().norm());
}

TEST(NonlinearForce, ComposerMatchesUnivariateExpansionAndTheHook) {
  // The force's own composer (make_composer: the quadrature-point one the SSM builder uses), fed
  // order by order as the recursion feeds it. One variable: W(p) = X1 p + X2 p^2 + X3 p^3,
  // f(W(p)) a degree-9 polynomial whose coefficients of p^2 .. p^4 (they need W up to order 3)
  // are read off by exact interpolation.
  const FemModel model = build_model(testing::beam_config(4));
  const Eigen::Index n = model.dofs.free_count();
  std::mt19937 rng(8);
  const MultiIndexSet set1(1, 4);
  Eigen::MatrixXcd c = Eigen::MatrixXcd::Zero(n, set1.size());
  for (int order = 1; order <= 3; ++order) c.col(set1.index_of({order})) = sample_state(static_cast<int>(n), rng, 1e-2).cast<std::complex<double>>();
  Eigen::MatrixXd vandermonde(10, 10), values(10, n);
  for (int k = 0; k < 10; ++k) {
    const double p = std::cos(M_PI * (k + 0.5) / 10);
    for (int d = 0; d < 10; ++d) vandermonde(k, d) = std::pow(p, d);
    Eigen::VectorXd x = Eigen::VectorXd::Zero(n);
    for (int order = 1; order <= 3; ++order) x += c.col(set1.index_of({order})).real() * std::pow(p, order);
    values.row(k) = (*model.force)(x).transpose();
  }
  const Eigen::MatrixXd poly = vandermonde.partialPivLu().solve(values);
  const auto composer = model.force->make_composer();
  Splittings s;
  Eigen::VectorXcd composed(n);
  for (int k = 1; k <= 4; ++k) {
    const Eigen::Index m = set1.index_of({k});
    if (k >= 2) {
      splittings(set1, m, s);
      composer->compose(m, s.pairs, s.triples, composed);
      // interpolation is exact; the 10-point Vandermonde solve costs ~cond(V) ~ 1e3 times rounding
      EXPECT_LT((composed.real() - poly.row(k).transpose()).norm(), 1e-9 * poly.row(k).norm()) << "order " << k;
    }
    composer->add(m, c.col(m));
  }
  // two variables: order-3 coefficient of p1 p2^2 against the explicit pair/triple hook
  const MultiIndexSet set2(2, 3);
  Eigen::MatrixXcd c2 = Eigen::MatrixXcd::Random(n, set2.size()) * 1e-2;
  c2.col(0).setZero();
  const auto composer2 = model.force->make_composer();
  const Eigen::Index target = set2.index_of({1, 2});
  Eigen::VectorXcd order3(n);
  for (int k = 1; k <= 3; ++k)
    for (const Eigen::Index m : set2.of_order(k)) {
      if (k >= 2) {
        splittings(set2, m, s);
        composer2->compose(m, s.pairs, s.triples, composed);
        if (m == target) order3 = composed;
      }
      composer2->add(m, c2.col(m));
    }
  const int e1 = static_cast<int>(set2.index_of({1, 0})), e2 = static_cast<int>(set2.index_of({0, 1}));
  const int m11 = static_cast<int>(set2.index_of({1, 1})), m02 = static_cast<int>(set2.index_of({0, 2}));
  const std::array<std::array<int, 2>, 4> pairs{{{e1, m02}, {m02, e1}, {e2, m11}, {m11, e2}}};
  const std::array<std::array<int, 3>, 3> triples{{{e1, e2, e2}, {e2, e1, e2}, {e2, e2, e1}}};
  const Eigen::VectorXcd expected = composition_coefficient(*model.force, c2, pairs, triples);
  // the same finite sums, grouped differently (pointwise products at the quadrature points vs
  // multilinear forms): they agree to rounding, 1e-12 relative as in von_karman_composer_test
  EXPECT_LT((order3 - expected).norm(), 1e-12 * expected.norm());
}

}  // namespace
}  // namespace ssmkit::fem
