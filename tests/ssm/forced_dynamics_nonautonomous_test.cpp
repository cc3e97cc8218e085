// The forced response model with the O(eps) part to order K > 0 in p (forced_dynamics.hpp,
// nonautonomous_order) on the 2-D SSM of a cantilever: at a Chebyshev node the rotated field turned
// back to the fixed frame is R0(p) + eps R1(p, Omega t) of the builder's ForcedExpansion (its terms
// |q|^2 e^{i Omega t}, q^2 e^{-i Omega t}, ... included), and the output rows and the full-model
// state are W0 + eps W1 to p^K; K = 0 is the p^0 model.
#include "cantilever_ssm.hpp"

#include <ssmkit/core/error.hpp>
#include <ssmkit/ssm/forced_dynamics.hpp>
#include <ssmkit/ssm/mechanical_spectrum.hpp>

#include <gtest/gtest.h>

#include <cmath>
#include <complex>

namespace ssmkit::ssm {
namespace {

using cd = std::complex<double>;

struct BeamCase : test::CantileverSsm {
  BeamCase() : CantileverSsm(ssmkit::fixtures::cantilever(8)) {}
  double omega_1 = std::abs(spectrum.eigenvalues(0).imag());
  PeriodicLoad load = PeriodicLoad::cosine(model.system.actuators.col(0), 2e-3);
  ForcedDynamicsOptions options(int nonautonomous_order) const {
    ForcedDynamicsOptions o;
    o.omega_low = 0.95 * omega_1;
    o.omega_high = 1.05 * omega_1;
    o.nodes = 5;
    o.nonautonomous_order = nonautonomous_order;
    return o;
  }
};

BeamCase& shared_case() {
  static BeamCase c;
  return c;
}

cd complex_of(const Eigen::VectorXd& x, int j) { return {x(2 * j), x(2 * j + 1)}; }

TEST(ForcedDynamicsNonautonomous, RotatedFieldIsR0PlusR1ToOrderK) {
  BeamCase& c = shared_case();
  const int K = 3;
  const ForcedDynamics fd = forced_dynamics(c.ssm, c.builder, c.load, c.options(K));
  EXPECT_EQ(fd.nonautonomous_order(), K);
  // The kept terms of a 2-D SSM forced at Omega ~ omega: |q|^(2a) e^{i Omega t} (row q) and, from the
  // conjugate row's q-bar^2 |q|^(2b) e^{i Omega t}, q^2 |q|^(2b) e^{-i Omega t}, up to degree K.
  int positive = 0, negative = 0;
  for (const ForcingMonomial& f : fd.form().forcing) {
    const int degree = f.exponents[0] + f.exponents[1];
    EXPECT_LE(degree, K);
    if (f.harmonic == 1) {
      EXPECT_EQ(f.exponents[0], f.exponents[1]);
      ++positive;
    }
    if (f.harmonic == -1) {
      EXPECT_EQ(f.exponents[0], f.exponents[1] + 2);
      ++negative;
    }
  }
  EXPECT_EQ(positive, 2);  // 1, |q|^2
  EXPECT_EQ(negative, 1);  // q^2 (q^2 |q|^2 has degree 4 > K)
  // Cost: (K + 1)(K + 2) / 2 shifts Lambda_m + i Omega per node, one factorisation each.
  EXPECT_EQ(fd.statistics().factorizations, 5 * (K + 1) * (K + 2) / 2);

  // At a node the series are the solved values (to rounding), so the field is exactly R0 + eps R1 there.
  const double omega = OmegaSeries::nodes(c.options(K).omega_low, c.options(K).omega_high, 5)[1];
  const ForcedExpansion part = c.builder.forced(c.ssm, c.load, omega, K, fd.omega_reference());
  const double eps = c.load.eps;
  const double phi_tip = c.ssm.master_vectors().cwiseAbs().maxCoeff();
  const double r = 2e-3 / phi_tip;  // a tip amplitude of a few mm: the SSM's terms of every order count
  const Eigen::VectorXd x = (Eigen::VectorXd(2) << 0.6 * r, -0.5 * r).finished();
  const Eigen::VectorXd F = fd.dynamics().vector_field(x, omega, eps);
  const int q = fd.pair_coordinates()[0], qbar = c.ssm.conjugate_coordinate()[static_cast<std::size_t>(q)];
  const Eigen::SparseMatrix<double>& H = c.model.system.outputs;
  for (double t : {0.0, 0.21, 0.77}) {
    const Eigen::VectorXcd p = fd.coordinates(x, omega, t);
    const Eigen::VectorXcd mono = c.ssm.monomials(p).head(part.columns);
    const Eigen::VectorXcd S = part.responses[0].R * mono * std::polar(1.0, omega * t);
    const cd fixed = c.ssm.reduced_at(p, 5)(q) + eps * (S(q) + std::conj(S(qbar)));
    const cd rotated = (complex_of(F, 0) + cd(0, omega) * complex_of(x, 0)) * std::polar(1.0, omega * t);
    // Rounding of sums of terms up to omega |q|: 1e-12 of the linear term.
    EXPECT_LT(std::abs(fixed - rotated), 1e-12 * omega * std::abs(p(q))) << "t " << t;
    // The outputs: H (W0(p) + 2 eps Re(X(p) e^{i Omega t})), the series exact at the node to rounding.
    const Eigen::VectorXd xt =
        c.ssm.displacement_at(p, 5).real() + 2 * eps * (part.responses[0].w * mono * std::polar(1.0, omega * t)).real();
    const Eigen::VectorXd y = fd.outputs_at(x, omega, t);
    EXPECT_LT(std::abs(y(0) - (H * xt)(0)), 1e-11 * xt.cwiseAbs().maxCoeff()) << "t " << t;
  }
  // The full-model state at t = 0: the same x(0) and its velocity V0 + 2 eps Re U(p).
  Eigen::VectorXd x0, v0;
  fd.full_state(c.builder, x, omega, x0, v0);
  const Eigen::VectorXcd p0 = fd.coordinates(x, omega, 0);
  const Eigen::VectorXcd mono = c.ssm.monomials(p0).head(part.columns);
  const Eigen::VectorXd x_expected = c.ssm.displacement_at(p0, 5).real() + 2 * eps * (part.responses[0].w * mono).real();
  const Eigen::VectorXd v_expected = c.ssm.velocity_at(p0, 5).real() + 2 * eps * (part.responses[0].u * mono).real();
  EXPECT_LT((x0 - x_expected).norm(), 1e-12 * x0.norm());
  EXPECT_LT((v0 - v_expected).norm(), 1e-12 * v0.norm());
  // The interpolation error estimate is reported; R1 is analytic on the range (its nearest poles, at
  // Lambda_m + i Omega = other eigenvalues, are several range widths away), so its Chebyshev
  // coefficients fall geometrically (measured: by ~50-80 per degree) and 5 nodes resolve the O(eps)
  // part at the linear response's amplitude to ~1e-5.
  EXPECT_LT(fd.statistics().forcing_tail, 1e-4);
  EXPECT_LT(fd.statistics().output_tail, 1e-4);
  EXPECT_GT(fd.statistics().forcing_tail, 0.0);
}

TEST(ForcedDynamicsNonautonomous, OrderZeroIsThePzeroModel) {
  // K = 0 keeps exactly the p^0 terms: one forcing term, one output term, one factorisation per node.
  BeamCase& c = shared_case();
  const ForcedDynamics fd = forced_dynamics(c.ssm, c.builder, c.load, c.options(0));
  ASSERT_EQ(fd.form().forcing.size(), 1u);
  EXPECT_EQ(fd.form().forcing[0].exponents, (std::vector<int>{0, 0}));
  EXPECT_EQ(fd.form().forcing[0].harmonic, 1);
  EXPECT_EQ(fd.output_map().forced.size(), 1u);
  EXPECT_EQ(fd.statistics().factorizations, 5);
}

TEST(ForcedDynamicsNonautonomous, TruncatedIsTheModelBuiltAtTheLowerOrders) {
  // truncated(order, K) of the O(5), K = 4 model drops terms of degree > order and > K in p; the O(eps) coefficients of
  // degree <= K are the same solves whatever K the expansion stops at, so it is forced_dynamics at (order, K) on the
  // same nodes: the field and the outputs agree to rounding (1e-12 of the linear term and of the output's size).
  BeamCase& c = shared_case();
  const ForcedDynamics top = forced_dynamics(c.ssm, c.builder, c.load, c.options(4));
  ForcedDynamicsOptions low = c.options(2);
  low.order = 3;
  const ForcedDynamics built = forced_dynamics(c.ssm, c.builder, c.load, low);
  const ForcedDynamics cut = top.truncated(3, 2);
  EXPECT_EQ(cut.order(), 3);
  EXPECT_EQ(cut.nonautonomous_order(), 2);
  ASSERT_EQ(cut.form().forcing.size(), built.form().forcing.size());
  ASSERT_EQ(cut.form().monomials.size(), built.form().monomials.size());
  ASSERT_EQ(cut.output_map().forced.size(), built.output_map().forced.size());
  const double phi_tip = c.ssm.master_vectors().cwiseAbs().maxCoeff();
  const double r = 2e-3 / phi_tip;
  const Eigen::VectorXd x = (Eigen::VectorXd(2) << 0.6 * r, -0.5 * r).finished();
  for (double omega : {0.96 * c.omega_1, c.omega_1, 1.04 * c.omega_1}) {
    const Eigen::VectorXd a = cut.dynamics().vector_field(x, omega, c.load.eps), b = built.dynamics().vector_field(x, omega, c.load.eps);
    EXPECT_LT((a - b).norm(), 1e-12 * omega * x.norm()) << "Omega " << omega;
    for (double t : {0.0, 0.4}) {
      const Eigen::VectorXd ya = cut.outputs_at(x, omega, t), yb = built.outputs_at(x, omega, t);
      EXPECT_LT((ya - yb).norm(), 1e-12 * yb.norm()) << "Omega " << omega << " t " << t;
    }
  }
  // And it differs from the K = 4 model it was cut from by the dropped terms (the check is not vacuous).
  const Eigen::VectorXd full = top.truncated(3).dynamics().vector_field(x, c.omega_1, c.load.eps);
  EXPECT_GT((full - cut.dynamics().vector_field(x, c.omega_1, c.load.eps)).norm(), 1e-6 * c.load.eps * c.omega_1 * x.norm());
  EXPECT_THROW((void)top.truncated(3, 3), Error);  // K above order - 1
  EXPECT_THROW((void)built.truncated(3, 3), Error);
}

}  // namespace
}  // namespace ssmkit::ssm
