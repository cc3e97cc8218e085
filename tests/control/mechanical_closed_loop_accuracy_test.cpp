// Accuracy and robustness of the full-model closed loop (mechanical_closed_loop.hpp) on the von
// Karman cantilever: the linear beam's steady state against the closed-form harmonic response of
// the N x N system, convergence under tolerance refinement, the nonlinear beam at two tolerances,
// and the reported outcomes of a diverging loop, a wall-time limit and a step limit.
#include <ssmkit/control/mechanical_closed_loop.hpp>

#include <ssmkit/core/error.hpp>
#include <ssmkit/fem/model.hpp>

#include <Eigen/LU>
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <complex>
#include <numbers>

namespace ssmkit::control {
namespace {

using ::testing::HasSubstr;
using Sparse = Eigen::SparseMatrix<double>;
using cd = std::complex<double>;

struct BeamLoop {
  MechanicalLoop loop;
  int tip = -1;
  double omega = 0;
};

/// The config's cantilever with `elements` elements, tip force u = a cos(Omega t) + g v_tip,
/// Omega = 0.95 w_1 (Euler-Bernoulli w_1 of the strip); linear (f = 0) unless `nonlinear`.
BeamLoop beam(int elements, bool nonlinear) {
  BeamLoop b;
  const fem::FemModel model = fem::build_model(fem::load_model_config(std::string(SSMKIT_SOURCE_DIR) + "/data/configs/ssmtool-vonkarman-beam.yaml",
                                                    {"mesh.elements=" + std::to_string(elements)}));
  const int n = static_cast<int>(model.system.dof());
  for (int k = 0; k < model.system.outputs.outerSize() && b.tip < 0; ++k)
    for (Sparse::InnerIterator it(model.system.outputs, k); it; ++it) b.tip = static_cast<int>(it.col());
  b.loop.plant = MechanicalOde::of(model.system);
  if (!nonlinear) {  // the linear beam
    b.loop.plant.force = nullptr;
    b.loop.plant.force_tangent = nullptr;
  }
  b.loop.actuators = {Actuator::point_force(n, b.tip, 1.0, "tip force")};
  b.loop.feedback = OutputMap::of_dofs(n, {{OutputKind::velocity, b.tip}});
  b.loop.observed = OutputMap::of_dofs(n, {{OutputKind::displacement, b.tip}});
  const double EI = 70e9 * 1e-9 / 12, rhoA = 2700 * 1e-3;
  b.omega = 0.95 * 1.8751 * 1.8751 * std::sqrt(EI / rhoA);
  return b;
}

Eigen::VectorXd law_coefficients(const PeriodicFeedbackLaw& law, double a, double g) {
  Eigen::VectorXd D = Eigen::VectorXd::Zero(law.parameter_count());
  D[law.index(0, 1, Harmonic::cosine)] = a;
  D[law.index(1, 0, Harmonic::constant)] = g;
  return D;
}

/// Complex amplitude Y (y = Re(Y e^{i Omega t})) of the samples over the last period, `per_period`
/// samples a period: the trapezoidal rule, exact for the first harmonic of a periodic signal
/// sampled uniformly (higher harmonics of a linear steady state are zero).
cd last_period_amplitude(const Eigen::RowVectorXd& y, const Eigen::VectorXd& times, int per_period, double omega) {
  cd sum = 0;
  const Eigen::Index first = times.size() - 1 - per_period;
  for (Eigen::Index k = first; k < times.size() - 1; ++k) sum += y[k] * std::exp(cd(0, -omega * times[k]));
  return 2.0 * sum / static_cast<double>(per_period);
}

TEST(MechanicalClosedLoopAccuracy, LinearBeamSteadyStateMatchesTheClosedFormHarmonicResponse) {
  // Linear beam (40 elements, 120 DOF): M x'' + (C - g b b^T) x' + K x = b a cos(Omega t) has the
  // steady state x = Re(X e^{i Omega t}) with (K - Omega^2 M + i Omega (C - g b b^T)) X = b a,
  // solved here directly (dense LU of the N x N system). Started on it, the closed loop must
  // reproduce the tip's amplitude and phase over the third period. CVODE holds each step's local
  // error to rtol of the amplitude (displacement_scale = |X_tip|); on this damped loop the global
  // error stays within 100 rtol, and it must fall with the tolerance (BDF's error ~ tolerance):
  // 10^4 x tighter tolerances cut it at least 100x.
  BeamLoop b = beam(40, false);
  const int n = static_cast<int>(b.loop.plant.dof());
  const double a = 0.05, g = -0.2;
  const auto law = PeriodicFeedbackLaw::taylor_fourier(b.omega, 1, 1);
  const Eigen::VectorXd D = law_coefficients(law, a, g);
  const Eigen::MatrixXd M(b.loop.plant.M), C(b.loop.plant.C), K(b.loop.plant.K);
  Eigen::VectorXd bb = Eigen::VectorXd::Zero(n);
  bb[b.tip] = 1;
  const Eigen::MatrixXcd Z =
      (K - b.omega * b.omega * M).cast<cd>() + cd(0, b.omega) * (C - g * bb * bb.transpose()).cast<cd>();
  // Z's condition (w_max / Omega)^2 ~ 1e9 makes one LU solve good to ~1e-7 only: refine with
  // residuals in extended precision until the closed form is exact to rounding.
  const auto lu = Z.partialPivLu();
  using cld = std::complex<long double>;
  const Eigen::MatrixX<cld> Zl = Z.cast<cld>();
  const Eigen::VectorX<cld> rhs = (a * bb).cast<cld>();
  Eigen::VectorXcd X = lu.solve((a * bb).cast<cd>());
  for (int step = 0; step < 3; ++step) X += lu.solve(Eigen::VectorXcd((rhs - Zl * X.cast<cld>()).cast<cd>()));
  const cd X_tip = X[b.tip];

  const int periods = 3, per_period = 64;
  const double T = 2 * std::numbers::pi / b.omega;
  const Eigen::VectorXd times = Eigen::VectorXd::LinSpaced(periods * per_period + 1, 0.0, periods * T);
  auto error_at = [&](double rtol) {
    MechanicalClosedLoopOptions options;
    options.relative_tolerance = rtol;
    options.displacement_scale = std::abs(X_tip);
    const auto run = simulate_mechanical_closed_loop(b.loop, law, D, X.real(), (cd(0, b.omega) * X).real(), times, options);
    EXPECT_TRUE(run.summary.success) << run.summary.message;
    const cd Y = last_period_amplitude(run.observed.row(0), times, per_period, b.omega);
    return std::abs(Y - X_tip) / std::abs(X_tip);  // amplitude and phase in one complex error
  };
  // Measured: 5.6e-6 at rtol 1e-6, 1.1e-8 at 1e-10 (1.5e-6 at 1e-7 and 1e-8: the error of a
  // variable-order BDF run is not monotone in the tolerance over small ranges).
  const double coarse = error_at(1e-6), fine = error_at(1e-10);
  EXPECT_LT(coarse, 100 * 1e-6);
  EXPECT_LT(fine, coarse / 100);
}

TEST(MechanicalClosedLoopAccuracy, NonlinearBeamFromRestAgreesAtTwoTolerances) {
  // The von Karman beam (30 elements) from rest over two periods: the tip displacement at rtol
  // 1e-6 and 1e-7 (atol scaled by the tip amplitude) differ by the coarse run's global error,
  // which on this damped loop stays within 100 rtol of the amplitude.
  BeamLoop b = beam(30, true);
  const int n = static_cast<int>(b.loop.plant.dof());
  const auto law = PeriodicFeedbackLaw::taylor_fourier(b.omega, 1, 1);
  const Eigen::VectorXd D = law_coefficients(law, 0.05, -0.2);
  const double T = 2 * std::numbers::pi / b.omega;
  const Eigen::VectorXd times = Eigen::VectorXd::LinSpaced(201, 0.0, 2 * T), zero = Eigen::VectorXd::Zero(n);
  auto tip_at = [&](double rtol) {
    MechanicalClosedLoopOptions options;
    options.relative_tolerance = rtol;
    options.displacement_scale = 0.01;  // m, the order of the tip amplitude
    const auto run = simulate_mechanical_closed_loop(b.loop, law, D, zero, zero, times, options);
    EXPECT_TRUE(run.summary.success) << run.summary.message;
    return Eigen::RowVectorXd(run.observed.row(0));
  };
  const Eigen::RowVectorXd coarse = tip_at(1e-6), fine = tip_at(1e-7);
  const double amplitude = fine.cwiseAbs().maxCoeff();
  ASSERT_GT(amplitude, 1e-3);  // the nonlinear regime: tip ~ 1 cm on a 1 mm thick strip
  EXPECT_LT((coarse - fine).cwiseAbs().maxCoeff(), 100 * 1e-6 * amplitude);
}

TEST(MechanicalClosedLoopAccuracy, DivergingLoopStopsAndIsReportedAsDiverged) {
  // Positive velocity feedback g = +2 N s/m beats the beam's damping (modal damping of mode 1
  // becomes 2 zeta w - g phi_tip^2 < 0): the tip grows like e^{sigma t}. The run stops at the
  // first output beyond divergence_bound instead of integrating the blow-up to the end.
  BeamLoop b = beam(10, false);
  const int n = static_cast<int>(b.loop.plant.dof());
  const auto law = PeriodicFeedbackLaw::taylor_fourier(b.omega, 1, 1);
  const Eigen::VectorXd D = law_coefficients(law, 0.05, 2.0);
  const double T = 2 * std::numbers::pi / b.omega;
  const Eigen::VectorXd times = Eigen::VectorXd::LinSpaced(2001, 0.0, 200 * T), zero = Eigen::VectorXd::Zero(n);
  MechanicalClosedLoopOptions options;
  options.relative_tolerance = 1e-6;
  options.displacement_scale = 0.01;
  options.divergence_bound = 1.0;  // m or m/s: the beam is 1 m long
  const auto run = simulate_mechanical_closed_loop(b.loop, law, D, zero, zero, times, options);
  EXPECT_TRUE(run.summary.diverged);
  EXPECT_FALSE(run.summary.success);
  EXPECT_THAT(run.summary.message, HasSubstr("diverged"));
  EXPECT_LT(run.summary.reached_time, times[times.size() - 1]);
  ASSERT_GE(run.observed.cols(), 2);
  const double last = std::max(run.observed.col(run.observed.cols() - 1).cwiseAbs().maxCoeff(),
                               run.feedback.col(run.feedback.cols() - 1).cwiseAbs().maxCoeff());
  EXPECT_GE(last, options.divergence_bound);  // stopped at the first output beyond the bound
  const PeriodicReference reference(b.omega, 0.0, Eigen::VectorXd::Constant(1, 0.01), Eigen::VectorXd::Zero(1));
  EXPECT_THAT([&] { loop_performance(run, reference, 0, 0.0); }, ::testing::ThrowsMessage<Error>(HasSubstr("unstable")));
}

TEST(MechanicalClosedLoopAccuracy, LimitsAndProgressAreReported) {
  BeamLoop b = beam(10, true);
  const int n = static_cast<int>(b.loop.plant.dof());
  const auto law = PeriodicFeedbackLaw::taylor_fourier(b.omega, 1, 1);
  const Eigen::VectorXd D = law_coefficients(law, 0.05, -0.2);
  const double T = 2 * std::numbers::pi / b.omega;
  const int periods = 3;
  const Eigen::VectorXd times = Eigen::VectorXd::LinSpaced(30 * periods + 1, 0.0, periods * T), zero = Eigen::VectorXd::Zero(n);

  // Progress: one report per law period (the first output time at or past each multiple of T).
  MechanicalClosedLoopOptions options;
  options.displacement_scale = 0.01;
  std::vector<OdeProgress> reports;
  options.progress = [&](const OdeProgress& p) { reports.push_back(p); };
  const auto run = simulate_mechanical_closed_loop(b.loop, law, D, zero, zero, times, options);
  ASSERT_TRUE(run.summary.success) << run.summary.message;
  ASSERT_EQ(reports.size(), static_cast<std::size_t>(periods));
  for (int k = 0; k < periods; ++k) EXPECT_NEAR(reports[static_cast<std::size_t>(k)].time, (k + 1) * T, 1e-12 * T);
  EXPECT_EQ(reports.back().steps, run.summary.steps);
  EXPECT_GE(reports.back().limiting_component, 0);
  EXPECT_LT(reports.back().limiting_component, 2 * n);
  EXPECT_THAT(progress_line(reports.back(), n), HasSubstr("steps"));

  // A step budget and a wall-time budget end the run with a message that names them.
  MechanicalClosedLoopOptions few_steps;
  few_steps.max_steps = 20;
  const auto stepped = simulate_mechanical_closed_loop(b.loop, law, D, zero, zero, times, few_steps);
  EXPECT_FALSE(stepped.summary.success);
  EXPECT_TRUE(stepped.summary.step_limit);
  EXPECT_FALSE(stepped.summary.diverged);
  EXPECT_THAT(stepped.summary.message, HasSubstr("max_steps"));
  MechanicalClosedLoopOptions no_time;
  no_time.max_wall_seconds = 1e-9;
  const auto timed = simulate_mechanical_closed_loop(b.loop, law, D, zero, zero, times, no_time);
  EXPECT_FALSE(timed.summary.success);
  EXPECT_TRUE(timed.summary.wall_time_limit);
  EXPECT_THAT(timed.summary.message, HasSubstr("max_wall_seconds"));
  EXPECT_LT(timed.summary.reached_time, times[times.size() - 1]);

  MechanicalClosedLoopOptions bad;
  bad.displacement_scale = -1;
  bad.max_order = 7;
  EXPECT_THAT([&] { bad.validate(); }, ::testing::ThrowsMessage<Error>(::testing::AllOf(HasSubstr("displacement_scale = -1"),
                                                                            HasSubstr("max_order = 7"))));
}

}  // namespace
}  // namespace ssmkit::control
