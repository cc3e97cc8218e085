#include <ssmkit/core/sparse_factorization.hpp>

#include "test_matrices.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <Eigen/Cholesky>
#include <Eigen/LU>
#include <Eigen/SVD>

#include <complex>
#include <limits>
#include <random>

namespace {

using ssmkit::FactorizationBackend;
using ssmkit::SparseFactorization;
using testing::HasSubstr;
using cd = std::complex<double>;

/// A nonsymmetric, diagonally dominant sparse matrix (random pattern, fixed seed).
template <class Scalar>
Eigen::SparseMatrix<Scalar> nonsymmetric(int n, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(-1, 1);
  std::uniform_int_distribution<int> col(0, n - 1);
  std::vector<Eigen::Triplet<Scalar>> t;
  for (int i = 0; i < n; ++i) {
    Scalar d;
    if constexpr (std::is_same_v<Scalar, double>) d = 8 + u(rng);
    else d = Scalar(8 + u(rng), 3 * u(rng));
    t.emplace_back(i, i, d);
    for (int k = 0; k < 4; ++k) {
      Scalar v;
      if constexpr (std::is_same_v<Scalar, double>) v = u(rng);
      else v = Scalar(u(rng), u(rng));
      t.emplace_back(i, col(rng), v);
    }
  }
  Eigen::SparseMatrix<Scalar> a(n, n);
  a.setFromTriplets(t.begin(), t.end());
  return a;
}

// Residual tolerances: a backward-stable direct solve gives ||A x - b|| <= c n eps ||A|| ||x||;
// the matrices here have condition numbers below 10^3, so 1e-12 relative is a safe bound.
template <class Scalar>
double relative_residual(const Eigen::SparseMatrix<Scalar>& a, const Eigen::Matrix<Scalar, -1, -1>& x,
                         const Eigen::Matrix<Scalar, -1, -1>& b) {
  return (a * x - b).norm() / b.norm();
}

TEST(SparseFactorization, CholmodSolvesSpdSystemWithManyRightHandSides) {
  const auto k = ssmkit::test::laplacian_2d(15);
  SparseFactorization<double> f(FactorizationBackend::cholmod, true);
  f.factorize(k);  // analyze() implied
  EXPECT_EQ(f.backend(), FactorizationBackend::cholmod);
  EXPECT_GT(f.factor_nonzeros(), k.nonZeros() / 2);
  const Eigen::MatrixXd b = Eigen::MatrixXd::Random(k.rows(), 7);
  const Eigen::MatrixXd x = f.solve(b);
  EXPECT_LT(relative_residual(k, x, b), 1e-12);
}

TEST(SparseFactorization, UmfpackSolvesRealNonsymmetricSystem) {
  const auto a = nonsymmetric<double>(300, 1);
  SparseFactorization<double> f;  // automatic, no SPD hint: UMFPACK
  f.analyze(a);
  f.factorize(a);
  EXPECT_EQ(f.backend(), FactorizationBackend::umfpack);
  const Eigen::MatrixXd b = Eigen::MatrixXd::Random(300, 3);
  EXPECT_LT(relative_residual(a, f.solve(b), b), 1e-12);
}

TEST(SparseFactorization, UmfpackSolvesComplexSystemAndAgreesWithDenseLu) {
  const auto a = nonsymmetric<cd>(120, 2);
  SparseFactorization<cd> f(FactorizationBackend::automatic, true);  // the SPD hint cannot apply to complex
  f.factorize(a);
  EXPECT_EQ(f.backend(), FactorizationBackend::umfpack);
  const Eigen::MatrixXcd b = Eigen::MatrixXcd::Random(120, 4);
  const Eigen::MatrixXcd x = f.solve(b);
  EXPECT_LT(relative_residual(a, x, b), 1e-12);
  const Eigen::MatrixXcd dense = Eigen::MatrixXcd(a).partialPivLu().solve(b);
  EXPECT_LT((x - dense).norm() / dense.norm(), 1e-12);
}

// The augmented strain-form system [[-g I, B], [B^T, t M]] (symmetric pattern, small diagonal:
// B a 1D difference operator of size 1e4, g = 1e-2) through UMFPACK's unsymmetric strategy, for
// complex t as the SSM's shifts give it, with one analysis shared by several t: backward stable
// (relative residual ~ eps; LU's bound does not depend on the conditioning) and equal to dense LU
// to ~ eps cond (both are backward stable; cond from the SVD).
TEST(SparseFactorization, UnsymmetricStrategySolvesAugmentedStrainSystems) {
  const int n = 60;
  std::vector<Eigen::Triplet<cd>> t0, tm;
  for (int i = 0; i < n; ++i) {
    t0.emplace_back(i, i, -1e-2);
    t0.emplace_back(i, n + i, 1e4);
    t0.emplace_back(n + i, i, 1e4);
    if (i + 1 < n) t0.emplace_back(i, n + i + 1, -1e4), t0.emplace_back(n + i + 1, i, -1e4);
    tm.emplace_back(n + i, n + i, 1.0);
  }
  Eigen::SparseMatrix<cd> a0(2 * n, 2 * n), m(2 * n, 2 * n);
  a0.setFromTriplets(t0.begin(), t0.end());
  m.setFromTriplets(tm.begin(), tm.end());
  SparseFactorization<cd> proto(FactorizationBackend::umfpack);
  proto.set_unsymmetric_strategy(true);
  const Eigen::SparseMatrix<cd> pattern = a0 + cd(1, 1) * m;
  proto.analyze(pattern);
  for (const cd t : {cd(-3, 0.01), cd(-250, 2), cd(0.5, -0.5)}) {
    const Eigen::SparseMatrix<cd> a = a0 + t * m;
    SparseFactorization<cd> f = proto.share_analysis();
    f.factorize(a);
    const Eigen::MatrixXcd b = Eigen::MatrixXcd::Random(2 * n, 2);
    const Eigen::MatrixXcd x = f.solve(b);
    EXPECT_LT((a * x - b).norm() / (Eigen::MatrixXcd(a).norm() * x.norm()), 1e-14) << t;
    const Eigen::MatrixXcd ad(a);
    const Eigen::MatrixXcd dense = ad.partialPivLu().solve(b);
    const Eigen::VectorXd sv = Eigen::JacobiSVD<Eigen::MatrixXcd>(ad).singularValues();
    const double cond = sv(0) / sv(sv.size() - 1);
    EXPECT_LT((x - dense).norm() / dense.norm(), 100 * std::numeric_limits<double>::epsilon() * cond) << t;
  }
}

TEST(SparseFactorization, SharedAnalysisServesEveryMatrixOfThePattern) {
  const auto k = ssmkit::test::laplacian_2d(10);
  Eigen::SparseMatrix<double> identity(k.rows(), k.rows());
  identity.setIdentity();
  SparseFactorization<double> base(FactorizationBackend::cholmod, true);
  base.analyze(k);
  const Eigen::MatrixXd b = Eigen::MatrixXd::Random(k.rows(), 2);
  for (double sigma : {0.0, 1.0, 10.0}) {
    const Eigen::SparseMatrix<double> a = k + sigma * identity;  // same pattern: K has a full diagonal
    auto f = base.share_analysis();
    EXPECT_FALSE(f.factorized());
    f.factorize(a);
    EXPECT_LT(relative_residual(a, f.solve(b), b), 1e-12) << "sigma = " << sigma;
  }
  EXPECT_FALSE(base.factorized());
}

TEST(SparseFactorization, NotPositiveDefiniteNamesTheFailingColumn) {
  Eigen::SparseMatrix<double> a(4, 4);
  a.insert(0, 0) = 2;
  a.insert(1, 1) = 3;
  a.insert(2, 2) = -1;
  a.insert(3, 3) = 1;
  SparseFactorization<double> f(FactorizationBackend::cholmod, true);
  try {
    f.factorize(a);
    FAIL() << "expected ssmkit::Error";
  } catch (const ssmkit::Error& e) {
    EXPECT_THAT(e.what(), HasSubstr("not positive definite"));
    EXPECT_THAT(e.what(), HasSubstr("column 2"));
  }
  EXPECT_FALSE(f.factorized());
}

TEST(SparseFactorization, SingularMatrixIsAnErrorInRealAndComplexLu) {
  Eigen::SparseMatrix<double> a(3, 3);
  a.insert(0, 0) = 1;
  a.insert(1, 0) = 1;
  a.insert(0, 1) = 1;
  a.insert(1, 1) = 1;  // rows 0 and 1 equal
  a.insert(2, 2) = 1;
  SparseFactorization<double> real(FactorizationBackend::umfpack);
  try {
    real.factorize(a);
    FAIL() << "expected ssmkit::Error";
  } catch (const ssmkit::Error& e) {
    EXPECT_THAT(e.what(), HasSubstr("UMFPACK"));
    EXPECT_THAT(e.what(), HasSubstr("singular"));
  }
  SparseFactorization<cd> complex;
  EXPECT_THROW(complex.factorize(a.cast<cd>()), ssmkit::Error);
}

TEST(SparseFactorization, BadInputIsAnError) {
  SparseFactorization<double> f;
  Eigen::SparseMatrix<double> rectangular(3, 4);
  EXPECT_THROW(f.analyze(rectangular), ssmkit::Error);
  EXPECT_THROW(f.factorize(rectangular), ssmkit::Error);

  auto k = ssmkit::test::laplacian_1d(5);
  k.coeffRef(2, 2) = std::numeric_limits<double>::quiet_NaN();
  try {
    f.factorize(k);
    FAIL() << "expected ssmkit::Error";
  } catch (const ssmkit::Error& e) {
    EXPECT_THAT(e.what(), HasSubstr("(2, 2) = nan"));
  }

  EXPECT_THROW(SparseFactorization<cd>(FactorizationBackend::cholmod), ssmkit::Error);
  EXPECT_THROW(f.solve(Eigen::MatrixXd::Ones(5, 1)), ssmkit::Error);  // not factorised

  const auto good = ssmkit::test::laplacian_1d(5);
  f.factorize(good);
  EXPECT_THROW(f.solve(Eigen::MatrixXd::Ones(4, 1)), ssmkit::Error);  // wrong rhs rows
  try {
    f.factorize(ssmkit::test::laplacian_1d(6));  // another pattern than the analysed one
    FAIL() << "expected ssmkit::Error";
  } catch (const ssmkit::Error& e) {
    EXPECT_THAT(e.what(), HasSubstr("analysed pattern"));
  }
}

}  // namespace

