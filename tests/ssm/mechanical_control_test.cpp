// The O(eps) part of the large-scale SSM for a feedback law (MechanicalSsmBuilder::parametric)
// and the real controlled ROM built from it (controlled_model), checked against the full model's
// equations and closed-form eigenvalue sensitivities.
#include "../cantilever.hpp"
#include "cantilever_ssm.hpp"
#include "eps_part_residual.hpp"

#include <ssmkit/ssm/mechanical_control.hpp>
#include <ssmkit/ssm/mechanical_spectrum.hpp>

#include <ssmkit/core/error.hpp>
#include <ssmkit/fem/model.hpp>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <Eigen/SparseLU>

#include <cmath>
#include <complex>
#include <numbers>
#include <random>

namespace ssmkit::ssm {
namespace {

using ::testing::HasSubstr;
using cd = std::complex<double>;

fem::FemModel beam(int elements) { return ssmkit::fixtures::cantilever(elements); }

int tip_dof(const fem::FemModel& model) { return ssmkit::fixtures::first_output_dof(model); }

// The law: feedforward (constant, cos, sin), a tip-velocity gain, a displacement gain times
// cos phi and a quadratic velocity term: every kind of term the forcings have.
PeriodicFeedbackLaw test_law(double omega) {
  PeriodicFeedbackLaw law;
  law.omega = omega;
  law.inputs = 1;
  law.outputs = 2;  // y = (w_tip, v_tip)
  law.terms = {{0, {0, 0}, 0, Trig::cosine}, {0, {0, 0}, 1, Trig::cosine}, {0, {0, 0}, 1, Trig::sine},
               {0, {0, 1}, 0, Trig::cosine}, {0, {1, 0}, 1, Trig::cosine}, {0, {0, 2}, 0, Trig::cosine}};
  return law;
}

struct ControlCase : test::CantileverSsm {
  ControlCase() : CantileverSsm(beam(8)) {}
  int n = static_cast<int>(model.system.dof());
  int tip = tip_dof(model);
  double omega = 1.02 * std::abs(spectrum.eigenvalues(0).imag());
  PeriodicFeedbackLaw law = test_law(omega);
  MechanicalControlPorts ports = MechanicalControlPorts::collocated(n, tip);
};

ControlCase& shared_case() {
  static ControlCase c;
  return c;
}

// The forcings controlled_model() makes of test_law: one per (monomial, harmonic).
std::vector<ParametricForcing> forcings_of(const ControlCase& c) {
  const Eigen::VectorXd b = c.ports.inputs.col(0);
  return {{b, {0, 0}, 0}, {b, {0, 0}, 1}, {b, {0, 1}, 0}, {b, {1, 0}, 1}, {b, {0, 2}, 0}};
}
// Parameter q of test_law -> (forcing, sine).
const std::array<std::pair<int, bool>, 6> kParameterForcing = {{{0, false}, {1, false}, {1, true}, {2, false}, {3, false}, {4, false}}};

// The closed loop's residual on the full model at (p, phi) for coefficients D, through the O(eps)
// part in complex form (not through the real ROM): the kinematic residual DW R + Omega W_phi - V
// and the force residual M (DV R + Omega V_phi) + C V + K W + f(W) - b kappa(H(W, V), phi; D),
// the latter as the static displacement K^{-1} r it causes.
using test::Residual;

Residual closed_loop_residual(const ControlCase& c, const ParametricPart& part, const Eigen::VectorXcd& p, double phi,
                              const Eigen::VectorXd& D, Eigen::SparseLU<Eigen::SparseMatrix<double>>& K) {
  const MechanicalSsm& e = c.ssm;
  const int d = e.dimension();
  const Eigen::VectorXcd mono = e.monomials(p);
  const std::vector<int>& conj = e.conjugate_coordinate();
  // p' = R0 + sum_q D_q S_q: cos -> (S_j + conj S_j')/2, sin -> (S_j - conj S_j')/(2i), k = 0 -> S_j.
  Eigen::VectorXcd R = e.reduced() * mono;
  const Eigen::Index S1 = part.columns;
  for (int q = 0; q < 6; ++q) {
    const auto [b, sine] = kParameterForcing[static_cast<std::size_t>(q)];
    const int k = c.law.terms[static_cast<std::size_t>(q)].harmonic;
    const Eigen::VectorXcd S = part.responses[static_cast<std::size_t>(b)].R * mono.head(S1) * std::polar(1.0, k * phi);
    for (int j = 0; j < d; ++j) {
      const cd sc = std::conj(S(conj[static_cast<std::size_t>(j)]));
      R(j) += D(q) * (k == 0 ? S(j) : sine ? (S(j) - sc) / cd(0, 2) : (S(j) + sc) / 2.0);
    }
  }
  const Eigen::VectorXcd rate = test::monomial_rate(e, mono, R);
  Eigen::VectorXd x = (e.displacement() * mono).real(), v = (e.velocity() * mono).real();
  Eigen::VectorXd xdot = (e.displacement() * rate).real(), vdot = (e.velocity() * rate).real();
  for (int q = 0; q < 6; ++q) {
    const auto [b, sine] = kParameterForcing[static_cast<std::size_t>(q)];
    const int k = c.law.terms[static_cast<std::size_t>(q)].harmonic;
    const ParametricResponse& X = part.responses[static_cast<std::size_t>(b)];
    const cd kappa = (sine ? cd(0, -1) : cd(1, 0)) * std::polar(1.0, k * phi);
    const Eigen::VectorXcd time_rate = rate.head(S1) + cd(0, k * c.omega) * mono.head(S1);
    x += D(q) * (kappa * (X.w * mono.head(S1))).real();
    v += D(q) * (kappa * (X.u * mono.head(S1))).real();
    xdot += D(q) * (kappa * (X.w * time_rate)).real();
    vdot += D(q) * (kappa * (X.u * time_rate)).real();
  }
  const auto& sys = c.model.system;
  Eigen::VectorXd f = Eigen::VectorXd::Zero(c.n);
  sys.force->evaluate(x, f);
  const Eigen::Vector2d y(x(c.tip), v(c.tip));
  Eigen::VectorXd u(1);
  c.law.evaluate(y.data(), phi, D.data(), u.data());
  const Eigen::VectorXd r = sys.M * vdot + sys.C * v + sys.K * x + f - c.ports.inputs.col(0) * u(0);
  return {xdot - v, K.solve(r)};
}

TEST(MechanicalControl, EpsPartSolvesTheClosedLoopToItsTaylorOrder) {
  // d/dD of the closed loop's residual at D = 0 is the O(eps) part's own residual: zero at p = 0
  // (the p^0 part is exact) and O(|p|^(order + 1)) elsewhere, since everything up to p^order is
  // solved. The residual is a cubic polynomial in the scale s of D (W, V, R affine in D, f cubic),
  // so the five-point difference below is its exact derivative at s = 0 (up to rounding).
  ControlCase& c = shared_case();
  Eigen::SparseLU<Eigen::SparseMatrix<double>> K(c.model.system.K);
  Eigen::VectorXd D(6);
  D << 2e-3, 1e-3, -5e-4, 0.1, 0.3, 4.0;  // N, N, N, N s/m, N/m, N s^2/m^2
  const std::vector<double> amplitudes = {5e-4, 2.5e-4, 1.25e-4};  // tip displacement (m); the SSM's radius is ~1e-2
  std::vector<double> force_at_order;
  for (int order = 1; order <= 3; ++order) {
    const ParametricPart part = c.builder.parametric(c.ssm, forcings_of(c), c.ports.Hx, c.ports.Hv, c.omega, order);
    ASSERT_EQ(part.responses.size(), 5u);
    EXPECT_LT(part.statistics.max_backward_error, 1e-10);
    const auto derivative = [&](const Eigen::VectorXcd& p, double phi) {
      return test::derivative_at_zero([&](double s) { return closed_loop_residual(c, part, p, phi, s * D, K); });
    };
    const test::RelativeResiduals r = test::relative_residuals(c.ssm, c.tip, part, derivative, amplitudes);
    // p = 0: the forced response itself is exact, to rounding.
    EXPECT_LT(r.force_at_origin, 1e-12);
    EXPECT_LT(r.kinematic_at_origin, 1e-12);
    const std::vector<double>& force = r.force;
    const std::vector<double>& kinematic = r.kinematic;
    // Halving the amplitude divides the residual by 2^(order + 1) at least (measured: the force
    // residual often one order better, the beam's bending/axial parity), with half an order of
    // slack for the next term's share at these amplitudes.
    for (std::size_t i = 0; i + 1 < force.size(); ++i) {
      EXPECT_GT(std::log2(force[i] / force[i + 1]), order + 0.5) << "order " << order << ", force residuals " << force[i] << " -> " << force[i + 1];
      EXPECT_GT(std::log2(kinematic[i] / kinematic[i + 1]), order + 0.5)
          << "order " << order << ", kinematic residuals " << kinematic[i] << " -> " << kinematic[i + 1];
    }
    force_at_order.push_back(force[1]);
  }
  // And each order is better than the one before at the same amplitude.
  for (std::size_t i = 0; i + 1 < force_at_order.size(); ++i) EXPECT_LT(force_at_order[i + 1], force_at_order[i]);
}

TEST(MechanicalControl, LinearGainsMoveTheEigenvalueAsPerturbationTheorySays) {
  // Tip feedback u = g v_tip adds -g b b^T to C, u = g w_tip adds -g b b^T to K. With the
  // normalisation phi^T (C + 2 lambda M) phi = 1 the eigenvalue moves by d lambda / dg =
  // lambda (b^T phi)^2 resp. (b^T phi)^2: the O(eps) part's R at m = e_0 is this derivative.
  ControlCase& c = shared_case();
  const Eigen::VectorXd b = c.ports.inputs.col(0);
  const std::vector<ParametricForcing> forcings = {{b, {0, 1}, 0}, {b, {1, 0}, 0}};
  const ParametricPart part = c.builder.parametric(c.ssm, forcings, c.ports.Hx, c.ports.Hv, c.omega, 1);
  const cd lambda = c.ssm.master_eigenvalues()(0);
  const cd bphi = c.ssm.master_vectors()(c.tip, 0);
  const Eigen::Index e0 = c.ssm.index_set().find({1, 0});
  const cd velocity_gain = part.responses[0].R(0, e0), displacement_gain = part.responses[1].R(0, e0);
  EXPECT_LT(std::abs(velocity_gain - lambda * bphi * bphi), 1e-9 * std::abs(lambda * bphi * bphi));
  EXPECT_LT(std::abs(displacement_gain - bphi * bphi), 1e-9 * std::abs(bphi * bphi));
  // And no other master direction is touched at this order (the pair's partner is not resonant).
  EXPECT_EQ(part.responses[0].R(1, e0), cd(0));
}

TEST(MechanicalControl, RealModelEvaluatesTheComplexExpansion) {
  // The real ROM's tables against a direct evaluation of the complex expansion at random points:
  // the same polynomial, so equal to rounding.
  ControlCase& c = shared_case();
  ParametricPartOptions po;
  po.order = 3;
  const MechanicalControlledModel rom = controlled_model(c.builder, c.ssm, c.law, c.ports, po);
  ASSERT_EQ(rom.dimension(), 2);
  ASSERT_EQ(rom.parameter_count(), 6);
  ASSERT_EQ(rom.full_dimension(), 3);
  const ParametricPart part = c.builder.parametric(c.ssm, forcings_of(c), c.ports.Hx, c.ports.Hv, c.omega, po.order);
  std::mt19937 gen(7);
  std::uniform_real_distribution<double> u(-1, 1);
  const double phi_tip = std::abs(c.ssm.master_vectors()(c.tip, 0));
  for (int trial = 0; trial < 5; ++trial) {
    const double r = 3e-3 / (2 * phi_tip);
    const cd q(r * u(gen), r * u(gen));
    Eigen::VectorXcd p(2);
    p << q, std::conj(q);
    const double phi = 3 * u(gen);
    Eigen::VectorXd D(6);
    for (int k = 0; k < 6; ++k) D(k) = u(gen);
    // Complex reference.
    const Eigen::VectorXcd mono = c.ssm.monomials(p);
    const Eigen::Index S1 = part.columns;
    cd rate = (c.ssm.reduced() * mono)(0);
    Eigen::Vector3d z;
    z(0) = (c.ssm.displacement().row(c.tip) * mono)(0).real();
    z(1) = (c.ssm.velocity().row(c.tip) * mono)(0).real();
    z(2) = z(0);
    for (int k = 0; k < 6; ++k) {
      const auto [b, sine] = kParameterForcing[static_cast<std::size_t>(k)];
      const int h = c.law.terms[static_cast<std::size_t>(k)].harmonic;
      const ParametricResponse& X = part.responses[static_cast<std::size_t>(b)];
      const cd e = std::polar(1.0, h * phi), kappa = (sine ? cd(0, -1) : cd(1, 0)) * e;
      const cd s0 = (X.R.row(0) * mono.head(S1))(0) * e, s1c = std::conj((X.R.row(1) * mono.head(S1))(0) * e);
      rate += D(k) * (h == 0 ? s0 : sine ? (s0 - s1c) / cd(0, 2) : (s0 + s1c) / 2.0);
      const double w = (kappa * (X.w.row(c.tip) * mono.head(S1))(0)).real();
      z(0) += D(k) * w;
      z(1) += D(k) * (kappa * (X.u.row(c.tip) * mono.head(S1))(0)).real();
      z(2) += D(k) * w;
    }
    const Eigen::Vector2d xi(q.real(), q.imag());
    Eigen::Vector2d dxi;
    rom.reduced_rhs(xi.data(), phi, D.data(), dxi.data());
    Eigen::Vector3d zr;
    rom.full_state(xi.data(), phi, D.data(), zr.data());
    EXPECT_NEAR(dxi(0), rate.real(), 1e-12 * std::abs(rate));
    EXPECT_NEAR(dxi(1), rate.imag(), 1e-12 * std::abs(rate));
    for (int k = 0; k < 3; ++k) EXPECT_NEAR(zr(k), z(k), 1e-12 * z.cwiseAbs().maxCoeff()) << "output " << k;
  }
  // reduce() inverts the outputs' linear part: rest maps to rest, a linear state to itself.
  EXPECT_EQ(rom.reduce(Eigen::Vector3d::Zero(), 0, Eigen::VectorXd::Zero(6)).norm(), 0.0);
  EXPECT_GE(rom.statistics().factorizations, 1);
}

TEST(MechanicalControl, ConjugateSymmetryOfRealForcingsChangesNothing) {
  // k = 0 forcings solve one of each conjugate pair of multi-indices and conjugate the other;
  // solving both (conjugate_symmetry = false) must give the same coefficients to rounding
  // (measured <= 3e-13 relative: the two autonomous SSMs differ by rounding too; 1e-11 bounds it).
  ControlCase& c = shared_case();
  const MechanicalSsmOptions both = test::first_mode_options([](MechanicalSsmOptions& o) { o.conjugate_symmetry = false; });
  MechanicalSsmBuilder builder(c.model.system, c.spectrum, {0, 1}, both);
  const MechanicalSsm ssm = builder.compute();
  const ParametricPart a = c.builder.parametric(c.ssm, forcings_of(c), c.ports.Hx, c.ports.Hv, c.omega, 3);
  const ParametricPart b = builder.parametric(ssm, forcings_of(c), c.ports.Hx, c.ports.Hv, c.omega, 3);
  EXPECT_LT(a.statistics.factorizations, b.statistics.factorizations);
  for (std::size_t f = 0; f < a.responses.size(); ++f) {
    const double scale = b.responses[f].w.cwiseAbs().maxCoeff();
    EXPECT_LT((a.responses[f].w - b.responses[f].w).cwiseAbs().maxCoeff(), 1e-11 * scale) << "forcing " << f;
    EXPECT_LT((a.responses[f].R - b.responses[f].R).cwiseAbs().maxCoeff(), 1e-11 * b.responses[f].R.cwiseAbs().maxCoeff()) << "forcing " << f;
  }
}

TEST(MechanicalControl, BadInputIsNamed) {
  ControlCase& c = shared_case();
  MechanicalControlPorts wrong = c.ports;
  wrong.inputs = Eigen::MatrixXd::Zero(c.n + 1, 1);
  try {
    (void)controlled_model(c.builder, c.ssm, c.law, wrong, {});
    FAIL() << "no error for an input of the wrong size";
  } catch (const Error& e) {
    EXPECT_THAT(e.what(), HasSubstr("MechanicalControlPorts.inputs"));
  }
  try {
    (void)MechanicalControlPorts::collocated(c.n, c.n);  // one past the last DOF
    FAIL() << "no error for a collocated DOF out of range";
  } catch (const Error& e) {
    EXPECT_THAT(e.what(), HasSubstr("MechanicalControlPorts::collocated dof"));
  }
  ParametricPartOptions high;
  high.order = c.ssm.order();
  try {
    (void)controlled_model(c.builder, c.ssm, c.law, c.ports, high);
    FAIL() << "no error for an eps-part order at the autonomous order";
  } catch (const Error& e) {
    EXPECT_THAT(e.what(), HasSubstr("ParametricPartOptions.order"));
  }
  MechanicalControlPorts one_output = c.ports;
  one_output.Hv.resize(0, 0);
  one_output.Hx = c.ports.Ox;  // one row: the tip displacement
  try {
    (void)controlled_model(c.builder, c.ssm, c.law, one_output, {});
    FAIL() << "no error for a law of two outputs on one";
  } catch (const Error& e) {
    EXPECT_THAT(e.what(), HasSubstr("outputs"));
  }
}

}  // namespace
}  // namespace ssmkit::ssm
