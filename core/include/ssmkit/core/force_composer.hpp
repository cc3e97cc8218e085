// Order-by-order composition of a NonlinearForce with a polynomial displacement field, for the
// large-scale SSM recursion, without global tensors (docs/ARCHITECTURE.md, Force composition).
// The caller owns the multi-index bookkeeping; the composer owns whatever per-index data makes
// [f∘x]_m cheap (the von Kármán force keeps Bm x_a and G x_a at the quadrature points, a
// generic force keeps x_a itself):
//
//   for each index m in an order where every splitting of m is already known:
//     composer.compose(m, pairs(m), triples(m), out);   // out = [f∘x]_m
//     ... solve for x_m ...
//     composer.add(m, x_m);                              // now x_m may appear in later splittings
//
// Indices are opaque non-negative integers (a multi-index, or a (multi-index, harmonic) pair of
// a Fourier-Taylor series): pairs(m) lists every ORDERED pair (a, b) of added indices whose
// product is the monomial of m, triples(m) every ordered triple (a, b, c) (splittings.hpp lists
// both for the indices of a MultiIndexSet). With f = f2 + f3,
//   [f∘x]_m = sum_{(a,b)} f2(x_a, x_b) + sum_{(a,b,c)} f3(x_a, x_b, x_c).
// A composer may ignore `triples` when it builds the cubic part from quantities of lower
// indices (the von Kármán composer does); it must then be given, for each m, every pair whose
// indices were themselves composed or added, in the caller's order. compose(m, ...) may keep
// data for m (e.g. the membrane strain product at m) that add(m, x_m) completes.
#pragma once

#include <Eigen/Core>

#include <array>
#include <cstddef>
#include <span>

namespace ssmkit {

class ForceComposer {
 public:
  virtual ~ForceComposer() = default;
  /// Registers coefficient x_m (length N) of index m (each index once, after compose(m) when
  /// m has splittings; linear indices are only added).
  virtual void add(Eigen::Index m, const Eigen::Ref<const Eigen::VectorXcd>& x) = 0;
  /// out (length N, overwritten) = [f∘x]_m from the added coefficients.
  virtual void compose(Eigen::Index m, std::span<const std::array<Eigen::Index, 2>> pairs,
                       std::span<const std::array<Eigen::Index, 3>> triples, Eigen::Ref<Eigen::VectorXcd> out) = 0;
  /// Registers index m whose coefficient is the complex conjugate of the one of `source` (already
  /// added): x_m = conj(x_source), and m's splittings are the conjugates of source's (real f2,
  /// f3). A composer whose per-index data is real-linear in x can conjugate it instead of
  /// composing; the default composes m and adds x, which is always right.
  virtual void add_conjugate(Eigen::Index m, Eigen::Index source, const Eigen::Ref<const Eigen::VectorXcd>& x,
                             std::span<const std::array<Eigen::Index, 2>> pairs,
                             std::span<const std::array<Eigen::Index, 3>> triples) {
    (void)source;
    Eigen::VectorXcd unused(x.size());
    compose(m, pairs, triples, unused);
    add(m, x);
  }
  /// Bytes the composer keeps per added index (for the memory estimate of an order).
  virtual std::size_t bytes_per_index() const = 0;
  /// Bytes it keeps per index added by add_conjugate (0 for a composer that reads the source's).
  virtual std::size_t bytes_per_conjugate_index() const { return bytes_per_index(); }
  /// Bytes held now.
  virtual std::size_t bytes() const = 0;
};

}  // namespace ssmkit
