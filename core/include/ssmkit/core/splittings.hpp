// The splittings of a multi-index that the order-by-order composition of a force needs
// (force_composer.hpp): for index m of a MultiIndexSet, every ORDERED pair (a, b) and triple
// (a, b, c) of non-constant multi-indices with m_a + m_b = m_m resp. m_a + m_b + m_c = m_m.
// Because the set is downward closed, every such splitting lies in the set, and every index
// in a splitting has a lower total order than m. Pairs come in both orders ((a, b) and (b, a)),
// triples in every permutation, which is what ForceComposer::compose expects.
#pragma once

#include <ssmkit/core/multi_index_set.hpp>

#include <Eigen/Core>

#include <array>
#include <vector>

namespace ssmkit {

struct Splittings {
  std::vector<std::array<Eigen::Index, 2>> pairs;    ///< (a, b): m_a + m_b = m, |m_a|, |m_b| >= 1
  std::vector<std::array<Eigen::Index, 3>> triples;  ///< (a, b, c): m_a + m_b + m_c = m, all >= 1
};

/// The splittings of index m (0 <= m < set.size()); empty for |m| <= 1 (pairs) or |m| <= 2
/// (triples). Built from set.product_terms: O(number of splittings) after a binary search per
/// factor. Throws ssmkit::Error for m outside the set.
Splittings splittings(const MultiIndexSet& set, Eigen::Index m);
/// The same into `out` (cleared first, capacity reused); with_triples = false leaves
/// out.triples empty (for composers that build the cubic part from pairs, e.g. von Kármán).
void splittings(const MultiIndexSet& set, Eigen::Index m, Splittings& out, bool with_triples = true);

}  // namespace ssmkit
