// The full model's linear force in strain form, B^T (B (x + beta v)) + alpha M v
// (MechanicalOde::strain), against the assembled K x + C v and against the mode it must follow.
#include "../cantilever.hpp"

#include <ssmkit/core/error.hpp>
#include <ssmkit/core/ode.hpp>
#include <ssmkit/fem/model.hpp>
#include <ssmkit/ssm/mechanical_spectrum.hpp>

#include <Eigen/SparseCholesky>
#include <gtest/gtest.h>

#include <cmath>
#include <complex>
#include <cstdio>
#include <numbers>
#include <string>
#include <vector>

namespace ssmkit {
namespace {

fem::FemModel beam(int elements, const std::vector<std::string>& overrides = {}) {
  return ssmkit::fixtures::cantilever(elements, overrides);
}

StrainForm strain_of(const fem::FemModel& model) {
  return {model.system.strain.B, model.config.damping.alpha, model.config.damping.beta};
}

MechanicalOde ode_of(const fem::FemModel& model, bool strain, bool nonlinear) {
  MechanicalOde ode;
  ode.M = model.system.M;
  ode.C = model.system.C;
  ode.K = model.system.K;
  if (strain) ode.strain = strain_of(model);
  if (nonlinear) {
    const auto force = model.force;
    ode.force = [force](const Eigen::Ref<const Eigen::VectorXd>& x, Eigen::Ref<Eigen::VectorXd> f) { force->evaluate(x, f); };
    ode.force_tangent = [force](const Eigen::Ref<const Eigen::VectorXd>& x) { return force->tangent(x); };
  }
  return ode;
}

// On a coarse mesh the two forms are the same mathematics (the assembled K's rounding is ~1e-12
// of omega_1 at 20 elements), so a nonlinear free decay with alpha and beta damping must agree to
// the integrator's error: rtol 1e-9 over ~3 periods, a few 1e-8 of the amplitude; 1e-6 leaves
// 30x for the different rounding of the two right-hand sides steering CVODE's steps.
TEST(StrainFormFullModel, EqualsAssembledFormOnCoarseMeshWithRayleighDamping) {
  const fem::FemModel model = beam(20, {"damping.alpha=0.3"});
  const int tip = ssmkit::fixtures::first_output_dof(model);
  const Eigen::Index n = model.system.dof();
  Eigen::VectorXd x0 = Eigen::VectorXd::Zero(n), v0 = Eigen::VectorXd::Zero(n);
  // A large static tip deflection (a few mm: the von Karman force matters) as the start.
  Eigen::VectorXd load = Eigen::VectorXd::Zero(n);
  load[tip] = 1.0;
  Eigen::SimplicialLDLT<Eigen::SparseMatrix<double>> k_solver(model.system.K);
  x0 = k_solver.solve(load);
  x0 *= 0.005 / std::abs(x0[tip]);
  const Eigen::VectorXd times = Eigen::VectorXd::LinSpaced(31, 0.0, 3.0 * 2 * std::numbers::pi / 5.168);
  OdeOptions options;
  options.relative_tolerance = 1e-9;
  options.absolute_tolerance = 1e-13;
  const Trajectory assembled = integrate(ode_of(model, false, true), x0, v0, times, options);
  const Trajectory strain = integrate(ode_of(model, true, true), x0, v0, times, options);
  ASSERT_TRUE(assembled.summary.success) << assembled.summary.message;
  ASSERT_TRUE(strain.summary.success) << strain.summary.message;
  double gap = 0;
  for (Eigen::Index k = 0; k < times.size(); ++k) gap = std::max(gap, std::abs(assembled.states(tip, k) - strain.states(tip, k)));
  EXPECT_LE(gap, 1e-6 * 0.005) << "tip displacement gap " << gap << " m";
}

// The point of the strain form. At 3,334 elements (10^4 DOF) the assembled K's first frequency is
// 0.27 % low (its entries' rounding, eps cond K on the slowest mode), while the SSM and its
// spectrum are computed through B. Started on the first mode shape of the strain-form spectrum,
// the linear full model must follow that mode, q(t) = e^{sigma t} (cos w_d t - sigma/w_d sin w_d t)
// for lambda_1 = sigma + i w_d, at the quarter periods where a phase error shows first order.
// Tolerance: CVODE's global error at rtol 1e-8 over one period (a few 1e-6 of the amplitude)
// plus the other modes the eigenvector's residual (~1e-10) excites: 5e-5 of the amplitude. The
// assembled form misses it by the phase error 0.0027 x 2 pi ~ 0.02, which shows the check
// has the power to see the defect it guards against.
TEST(StrainFormFullModel, FollowsTheStrainFormFirstModeAtTenThousandDof) {
  const fem::FemModel model = beam(3334);
  ASSERT_GT(model.system.strain.B.rows(), 0);
  const int tip = ssmkit::fixtures::first_output_dof(model);
  ssm::MechanicalSpectrumOptions so;
  so.count = 2;
  so.rayleigh = ssm::RayleighDamping{model.config.damping.alpha, model.config.damping.beta};
  const ssm::MechanicalSpectrum spectrum = ssm::mechanical_spectrum(model.system, so, model.system.strain.B);
  const std::complex<double> lambda = spectrum.eigenvalues[0];
  const double sigma = lambda.real(), wd = lambda.imag();
  ASSERT_GT(wd, 0);
  Eigen::VectorXd phi = spectrum.modes.col(0);
  phi /= phi[tip];  // tip amplitude 1 m: the problem is linear, the scale only sets atol's meaning
  const Eigen::Index n = model.system.dof();
  const double period = 2 * std::numbers::pi / wd;
  Eigen::VectorXd times(4);
  for (int k = 0; k < times.size(); ++k) times[k] = (0.25 + 0.25 * k) * period;
  OdeOptions options;
  options.relative_tolerance = 1e-8;
  options.absolute_tolerance = 1e-8;  // of a unit amplitude
  auto worst_error = [&](bool strain) {
    MechanicalOde ode = ode_of(model, strain, false);
    ode.output.resize(1, 2 * n);
    ode.output.insert(0, tip) = 1.0;
    Eigen::VectorXd t(times.size() + 1);
    t << 0.0, times;
    const Trajectory run = integrate(ode, phi, Eigen::VectorXd::Zero(n), t, options);
    EXPECT_TRUE(run.summary.success) << run.summary.message;
    double worst = 0;
    for (Eigen::Index k = 0; k < times.size(); ++k) {
      const double s = times[k];
      const double q = std::exp(sigma * s) * (std::cos(wd * s) - sigma / wd * std::sin(wd * s));
      worst = std::max(worst, std::abs(run.states(0, k + 1) - q));
    }
    return worst;
  };
  const double strain_error = worst_error(true);
  EXPECT_LE(strain_error, 5e-5) << "strain form: tip off the first mode by " << strain_error << " of its amplitude";
  const double assembled_error = worst_error(false);
  EXPECT_GE(assembled_error, 100 * strain_error) << "assembled K: " << assembled_error << ", strain form: " << strain_error;
  std::printf("tip off mode 1 over one period at %ld DOF: strain form %.3g, assembled K %.3g (of the amplitude)\n",
              static_cast<long>(n), strain_error, assembled_error);
}

TEST(StrainFormFullModel, RejectsAStrainOperatorOfAnotherStiffness) {
  const fem::FemModel model = beam(10);
  MechanicalOde ode = ode_of(model, true, false);
  ode.strain.B *= 1.01;  // K = 1.0201 B^T B: not this system's strain operator
  const Eigen::Index n = model.system.dof();
  const Eigen::VectorXd times = Eigen::VectorXd::LinSpaced(3, 0.0, 0.1);
  try {
    (void)integrate(ode, Eigen::VectorXd::Zero(n), Eigen::VectorXd::Zero(n), times);
    FAIL() << "a wrong strain operator was accepted";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("MechanicalOde.strain.B"), std::string::npos) << e.what();
  }
  ode = ode_of(model, true, false);
  ode.strain.beta *= 2;  // C != alpha M + beta K
  EXPECT_THROW((void)integrate(ode, Eigen::VectorXd::Zero(n), Eigen::VectorXd::Zero(n), times), Error);
}

}  // namespace
}  // namespace ssmkit
