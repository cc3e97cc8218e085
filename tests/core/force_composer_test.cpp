// The order-by-order composition of a polynomial force with a polynomial displacement field:
// the splittings of a multi-index and the generic ForceComposer (NonlinearForce::make_composer),
// against the Taylor coefficients of f(x(p)) obtained independently by a discrete Cauchy
// integral over a torus of sample points.
#include <ssmkit/core/error.hpp>
#include <ssmkit/core/multi_index_set.hpp>
#include <ssmkit/core/splittings.hpp>
#include <ssmkit/core/tensor_force.hpp>

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <complex>
#include <memory>
#include <numbers>
#include <random>
#include <set>

namespace {

using ssmkit::MultiIndexSet;
using ssmkit::TensorForce;
using Complex = std::complex<double>;

// A random dense cubic force in n variables: every canonical tensor entry present.
TensorForce random_tensor_force(int n, std::mt19937& rng) {
  std::uniform_real_distribution<double> u(-1, 1);
  std::vector<ssmkit::QuadraticEntry> quadratic;
  std::vector<ssmkit::CubicEntry> cubic;
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j)
      for (int k = j; k < n; ++k) {
        quadratic.push_back({i, j, k, u(rng)});
        for (int l = k; l < n; ++l) cubic.push_back({i, j, k, l, u(rng)});
      }
  return TensorForce(n, std::move(quadratic), std::move(cubic));
}

// rows x set.size() random complex coefficients, zero outside total orders [low, high].
Eigen::MatrixXcd random_coefficients(const MultiIndexSet& set, Eigen::Index rows, int low, int high, std::mt19937& rng) {
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  Eigen::MatrixXcd c = Eigen::MatrixXcd::Zero(rows, set.size());
  for (Eigen::Index i = 0; i < set.size(); ++i)
    if (set.order(i) >= low && set.order(i) <= high)
      for (Eigen::Index r = 0; r < rows; ++r) c(r, i) = {u(rng), u(rng)};
  return c;
}

// Taylor coefficients of F(p) = f(x(p)) for every index of `set`, from samples on the torus
// p_j = rho exp(2 pi i n_j / L): c_m = rho^-|m| L^-d sum_n F(p_n) exp(-2 pi i m.n / L). F has
// degree <= 3 K in each variable, so L = 3 K + 1 samples per variable leave no aliases for
// 0 <= m_j <= K: the sum is exact up to rounding. `scale` returns max |F| over the samples,
// the size of the rounding error of every coefficient times rho^|m|.
Eigen::MatrixXcd cauchy_coefficients(const TensorForce& f, const MultiIndexSet& set, const Eigen::MatrixXcd& x, double rho,
                                     double& scale) {
  const int d = set.variables(), samples = 3 * set.max_order() + 1;
  const Eigen::Index n = f.dof();
  Eigen::MatrixXcd c = Eigen::MatrixXcd::Zero(n, set.size());
  std::vector<int> node(static_cast<std::size_t>(d), 0);
  std::vector<Complex> monomial(static_cast<std::size_t>(set.size())), unit(static_cast<std::size_t>(samples));
  for (int s = 0; s < samples; ++s) unit[static_cast<std::size_t>(s)] = std::polar(1.0, 2 * std::numbers::pi * s / samples);
  std::vector<double> inverse_rho2(static_cast<std::size_t>(set.max_order()) + 1, 1.0);  // rho^-2k
  for (std::size_t k = 1; k < inverse_rho2.size(); ++k) inverse_rho2[k] = inverse_rho2[k - 1] / (rho * rho);
  Eigen::VectorXcd xp(n), fp(n), term(n);
  Eigen::VectorXcd p(d);
  scale = 0;
  long total = 1;
  for (int j = 0; j < d; ++j) total *= samples;
  for (long sample = 0; sample < total; ++sample) {
    long rest = sample;
    for (int j = 0; j < d; ++j) node[static_cast<std::size_t>(j)] = static_cast<int>(rest % samples), rest /= samples;
    for (int j = 0; j < d; ++j) p(j) = rho * unit[static_cast<std::size_t>(node[static_cast<std::size_t>(j)])];
    // monomials p^m incrementally from the parent m - e_j
    monomial[0] = 1;
    for (Eigen::Index i = 1; i < set.size(); ++i) {
      const auto [parent, j] = set.parent(i);
      monomial[static_cast<std::size_t>(i)] = monomial[static_cast<std::size_t>(parent)] * p(j);
    }
    xp.setZero();
    for (Eigen::Index i = 0; i < set.size(); ++i) xp += x.col(i) * monomial[static_cast<std::size_t>(i)];
    f.quadratic(xp, xp, fp);
    f.cubic(xp, xp, xp, term);
    fp += term;
    scale = std::max(scale, fp.cwiseAbs().maxCoeff());
    for (Eigen::Index i = 0; i < set.size(); ++i) {
      // exp(-2 pi i m.n / L) = conj(p^m) / rho^|m| on the torus
      const Complex phase = std::conj(monomial[static_cast<std::size_t>(i)]) * inverse_rho2[static_cast<std::size_t>(set.order(i))];
      c.col(i) += fp * phase;
    }
  }
  return c / static_cast<double>(total);
}

