// The check the FE force tests share for a force's own (quadrature-point) composer: the generic
// composer (quadratic() and cubic() per unordered pair and triple) on the same force evaluates
// the same finite sums grouped differently, so the two agree to rounding order by order.
#pragma once

#include <ssmkit/core/multi_index_set.hpp>
#include <ssmkit/core/nonlinear_force.hpp>
#include <ssmkit/core/splittings.hpp>

#include <gtest/gtest.h>

#include <complex>
#include <cstddef>
#include <vector>

namespace ssmkit::fem::testing {

/// Feeds both composers of `force` the coefficients coefficient() of the indices of `set` in
/// order (one call per index, after composing it) and expects their compositions to agree to
/// 1e-12 relative at every index of order >= 2, and the force's composer to hold
/// bytes_per_index() per added index.
template <class Coefficient>
void expect_composer_agrees_with_the_generic_one(const NonlinearForce& force, const MultiIndexSet& set, Coefficient&& coefficient) {
  const Eigen::Index n = force.dof();
  const auto generic = force.NonlinearForce::make_composer();
  const auto quadrature = force.make_composer();
  Splittings s;
  Eigen::VectorXcd expected(n), got(n);
  for (int k = 1; k <= set.max_order(); ++k)
    for (const Eigen::Index m : set.of_order(k)) {
      if (k >= 2) {
        splittings(set, m, s);
        generic->compose(m, s.pairs, s.triples, expected);
        quadrature->compose(m, s.pairs, {}, got);
        EXPECT_LT((got - expected).norm(), 1e-12 * expected.norm()) << "order " << k << ", index " << m;
      }
      const Eigen::VectorXcd x = coefficient();
      generic->add(m, x);
      quadrature->add(m, x);
    }
  EXPECT_EQ(quadrature->bytes(), static_cast<std::size_t>(set.size() - 1) * quadrature->bytes_per_index());
}

/// The same for the series of a real SSM in (p, conj p): x_(b,a) = conj(x_(a,b)) (so x_(a,a) is
/// real). The force's
/// composer gets each conjugate index by add_conjugate (not composed: it aliases the source's
/// values), the generic one by add; every composition of order >= 2 then agrees, those that pair
/// conjugates with anything (themselves included) too, and the force's composer holds only the
/// indices with a >= b.
template <class Coefficient>
void expect_conjugates_agree_with_the_generic_one(const NonlinearForce& force, int order, Coefficient&& coefficient) {
  const MultiIndexSet set(2, order);
  const Eigen::Index n = force.dof();
  const auto generic = force.NonlinearForce::make_composer();
  const auto quadrature = force.make_composer();
  Splittings s;
  Eigen::VectorXcd expected(n), got(n);
  std::vector<Eigen::VectorXcd> x(static_cast<std::size_t>(set.size()));
  std::size_t own = 0;
  for (int k = 1; k <= order; ++k) {
    for (const Eigen::Index m : set.of_order(k)) {  // sources (a >= b) first
      const auto e = set.exponents(m);
      if (e[0] < e[1]) continue;
      if (k >= 2) {
        splittings(set, m, s);
        generic->compose(m, s.pairs, s.triples, expected);
        quadrature->compose(m, s.pairs, {}, got);
        EXPECT_LT((got - expected).norm(), 1e-12 * expected.norm()) << "order " << k << ", index " << m;
      }
      x[static_cast<std::size_t>(m)] = coefficient();
      if (e[0] == e[1]) x[static_cast<std::size_t>(m)] = x[static_cast<std::size_t>(m)].real().cast<std::complex<double>>();  // its own conjugate
      generic->add(m, x[static_cast<std::size_t>(m)]);
      quadrature->add(m, x[static_cast<std::size_t>(m)]);
      ++own;
    }
    for (const Eigen::Index m : set.of_order(k)) {  // their conjugates
      const auto e = set.exponents(m);
      if (e[0] >= e[1]) continue;
      const Eigen::Index source = set.index_of(std::vector<int>{e[1], e[0]});
      const Eigen::VectorXcd xm = x[static_cast<std::size_t>(source)].conjugate();
      splittings(set, m, s);
      generic->add(m, xm);
      quadrature->add_conjugate(m, source, xm, s.pairs, s.triples);
    }
  }
  EXPECT_EQ(quadrature->bytes(), own * quadrature->bytes_per_index());
}

}  // namespace ssmkit::fem::testing
