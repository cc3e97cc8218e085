// Periodic orbits of the full model by shooting (shooting.hpp): on a linear system the orbit is the
// harmonic response (K + i Omega C - Omega^2 M)^{-1} c e^{i Omega t} + c.c. and the Floquet multipliers
// are e^{lambda_k T}; on the von Karman cantilever Newton converges, the monodromy is the flow's
// derivative, and the continuation problem's Jacobian is that of its residual.
#include "../cantilever.hpp"

#include <ssmkit/ssm/mechanical_spectrum.hpp>
#include <ssmkit/ssm/shooting.hpp>

#include <gtest/gtest.h>

#include <Eigen/Dense>

#include <algorithm>
#include <cmath>
#include <numbers>

namespace ssmkit::ssm {
namespace {

using cd = std::complex<double>;

TEST(Shooting, LinearOrbitIsTheHarmonicResponse) {
  fem::FemModel model = ssmkit::fixtures::cantilever(4);
  MechanicalSystem sys = model.system;
  sys.force = nullptr;  // linear
  const Eigen::Index n = sys.dof();
  MechanicalSpectrumOptions so;
  so.count = 4;
  const MechanicalSpectrum spectrum = mechanical_spectrum(sys, so);
  const double w1 = std::abs(spectrum.eigenvalues(0).imag());
  const double omega = 1.01 * w1;
  const PeriodicLoad load = PeriodicLoad::cosine(sys.actuators.col(0), 1e-3);
  const FullModelShooting shooting(sys, load);
  const FullModelOrbit orbit = shooting.orbit(Eigen::VectorXd::Zero(n), Eigen::VectorXd::Zero(n), omega, 0);
  ASSERT_TRUE(orbit.converged) << orbit.message;
  // Linear: the flow map is affine, so the first Newton step lands on the orbit (to the runs' accuracy).
  EXPECT_LE(orbit.iterations, 2);
  const Eigen::MatrixXcd L = (Eigen::MatrixXd(sys.K) - omega * omega * Eigen::MatrixXd(sys.M)).cast<cd>() + cd(0, omega) * Eigen::MatrixXd(sys.C).cast<cd>();
  const Eigen::VectorXcd X = L.partialPivLu().solve(Eigen::VectorXcd(load.eps * load.coefficients.col(0)));
  const Eigen::VectorXd x0 = 2 * X.real(), v0 = 2 * (cd(0, omega) * X).real();
  // CVODE at rtol 1e-11 over one period, amplified by 1 / |1 - mu_1| ~ 1 / (2 pi zeta_1) ~ 400 in the
  // resonant direction: 1e-7 bounds the error.
  EXPECT_LT((orbit.x0 - x0).norm(), 1e-7 * x0.norm());
  EXPECT_LT((orbit.v0 - v0).norm(), 1e-7 * v0.norm());
  const Eigen::RowVectorXd h = Eigen::RowVectorXd(sys.outputs.row(0));
  EXPECT_NEAR(orbit.amplitude, 2 * std::abs((h.cast<cd>() * X)(0)), 1e-6 * orbit.amplitude);
  // Floquet multipliers e^{lambda T} of the slow pairs (the fast ones are damped to nothing).
  const double T = 2 * std::numbers::pi / omega;
  for (int k = 0; k < 4; k += 2) {
    const cd mu = std::exp(spectrum.eigenvalues(k) * T);
    double best = 1e300;
    for (const cd m : orbit.floquet_multipliers) best = std::min(best, std::abs(m - mu));
    EXPECT_LT(best, 1e-7) << "pair " << k / 2;
  }
  EXPECT_TRUE(orbit.stable);
}

/// The 4-element von Karman cantilever forced by its tip load (eps = 1e-3) at 1.01 of its first
/// frequency, and the linear harmonic response there: the nonlinear orbit's start (~10 % from it).
struct NearResonance {
  fem::FemModel model = ssmkit::fixtures::cantilever(4);
  const MechanicalSystem& sys = model.system;
  Eigen::Index n = sys.dof();
  double omega = 0;
  PeriodicLoad load = PeriodicLoad::cosine(sys.actuators.col(0), 1e-3);
  Eigen::VectorXd x0, v0;  // 2 Re X, 2 Re(i Omega X)

