// The linear modal ROM (linear_modal_model.hpp) against the full N x N harmonic solve of the
// linearised closed loop on a 10-element cantilever (30 DOF), near the first resonance: the two
// agree to the modal truncation error, estimated as the quasi-static residual flexibility of the
// modes left out, and more masters bring both the error and the estimate down. The rule-chosen
// velocity gain (modal_damping_gain) gives the ROM's closed-loop pole the target damping ratio.
#include "beam_control_case.hpp"

#include <ssmkit/control/design_steps.hpp>
#include <ssmkit/control/linear_modal_model.hpp>
#include <ssmkit/control/periodic_orbit.hpp>
#include <ssmkit/control/reduced_model.hpp>
#include <ssmkit/core/error.hpp>

#include <Eigen/Eigenvalues>
#include <Eigen/LU>
#include <gtest/gtest.h>

#include <complex>
#include <numbers>

namespace ssmkit::control {
namespace {

using testing::BeamControlCase;
using testing::term_index;
using testing::tip_law;
using cd = std::complex<double>;

static_assert(ReducedModel<LinearModalModel>);

TEST(LinearModalModel, VelocityGainByTheModalFormulaGivesTheTargetClosedLoopDamping) {
  const BeamControlCase c(10);
  const double target = 0.05;
  const double g = modal_damping_gain(c.spectrum, 0, c.b, c.h, target);
  EXPECT_LT(g, 0.0);  // collocated: a negative velocity gain removes energy
  const auto law = tip_law(c.spectrum.frequencies(0));
  const LinearModalModel rom = linear_modal_model(c.spectrum, {0, 1}, law, c.ports);
  ASSERT_EQ(rom.dimension(), 2);
  // Closed loop of the ROM: p' = (Lambda + Psi^T b g Y_v) p; its pair must have zeta = target.
  const Eigen::MatrixXd A = rom.state_matrix() + rom.input_matrix() * g * rom.output_matrix().row(1);
  const Eigen::VectorXcd l = A.eigenvalues();
  for (const cd& z : l) EXPECT_NEAR(-z.real() / std::abs(z), target, 1e-10);
  // Open loop: the spectrum's eigenvalue, and the ROM's linear output is the mode's tip motion.
  const Eigen::VectorXcd l0 = rom.state_matrix().eigenvalues();
  const cd lam = c.spectrum.eigenvalues(0);
  EXPECT_NEAR(std::abs(l0(0) - lam) * std::abs(l0(1) - lam), 0.0, 1e-12 * std::norm(lam));
}

/// Tip response of the full linearised closed loop u = a cos(W t) + g v_tip: X = Z^{-1} b a.
cd full_tip_amplitude(const BeamControlCase& c, double W, double a, double g, cd* control_amplitude) {
  const Eigen::MatrixXd M(c.model.system.M), C(c.model.system.C), K(c.model.system.K);
  const Eigen::MatrixXcd Z =
      (K - W * W * M).cast<cd>() + cd(0, W) * (C - g * c.b * c.h.transpose()).cast<cd>();
  const Eigen::VectorXcd X = Z.partialPivLu().solve((a * c.b).cast<cd>());
  *control_amplitude = a + g * cd(0, W) * X[c.tip];
  return X[c.tip];
}

/// h^T (K^{-1} - sum_{k in modes} phi_k phi_k^T / w_k^2) b: the quasi-static flexibility of the modes left out.
double residual_flexibility(const BeamControlCase& c, const std::vector<int>& modes) {
  const Eigen::MatrixXd K(c.model.system.K);
  double r = c.h.dot(K.partialPivLu().solve(c.b));
  for (int m : modes) {
    const Eigen::VectorXd phi = c.spectrum.modes.col(m);
    r -= c.h.dot(phi) * c.b.dot(phi) / std::pow(c.spectrum.frequencies(m), 2);
  }
  return r;
}

/// sum_{k in modes} (h^T phi_k)(b^T phi_k) / (w_k^2 - W^2 + 2 i zeta_k w_k W): the masters' open-loop transfer.
cd modal_transfer(const BeamControlCase& c, const std::vector<int>& modes, double W) {
  cd G = 0;
  for (int m : modes) {
    const Eigen::VectorXd phi = c.spectrum.modes.col(m);
    const double w = c.spectrum.frequencies(m), z = c.spectrum.damping_ratios(m);
    G += c.h.dot(phi) * c.b.dot(phi) / cd(w * w - W * W, 2 * z * w * W);
  }
  return G;
}

TEST(LinearModalModel, PeriodicResponseMatchesTheFullHarmonicSolveToTheModalTruncationError) {
  // u = a cos(W t) + g v_tip at W = w_1 (the open-loop resonance), g for 5 % damping of mode 1.
  // The ROM's periodic orbit (shooting, RK4 with 800 steps) against the full 30 x 30 solve.
  // The estimate: actuator and sensor are one point, so the loop is scalar. The ROM's tip
  // transfer is G (the masters' modes), the full model's G + r with r the left-out modes, ~ their
  // quasi-static flexibility r_qs near w_1 << w_2 (relative error ~ W^2 / w_2^2 ~ 1/40). Closing
  // u = a + g i W y on both: y = G a / (1 - g i W G), and the truncation error is
  //   e = |a r / ((1 - g i W G)(1 - g i W (G + r)))|,
  // the open-loop residual r a reduced by the feedback twice (|1 - g i W G| ~ 100 at resonance:
  // the feedback gives most of the damping). The measured error must be e to the quasi-static
  // approximation (W^2 / w_2^2 ~ 2.5 % for one master; measured 2.6 % for one master and 2.7 % for
  // two: 10 % allowed); with modes 1 and 2 as masters the error falls by 6x.
  const BeamControlCase c(10);
  const double W = c.spectrum.frequencies(0), a = 1e-3;
  const double g = modal_damping_gain(c.spectrum, 0, c.b, c.h, 0.05);
  const auto law = tip_law(W);
  Eigen::VectorXd D = Eigen::VectorXd::Zero(law.parameter_count());
  D[term_index(law, {0, 0}, 1)] = a;
  D[term_index(law, {0, 1}, 0)] = g;
  cd U;
  const cd Y = full_tip_amplitude(c, W, a, g, &U);

  double previous_error = 0;
  for (const std::vector<int> modes : {std::vector<int>{0}, std::vector<int>{0, 1}}) {
    const LinearModalModel rom = linear_modal_model(c.spectrum, ssm::eigenvalues_of_modes(c.spectrum, modes), law, c.ports);
    ASSERT_EQ(rom.dimension(), 2 * static_cast<int>(modes.size()));
    ASSERT_EQ(rom.full_dimension(), 3);
    PeriodicOrbitOptions po;
    po.steps_per_period = 800;
    po.warmup_periods = 0;
    const PeriodicOrbit orbit = periodic_orbit(rom, D, po);
    ASSERT_TRUE(orbit.converged) << orbit.message;
    EXPECT_TRUE(orbit.stable);
    double error = 0;
    for (Eigen::Index k = 0; k < orbit.times.size(); ++k) {
      const double full = (Y * std::exp(cd(0, W * orbit.times[k]))).real();
      error = std::max(error, std::abs(orbit.full(2, k) - full));
      EXPECT_NEAR(orbit.full(0, k), orbit.full(2, k), 1e-15);  // y0 and the observed row are both w_tip
    }
    const cd G = modal_transfer(c, modes, W), loop = g * cd(0, W);
    const double r = residual_flexibility(c, modes);
    const double estimate = std::abs(a * r / ((1.0 - loop * G) * (1.0 - loop * (G + r))));
    EXPECT_NEAR(error, estimate, 0.1 * estimate) << modes.size() << " masters; |Y| = " << std::abs(Y);
    if (modes.size() == 2) EXPECT_LT(error, previous_error);
    previous_error = error;
  }
}

TEST(LinearModalModel, ReduceInvertsTheOutputsAndBadInputIsNamed) {
  const BeamControlCase c(10);
  const auto law = tip_law(c.spectrum.frequencies(0));
  const LinearModalModel rom = linear_modal_model(c.spectrum, {0, 1}, law, c.ports);
  const Eigen::VectorXd D = Eigen::VectorXd::Zero(law.parameter_count());
  const Eigen::Vector2d p(0.3, -0.7);
  Eigen::VectorXd z(3);
  rom.full_state(p.data(), 0.0, D.data(), z.data());
  EXPECT_LT((rom.reduce(z, 0.0, D) - p).norm(), 1e-12 * p.norm());
  try {
    (void)linear_modal_model(c.spectrum, {0}, law, c.ports);
    ADD_FAILURE() << "a split pair was accepted";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("pair split"), std::string::npos) << e.what();
  }
  ssm::MechanicalControlPorts bad = c.ports;
  bad.inputs = Eigen::MatrixXd::Zero(5, 1);
  try {
    (void)linear_modal_model(c.spectrum, {0, 1}, law, bad);
    ADD_FAILURE() << "inputs of the wrong size were accepted";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("ports.inputs"), std::string::npos) << e.what();
  }
  // Outputs that see only the displacement of a 4-D ROM cannot be inverted (rank 2 < 4).
  ssm::MechanicalControlPorts blind = c.ports;
  blind.Hv = Eigen::SparseMatrix<double>(2, c.model.system.dof());
  const LinearModalModel four = linear_modal_model(c.spectrum, {0, 1, 2, 3}, law, blind);
  EXPECT_THROW((void)four.reduce(Eigen::VectorXd::Zero(3), 0.0, D), Error);
}

}  // namespace
}  // namespace ssmkit::control
