// The paper's design loop on the SSM-ROM (ssm::ControlledReducedModel): shooting on the ROM, the
// Ceres fit on the ROM alone, and the check on the full pendulum in closed loop (CVODE). The
// targets: paper level (0.49 deg, 0.19 rad/s) with the O(eps) ROM, within 1.5x of
// the law family's floor (0.047 deg, the full-model fit in full_model_fit_test) at eps^3.
#include <ssmkit/control/closed_loop.hpp>
#include <ssmkit/control/periodic_orbit.hpp>
#include <ssmkit/control/tracking_fit.hpp>
#include <ssmkit/ssm/controlled_rom.hpp>
#include <ssmkit/ssm/pendulum.hpp>

#include <gtest/gtest.h>

#include <cmath>
#include <map>
#include <numbers>

namespace ssmkit::control {
namespace {

constexpr double kPi = std::numbers::pi;
constexpr double kDeg = kPi / 180.0;

// The pendulum ROM with a linear gain k0 moved into A (thetadot' += k0 theta): the law's D4 is
// then the deviation c4 - k0 (the gain is larger than the spectral gap, so the ROM must know it).
ssm::ControlledReducedModel pendulum_rom(int eps_order, double k0) {
  ssm::FirstOrderSystem system = ssm::pendulum_system(ssm::PendulumParameters{}, 9);
  system.A(1, 0) += k0;
  ssm::ControlledModelOptions options;
  options.ssm.order = 7;
  options.ssm.eps_order = eps_order;
  return ssm::build_controlled_model(system, PeriodicFeedbackLaw::paper_pendulum(kPi), options);
}

struct Design {
  ssm::ControlledReducedModel rom;
  FitResult fit;
  Eigen::VectorXd coefficients;  // c1..c6 = ROM parameters with k0 added back to c4
};

// Designed on the ROM alone, as `ssmkit pendulum` does: a fit with the whole law in eps, then two
// refits around A + k0 with k0 = the fitted c4; Tikhonov 1e-4 on (c4 - k0, c5, c6) pins the
// ill-posed direction (c4 against c1, c3) near the gain already in A.
const Design& design(int eps_order) {
  static std::map<int, Design> cache;
  auto it = cache.find(eps_order);
  if (it != cache.end()) return it->second;
  TrackingObjective objective;
  objective.initial_state = Eigen::Vector2d::Zero();
  FitOptions options;
  options.steps_per_period = 100;
  options.gain_regularization = 1e-4;
  options.regularized_coefficients = PeriodicFeedbackLaw::paper_pendulum().gain_indices();
  // linearised inverse dynamics of theta* as the start: u = theta*'' + 35 theta*' + 9.81 theta*
  Eigen::VectorXd total = (Eigen::VectorXd(6) << 9.81 * 30 * kDeg, 35 * kPi * 60 * kDeg,
                           (9.81 - kPi * kPi) * 60 * kDeg, 0, 0, 0).finished();
  Design d;
  for (int pass = 0; pass < 3; ++pass) {
    const double k0 = pass == 0 ? 0.0 : total[3];
    d.rom = pendulum_rom(eps_order, k0);
    options.initial_coefficients = total;
    options.initial_coefficients[3] -= k0;
    d.fit = fit_tracking_law(d.rom, PeriodicReference::paper_pendulum(), objective, options);
    total = d.fit.coefficients;
    total[3] += k0;
  }
  d.coefficients = total;
  return cache.emplace(eps_order, std::move(d)).first->second;
}

TrackingError on_full_model(const Eigen::VectorXd& D, double theta0) {
  const auto loop = simulate_closed_loop(PendulumPlant{}, PeriodicFeedbackLaw::paper_pendulum(), D,
                                         Eigen::Vector2d(theta0, 0.0), Eigen::VectorXd::LinSpaced(2001, 0.0, 10.0));
  return tracking_error(loop, PeriodicReference::paper_pendulum(), 4.0, 10.0);
}

TEST(RomDesign, FirstOrderRomReachesThePaperLevelOnTheFullModel) {
  const Design& d = design(1);
  ASSERT_TRUE(d.fit.summary.converged) << d.fit.summary.termination;
  const TrackingError e = on_full_model(d.coefficients, 0.0);
  EXPECT_LE(e.rmse_theta_deg, 0.49);
  EXPECT_LE(e.rmse_thetadot_rad_s, 0.19);
}

TEST(RomDesign, ThirdOrderRomComesWithinOneAndAHalfOfTheFloor) {
  const Design& d = design(3);
  ASSERT_TRUE(d.fit.summary.converged) << d.fit.summary.termination;
  EXPECT_LE(on_full_model(d.coefficients, 0.0).rmse_theta_deg, 0.07);
  // From -180 deg the transient is longer (the window starts at 2T all the same): converged to
  // the orbit at the paper level.
  EXPECT_LE(on_full_model(d.coefficients, -kPi).rmse_theta_deg, 0.49);
}

TEST(RomDesign, ShootingOnTheRomFindsAStableOrbitConsistentWithLiouville) {
  const Design& d = design(3);
  const PeriodicOrbit orbit = periodic_orbit(d.rom, d.fit.coefficients);
  ASSERT_TRUE(orbit.converged) << orbit.message;
  EXPECT_LT(orbit.residual, 1e-10);
  ASSERT_TRUE(orbit.stable);
  ASSERT_EQ(orbit.floquet_multipliers.size(), 1);
  // 1-D ROM: mu = exp(integral of dR/dp over the orbit). The fit measured that integral (finite
  // differences, trapezoid) over the last period of the run from rest, 4 periods after the
  // start, where the transient has decayed like mu^4: the two agree to that level.
  const double mu = orbit.floquet_multipliers[0].real();
  EXPECT_NEAR(std::log(mu) / 2.0, d.fit.summary.mean_divergence, 1e-3 + std::pow(mu, 4.0));
  // The ROM orbit on the SSM vs the full model's own periodic orbit (shooting on the full model):
  // same law, the difference is the ROM's truncation error (well below the tracking error).
  const FullPendulumModel fom(PendulumPlant{}, PeriodicFeedbackLaw::paper_pendulum(kPi));
  const PeriodicOrbit full = periodic_orbit(fom, d.coefficients);
  ASSERT_TRUE(full.converged) << full.message;
  EXPECT_LT((orbit.full.row(0) - full.full.row(0)).cwiseAbs().maxCoeff(), 0.07 * kDeg);
}

}  // namespace
}  // namespace ssmkit::control
