// The SSM-based controlled ROM of a finite-element beam (ssm::controlled_model) against the full
// model in closed loop: a feedback law (tip velocity gain for damping, a harmonic feedforward at
// the first resonance) drives the von Karman cantilever to a tip amplitude where its nonlinear
// damping matters; the ROM's periodic orbit must predict the full model's steady state, which the
// linear steady state misses.
#include "../cantilever.hpp"

#include <ssmkit/control/mechanical_closed_loop.hpp>
#include <ssmkit/control/periodic_orbit.hpp>

#include <ssmkit/fem/model.hpp>
#include <ssmkit/ssm/mechanical_control.hpp>
#include <ssmkit/ssm/mechanical_spectrum.hpp>

#include <gtest/gtest.h>

#include <Eigen/Dense>

#include <cmath>
#include <complex>
#include <numbers>

namespace ssmkit::control {
namespace {

fem::FemModel beam(int elements) { return ssmkit::fixtures::cantilever(elements); }

int tip_dof(const fem::FemModel& model) { return ssmkit::fixtures::first_output_dof(model); }

TEST(FeControlledRom, PeriodicOrbitPredictsTheFullModelsSteadyState) {
  const fem::FemModel model = beam(20);
  const int n = static_cast<int>(model.system.dof()), tip = tip_dof(model);
  ssm::MechanicalSpectrumOptions so;
  so.count = 10;
  const ssm::MechanicalSpectrum spectrum = ssm::mechanical_spectrum(model.system, so);
  ssm::MechanicalSsmOptions o;
  o.order = 7;
  o.threads = 1;
  ssm::MechanicalSsmBuilder builder(model.system, spectrum, {0, 1}, o);
  const ssm::MechanicalSsm autonomous = builder.compute();
  const double w1 = std::abs(spectrum.eigenvalues(0).imag()), omega = w1;

  // y = (w_tip, v_tip), one tip force; Taylor order 1, harmonics {0, 1}: 9 coefficients.
  ssm::TaylorFourierFamily family;
  family.outputs = 2;
  const PeriodicFeedbackLaw law = PeriodicFeedbackLaw::taylor_fourier(omega, family);
  const ssm::MechanicalControlPorts ports = ssm::MechanicalControlPorts::collocated(n, tip);
  ssm::ParametricPartOptions po;
  po.order = 3;
  const ssm::MechanicalControlledModel rom = ssm::controlled_model(builder, autonomous, law, ports, po);

  // Velocity gain for 5 % damping of the first mode: d(2 zeta w1) = -g phi_tip^2 (phi mass-normalised).
  const Eigen::VectorXcd phi = autonomous.master_vectors().col(0);
  const double phi_tip2 = std::norm(phi(tip)) / std::abs((phi.adjoint() * model.system.M * phi)(0));
  const double g = -2 * 0.05 * w1 / phi_tip2;
  const double force = 0.8 * 2 * 0.05 * w1 * w1 * 6e-3 / phi_tip2;  // ~6 mm linear tip amplitude at resonance
  // Coefficient layout: monomial outer (1, y0, y1), then [const, cos, sin].
  Eigen::VectorXd D = Eigen::VectorXd::Zero(law.parameter_count());
  D[1] = force;  // cos(phi)
  D[6] = g;      // y1 = v_tip, constant

  PeriodicOrbitOptions oo;
  oo.warmup_periods = 10;
  oo.samples_per_period = 100;
  const PeriodicOrbit orbit = periodic_orbit(rom, D, oo);
  ASSERT_TRUE(orbit.converged) << orbit.message;
  EXPECT_TRUE(orbit.stable);

  // The full model from rest: 5 % damping settles to 1e-4 in ~30 / (2 pi 0.05) ~ 30 periods; 40 run.
  MechanicalLoop loop;
  loop.plant = MechanicalOde::of(model.system);
  loop.actuators = {Actuator::point_force(n, tip, 1.0, "tip force")};
  loop.feedback = OutputMap::of_dofs(n, {{OutputKind::displacement, tip}, {OutputKind::velocity, tip}});
  loop.observed = OutputMap::of_dofs(n, {{OutputKind::displacement, tip}});
  const double T = 2 * std::numbers::pi / omega;
  const int periods = 40, per = 100;
  const Eigen::VectorXd times = Eigen::VectorXd::LinSpaced(periods * per + 1, 0.0, periods * T);
  const Eigen::VectorXd zero = Eigen::VectorXd::Zero(n);
  MechanicalClosedLoopOptions lo;
  lo.relative_tolerance = 1e-8;
  lo.absolute_tolerance = 1e-11;
  const MechanicalClosedLoopResult full = simulate_mechanical_closed_loop(loop, law, D, zero, zero, times, lo);
  ASSERT_TRUE(full.summary.success) << full.summary.message;

  // Last period against the orbit (phase phi = omega t: sample k of the orbit is t = k T / per).
  double amplitude = 0, rom_error = 0;
  for (int k = 0; k <= per; ++k) {
    const double y = full.observed(0, (periods - 1) * per + k);
    amplitude = std::max(amplitude, std::abs(y));
    rom_error = std::max(rom_error, std::abs(y - orbit.full(2, k)));
  }
  // The linear steady state: X = (K - Omega^2 M + i Omega (C - g b b^T))^{-1} b F.
  using cd = std::complex<double>;
  Eigen::MatrixXcd A = (Eigen::MatrixXd(model.system.K) - omega * omega * Eigen::MatrixXd(model.system.M)).cast<cd>() +
                       cd(0, omega) * Eigen::MatrixXd(model.system.C).cast<cd>();
  A(tip, tip) -= cd(0, omega) * g;
  Eigen::VectorXcd rhs = Eigen::VectorXcd::Zero(n);
  rhs(tip) = force;
  const Eigen::VectorXcd X = A.partialPivLu().solve(rhs);
  double linear_error = 0;
  for (int k = 0; k <= per; ++k) {
    const double t = k * T / per;
    linear_error = std::max(linear_error, std::abs(full.observed(0, (periods - 1) * per + k) - (X(tip) * std::polar(1.0, omega * t)).real()));
  }
  std::printf("tip amplitude %.4g m, ROM error %.3g, linear error %.3g (relative)\n", amplitude, rom_error / amplitude,
              linear_error / amplitude);
  // Measured: ROM 0.53 % for eps-part orders 3..6 alike (0.71 % at order 1), so what is left is
  // not the Taylor order in p but the O(D^2) terms the eps-part leaves out (the feedback acting on
  // the feedforward's response), ~ g Omega x (residual tip flexibility) ~ 0.5 %; 1 % bounds it.
  // The linear steady state misses the beam's amplitude-dependent damping: 30 % off.
  EXPECT_LT(rom_error / amplitude, 0.01);
  EXPECT_GT(linear_error / amplitude, 0.1);
}

}  // namespace
}  // namespace ssmkit::control