TEST(Splittings, EveryOrderedPairAndTripleOnceAgainstBruteForce) {
  const MultiIndexSet set(3, 6);
  for (Eigen::Index m = 0; m < set.size(); ++m) {
    const auto s = ssmkit::splittings(set, m);
    const auto target = set.multi_index(m);
    std::set<std::array<Eigen::Index, 2>> pairs;
    std::set<std::array<Eigen::Index, 3>> triples;
    std::vector<int> rest(3);
    for (Eigen::Index a = 1; a < set.size(); ++a)
      for (Eigen::Index b = 1; b < set.size(); ++b) {
        bool fits = true;
        for (int j = 0; j < 3; ++j) {
          rest[static_cast<std::size_t>(j)] = target[static_cast<std::size_t>(j)] - set.exponents(a)[static_cast<std::size_t>(j)] -
                                              set.exponents(b)[static_cast<std::size_t>(j)];
          fits = fits && rest[static_cast<std::size_t>(j)] >= 0;
        }
        if (!fits) continue;
        const Eigen::Index c = set.find(rest);
        ASSERT_GE(c, 0);  // downward closed
        if (c == 0)
          pairs.insert({a, b});
        else
          triples.insert({a, b, c});
      }
    const std::set<std::array<Eigen::Index, 2>> got_pairs(s.pairs.begin(), s.pairs.end());
    const std::set<std::array<Eigen::Index, 3>> got_triples(s.triples.begin(), s.triples.end());
    EXPECT_EQ(got_pairs.size(), s.pairs.size()) << "duplicate pair at index " << m;
    EXPECT_EQ(got_triples.size(), s.triples.size()) << "duplicate triple at index " << m;
    EXPECT_EQ(got_pairs, pairs) << "index " << m;
    EXPECT_EQ(got_triples, triples) << "index " << m;
  }
  ssmkit::Splittings reused;
  ssmkit::splittings(set, set.size() - 1, reused, false);
  EXPECT_EQ(reused.pairs, ssmkit::splittings(set, set.size() - 1).pairs);
  EXPECT_TRUE(reused.triples.empty());
  EXPECT_THROW(ssmkit::splittings(set, set.size()), ssmkit::Error);
}

class GenericComposer : public ::testing::TestWithParam<int> {};

// The generic composer fed order by order (compose m, then add x_m, as the SSM recursion
// does) gives the Cauchy coefficients.
TEST_P(GenericComposer, MatchesCauchyCoefficientsOfTheComposedForce) {
  const int d = GetParam(), order = 5, n = 4;
  std::mt19937 rng(70 + d);
  const TensorForce f = random_tensor_force(n, rng);
  const auto set = std::make_shared<const MultiIndexSet>(d, order);
  const Eigen::MatrixXcd x = random_coefficients(*set, n, 1, order, rng);
  const double rho = 0.5;
  double scale = 0;
  const Eigen::MatrixXcd reference = cauchy_coefficients(f, *set, x, rho, scale);
  // Each sample of F carries a rounding error of a few eps |F| and the average keeps it, so
  // the coefficient of order k is accurate to ~eps max|F| / rho^k; 1e-12 leaves room for the
  // O(L^d) sums.
  const auto tolerance = [&](int k) { return 1e-12 * scale / std::pow(rho, k); };

  const auto composer = f.make_composer();
  ssmkit::Splittings s;
  Eigen::VectorXcd out(n);
  for (int k = 1; k <= order; ++k) {
    for (const Eigen::Index m : set->of_order(k)) {
      if (k >= 2) {
        ssmkit::splittings(*set, m, s);
        composer->compose(m, s.pairs, s.triples, out);
        const Eigen::VectorXcd expected = reference.col(m);
        EXPECT_LT((out - expected).norm(), tolerance(k)) << "composer, index " << m << ", |expected| " << expected.norm();
        EXPECT_GT(expected.norm(), 1e3 * tolerance(k)) << "index " << m << ": the check must resolve the coefficient";
      }
      composer->add(m, x.col(m));
    }
  }
  // the reference also confirms f∘x has no terms of order 0 and 1 (f has no linear part)
  for (Eigen::Index m = 0; m <= d; ++m) EXPECT_LT(reference.col(m).norm(), tolerance(1));
  EXPECT_EQ(composer->bytes(), static_cast<std::size_t>(set->size() - 1) * composer->bytes_per_index());
}

INSTANTIATE_TEST_SUITE_P(Variables, GenericComposer, ::testing::Values(2, 4));

TEST(GenericComposerInput, RejectsAnIndexNotAddedAndAWrongLength) {
  std::mt19937 rng(7);
  const TensorForce f = random_tensor_force(3, rng);
  const auto composer = f.make_composer();
  composer->add(1, Eigen::VectorXcd::Ones(3));
  Eigen::VectorXcd out(3);
  const std::array<Eigen::Index, 2> pair{1, 2};
  EXPECT_THROW(composer->compose(3, std::span(&pair, 1), {}, out), ssmkit::Error);
  EXPECT_THROW(composer->add(2, Eigen::VectorXcd::Ones(4)), ssmkit::Error);
}

}  // namespace