  NearResonance() {
    MechanicalSpectrumOptions so;
    so.count = 4;
    omega = 1.01 * std::abs(mechanical_spectrum(sys, so).eigenvalues(0).imag());
    const Eigen::MatrixXcd L =
        (Eigen::MatrixXd(sys.K) - omega * omega * Eigen::MatrixXd(sys.M)).cast<cd>() + cd(0, omega) * Eigen::MatrixXd(sys.C).cast<cd>();
    const Eigen::VectorXcd X = L.partialPivLu().solve(Eigen::VectorXcd(load.eps * load.coefficients.col(0)));
    x0 = 2 * X.real();
    v0 = 2 * (cd(0, omega) * X).real();
  }
};

TEST(Shooting, NonlinearOrbitConvergesAndTheMonodromyIsTheFlowsDerivative) {
  const NearResonance c;
  const MechanicalSystem& sys = c.sys;
  const Eigen::Index n = c.n;
  const double omega = c.omega;
  const FullModelShooting shooting(sys, c.load);
  const FullModelOrbit orbit = shooting.orbit(c.x0, c.v0, omega, 0);
  ASSERT_TRUE(orbit.converged) << orbit.message;
  EXPECT_LE(orbit.defect, 100 * ShootingOptions{}.defect_tolerance);
  EXPECT_GT(orbit.amplitude, 3e-4);  // a tip amplitude of 0.5 mm: the nonlinearity matters
  EXPECT_GT((orbit.x0 - c.x0).norm(), 1e-2 * orbit.x0.norm());
  // The monodromy against central differences of the flow (error h^2 |z'''| + rtol / h: ~1e-5 relative).
  Eigen::VectorXd z(2 * n);
  z << orbit.x0, orbit.v0;
  Eigen::MatrixXd Phi;
  (void)shooting.flow(z, omega, &Phi);
  for (const Eigen::Index j : {Eigen::Index{1}, n - 2, n + 1}) {
    const double h = 1e-4 * (j < n ? z.head(n).cwiseAbs().maxCoeff() : z.tail(n).cwiseAbs().maxCoeff());
    Eigen::VectorXd a = z, b = z;
    a(j) += h;
    b(j) -= h;
    const Eigen::VectorXd fd = (shooting.flow(a, omega) - shooting.flow(b, omega)) / (2 * h);
    EXPECT_LT((Phi.col(j) - fd).norm(), 1e-4 * Phi.col(j).norm()) << "column " << j;
  }
  // The continuation problem: zero residual on the orbit, and dF/dOmega against a difference.
  const double xs = z.head(n).cwiseAbs().maxCoeff(), vs = z.tail(n).cwiseAbs().maxCoeff();
  const ContinuationProblem p = shooting.frequency_problem(xs, vs);
  Eigen::VectorXd u(2 * n);
  u << z.head(n) / xs, z.tail(n) / vs;
  EXPECT_LT(p.residual(u, omega).lpNorm<Eigen::Infinity>(), 1e-7);
  const Eigen::MatrixXd J = p.jacobian(u, omega);
  const double dw = 1e-4 * omega;
  const Eigen::VectorXd d = (p.residual(u, omega + dw) - p.residual(u, omega - dw)) / (2 * dw);
  EXPECT_LT((J.col(2 * n) - d).norm(), 1e-3 * d.norm());
}

TEST(Shooting, KrylovNewtonConvergesToTheDenseNewtonsOrbit) {
  // Matrix-free Newton (GMRES on monodromy-vector products, ShootingSolver::krylov) and dense Newton from the same
  // start reach the same orbit: each within its defect d <= 1e-9 times ||(Phi - I)^{-1}|| ~ 1 / |1 - mu_1| ~ 400 of
  // it (mu_1 the resonant multiplier, 1 - mu_1 ~ 2 pi zeta_1 + the detuning), so 1e-6 apart at most.
  const NearResonance c;
  const Eigen::Index n = c.n;
  ShootingOptions ko;
  ko.solver = ShootingSolver::krylov;
  const FullModelOrbit dense = FullModelShooting(c.sys, c.load).orbit(c.x0, c.v0, c.omega, 0);
  const FullModelOrbit krylov = FullModelShooting(c.sys, c.load, ko).orbit(c.x0, c.v0, c.omega, 0);
  ASSERT_TRUE(dense.converged) << dense.message;
  ASSERT_TRUE(krylov.converged) << krylov.message;
  EXPECT_FALSE(dense.krylov);
  EXPECT_TRUE(krylov.krylov);
  EXPECT_LT((krylov.x0 - dense.x0).norm(), 1e-6 * dense.x0.norm());
  EXPECT_LT((krylov.v0 - dense.v0).norm(), 1e-6 * dense.v0.norm());
  EXPECT_NEAR(krylov.amplitude, dense.amplitude, 1e-6 * dense.amplitude);
  // Its cost: monodromy-vector products, fewer per Newton step than the dense monodromy's 2N directions (the fast
  // modes' multipliers are ~0: GMRES needs about the slow ones).
  ASSERT_GT(krylov.iterations, 0);
  EXPECT_GT(krylov.krylov_iterations, 0);
  EXPECT_LT(krylov.krylov_iterations, krylov.iterations * 2 * n);
  // Its Ritz values hold the slowest multiplier: GMRES reaches its tolerance only once the Krylov space resolves the
  // direction nearest 1 - mu = 0 (an isolated eigenvalue of Phi - I, the others cluster at -1), to ~the residual's
  // reduction; 1e-3 leaves room.
  ASSERT_GT(krylov.floquet_multipliers.size(), 0);
  EXPECT_NEAR(krylov.floquet_multipliers.cwiseAbs().maxCoeff(), dense.floquet_multipliers.cwiseAbs().maxCoeff(), 1e-3);
  EXPECT_EQ(krylov.stable, dense.stable);
}

}  // namespace
}  // namespace ssmkit::ssm