namespace {

/// Every backend on one SPD system: each solves it to rounding and all agree.
class EveryBackend : public testing::TestWithParam<ssmkit::FactorizationBackend> {};

TEST_P(EveryBackend, SolvesTheSquareLaplacianToRounding) {
  const auto k = ssmkit::test::laplacian_2d(18);
  SparseFactorization<double> f(GetParam(), true);
  f.factorize(k);
  const Eigen::MatrixXd b = Eigen::MatrixXd::Random(k.rows(), 3);
  const Eigen::MatrixXd x = f.solve(b);
  EXPECT_LT(relative_residual(k, x, b), 1e-12);
  const Eigen::MatrixXd reference = Eigen::MatrixXd(k).llt().solve(b);  // dense Cholesky
  EXPECT_LT((x - reference).norm() / reference.norm(), 1e-12);  // cond(K) ~ 150: forward error ~ cond eps
  EXPECT_GT(f.factor_megabytes(), 0);
  EXPECT_GE(f.peak_megabytes(), f.factor_megabytes());  // the factor is held at the peak too
}

// UMFPACK's frontal matrices live only while it factorises: its peak (UMFPACK_PEAK_MEMORY) is
// above the factor it keeps. The memory estimate of `ssmkit bench` counts on that difference.
TEST(SparseFactorization, UmfpackPeakCountsItsWorkingMemory) {
  const auto k = ssmkit::test::laplacian_2d(60);
  SparseFactorization<std::complex<double>> f(FactorizationBackend::umfpack, false);
  Eigen::SparseMatrix<std::complex<double>> a = k.cast<std::complex<double>>();
  f.factorize(a);
  EXPECT_GT(f.peak_megabytes(), f.factor_megabytes());
  EXPECT_LT(f.peak_megabytes(), 20 * f.factor_megabytes());  // the same order: working memory, not a unit error
  SparseFactorization<std::complex<double>> empty(FactorizationBackend::umfpack, false);
  EXPECT_EQ(empty.peak_megabytes(), 0);
}

INSTANTIATE_TEST_SUITE_P(SparseFactorization, EveryBackend,
                         testing::Values(FactorizationBackend::automatic, FactorizationBackend::cholmod,
                                         FactorizationBackend::umfpack),
                         [](const auto& info) { return ssmkit::to_string(info.param); });

}  // namespace
