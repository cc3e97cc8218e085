// Every CVODE failure flag ssmkit can meet comes back in the summary (success = false, the flag in
// words, the state up to where the integration got), and callback exceptions are re-thrown
// unchanged. The Newton-solver failures are driven through the CVODE driver (core/src) with a
// stand-in NewtonSystem whose factorisation or solve fails on purpose: that is the only way to
// make "the Newton matrix is singular at every step size" happen deterministically.
#include "../../core/src/cvode_driver.hpp"

#include <ssmkit/core/error.hpp>
#include <ssmkit/core/ode.hpp>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <new>
#include <string>
#include <vector>

namespace {

using ::testing::HasSubstr;
using ssmkit::FirstOrderOde;
using ssmkit::OdeOptions;
using ssmkit::Trajectory;
using Eigen::VectorXd;

VectorXd linspace(double a, double b, int n) { return VectorXd::LinSpaced(n, a, b); }

/// z' = -z: z(t) = exp(-t), smooth; every failure below is one we inject.
FirstOrderOde decay() {
  FirstOrderOde ode;
  ode.rhs = [](double, const Eigen::Ref<const VectorXd>& z, Eigen::Ref<VectorXd> f) { f = -z; };
  return ode;
}

TEST(OdeFailure, RightHandSideNonFiniteAtTheFirstCall) {
  FirstOrderOde ode;
  ode.rhs = [](double, const Eigen::Ref<const VectorXd>&, Eigen::Ref<VectorXd> f) {
    f.setConstant(std::numeric_limits<double>::quiet_NaN());
  };
  const Trajectory tr = ssmkit::integrate(ode, VectorXd::Ones(1), linspace(0, 1, 3));
  EXPECT_FALSE(tr.summary.success);
  EXPECT_THAT(tr.summary.message, HasSubstr("at the first call"));
  EXPECT_THAT(tr.summary.message, HasSubstr("non-finite value at t = 0"));
  EXPECT_EQ(tr.times.size(), 1);  // only the initial state
}

TEST(OdeFailure, RightHandSideKeepsFailingAsTheStepShrinks) {
  // Finite until the first call past t = 0.5, NaN from then on (also at earlier t: a broken
  // model, not a singularity CVODE could step up to), so every retry with a smaller step fails
  // too. The output time t = 0.25 before the trouble is kept with its exact value. (A right-hand
  // side failing only for t > 0.5 instead lets CVODE creep towards 0.5 until max_steps.)
  bool broken = false;
  FirstOrderOde ode;
  ode.rhs = [&broken](double t, const Eigen::Ref<const VectorXd>& z, Eigen::Ref<VectorXd> f) {
    f = -z;
    if (t > 0.5) broken = true;
    if (broken) f.setConstant(std::numeric_limits<double>::quiet_NaN());
  };
  // An exact Jacobian, so every failing call is the Newton iteration's own right-hand side (a
  // difference-quotient Jacobian would fail in the linear setup instead).
  ode.dense_jacobian = [](double, const Eigen::Ref<const VectorXd>&, Eigen::Ref<Eigen::MatrixXd> j) { j.setConstant(-1.0); };
  OdeOptions o;
  o.relative_tolerance = 1e-10;
  o.absolute_tolerance = 1e-12;
  const Trajectory tr = ssmkit::integrate(ode, VectorXd::Ones(1), linspace(0, 1, 5), o);
  EXPECT_FALSE(tr.summary.success);
  EXPECT_THAT(tr.summary.message, HasSubstr("kept returning non-finite values"));
  EXPECT_THAT(tr.summary.message, HasSubstr("the right-hand side returned a non-finite value at t = "));
  EXPECT_GE(tr.summary.reached_time, 0.25);
  EXPECT_LE(tr.summary.reached_time, 0.5 + 1e-9);
  ASSERT_GE(tr.times.size(), 2);
  // z(0.25) = exp(-0.25); global error a few hundred rtol (see ode_test.cpp).
  EXPECT_NEAR(tr.states(0, 1), std::exp(-0.25), 1e-7);
}

TEST(OdeFailure, TooMuchAccuracyRequested) {
  OdeOptions o;
  o.relative_tolerance = 1e-30;  // far below double precision (eps = 2.2e-16)
  o.absolute_tolerance = 0;
  const Trajectory tr = ssmkit::integrate(decay(), VectorXd::Ones(1), linspace(0, 1, 3), o);
  EXPECT_FALSE(tr.summary.success);
  EXPECT_THAT(tr.summary.message, HasSubstr("below what double precision allows"));
}

/// I - gamma J of z' = -z solved exactly, unless told to fail.
class StandInNewton final : public ssmkit::detail::NewtonSystem {
 public:
  enum class Fault { none, singular, out_of_memory, nan_solution, wrong_solution, offset_solution };
  explicit StandInNewton(Fault fault) : fault_(fault) {}
  void assemble(double, const Eigen::Ref<const VectorXd>&, bool, bool& current, double gamma) override {
    current = true;
    gamma_ = gamma;
  }
  void factorize() override {
    ++factorizations_;
    if (fault_ == Fault::singular) throw ssmkit::Error("Newton matrix", "singular", "a nonsingular matrix (stand-in)");
    if (fault_ == Fault::out_of_memory) throw std::bad_alloc();
  }
  void solve(const Eigen::Ref<const VectorXd>& b, Eigen::Ref<VectorXd> x) override {
    x = b / (1.0 + gamma_);  // (I - gamma J)^{-1} b with J = -I
    if (fault_ == Fault::nan_solution) x.setConstant(std::numeric_limits<double>::quiet_NaN());
    // 100 times the Newton correction: the iteration diverges at every step size. (A constant
    // offset instead is caught by the error test, not the convergence test.)
    if (fault_ == Fault::wrong_solution) x *= 100.0;
    // A correction off by a constant: CVODE's corrector test passes (observed with SUNDIALS 6.4)
    // and the wrong corrector then fails the local error test at every step size.
    if (fault_ == Fault::offset_solution) x.array() += 1.0;
  }
  long factorizations() const override { return factorizations_; }
  long symbolic_analyses() const override { return 1; }

