// tracking_error on a trajectory whose error is known in closed form. The trajectory is built by
// hand (no integrator): theta = theta* + a + b sin(Omega t), thetadot = dtheta*/dt + c cos(Omega t)
// on a uniform grid, with a wrong value outside the window [t0, t1] that must not count.
//
// With t_k = t0 + k h, k = 0..N, N h = 3 periods and N > 2, the discrete orthogonality of the
// trigonometric polynomials gives sum_{k<N} sin(Omega t_k) = 0, sum_{k<N} sin^2 = sum_{k<N} cos^2 = N/2;
// the endpoint k = N adds sin = 0, cos = 1. Hence, exactly:
//   RMSE(theta)    = sqrt((N + 1) a^2 + b^2 N / 2) / sqrt(N + 1)
//   RMSE(thetadot) = |c| sqrt((N / 2 + 1) / (N + 1))
//   max |theta - theta*| = |a| + |b| (sin = 1 at t = 4.5, a grid point)
// so the only error is rounding (~1e-15 relative).
#include <ssmkit/control/closed_loop.hpp>
#include <ssmkit/control/periodic_reference.hpp>
#include <ssmkit/core/error.hpp>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

namespace ssmkit::control {
namespace {

constexpr double kPi = std::numbers::pi;
constexpr double kDeg = 180.0 / kPi;

struct KnownTrajectory {
  double a = 0.01, b = -0.02, c = 0.3;  // rad, rad, rad/s
  double t0 = 4.0, t1 = 10.0, h = 0.005;
  int N() const { return static_cast<int>(std::lround((t1 - t0) / h)); }
  ClosedLoopTrajectory build(const PeriodicReference& ref) const {
    const double omega = ref.omega();
    const int before = static_cast<int>(std::lround(t0 / h)), total = before + N() + 400;  // 2 s past t1
    ClosedLoopTrajectory traj;
    traj.times.resize(total + 1);
    traj.theta.resize(total + 1);
    traj.thetadot.resize(total + 1);
    traj.torque = Eigen::VectorXd::Zero(total + 1);
    for (int k = 0; k <= total; ++k) {
      const double t = k * h;
      const bool inside = k >= before && k <= before + N();
      traj.times[k] = t;
      // Outside the window a 1 rad offset: any sample of it counted would change the RMSE at O(1).
      traj.theta[k] = ref.value(t) + (inside ? a + b * std::sin(omega * t) : 1.0);
      traj.thetadot[k] = ref.derivative(t) + (inside ? c * std::cos(omega * t) : 1.0);
    }
    traj.summary.success = true;
    traj.summary.reached_time = traj.times[total];
    return traj;
  }
};

TEST(TrackingError, MatchesTheClosedFormOnAKnownTrajectory) {
  const PeriodicReference ref = PeriodicReference::paper_pendulum();  // Omega = pi: 3 periods in [4, 10]
  const KnownTrajectory known;
  const TrackingError e = tracking_error(known.build(ref), ref, known.t0, known.t1);
  const double n = known.N();
  ASSERT_EQ(n, 1200);
  EXPECT_EQ(e.samples, 1201);
  const double rmse_theta = std::sqrt(((n + 1) * known.a * known.a + known.b * known.b * n / 2) / (n + 1)) * kDeg;
  const double rmse_thetadot = std::abs(known.c) * std::sqrt((n / 2 + 1) / (n + 1));
  // Sums of 1201 squares in double precision: relative rounding ~1201 * 1.1e-16 < 1e-12.
  EXPECT_NEAR(e.rmse_theta_deg, rmse_theta, 1e-12 * rmse_theta);
  EXPECT_NEAR(e.rmse_thetadot_rad_s, rmse_thetadot, 1e-12 * rmse_thetadot);
  EXPECT_NEAR(e.max_theta_error_deg, (std::abs(known.a) + std::abs(known.b)) * kDeg, 1e-12);
}

TEST(TrackingError, ZeroForAPerfectTrajectoryAndSymmetricInTheSign) {
  const PeriodicReference ref = PeriodicReference::paper_pendulum();
  KnownTrajectory perfect;
  perfect.a = perfect.b = perfect.c = 0.0;
  const TrackingError zero = tracking_error(perfect.build(ref), ref, perfect.t0, perfect.t1);
  EXPECT_EQ(zero.rmse_theta_deg, 0.0);
  EXPECT_EQ(zero.rmse_thetadot_rad_s, 0.0);
  KnownTrajectory plus, minus;
  minus.a = -plus.a, minus.b = -plus.b, minus.c = -plus.c;
  const TrackingError ep = tracking_error(plus.build(ref), ref, plus.t0, plus.t1);
  const TrackingError em = tracking_error(minus.build(ref), ref, minus.t0, minus.t1);
  EXPECT_NEAR(ep.rmse_theta_deg, em.rmse_theta_deg, 1e-12 * ep.rmse_theta_deg);
  EXPECT_NEAR(ep.rmse_thetadot_rad_s, em.rmse_thetadot_rad_s, 1e-12 * ep.rmse_thetadot_rad_s);
}

TEST(TrackingError, RejectsAnEmptyWindowAndAnUnfinishedRun) {
  const PeriodicReference ref = PeriodicReference::paper_pendulum();
  const KnownTrajectory known;
  const ClosedLoopTrajectory traj = known.build(ref);
  // A window between two samples holds none.
  EXPECT_THAT([&] { tracking_error(traj, ref, 4.001, 4.004); },
              ::testing::ThrowsMessage<Error>(::testing::HasSubstr("tracking window")));
  // A window past the last sample: the run did not reach it.
  EXPECT_THAT([&] { tracking_error(traj, ref, 4.0, 20.0); },
              ::testing::ThrowsMessage<Error>(::testing::HasSubstr("end of the window")));
}

}  // namespace
}  // namespace ssmkit::control
