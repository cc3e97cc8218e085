// The check the FE force tests share for a force's own (quadrature-point) composer: the generic
// composer (quadratic() and cubic() per unordered pair and triple) on the same force evaluates
// the same finite sums grouped differently, so the two agree to rounding order by order.
#pragma once

#include <ssmkit/core/multi_index_set.hpp>
#include <ssmkit/core/nonlinear_force.hpp>
#include <ssmkit/core/splittings.hpp>

#include <gtest/gtest.h>

#include <cstddef>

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

}  // namespace ssmkit::fem::testing
