// The general mechanical closed loop (mechanical_closed_loop.hpp) against the closed-form
// steady state of a linear chain under velocity feedback, against a full-state run of core's
// integrator on a 10-element von Karman beam, and on bad input; the law's Jet evaluation
// against finite differences.
#include "../cantilever.hpp"

#include <ssmkit/control/mechanical_closed_loop.hpp>

#include <ssmkit/core/error.hpp>
#include <ssmkit/core/nonlinear_force.hpp>
#include <ssmkit/core/ode.hpp>
#include <ssmkit/fem/model.hpp>

#include <Eigen/LU>
#include <ceres/jet.h>
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <complex>
#include <numbers>

namespace ssmkit::control {
namespace {

using ::testing::HasSubstr;
using Sparse = Eigen::SparseMatrix<double>;

/// N unit masses in a chain of unit springs, fixed at one end, C = 0.01 M + 0.02 K.
MechanicalPlant chain(int n) {
  Eigen::MatrixXd K = Eigen::MatrixXd::Zero(n, n);
  for (int i = 0; i < n; ++i) {
    K(i, i) = i + 1 < n ? 2.0 : 1.0;
    if (i + 1 < n) K(i, i + 1) = K(i + 1, i) = -1.0;
  }
  MechanicalPlant p;
  p.M = Eigen::MatrixXd::Identity(n, n).sparseView();
  p.K = K.sparseView();
  p.C = (0.01 * Eigen::MatrixXd::Identity(n, n) + 0.02 * K).sparseView();
  return p;
}

TEST(MechanicalClosedLoop, LinearChainWithVelocityFeedbackMatchesTheClosedFormSteadyState) {
  // u = a cos(Omega t) + g v_tip at the tip force: M x'' + (C - g b h^T) x' + K x = b a cos(Omega t),
  // steady state x = Re(X e^{i Omega t}), X = (K - Omega^2 M + i Omega (C - g b h^T))^{-1} b a.
  // Started on it, the run stays on it up to CVODE's error (rtol 1e-10: ~1e-8 relative).
  const int n = 5, tip = n - 1;
  const double omega = 0.9, a = 0.3, g = -0.5;  // g < 0: collocated velocity feedback adds damping
  MechanicalLoop loop;
  loop.plant = chain(n);
  loop.actuators = {Actuator::point_force(n, tip, 1.0, "tip force")};
  loop.feedback = OutputMap::of_dofs(n, {{OutputKind::velocity, tip}});
  loop.observed = OutputMap::of_dofs(n, {{OutputKind::displacement, tip}, {OutputKind::displacement, 0}});
  const auto law = PeriodicFeedbackLaw::taylor_fourier(omega, 1, 1);
  Eigen::VectorXd D = Eigen::VectorXd::Zero(6);
  D[law.index(0, 1, Harmonic::cosine)] = a;
  D[law.index(1, 0, Harmonic::constant)] = g;

  using cd = std::complex<double>;
  const Eigen::MatrixXd M(loop.plant.M), C(loop.plant.C), K(loop.plant.K);
  Eigen::VectorXd b = Eigen::VectorXd::Zero(n), h = Eigen::VectorXd::Zero(n);
  b[tip] = h[tip] = 1.0;
  const Eigen::MatrixXcd Z = (K - omega * omega * M).cast<cd>() + cd(0, omega) * (C - g * b * h.transpose()).cast<cd>();
  const Eigen::VectorXcd X = Z.partialPivLu().solve((a * b).cast<cd>());
  const double amplitude = std::abs(X[tip]);

  const double T = 2 * std::numbers::pi / omega;
  const Eigen::VectorXd times = Eigen::VectorXd::LinSpaced(401, 0.0, 10 * T);
  MechanicalClosedLoopOptions options;
  options.relative_tolerance = 1e-10;
  options.absolute_tolerance = 1e-12;
  const auto run = simulate_mechanical_closed_loop(loop, law, D, X.real(), (cd(0, omega) * X).real(), times, options);
  ASSERT_TRUE(run.summary.success) << run.summary.message;
  ASSERT_EQ(run.observed.rows(), 2);
  ASSERT_EQ(run.feedback.rows(), 1);
  double worst = 0;
  for (Eigen::Index k = 0; k < times.size(); ++k) {
    const cd e = std::exp(cd(0, omega * times[k]));
    worst = std::max(worst, std::abs(run.observed(0, k) - (X[tip] * e).real()));
    worst = std::max(worst, std::abs(run.observed(1, k) - (X[0] * e).real()));
    EXPECT_NEAR(run.control(0, k), a * std::cos(omega * times[k]) + g * run.feedback(0, k), 1e-12);
  }
  EXPECT_LT(worst, 1e-6 * amplitude);

  // The same steady state as a reference: RMSE ~ 0, settled from the start, peak force = max |u|.
  const PeriodicReference reference(omega, 0.0, Eigen::VectorXd::Constant(1, X[tip].real()),
                                    Eigen::VectorXd::Constant(1, -X[tip].imag()));
  const LoopPerformance p = loop_performance(run, reference, 0, 2 * T);
  EXPECT_LT(p.relative_rmse, 1e-6);
  EXPECT_EQ(p.settling_time, 0.0);
  EXPECT_NEAR(p.peak_control, run.control.cwiseAbs().maxCoeff(), 0.0);
  // Closed form of the force: |a + g i Omega X_tip| bounds every sample and is reached to the grid's resolution.
  EXPECT_LE(p.peak_control, std::abs(a + g * cd(0, omega) * X[tip]) * (1 + 1e-6));
  EXPECT_GE(p.peak_control, std::abs(a + g * cd(0, omega) * X[tip]) * std::cos(2 * std::numbers::pi / 40));

  // From rest, the transient is part of the error and the loop settles later.
  const auto from_rest = simulate_mechanical_closed_loop(loop, law, D, Eigen::VectorXd::Zero(n), Eigen::VectorXd::Zero(n),
                                                         times, options);
  const LoopPerformance q = loop_performance(from_rest, reference, 0, 8 * T);
  EXPECT_GT(q.settling_time, 0.0);  // starts at rest: the error is the whole amplitude
  for (Eigen::Index k = 0; k < times.size(); ++k)
    if (times[k] >= q.settling_time)  // the definition, against the raw samples
      EXPECT_LE(std::abs(from_rest.observed(0, k) - reference.value(times[k])), 0.02 * amplitude * (1 + 1e-9));
}

fem::FemModel beam10() {
  const fem::ModelConfig config = fem::load_model_config(
      std::string(SSMKIT_SOURCE_DIR) + "/data/configs/ssmtool-vonkarman-beam.yaml", {"mesh.elements=10"});
  return fem::build_model(config);
}

int tip_dof(const fem::FemModel& model) { return ssmkit::fixtures::first_output_dof(model); }

TEST(MechanicalClosedLoop, BeamObserverStoresOnlyOutputsAndMatchesAFullStateRun) {
  // 10-element cantilever (30 free DOF), tip force u = a cos(Omega t) + g v_tip, Omega near the
  // first resonance: the loop keeps 1 + 1 rows per time; core's integrate storing all 2N rows with
  // the same force, by hand, gives the same tip displacement (same integrator and tolerances:
  // the two differ by rounding in the callbacks, amplified at most to CVODE's local error ~ rtol).
  const fem::FemModel model = beam10();
  const int n = static_cast<int>(model.system.dof()), tip = tip_dof(model);
  ASSERT_GE(tip, 0);
  MechanicalLoop loop;
  loop.plant = MechanicalOde::of(model.system);
  loop.actuators = {Actuator::point_force(n, tip, 1.0, "tip force")};
  loop.feedback = OutputMap::of_dofs(n, {{OutputKind::velocity, tip}});
  loop.observed = OutputMap::of_dofs(n, {{OutputKind::displacement, tip}});
  const double omega = 5.0, a = 0.05, g = -0.2;
  const auto law = PeriodicFeedbackLaw::taylor_fourier(omega, 1, 1);
  Eigen::VectorXd D = Eigen::VectorXd::Zero(6);
  D[law.index(0, 1, Harmonic::cosine)] = a;
  D[law.index(1, 0, Harmonic::constant)] = g;
  const Eigen::VectorXd times = Eigen::VectorXd::LinSpaced(201, 0.0, 2 * 2 * std::numbers::pi / omega);
  MechanicalClosedLoopOptions options;
  const Eigen::VectorXd zero = Eigen::VectorXd::Zero(n);
  const auto run = simulate_mechanical_closed_loop(loop, law, D, zero, zero, times, options);
  ASSERT_TRUE(run.summary.success) << run.summary.message;
  EXPECT_EQ(run.observed.rows(), 1);
  EXPECT_EQ(run.feedback.rows(), 1);
  EXPECT_EQ(run.observed.cols(), times.size());

  MechanicalOde ode;
  ode.M = loop.plant.M;
  ode.C = loop.plant.C;
  ode.K = loop.plant.K;
  ode.force = loop.plant.force;
  ode.force_tangent = loop.plant.force_tangent;
  ode.external = [&](double t, const Eigen::Ref<const Eigen::VectorXd>&, const Eigen::Ref<const Eigen::VectorXd>& v,
                     Eigen::Ref<Eigen::VectorXd> f) { f[tip] = a * std::cos(omega * t) + g * v[tip]; };
  ode.external_tangent = [&](double, const Eigen::Ref<const Eigen::VectorXd>&, const Eigen::Ref<const Eigen::VectorXd>&) {
    Sparse dv(n, n);
    dv.insert(tip, tip) = g;
    return std::pair<Sparse, Sparse>(Sparse(), dv);
  };
  OdeOptions ode_options;
  ode_options.relative_tolerance = options.relative_tolerance;
  ode_options.absolute_tolerance = options.absolute_tolerance;
  const Trajectory full = integrate(ode, zero, zero, times, ode_options);
  ASSERT_TRUE(full.summary.success) << full.summary.message;
  ASSERT_EQ(full.states.rows(), 2 * n);
  const Eigen::VectorXd tip_full = full.states.row(tip).transpose(), tip_loop = run.observed.row(0).transpose();
  const double scale = tip_full.cwiseAbs().maxCoeff();
  ASSERT_GT(scale, 0.0);
  EXPECT_LT((tip_full - tip_loop).cwiseAbs().maxCoeff(), 1e-6 * scale);
  EXPECT_LT((full.states.row(n + tip).transpose() - run.feedback.row(0).transpose()).cwiseAbs().maxCoeff(),
            1e-6 * full.states.row(n + tip).cwiseAbs().maxCoeff());
}

TEST(MechanicalClosedLoop, BadInputNamesTheField) {
  const int n = 3;
  MechanicalLoop loop;
  loop.plant = chain(n);
  loop.actuators = {Actuator::point_force(n, 2)};
  loop.feedback = OutputMap::of_dofs(n, {{OutputKind::velocity, 2}});
  const auto law = PeriodicFeedbackLaw::taylor_fourier(1.0, 1, 1);
  const Eigen::VectorXd D = Eigen::VectorXd::Zero(6), z = Eigen::VectorXd::Zero(n);
  const Eigen::VectorXd times = Eigen::VectorXd::LinSpaced(5, 0.0, 1.0);
  EXPECT_THAT([&] { Actuator::point_force(n, 3); }, ::testing::ThrowsMessage<Error>(HasSubstr("point force DOF = 3")));
  EXPECT_THAT([&] { OutputMap::of_dofs(n, {{OutputKind::displacement, -1}}); },
              ::testing::ThrowsMessage<Error>(HasSubstr("output 0 DOF = -1")));
  EXPECT_THAT([&] { simulate_mechanical_closed_loop(loop, law, D, Eigen::VectorXd::Zero(2), z, times); },
              ::testing::ThrowsMessage<Error>(HasSubstr("closed loop x0.size() = 2")));
  EXPECT_THAT([&] { simulate_mechanical_closed_loop(loop, law, Eigen::VectorXd::Zero(4), z, z, times); },
              ::testing::ThrowsMessage<Error>(HasSubstr("control coefficients.size() = 4")));
  auto no_omega = law;
  no_omega.omega = 0;  // harmonics without Omega
  EXPECT_THAT([&] { simulate_mechanical_closed_loop(loop, no_omega, D, z, z, times); },
              ::testing::ThrowsMessage<Error>(HasSubstr("PeriodicFeedbackLaw.omega = 0")));
  auto two_actuators = loop;
  two_actuators.actuators.push_back(Actuator::point_force(n, 0));
  EXPECT_THAT([&] { simulate_mechanical_closed_loop(two_actuators, law, D, z, z, times); },
              ::testing::ThrowsMessage<Error>(HasSubstr("MechanicalLoop.actuators.size() = 2")));
  auto wrong_size = loop;
  wrong_size.actuators = {Actuator::point_force(n + 1, 0)};
  EXPECT_THAT([&] { simulate_mechanical_closed_loop(wrong_size, law, D, z, z, times); },
              ::testing::ThrowsMessage<Error>(HasSubstr("load.size() = 4")));
  EXPECT_THAT([&] { simulate_mechanical_closed_loop(loop, law, D, z, z, times.reverse().eval()); },
              ::testing::ThrowsMessage<Error>(HasSubstr("strictly increasing")));
  EXPECT_THAT([&] { Actuator::distributed(Eigen::VectorXd::Zero(n)); },
              ::testing::ThrowsMessage<Error>(HasSubstr("nonzero")));
}

TEST(PeriodicFeedbackLawJet, JetDerivativesMatchFiniteDifferences) {
  // kappa over two outputs, Upsilon = 2, harmonics {0, 1, 2}: d kappa / dD_q and d kappa / dy_r by
  // forward-mode Jets against central differences (error ~ h^2 ~ 1e-10 at h = 1e-5, kappa is
  // quadratic in y so the y-differences are exact up to rounding ~ 1e-16 / h).
  TaylorFourierFamily family;
  family.taylor_order = 2;
  family.harmonics = {0, 1, 2};
  family.outputs = 2;
  const auto law = PeriodicFeedbackLaw::taylor_fourier(1.5, family);
  const int np = law.parameter_count();
  ASSERT_EQ(np, 30);
  using Jet = ceres::Jet<double, 32>;
  Eigen::VectorXd D(np);
  for (int q = 0; q < np; ++q) D[q] = std::sin(0.3 * q + 0.2);
  const Eigen::Vector2d y(0.4, -0.9);
  const double phi = 2.3, h = 1e-5;
  std::vector<Jet> Dj(static_cast<std::size_t>(np));
  for (int q = 0; q < np; ++q) Dj[static_cast<std::size_t>(q)] = Jet(D[q], q);
  const Jet yj[2] = {Jet(y[0], np), Jet(y[1], np + 1)};
  Jet u;
  law.evaluate<Jet>(yj, phi, Dj.data(), &u);
  EXPECT_NEAR(u.a, law.evaluate(Eigen::VectorXd(y), phi, D, 1)[0], 1e-14);
  for (int q = 0; q < np; ++q) {
    Eigen::VectorXd Dp = D, Dm = D;
    Dp[q] += h;
    Dm[q] -= h;
    const double fd = (law.evaluate(Eigen::VectorXd(y), phi, Dp, 1)[0] - law.evaluate(Eigen::VectorXd(y), phi, Dm, 1)[0]) / (2 * h);
    EXPECT_NEAR(u.v[q], fd, 1e-9) << law.coefficient_name(q);
  }
  for (int r = 0; r < 2; ++r) {
    Eigen::VectorXd yp = y, ym = y;
    yp[r] += h;
    ym[r] -= h;
    const double fd = (law.evaluate(yp, phi, D, 1)[0] - law.evaluate(ym, phi, D, 1)[0]) / (2 * h);
    EXPECT_NEAR(u.v[np + r], fd, 1e-9);
  }
}

}  // namespace
}  // namespace ssmkit::control
