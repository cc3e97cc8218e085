// What the quadrature-point composers (von_karman_composer.cpp, solid_composer.cpp) share: one
// slot of doubles per multi-index, its state (empty, composed: the pair sum of compose() kept
// until add(); added: the index's own point values, usable in splittings), the checks of the
// ForceComposer contract (force_composer.hpp) on indices, lengths and order of calls, and the
// unordered pair terms of a splitting. Each composer owns the layout of a slot's doubles.
#pragma once

#include <ssmkit/core/error.hpp>

#include <Eigen/Core>

#include <array>
#include <complex>
#include <cstddef>
#include <span>
#include <string>
#include <type_traits>
#include <vector>

namespace ssmkit::fem::detail {

/// One unordered pair {a, b} of a splitting: both ordered pairs' contribution, weight 1 (a != b)
/// or 1/2 (a = b, counted once as (a, a)). conj_a, conj_b: the side is an index stored as the
/// conjugate of another (PointSlots::alias_conjugate): its values are those at a (b) with every
/// imaginary part negated; only a composer that aliases has to read them.
struct PairTerm {
  const double* a;
  const double* b;
  double weight;
  bool conj_a = false;
  bool conj_b = false;
};

/// Calls kernel(SA, SB) with std::integral_constant<int, +-1> signs of the pair's two sides (-1:
/// conjugated), so that a composer's kernel is compiled once per combination with the signs as
/// constants (x 1 folds away).
template <class Kernel>
void with_conjugation_signs(const PairTerm& pair, Kernel&& kernel) {
  using plus = std::integral_constant<int, 1>;
  using minus = std::integral_constant<int, -1>;
  if (pair.conj_a)
    pair.conj_b ? kernel(minus{}, minus{}) : kernel(minus{}, plus{});
  else
    pair.conj_b ? kernel(plus{}, minus{}) : kernel(plus{}, plus{});
}

class PointSlots {
 public:
  using Index = Eigen::Index;

  /// doubles_per_index: the size of one index's slot; dof: the force's N (checked on every vector).
  PointSlots(std::size_t doubles_per_index, Index dof) : size_(doubles_per_index), dof_(dof) {}

  /// The slot of a new index m for add(): zero when it was not composed (a linear index), else
  /// what compose() left in it. Call added(m) when its values are written.
  double* for_add(Index m, Index length, const char* call) {
    Slot& slot = checked_new(m, length, call);
    if (slot.state == State::empty) slot.data.assign(size_, 0.0);
    return slot.data.data();
  }
  void added(Index m) { slots_[static_cast<std::size_t>(m)].state = State::added; }

  /// For add_conjugate(m, source) of a composer whose slots are real and imaginary parts (the
  /// conjugate's values are the source's with the imaginary parts negated): m is added as an alias
  /// of source's values, holding none of its own (what compose() kept in m's slot is released).
  /// The pair terms then carry the conjugation (PairTerm::conj_a, conj_b).
  void alias_conjugate(Index m, Index source, Index length) {
    (void)view(source);  // checked as added
    Slot& slot = checked_new(m, length, "add_conjugate");
    const Alias of = slots_[static_cast<std::size_t>(source)].alias;  // an alias's conjugate is its source
    std::vector<double>().swap(slot.data);
    slot.alias = of.source >= 0 ? Alias{of.source, !of.conjugate} : Alias{source, true};
    slot.state = State::added;
  }

  /// For compose(m, pairs): the unordered pair terms into `terms` (every index checked as added,
  /// every ordered pair (a, b) with its (b, a)) and m's slot, zeroed on first use and marked
  /// composed, for the pair sum kept until add(m).
  double* for_compose(Index m, std::span<const std::array<Index, 2>> pairs, Index out_length, std::vector<PairTerm>& terms) {
    require(out_length == dof_, "ForceComposer::compose out length", out_length, "need the force's N = " + std::to_string(dof_));
    require(m >= 0, "ForceComposer::compose index", m, "need a non-negative index");
    terms.clear();
    std::size_t forward = 0, backward = 0;
    for (const auto& [a, b] : pairs) {
      if (a < b) ++forward;
      if (a > b) ++backward;
      if (a <= b) {
        const View va = view(a), vb = view(b);
        terms.push_back({va.data, vb.data, a == b ? 0.5 : 1.0, va.conjugate, vb.conjugate});
      } else {
        (void)view(a), (void)view(b);  // checked, counted with (b, a)
      }
    }
    require(forward == backward, "ForceComposer::compose pairs",
            std::to_string(forward) + " with a < b vs " + std::to_string(backward) + " with a > b",
            "every ordered pair (a, b) together with (b, a)");
    Slot& slot = slot_for(m);  // after view(): slot_for may grow slots_, the viewed pointers stay valid
    require(slot.state != State::added, "ForceComposer::compose index", m, "an index not added yet (compose before add)");
    if (slot.state == State::empty) slot.data.assign(size_, 0.0);
    slot.state = State::composed;
    return slot.data.data();
  }

  /// The values of an added index k (an ssmkit::Error for any other): its own, or for an alias
  /// (alias_conjugate) its source's, to be read conjugated.
  struct View {
    const double* data;
    bool conjugate;
  };
  [[nodiscard]] View view(Index k) const {
    require(k >= 0 && k < static_cast<Index>(slots_.size()) && slots_[static_cast<std::size_t>(k)].state == State::added,
            "ForceComposer index", k, "an index added before it is used in a splitting");
    const Slot& slot = slots_[static_cast<std::size_t>(k)];
    if (slot.alias.source < 0) return {slot.data.data(), false};
    return {slots_[static_cast<std::size_t>(slot.alias.source)].data.data(), slot.alias.conjugate};
  }

  [[nodiscard]] std::size_t bytes_per_index() const { return size_ * sizeof(double); }
  [[nodiscard]] std::size_t bytes() const {
    std::size_t total = 0;
    for (const Slot& s : slots_) total += s.data.size() * sizeof(double);
    return total;
  }

 private:
  enum class State { empty, composed, added };
  struct Alias {
    Index source = -1;       ///< >= 0: an alias, reading the values of this index
    bool conjugate = false;  ///< conjugated (an alias of an alias's source is not)
  };
  struct Slot {
    State state = State::empty;
    std::vector<double> data;
    Alias alias;
  };
  /// m's slot, checked for an add of an index of length `length` (not added before).
  Slot& checked_new(Index m, Index length, const char* call) {
    require(length == dof_, std::string("ForceComposer::") + call + " coefficient length", length,
            "need the force's N = " + std::to_string(dof_));
    require(m >= 0, std::string("ForceComposer::") + call + " index", m, "need a non-negative index");
    Slot& slot = slot_for(m);
    require(slot.state != State::added, std::string("ForceComposer::") + call + " index", m,
            "an index not added before (each index once)");
    return slot;
  }
  Slot& slot_for(Index m) {
    if (m >= static_cast<Index>(slots_.size())) slots_.resize(static_cast<std::size_t>(m) + 1);
    return slots_[static_cast<std::size_t>(m)];
  }

  std::size_t size_;
  Index dof_;
  std::vector<Slot> slots_;
};

}  // namespace ssmkit::fem::detail
