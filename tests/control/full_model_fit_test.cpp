// The six-coefficient law fitted directly on the full pendulum (FullPendulumModel, real sin):
// the reference floor of the law family (about 0.047 deg from rest, 0.05 deg from
// -180 deg), checked with the independent adaptive closed-loop integrator on the paper's metric.
#include <ssmkit/control/closed_loop.hpp>
#include <ssmkit/control/model_simulation.hpp>
#include <ssmkit/control/tracking_fit.hpp>

#include <ssmkit/core/error.hpp>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

namespace ssmkit::control {
namespace {

constexpr double kPi = std::numbers::pi;
constexpr double kDeg = kPi / 180.0;

struct FloorFit {
  FullPendulumModel model{PendulumPlant{}, PeriodicFeedbackLaw::paper_pendulum(kPi)};
  PeriodicReference reference = PeriodicReference::paper_pendulum();
  TrackingObjective objective;
  FitResult fit;
  FloorFit() {
    objective.initial_state = Eigen::Vector2d::Zero();
    fit = fit_tracking_law(model, reference, objective);
  }
};

const FloorFit& floor_fit() {
  static const FloorFit f;
  return f;
}

Eigen::VectorXd grid(double t_end, double dt) {
  const int n = static_cast<int>(std::round(t_end / dt));
  return Eigen::VectorXd::LinSpaced(n + 1, 0.0, n * dt);
}

// RMSE over [2T, 5T] of the RK4 model simulation, on the fit's own grid.
double model_rmse_deg(const FullPendulumModel& model, const PeriodicReference& ref, const Eigen::VectorXd& D) {
  const auto run = simulate_model(model, D, Eigen::Vector2d::Zero(), 10.0, 200);
  double sum = 0;
  int n = 0;
  for (Eigen::Index k = 0; k < run.times.size(); ++k)
    if (run.times[k] >= 4.0 - 1e-12) {
      const double e = run.full(0, k) - ref.value(run.times[k]);
      sum += e * e;
      ++n;
    }
  return std::sqrt(sum / n) / kDeg;
}

TEST(FullModelFit, ReachesTheFloorOfTheSixCoefficientLaw) {
  const auto& f = floor_fit();
  ASSERT_TRUE(f.fit.summary.converged) << f.fit.summary.termination;
  const auto traj = simulate_closed_loop(f.model.plant(), f.model.law(), f.fit.coefficients,
                                         Eigen::Vector2d::Zero(), grid(10.0, 0.001));
  const auto err = tracking_error(traj, f.reference, 4.0, 10.0);
  // The fit's RK4 (h = 0.01 s) and the adaptive integrator (rtol 1e-10) measure the same closed
  // loop; RK4's error on the slow orbit is ~1e-6 rad, far below the 1e-3 deg asserted here.
  EXPECT_NEAR(err.rmse_theta_deg, f.fit.summary.model_rmse / kDeg, 1e-3);
  EXPECT_LT(err.rmse_theta_deg, 0.05);  // the family's floor, about 0.047 deg
  EXPECT_GT(err.rmse_theta_deg, 0.03);  // ... and not below it: the law cannot track exactly
  EXPECT_LT(err.rmse_thetadot_rad_s, 0.02);
  const auto from_bottom = simulate_closed_loop(f.model.plant(), f.model.law(), f.fit.coefficients,
                                                Eigen::Vector2d(-kPi, 0.0), grid(10.0, 0.001));
  EXPECT_LT(tracking_error(from_bottom, f.reference, 4.0, 10.0).rmse_theta_deg, 0.055);  // about 0.05 deg
}

TEST(FullModelFit, OptimumIsALocalMinimumOfTheMetric) {
  // Independent of Ceres' own report: moving any coefficient by a relative 1e-3 does not lower
  // the RMSE (a first-order change would, at a non-stationary point).
  const auto& f = floor_fit();
  const double best = model_rmse_deg(f.model, f.reference, f.fit.coefficients);
  for (int k = 0; k < 6; ++k)
    for (double sign : {-1.0, 1.0}) {
      Eigen::VectorXd D = f.fit.coefficients;
      D[k] += sign * 1e-3 * (1.0 + std::abs(D[k]));
      EXPECT_GE(model_rmse_deg(f.model, f.reference, D), best - 1e-9) << "coefficient " << k;
    }
}

TEST(FullModelFit, TikhonovPinsTheGainAtASmallCost) {
  // theta* in span{1, sin phi}: c4 trades against c1, c3 along the reference. A Tikhonov term on
  // the gains moves c4 towards 0 and costs tracking only through the transient.
  const auto& f = floor_fit();
  FitOptions options;
  options.gain_regularization = 1e-4;
  options.regularized_coefficients = f.model.law().gain_indices();
  const FitResult pinned = fit_tracking_law(f.model, f.reference, f.objective, options);
  ASSERT_TRUE(pinned.summary.converged) << pinned.summary.termination;
  EXPECT_LT(std::abs(pinned.coefficients[3]), std::abs(f.fit.coefficients[3]));
  EXPECT_GE(pinned.summary.model_rmse, f.fit.summary.model_rmse * (1 - 1e-9));
  EXPECT_LT(pinned.summary.model_rmse / kDeg, 0.2);
}

TEST(FullModelFit, BadInputIsRejected) {
  const auto& f = floor_fit();
  TrackingObjective objective = f.objective;
  objective.initial_state = Eigen::VectorXd::Zero(3);
  EXPECT_THAT([&] { fit_tracking_law(f.model, f.reference, objective); },
              ::testing::ThrowsMessage<Error>(::testing::HasSubstr("initial_state.size() = 3")));
  const PeriodicReference wrong_period(2.0, 0.0, Eigen::VectorXd::Zero(1), Eigen::VectorXd::Ones(1));
  EXPECT_THAT([&] { fit_tracking_law(f.model, wrong_period, f.objective); },
              ::testing::ThrowsMessage<Error>(::testing::HasSubstr("forcing period")));
  FitOptions options;
  options.steps_per_period = 2;
  options.initial_coefficients = Eigen::VectorXd::Zero(4);
  EXPECT_THAT([&] { fit_tracking_law(f.model, f.reference, f.objective, options); },
              ::testing::ThrowsMessage<Error>(::testing::HasSubstr("2 problems")));
}

}  // namespace
}  // namespace ssmkit::control
