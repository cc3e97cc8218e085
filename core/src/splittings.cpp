#include <ssmkit/core/splittings.hpp>

#include <ssmkit/core/error.hpp>

#include <algorithm>
#include <span>
#include <string>

namespace ssmkit {
namespace {

// The product terms (left, right) of index m: a contiguous run of product_terms(|m|), which is
// sorted by product index.
std::span<const ProductTerm> terms_of(const MultiIndexSet& set, Eigen::Index m) {
  const auto terms = set.product_terms(set.order(m));
  const auto first = std::lower_bound(terms.begin(), terms.end(), m,
                                      [](const ProductTerm& t, Eigen::Index product) { return t.product < product; });
  auto last = first;
  while (last != terms.end() && last->product == m) ++last;
  return {first, last};
}

}  // namespace

void splittings(const MultiIndexSet& set, Eigen::Index m, Splittings& out, bool with_triples) {
  require(m >= 0 && m < set.size(), "splittings index", m, "need an index of the set in [0, " + std::to_string(set.size()) + ")");
  out.pairs.clear();
  out.triples.clear();
  if (set.order(m) < 2) return;
  for (const ProductTerm& t : terms_of(set, m)) {
    if (set.order(t.left) == 0 || set.order(t.right) == 0) continue;
    out.pairs.push_back({t.left, t.right});
    // a + (b + c) = m with q = b + c: each ordered triple arises once, from its pair (a, q).
    if (with_triples && set.order(t.right) >= 2)
      for (const ProductTerm& u : terms_of(set, t.right))
        if (set.order(u.left) > 0 && set.order(u.right) > 0) out.triples.push_back({t.left, u.left, u.right});
  }
}

Splittings splittings(const MultiIndexSet& set, Eigen::Index m) {
  Splittings s;
  splittings(set, m, s);
  return s;
}

}  // namespace ssmkit