 private:
  Fault fault_;
  double gamma_ = 0;
  long factorizations_ = 0;
};

Trajectory run_with(StandInNewton& newton) {
  ssmkit::detail::CvodeProblem problem;
  problem.size = 1;
  problem.rhs = [](double, const Eigen::Ref<const VectorXd>& z, Eigen::Ref<VectorXd> f) { f = -z; };
  problem.newton = &newton;
  return ssmkit::detail::run_cvode(problem, VectorXd::Ones(1), linspace(0, 1, 3), OdeOptions{});
}

/// A run with a faulty stand-in that must end unsuccessfully, its message containing `message`;
/// returned for the fault's own checks.
Trajectory failed_run(StandInNewton& newton, const std::string& message) {
  Trajectory tr = run_with(newton);
  EXPECT_FALSE(tr.summary.success);
  EXPECT_THAT(tr.summary.message, HasSubstr(message));
  return tr;
}

TEST(OdeFailure, TheStandInNewtonSolverIntegratesCorrectlyWhenNothingFails) {
  // The control case: the same driver and stand-in without a fault reach exp(-1).
  StandInNewton newton(StandInNewton::Fault::none);
  const Trajectory tr = run_with(newton);
  ASSERT_TRUE(tr.summary.success) << tr.summary.message;
  EXPECT_NEAR(tr.states(0, 2), std::exp(-1.0), 1e-6);  // rtol 1e-8 default: global error < 100 rtol
  EXPECT_GE(tr.summary.factorizations, 1);
}

TEST(OdeFailure, SingularNewtonMatrixAtEveryStepSize) {
  StandInNewton newton(StandInNewton::Fault::singular);
  const Trajectory tr = failed_run(newton, "Newton matrix factorisation failed");
  EXPECT_THAT(tr.summary.message, HasSubstr("singular"));
  EXPECT_GT(newton.factorizations(), 1);  // recoverable: CVODE retried with smaller steps
  EXPECT_EQ(tr.times.size(), 1);
}

TEST(OdeFailure, LinearSolverReturningNonFiniteValues) {
  StandInNewton newton(StandInNewton::Fault::nan_solution);
  (void)failed_run(newton, "Newton iteration failed to converge");
}

TEST(OdeFailure, NewtonIterationThatNeverConverges) {
  StandInNewton newton(StandInNewton::Fault::wrong_solution);
  const Trajectory tr = failed_run(newton, "Newton iteration failed to converge");
  EXPECT_GT(tr.summary.nonlinear_failures, 1);
}

TEST(OdeFailure, LocalErrorTestFailsAtEveryStepSize) {
  StandInNewton newton(StandInNewton::Fault::offset_solution);
  const Trajectory tr = failed_run(newton, "the local error test failed repeatedly");
  EXPECT_GT(tr.summary.error_test_failures, 1);
}

TEST(OdeFailure, OutOfMemoryInTheFactorisationIsNotAStepSizeCut) {
  // Lack of memory does not go away with a smaller step: the exception reaches the caller.
  StandInNewton newton(StandInNewton::Fault::out_of_memory);
  EXPECT_THROW((void)run_with(newton), std::bad_alloc);
  EXPECT_EQ(newton.factorizations(), 1);
}

}  // namespace

namespace {

TEST(OdeFailure, ProgressCallbackSeesEveryOutputAndCanStopTheRun) {
  // z' = -z: the progress report carries the stored state, which is exp(-t) to the tolerance
  // (global error a few hundred rtol, see ode_test.cpp); returning false stops at that output.
  OdeOptions o;
  std::vector<double> seen;
  o.progress = [&](const ssmkit::OdeProgress& p) {
    EXPECT_NEAR(p.stored[0], std::exp(-p.time), 1e-5);
    EXPECT_GE(p.steps, 1);
    EXPECT_EQ(p.limiting_component, 0);
    seen.push_back(p.time);
    return seen.size() < 2;
  };
  const Trajectory tr = ssmkit::integrate(decay(), VectorXd::Ones(1), linspace(0, 1, 5), o);
  EXPECT_FALSE(tr.summary.success);
  EXPECT_TRUE(tr.summary.stopped_by_caller);
  EXPECT_THAT(tr.summary.message, HasSubstr("stopped by the progress callback"));
  ASSERT_EQ(seen.size(), 2u);
  EXPECT_DOUBLE_EQ(tr.summary.reached_time, 0.5);
  EXPECT_EQ(tr.times.size(), 3);  // t0 and the two outputs reached
}

TEST(OdeFailure, PerComponentToleranceVectorIsChecked) {
  OdeOptions o;
  o.absolute_tolerances = VectorXd::Constant(2, 1e-10);
  EXPECT_THAT([&] { ssmkit::integrate(decay(), VectorXd::Ones(1), linspace(0, 1, 3), o); },
              ::testing::ThrowsMessage<ssmkit::Error>(HasSubstr("OdeOptions.absolute_tolerances.size = 2")));
  o.absolute_tolerances = VectorXd::Constant(1, -1.0);
  o.max_order = 6;
  EXPECT_THAT([&] { o.validate(); }, ::testing::ThrowsMessage<ssmkit::Error>(::testing::AllOf(
                                         HasSubstr("OdeOptions.absolute_tolerances"), HasSubstr("OdeOptions.max_order = 6"))));
}

}  // namespace
