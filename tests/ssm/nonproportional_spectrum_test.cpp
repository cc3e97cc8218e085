// mechanical_spectrum's quadratic-pencil path (non-proportional damping) against independent
// references: the dense eigenvalues of the 2N first-order linearisation, the proportional path on
// Rayleigh damping, the normalisation and residual of every pair recomputed here, and the order of
// the invariance residual of an SSM built on the non-proportional spectrum.
#include "../cantilever.hpp"
#include "truncation_order.hpp"

#include <ssmkit/ssm/mechanical_spectrum.hpp>
#include <ssmkit/ssm/mechanical_ssm.hpp>

#include <ssmkit/core/error.hpp>
#include <ssmkit/fem/model.hpp>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <Eigen/Eigenvalues>

#include <cmath>
#include <limits>
#include <vector>

namespace ssmkit::ssm {
namespace {

using ::testing::HasSubstr;
using cd = std::complex<double>;

fem::FemModel beam(int elements) { return ssmkit::fixtures::cantilever(elements); }

/// A dashpot c from `dof` to ground added to the system's C: non-proportional damping.
void add_dashpot(MechanicalSystem& s, Eigen::Index dof, double c) {
  Eigen::SparseMatrix<double> D(s.dof(), s.dof());
  D.insert(dof, dof) = c;
  s.C = s.C + D;
}

/// The DOF an output row reads (a selection row).
Eigen::Index output_dof(const MechanicalSystem& s, int row) {
  const Eigen::SparseMatrix<double, Eigen::RowMajor> H = s.outputs;
  Eigen::SparseMatrix<double, Eigen::RowMajor>::InnerIterator it(H, row);
  return it.col();
}

/// N masses between two walls, unit springs scaled by 100, Rayleigh damping, unequal masses.
MechanicalSystem chain(int n, bool free = false) {
  MechanicalSystem s;
  std::vector<Eigen::Triplet<double>> k, m;
  for (int i = 0; i < n; ++i) {
    m.emplace_back(i, i, 1.0 + 0.05 * i);
    const double diag = free ? (i == 0 || i + 1 == n ? 1.0 : 2.0) : 2.0;
    k.emplace_back(i, i, 100.0 * diag);
    if (i + 1 < n) k.emplace_back(i, i + 1, -100.0), k.emplace_back(i + 1, i, -100.0);
  }
  s.M.resize(n, n);
  s.K.resize(n, n);
  s.M.setFromTriplets(m.begin(), m.end());
  s.K.setFromTriplets(k.begin(), k.end());
  s.C = 0.01 * s.M + 1e-4 * s.K;
  return s;
}

/// chain(n, free) with a dashpot c from the first mass to ground.
MechanicalSystem dashpot_chain(int n, double c, bool free = false) {
  MechanicalSystem s = chain(n, free);
  add_dashpot(s, 0, c);
  return s;
}

/// The eigenvalues of the quadratic pencil by a dense eigen solve of the inverse of the 2N
/// companion linearisation, D = [[-K^{-1} C, -K^{-1} M], [I, 0]] (eigenvalues 1/lambda, the slow
/// ones largest), each polished by two steps of dense Rayleigh-quotient iteration on the pencil
/// itself (x <- P(l)^{-1} P'(l) x, l <- the root of x^T P(l) x = 0 nearest l; dense LU): D is badly
/// scaled (its identity block against K^{-1} M ~ 1/w^2), so its raw eigenvalues carry ~ eps cond(D).
/// Also each eigenvalue's first-order error bound ||P(l) x|| ||x|| / |x^T P'(l) x| from its own residual.
struct DenseReference {
  Eigen::VectorXcd lambda;
  Eigen::VectorXd error;
  explicit DenseReference(const MechanicalSystem& s) {
    const Eigen::Index n = s.dof();
    const Eigen::MatrixXd K(s.K), C(s.C), M(s.M);
    const Eigen::MatrixXcd Kc = K.cast<cd>(), Cc = C.cast<cd>(), Mc = M.cast<cd>();
    const Eigen::PartialPivLU<Eigen::MatrixXd> lu(K);
    Eigen::MatrixXd D = Eigen::MatrixXd::Zero(2 * n, 2 * n);
    D.topLeftCorner(n, n) = -lu.solve(C);
    D.topRightCorner(n, n) = -lu.solve(M);
    D.bottomLeftCorner(n, n).setIdentity();
    const Eigen::ComplexEigenSolver<Eigen::MatrixXcd> es(D.cast<cd>());
    lambda = es.eigenvalues().cwiseInverse();
    error.resize(2 * n);
    for (Eigen::Index i = 0; i < 2 * n; ++i) {
      Eigen::VectorXcd x = es.eigenvectors().col(i).head(n).normalized();
      cd l = lambda(i);
      const auto quotient = [&](const Eigen::VectorXcd& y, cd guess) {
        const cd a = (y.transpose() * Mc * y)(0), b = (y.transpose() * Cc * y)(0), c = (y.transpose() * Kc * y)(0);
        const cd root = std::sqrt(b * b - 4.0 * a * c);
        const cd l1 = (-b + root) / (2.0 * a), l2 = (-b - root) / (2.0 * a);
        return std::abs(l1 - guess) < std::abs(l2 - guess) ? l1 : l2;
      };
      for (int step = 0; step < 2; ++step) {
        const Eigen::MatrixXcd P = l * l * Mc + l * Cc + Kc;
        const Eigen::VectorXcd y = P.partialPivLu().solve((Cc + 2.0 * l * Mc) * x);  // no rank threshold: P is singular to rounding at the end
        if (!y.allFinite() || y.norm() == 0) break;  // l is an eigenvalue to working precision
        x = y.normalized();
        l = quotient(x, l);
      }
      lambda(i) = l;
      const Eigen::VectorXcd r = (l * l * Mc + l * Cc + Kc) * x;
      const cd d = (x.transpose() * (Cc + 2.0 * l * Mc) * x)(0);
      error(i) = r.norm() * x.norm() / std::abs(d);
    }
  }
};

/// ||(l^2 M + l C + K) phi|| / ((|l|^2 ||M|| + |l| ||C|| + ||K||) ||phi||) in 1-norms, recomputed here.
double quadratic_residual(const MechanicalSystem& s, const Eigen::VectorXcd& phi, cd l) {
  const auto norm1 = [](const Eigen::SparseMatrix<double>& A) { return Eigen::MatrixXd(A).cwiseAbs().colwise().sum().maxCoeff(); };
  const Eigen::VectorXcd r = l * l * (s.M.cast<cd>() * phi) + l * (s.C.cast<cd>() * phi) + s.K.cast<cd>() * phi;
  const double a = std::abs(l);
  return r.norm() / ((a * a * norm1(s.M) + a * norm1(s.C) + norm1(s.K)) * phi.norm());
}

/// Every structural promise of the struct, checked against the mathematics (not the code's words).
void expect_consistent(const MechanicalSystem& sys, const MechanicalSpectrum& sp, double tolerance) {
  ASSERT_EQ(static_cast<Eigen::Index>(sp.mode_of.size()), sp.eigenvalues.size());
  ASSERT_EQ(sp.vectors.cols(), sp.eigenvalues.size());
  for (Eigen::Index j = 0; j < sp.eigenvalues.size(); ++j) {
    const cd l = sp.eigenvalues(j);
    const Eigen::VectorXcd phi = sp.vectors.col(j);
    const int k = sp.mode_of[static_cast<std::size_t>(j)];
    // Normalisation v^T B v = phi^T (C + 2 lambda M) phi = 1 (transpose): to rounding of the products.
    const cd nrm = (phi.transpose() * (sys.C.cast<cd>() * phi + 2.0 * l * (sys.M.cast<cd>() * phi)))(0);
    EXPECT_LT(std::abs(nrm - 1.0), 1e-11) << j;
    EXPECT_LE(quadratic_residual(sys, phi, l), tolerance) << j;
    EXPECT_NEAR(sp.frequencies(k), std::abs(l), 1e-12 * std::abs(l)) << j;
    EXPECT_NEAR(sp.damping_ratios(k), -l.real() / std::abs(l), 1e-12) << j;
    EXPECT_LT(l.real(), 0) << j;
    EXPECT_GE(l.real(), sp.fastest_decay_bound) << j;
    if (l.imag() != 0) {  // a pair: positive imaginary part first, the partner conjugate in value and vector
      ASSERT_GT(l.imag(), 0) << j;
      ASSERT_LT(j + 1, sp.eigenvalues.size());
      EXPECT_EQ(sp.eigenvalues(j + 1), std::conj(l));
      EXPECT_TRUE(sp.vectors.col(j + 1) == phi.conjugate());
      EXPECT_EQ(sp.mode_of[static_cast<std::size_t>(j) + 1], k);
      ++j;
    }
  }
  // Biorthogonality v_i^T B v_j = phi_i^T (C + (l_i + l_j) M) phi_j = 0 (i != j): for distinct eigenvalues
  // |v_i^T B v_j| <= (||r_i|| ||v_j|| + ||r_j|| ||v_i||) / |l_i - l_j| from v_i^T r_j - v_j^T r_i = (l_i - l_j) v_i^T B v_j,
  // r = (A - l B) v = (-P(l) phi, 0); a multiple eigenvalue's vectors must have been made so; plus rounding.
  const auto norm1 = [](const Eigen::SparseMatrix<double>& A) { return Eigen::MatrixXd(A).cwiseAbs().colwise().sum().maxCoeff(); };
  const double c1 = norm1(sys.C), m1 = norm1(sys.M), eps = std::numeric_limits<double>::epsilon();
  for (Eigen::Index i = 0; i < sp.eigenvalues.size(); ++i)
    for (Eigen::Index j = i + 1; j < sp.eigenvalues.size(); ++j) {
      const cd li = sp.eigenvalues(i), lj = sp.eigenvalues(j);
      const Eigen::VectorXcd pi = sp.vectors.col(i), pj = sp.vectors.col(j);
      const cd bij = (pi.transpose() * (sys.C.cast<cd>() * pj + (li + lj) * (sys.M.cast<cd>() * pj)))(0);
      const auto res = [&](const Eigen::VectorXcd& p, cd l) {
        return (l * l * (sys.M.cast<cd>() * p) + l * (sys.C.cast<cd>() * p) + sys.K.cast<cd>() * p).norm();
      };
      double allowance = 1e3 * eps * pi.norm() * pj.norm() * (c1 + std::abs(li + lj) * m1);
      if (std::abs(li - lj) > 1e-6 * std::abs(li))
        allowance += (res(pi, li) * pj.norm() * std::sqrt(1 + std::norm(lj)) + res(pj, lj) * pi.norm() * std::sqrt(1 + std::norm(li))) /
                     std::abs(li - lj);
      EXPECT_LE(std::abs(bij), allowance) << i << ", " << j;
    }
  for (int k = 1; k < sp.mode_count(); ++k) EXPECT_LE(sp.frequencies(k - 1), sp.frequencies(k));
  // The real shapes are M-normalised.
  for (int k = 0; k < sp.mode_count(); ++k)
    EXPECT_NEAR(sp.modes.col(k).dot(sys.M * sp.modes.col(k)), 1.0, 1e-12);
}

/// Every computed eigenvalue within its own and the reference's first-order error bound (x2 for the
/// neglected second-order terms) of a dense one, and every dense eigenvalue with |lambda| below the
/// covered frequency found (shift 0: nothing is skipped at the slow end).
void expect_matches_dense(const MechanicalSystem& sys, const MechanicalSpectrum& sp) {
  const DenseReference dense(sys);
  for (Eigen::Index j = 0; j < sp.eigenvalues.size(); ++j) {
    const cd l = sp.eigenvalues(j);
    Eigen::Index best = 0;
    (dense.lambda.array() - l).abs().minCoeff(&best);
    // First-order: |dlambda| <= ||P(l) phi|| ||phi|| for phi^T P'(l) phi = 1 (the left vector is phi).
    const Eigen::VectorXcd phi = sp.vectors.col(j);
    const Eigen::VectorXcd r = l * l * (sys.M.cast<cd>() * phi) + l * (sys.C.cast<cd>() * phi) + sys.K.cast<cd>() * phi;
    const double bound = 2 * (r.norm() * phi.norm() + dense.error(best)) + 8 * std::numeric_limits<double>::epsilon() * std::abs(l);
    EXPECT_LE(std::abs(dense.lambda(best) - l), bound) << j << ": " << l << " vs " << dense.lambda(best);
    // The check must mean something: the bound is far below |lambda| (an FE beam's eigenvalue condition
    // numbers, ||K|| ||phi||^2 / |lambda| ~ cond K, hold any method to ~ 1e-9..1e-7 relative).
    EXPECT_LT(bound, 1e-6 * std::abs(l)) << j << ": ours " << r.norm() * phi.norm() << ", dense " << dense.error(best)
                                         << ", difference " << std::abs(dense.lambda(best) - l);
  }
  int inside = 0;
  for (Eigen::Index i = 0; i < dense.lambda.size(); ++i) {
    if (std::abs(dense.lambda(i)) > sp.covered_frequency * (1 + 1e-8)) continue;
    ++inside;
    EXPECT_LT((sp.eigenvalues.array() - dense.lambda(i)).abs().minCoeff(), 1e-7 * std::abs(dense.lambda(i)))
        << "missed " << dense.lambda(i);
  }
  EXPECT_EQ(inside, sp.eigenvalues.size());
}

TEST(NonProportionalSpectrum, ChainWithADashpotMatchesTheDenseLinearisation) {
  MechanicalSystem sys = dashpot_chain(30, 2.0);
  MechanicalSpectrumOptions o;
  o.count = 8;
  const MechanicalSpectrum sp = mechanical_spectrum(sys, o);
  EXPECT_FALSE(sp.proportional);
  EXPECT_GT(sp.proportional_defect, o.proportional_tolerance);
  EXPECT_THAT(sp.method, HasSubstr("non-proportional damping"));
  ASSERT_TRUE(sp.summary.converged) << sp.summary.message;
  EXPECT_EQ(sp.mode_count(), 8);
  EXPECT_LE(sp.summary.max_backward_error, o.tolerance);
  EXPECT_EQ(sp.covered_frequency, sp.frequencies(sp.mode_count() - 1));
  expect_consistent(sys, sp, o.tolerance);
  expect_matches_dense(sys, sp);
}

// The same on MUMPS (MechanicalSpectrumOptions.backend, what solver.backend = mumps gives): the
// undamped modes' shift-invert operator and the quadratic path's K + s C + s^2 M factorisations
// both go to MUMPS, and the result meets the same independent checks.
TEST(NonProportionalSpectrum, ChainWithADashpotOnMumpsMatchesTheDenseLinearisation) {
  if (!mumps_available()) GTEST_SKIP() << "built without MUMPS (SSMKIT_WITH_MUMPS=OFF)";
  MechanicalSystem sys = dashpot_chain(30, 2.0);
  MechanicalSpectrumOptions o;
  o.count = 8;
  o.backend = FactorizationBackend::mumps;
  const MechanicalSpectrum sp = mechanical_spectrum(sys, o);
  EXPECT_FALSE(sp.proportional);
  ASSERT_TRUE(sp.summary.converged) << sp.summary.message;
  EXPECT_EQ(sp.mode_count(), 8);
  EXPECT_LE(sp.summary.max_backward_error, o.tolerance);
  expect_consistent(sys, sp, o.tolerance);
  expect_matches_dense(sys, sp);
}

TEST(NonProportionalSpectrum, BeamWithATipDashpotMatchesTheDenseLinearisation) {
  fem::FemModel model = beam(10);
  MechanicalSystem& sys = model.system;
  add_dashpot(sys, output_dof(sys, 0), 0.05);  // ~1% extra damping of the first mode
  MechanicalSpectrumOptions o;
  o.count = 6;
  // The strain operator is given: the quadratic path uses the assembled K and says so.
  const MechanicalSpectrum sp = mechanical_spectrum(sys, o, model.system.strain.B);
  EXPECT_FALSE(sp.proportional);
  EXPECT_THAT(sp.method, HasSubstr("K assembled"));
  expect_consistent(sys, sp, o.tolerance);
  expect_matches_dense(sys, sp);
  // The dashpot damps the first mode far more than beta K does (zeta = beta w / 2 ~ 4e-4).
  EXPECT_GT(sp.damping_ratios(0), 10 * 0.5 * 1.4285714285714286e-4 * sp.frequencies(0));
}

// cover_frequency grows the quadratic path's count (doubling) until |lambda| up to it is covered.
TEST(NonProportionalSpectrum, CoverFrequencyGrowsTheModesUntilCovered) {
  MechanicalSystem sys = dashpot_chain(30, 2.0);
  MechanicalSpectrumOptions o;
  o.count = 2;
  o.cover_frequency = 7.0;  // rad/s: the chain's 9th pair (w_k ~ 0.77 k rad/s)
  const MechanicalSpectrum sp = mechanical_spectrum(sys, o);
  EXPECT_GT(sp.covered_frequency, o.cover_frequency);
  EXPECT_EQ(sp.mode_count(), 16);  // 2, 4, 8, 16
  expect_consistent(sys, sp, o.tolerance);
  expect_matches_dense(sys, sp);
  o.max_count = 8;
  EXPECT_THAT([&] { (void)mechanical_spectrum(sys, o); }, testing::ThrowsMessage<Error>(HasSubstr("raise max_count")));
}

// A stiff dashpot (c >> sqrt(k m)) at the first mass gives a slow real eigenvalue (the dashpot's
// relaxation, lambda ~ -k/c): a mode of one eigenvalue, damping ratio 1, real vector up to the
// normalisation's scale.
TEST(NonProportionalSpectrum, AnOverdampedDashpotGivesARealEigenvalueOfItsOwn) {
  MechanicalSystem sys = dashpot_chain(20, 2000.0);
  MechanicalSpectrumOptions o;
  o.count = 6;
  const MechanicalSpectrum sp = mechanical_spectrum(sys, o);
  expect_consistent(sys, sp, o.tolerance);
  expect_matches_dense(sys, sp);
  int real = -1;
  for (int k = 0; k < sp.mode_count(); ++k)
    if (eigenvalues_of_modes(sp, {k}).size() == 1) real = k;
  ASSERT_GE(real, 0) << "no real eigenvalue among the slow modes";
  const int e = eigenvalues_of_modes(sp, {real})[0];
  EXPECT_EQ(sp.eigenvalues(e).imag(), 0);
  EXPECT_DOUBLE_EQ(sp.damping_ratios(real), 1.0);
  // phi is a real vector times the (real or imaginary) normalisation scale.
  const Eigen::VectorXcd phi = sp.vectors.col(e);
  EXPECT_LT(std::min(phi.real().norm(), phi.imag().norm()), 1e-14 * phi.norm());
  EXPECT_EQ(sp.eigenvalues.size(), 2 * sp.mode_count() - 1);
}

// Two identical chains side by side, each with its dashpot: every eigenvalue is double. Both vectors
// of each are found (a Krylov method sees the second copy only through rounding: the guard pairs),
// and made B-orthogonal (checked in expect_consistent) so an SSM's projections stay biorthogonal.
TEST(NonProportionalSpectrum, DoubleEigenvaluesGiveTwoBiorthogonalModes) {
  const MechanicalSystem one = chain(10);
  MechanicalSystem sys;
  const auto twice = [](const Eigen::SparseMatrix<double>& A) {
    const Eigen::Index n = A.rows();
    Eigen::MatrixXd D = Eigen::MatrixXd::Zero(2 * n, 2 * n);
    D.topLeftCorner(n, n) = Eigen::MatrixXd(A);
    D.bottomRightCorner(n, n) = Eigen::MatrixXd(A);
    return Eigen::SparseMatrix<double>(D.sparseView());
  };
  sys.M = twice(one.M);
  sys.K = twice(one.K);
  sys.C = twice(one.C);
  add_dashpot(sys, 0, 2.0);
  add_dashpot(sys, 10, 2.0);
  MechanicalSpectrumOptions o;
  o.count = 6;
  const MechanicalSpectrum sp = mechanical_spectrum(sys, o);
  ASSERT_FALSE(sp.proportional);
  expect_consistent(sys, sp, o.tolerance);
  expect_matches_dense(sys, sp);
  for (int k = 0; k + 1 < sp.mode_count(); k += 2) {
    EXPECT_NEAR(sp.frequencies(k), sp.frequencies(k + 1), 1e-9 * sp.frequencies(k)) << k;
    // Independent vectors: the 2 x 2 Gram matrix of the unit vectors is far from singular.
    Eigen::MatrixXcd V(sys.dof(), 2);
    V << sp.vectors.col(2 * k).normalized(), sp.vectors.col(2 * k + 2).normalized();
    EXPECT_GT(std::abs((V.adjoint() * V).determinant()), 1e-3) << k;
  }
}

// A free chain held by a dashpot to ground: K is singular, so shift 0 is refused, but at a shift the
// rigid-body motion is a simple eigenvalue 0 (P(l) phi = l (C + l M) phi) and comes back as a real
// mode; every eigenvalue matches the dense eigenvalues of the 2N pencil (A, B) (B^{-1} A: B is
// regular, the chain is well conditioned).
TEST(NonProportionalSpectrum, AShiftHandlesADampedRigidBodyMode) {
  MechanicalSystem sys = dashpot_chain(12, 2.0, true);
  MechanicalSpectrumOptions o;
  o.count = 4;
  o.damping = DampingModel::non_proportional;
  o.shift = cd(0, 0.5);
  const MechanicalSpectrum sp = mechanical_spectrum(sys, o);
  const Eigen::Index n = sys.dof();
  const Eigen::MatrixXd K(sys.K), C(sys.C), M(sys.M);
  Eigen::MatrixXd A = Eigen::MatrixXd::Zero(2 * n, 2 * n), B = Eigen::MatrixXd::Zero(2 * n, 2 * n);
  A << -K, Eigen::MatrixXd::Zero(n, n), Eigen::MatrixXd::Zero(n, n), M;
  B << C, M, M, Eigen::MatrixXd::Zero(n, n);
  const Eigen::VectorXcd dense = Eigen::EigenSolver<Eigen::MatrixXd>(B.lu().solve(A)).eigenvalues();
  EXPECT_NEAR(sp.frequencies(0), 0.0, 1e-10);  // the rigid-body mode, a real eigenvalue
  EXPECT_EQ(eigenvalues_of_modes(sp, {0}).size(), 1u);
  for (Eigen::Index j = 0; j < sp.eigenvalues.size(); ++j) {
    const cd l = sp.eigenvalues(j);
    const Eigen::VectorXcd phi = sp.vectors.col(j);
    EXPECT_LE(quadratic_residual(sys, phi, l), o.tolerance) << j;
    const cd nrm = (phi.transpose() * (sys.C.cast<cd>() * phi + 2.0 * l * (sys.M.cast<cd>() * phi)))(0);
    EXPECT_LT(std::abs(nrm - 1.0), 1e-11) << j;
    // The chain's eigenvalues are O(1..20) and well conditioned: both agree to ~1e-10 absolute.
    EXPECT_LT((dense.array() - l).abs().minCoeff(), 1e-9) << l;
  }
}

// A complex shift near the third pair finds the pairs nearest it; the conjugate partners are added.
TEST(NonProportionalSpectrum, ComplexShiftFindsThePairsNearIt) {
  MechanicalSystem sys = dashpot_chain(30, 2.0);
  MechanicalSpectrumOptions o;
  o.count = 8;
  const MechanicalSpectrum slow = mechanical_spectrum(sys, o);
  MechanicalSpectrumOptions oc;
  oc.count = 3;
  oc.damping = DampingModel::non_proportional;
  oc.shift = cd(0, slow.frequencies(4));
  const MechanicalSpectrum near = mechanical_spectrum(sys, oc);
  expect_consistent(sys, near, oc.tolerance);
  // The three pairs nearest i w_5 are pairs 4, 5, 6 of the slow spectrum (the chain's frequencies are well separated).
  ASSERT_EQ(near.mode_count(), 3);
  for (int k = 0; k < 3; ++k)
    EXPECT_LT(std::abs(near.eigenvalues(2 * k) - slow.eigenvalues(2 * (k + 3))), 1e-8 * slow.frequencies(k + 3)) << k;
  EXPECT_EQ(near.covered_frequency, 0);  // nothing below |shift| is claimed
}

// Rayleigh damping through the quadratic path: the same eigenvalues, vectors (up to sign: the
// normalisation fixes the scale but not the sign), frequencies, damping ratios and real shapes as
// the proportional path. Both have backward error <= 1e-10; the vectors differ by ~ that over the
// relative gap between eigenvalues, the eigenvalues by the first-order bound of test one.
TEST(NonProportionalSpectrum, ProportionalDampingThroughTheQuadraticPathEqualsTheProportionalPath) {
  const MechanicalSystem sys = chain(30);
  MechanicalSpectrumOptions o;
  o.count = 6;
  const MechanicalSpectrum p = mechanical_spectrum(sys, o);
  ASSERT_TRUE(p.proportional);
  o.damping = DampingModel::non_proportional;
  const MechanicalSpectrum q = mechanical_spectrum(sys, o);
  ASSERT_FALSE(q.proportional);
  EXPECT_TRUE(std::isnan(q.proportional_defect));  // not checked on this path
  expect_consistent(sys, q, o.tolerance);
  ASSERT_EQ(q.eigenvalues.size(), p.eigenvalues.size());
  double gap = 1;
  for (Eigen::Index i = 0; i < p.eigenvalues.size(); ++i)
    for (Eigen::Index j = 0; j < p.eigenvalues.size(); ++j)
      if (i != j) gap = std::min(gap, std::abs(p.eigenvalues(i) - p.eigenvalues(j)) / std::abs(p.eigenvalues(i)));
  const double vector_tol = 100 * o.tolerance / gap;
  ASSERT_LT(vector_tol, 1e-5);
  for (Eigen::Index j = 0; j < p.eigenvalues.size(); ++j) {
    EXPECT_LT(std::abs(q.eigenvalues(j) - p.eigenvalues(j)), 1e-9 * std::abs(p.eigenvalues(j))) << j;
    const Eigen::VectorXcd a = p.vectors.col(j), b = q.vectors.col(j);
    EXPECT_LT(std::min((a - b).norm(), (a + b).norm()), vector_tol * a.norm()) << j;
    EXPECT_EQ(q.mode_of[static_cast<std::size_t>(j)], p.mode_of[static_cast<std::size_t>(j)]);
  }
  for (int k = 0; k < p.mode_count(); ++k) {
    EXPECT_NEAR(q.frequencies(k), p.frequencies(k), 1e-9 * p.frequencies(k));
    EXPECT_NEAR(q.damping_ratios(k), p.damping_ratios(k), 1e-9 * p.damping_ratios(k));
    const Eigen::VectorXd a = p.modes.col(k), b = q.modes.col(k);
    EXPECT_LT(std::min((a - b).norm(), (a + b).norm()), vector_tol * a.norm()) << k;
  }
  EXPECT_NEAR(q.fastest_decay_bound, p.fastest_decay_bound, 1e-12 * std::abs(p.fastest_decay_bound));
  EXPECT_EQ(eigenvalues_of_modes(q, {0, 2}), (std::vector<int>{0, 1, 4, 5}));
}

// A truncation at order k leaves an invariance residual O(|p|^{k+1}) (mechanical_ssm_test's
// InvarianceResidualHasTheOrderOfTheTruncation, same amplitudes and parity argument: the dashpot on
// the transverse DOF keeps the beam's w -> -w symmetry), here with complex non-proportional master
// vectors (the builder's gauge phi_j^T (C + (lambda_j + L) M) w and border need only v_j being its own
// left vector, which holds for any symmetric C).
TEST(NonProportionalSpectrum, SsmOfTheBeamWithATipDashpotHasTheOrderOfItsTruncation) {
  fem::FemModel model = beam(10);
  MechanicalSystem& sys = model.system;
  add_dashpot(sys, output_dof(sys, 0), 0.05);
  MechanicalSpectrumOptions so;
  so.count = 8;
  const MechanicalSpectrum spectrum = mechanical_spectrum(sys, so);
  ASSERT_FALSE(spectrum.proportional);
  // The master vector is genuinely complex: no real multiple of it.
  const Eigen::VectorXcd phi = spectrum.vectors.col(0);
  const cd tt = phi.transpose() * phi;
  const Eigen::VectorXcd turned = std::polar(1.0, -0.5 * std::arg(tt)) * phi;
  EXPECT_GT(turned.imag().norm(), 1e-4 * turned.norm());
  MechanicalSsmOptions o;
  o.order = 7;
  MechanicalSsmBuilder builder(sys, spectrum, eigenvalues_of_modes(spectrum, {0}), o);
  EXPECT_TRUE(builder.resonance_report().complete);
  const MechanicalSsm ssm = builder.compute();
  for (const auto& s : ssm.statistics()) EXPECT_LE(s.max_backward_error, o.solve_tolerance);
  EXPECT_GT(ssm.spectral_quotient(), 1);
  const auto at = [&](double amplitude, int k) { return fixtures::residual_at_amplitude(ssm, sys, builder.solver(), amplitude, k); };
  fixtures::expect_odd_truncation_orders(at);
  // The assembled K (this path has no strain form) floors the residual at ~1e-12 (rounding of K W
  // seen through K^{-1}; measured 4e-13..1e-12 at 0.1 mm for orders 6, 7 with Rayleigh damping through
  // either path too): order 7 is compared where its truncation error is above that floor.
  EXPECT_LT(at(2e-4, 7), at(2e-4, 5) / 100);
}

TEST(NonProportionalSpectrum, BadInputIsAClearError) {
  MechanicalSystem sys = dashpot_chain(12, 2.0);
  MechanicalSpectrumOptions o;
  o.count = 3;
  o.damping = DampingModel::proportional;
  EXPECT_THAT([&] { (void)mechanical_spectrum(sys, o); },
              testing::ThrowsMessage<Error>(HasSubstr("damping = proportional; use damping = automatic or non_proportional")));
  o.damping = DampingModel::automatic;
  o.shift = cd(0, 3.0);
  EXPECT_THAT([&] { (void)mechanical_spectrum(sys, o); },
              testing::ThrowsMessage<Error>(HasSubstr("MechanicalSpectrumOptions.shift = (0,3): 0 unless damping = non_proportional")));
  // A free chain: K is singular, the quadratic pencil cannot be inverted at 0; a shift is suggested.
  MechanicalSystem free = chain(12, true);
  add_dashpot(free, 0, 2.0);
  MechanicalSpectrumOptions of;
  of.count = 3;
  of.damping = DampingModel::non_proportional;
  EXPECT_THAT([&] { (void)mechanical_spectrum(free, of); },
              testing::ThrowsMessage<Error>(HasSubstr("set MechanicalSpectrumOptions.shift to a non-zero value")));
  // With a shift the factorisation works; an undamped rigid-body mode (C = beta K plus a dashpot
  // between two masses: C phi = 0) is a defective eigenvalue 0.
  MechanicalSystem floating = chain(12, true);
  floating.C = 1e-4 * floating.K;
  floating.C.coeffRef(0, 0) += 2.0;
  floating.C.coeffRef(1, 1) += 2.0;
  floating.C.coeffRef(0, 1) -= 2.0;
  floating.C.coeffRef(1, 0) -= 2.0;
  of.shift = cd(0, 0.5);
  EXPECT_THAT([&] { (void)mechanical_spectrum(floating, of); }, testing::ThrowsMessage<Error>(HasSubstr("undamped rigid-body mode")));
  of.shift = 0.0;
  // An asymmetric C (gyroscopic-like): phi is no longer its own left vector.
  MechanicalSystem skew = chain(12);
  skew.C.coeffRef(0, 1) += 0.5;
  of.count = 3;
  EXPECT_THAT([&] { (void)mechanical_spectrum(skew, of); }, testing::ThrowsMessage<Error>(HasSubstr("a symmetric C")));
}

// A critically damped mode, lambda^2 + 2 w lambda + w^2 = (lambda + w)^2, is defective: one vector,
// phi^T (C + 2 lambda M) phi = 0, no normalisation. Two uncoupled masses, the first critically damped.
TEST(NonProportionalSpectrum, DefectiveEigenvalueIsAClearError) {
  MechanicalSystem sys;
  sys.M = Eigen::MatrixXd::Identity(3, 3).sparseView();
  sys.K = Eigen::Vector3d(1.0, 4.0, 9.0).asDiagonal().toDenseMatrix().sparseView();
  sys.C = Eigen::Vector3d(2.0, 0.1, 0.1).asDiagonal().toDenseMatrix().sparseView();
  MechanicalSpectrumOptions o;
  o.count = 1;
  o.damping = DampingModel::non_proportional;
  EXPECT_THAT([&] { (void)mechanical_spectrum(sys, o); }, testing::ThrowsMessage<Error>(HasSubstr("defective")));
}

}  // namespace
}  // namespace ssmkit::ssm
