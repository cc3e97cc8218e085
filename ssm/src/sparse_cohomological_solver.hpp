// Private: the sparse bordered N x N cohomological solve of second-order systems behind the
// order recursion (order_recursion.hpp): each group of equal (s, J) is one bordered block solve
// (bordered_solver.hpp) through one factorisation of K + s C + s^2 M on its lane's sibling
// ShiftedSolver, the factor dropped after it. The lanes follow MechanicalSsmOptions.threads, the
// backend, the BLAS and the memory budget (core's plan_lanes).
//
// Nearby shifts (set_nearby(true), the O(eps) parts): a shift s whose (J, arithmetic) matches an
// earlier shift s0 (an anchor) with |s - s0| <= nearby_radius dist(s0), dist(s0) the distance from
// s0 to the eigenvalues outside J (the computed spectrum, and the first uncomputed one no nearer
// than covered_frequency - |s0|), is solved by GMRES preconditioned with the anchor's factor
// (BorderedSolver::solve_near) instead of a factorisation of its own. Why it pays: the O(eps)
// shifts Lambda_m + i k Omega with equal m_1 - m_2 differ only by (m_1 + m_2) Re lambda, small
// for a lightly damped structure, and those of the Omega nodes by the nodes' spacing; in modal
// terms the preconditioned operator is diag((s - mu)(s - conj mu) / ((s0 - mu)(s0 - conj mu))),
// near 1 except for the few modes mu near s, so GMRES needs a few iterations, each one solve. Which
// shift serves as whose anchor is decided in the recursion's sequential pass (plan_group), so the
// coefficients do not depend on the lanes; a lane without the anchor's factor makes it. A solve
// that misses the tolerance within nearby_iterations falls back to its own factorisation.
#pragma once

#include <ssmkit/core/blas.hpp>
#include <ssmkit/core/lanes.hpp>
#include <ssmkit/core/timing.hpp>
#include <ssmkit/ssm/mechanical_ssm_options.hpp>

#include "bordered_solver.hpp"
#include "order_recursion.hpp"
#include "shifted_operator.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <span>
#include <string>
#include <vector>

namespace ssmkit::ssm::detail {

class SparseCohomologicalSolver final : public CohomologicalSolver {
 public:
  /// op, bordered and options are referenced and must outlive the solver. master: the master
  /// eigenvalues (J indexes them); spectrum: every computed eigenvalue, masters included, complete
  /// up to |lambda| = covered (MechanicalSpectrum::covered_frequency; 0: unknown).
  SparseCohomologicalSolver(ShiftedOperator& op, BorderedSolver& bordered, const MechanicalSsmOptions& options,
                            Eigen::VectorXcd master = {}, Eigen::VectorXcd spectrum = {}, double covered = 0)
      : op_(op), bordered_(bordered), options_(options), master_(std::move(master)), spectrum_(std::move(spectrum)),
        covered_(covered) {}

  /// What the nearby-shift solves did since construction (counts over every lane).
  struct NearbyStats {
    long solves = 0;       ///< groups solved by GMRES against an anchor's factor
    long iterations = 0;   ///< GMRES iterations (one factor solve each), converged or not
    long fallbacks = 0;    ///< groups whose GMRES missed the tolerance and were factorised
  };
  [[nodiscard]] NearbyStats nearby_stats() const {
    return {nearby_solves_.load(), nearby_iterations_.load(), nearby_fallbacks_.load()};
  }

  /// Nearby-shift solves on or off (above) for the recursions that follow (not while one runs).
  /// The anchors' factors stay held for the next call with them on, until a solve with them off
  /// clears its lane or release_nearby().
  void set_nearby(bool on) {
    nearby_ = on && options_.nearby_shift_iterations > 0 && op_.size() >= options_.nearby_shift_min_size;
  }
  /// Drops every lane's anchor factors and eliminations (the designations stay: the same shifts
  /// keep the same anchors, so a later call gives the same coefficients).
  void release_nearby() {
    for (std::size_t l = 0; l < held_.size(); ++l) {
      if (!held_[l].empty()) op_.lane(static_cast<int>(l)).clear();
      held_[l].clear();
    }
  }

  /// The lanes lanes() starts from, before the memory budget: threads, at most one per group,
  /// one with MUMPS or a BLAS unsafe for concurrent calls. No side effects.
  [[nodiscard]] static int planned_lanes(const MechanicalSsmOptions& options, int groups) {
    return plan_lanes(groups, {.threads = options.threads,
                               .serialised_backend = options.solver.backend == FactorizationBackend::mumps,
                               .concurrent_blas = blas_info().concurrent_calls_safe})
        .lanes;
  }

  /// options.threads (0: the hardware's threads), at most one per group, and no more than the
  /// memory budget holds when every lane keeps one factor of the largest size seen so far next
  /// to the coefficients; the operator gets that many lanes.
  int lanes(int groups, double held_mb) override {
    const auto chosen = op_.solver().auto_choice(true);
    const bool mumps = options_.solver.backend == FactorizationBackend::mumps ||
                       (chosen && chosen->backend == FactorizationBackend::mumps);
    const double factor_mb = op_.stats().largest_factor_mb;
    const LanePlan plan = plan_lanes(groups, {.threads = options_.threads,
                                              .serialised_backend = mumps,
                                              .concurrent_blas = blas_.concurrent_calls_safe,
                                              .memory_mb = options_.memory_budget_mb - held_mb,
                                              .lane_mb = factor_mb});
    switch (plan.limit) {
      case LanePlan::Limit::backend:
        // MUMPS calls are serialised process-wide (MPI_THREAD_SERIALIZED, core/src/mpi_session.hpp):
        // more lanes would only wait for each other and hold more factors.
        if (!mumps_lane_said_) progress("1 thread: the MUMPS backend factorises one shift at a time (its calls are serialised)");
        mumps_lane_said_ = true;
        break;
      case LanePlan::Limit::blas:
        if (!blas_warned_)
          progress(fmt::format("1 thread: {} is not safe for concurrent calls (install the reference BLAS or a threaded "
                               "OpenBLAS to factorise shifts concurrently)",
                               blas_.name));
        blas_warned_ = true;
        break;
      case LanePlan::Limit::memory:
        progress(fmt::format("{} threads instead of {}: each holds a factor of about {:.0f} MB and the memory budget is "
                             "{:.0f} MB (MechanicalSsmOptions.memory_budget_mb)",
                             plan.lanes, plan.wanted, factor_mb, options_.memory_budget_mb));
        break;
      case LanePlan::Limit::none:
        break;
    }
    if (op_.lanes() < plan.lanes) op_.set_lanes(plan.lanes);
    if (held_.size() < static_cast<std::size_t>(op_.lanes())) held_.resize(static_cast<std::size_t>(op_.lanes()));
    // The anchors a lane may hold: what the budget leaves beside every lane's one factor.
    const double left = options_.memory_budget_mb - held_mb - plan.lanes * factor_mb;
    const double per_lane = factor_mb > 0 ? left / (plan.lanes * factor_mb) : 16.0;
    anchors_per_lane_ = static_cast<int>(std::clamp(std::floor(per_lane), 1.0, static_cast<double>(options_.nearby_held_factors)));
    return plan.lanes;
  }

  /// The symbolic analysis of each arithmetic is made from the first matrix factorised in it,
  /// and UMFPACK's analysis reads the values: so the first real and the first complex shift run
  /// alone, first, as they do on one lane, and the analysis (with it every coefficient) does not
  /// depend on which lane would have won the race.
  bool solve_first(cd shift) override {
    bool& analysed = shift.imag() == 0 ? analysed_real_ : analysed_complex_;
    if (analysed) return false;
    analysed = true;
    return true;
  }

  void plan_group(const Equation& first) override {
    if (!nearby_) return;
    if (find_anchor(first.shift, first.J) >= 0) return;
    if (!nearby_pays()) return;  // factorised, neither anchor nor member
    if (anchors_.size() + members_.size() > 4096) {  // a long run of calls: start the designations afresh
      release_nearby();
      anchors_.clear();
      members_.clear();
    }
    int best = -1;
    double best_distance = 0;
    for (std::size_t a = 0; a < anchors_.size(); ++a) {
      const Anchor& x = anchors_[a];
      if (x.J != first.J || (x.shift.imag() == 0) != (first.shift.imag() == 0)) continue;
      const double distance = std::abs(first.shift - x.shift);
      if (distance <= options_.nearby_radius * x.distance && (best < 0 || distance < best_distance)) {
        best = static_cast<int>(a);
        best_distance = distance;
      }
    }
    if (best >= 0) {
      members_.push_back({first.shift, first.J, best});
      return;
    }
    anchors_.push_back({first.shift, first.J, spectral_distance(first.shift, first.J)});
  }

  /// The shifts one anchor serves (itself and its members) are solved in order on one lane, which makes
  /// the anchor's factor once for them all.
  [[nodiscard]] int chain(const Equation& first) const override {
    if (!nearby_) return -1;
    const int self = find_anchor(first.shift, first.J);
    return self >= 0 ? self : anchor_of(first.shift, first.J);
  }

  CohomologicalSolution solve(std::span<const Equation* const> group, const std::string& what, int lane) override {
    const Equation& first = *group.front();
    const Eigen::Index n = first.b.size();
    const auto kJ = static_cast<Eigen::Index>(first.J.size()), width = static_cast<Eigen::Index>(group.size());
    Eigen::MatrixXcd B(n, width), Cb(kJ, width);
    for (Eigen::Index a = 0; a < width; ++a) {
      B.col(a) = group[static_cast<std::size_t>(a)]->b;
      Cb.col(a) = group[static_cast<std::size_t>(a)]->c;
    }
    if (!nearby_) {
      BorderedSolver::Result r = bordered_.solve(first.shift, first.J, B, Cb, what, lane, options_.block_solves);
      op_.lane(lane).clear();  // each shift serves one group; keep only the symbolic analyses
      if (static_cast<std::size_t>(lane) < held_.size()) held_[static_cast<std::size_t>(lane)].clear();
      return {std::move(r.w), std::move(r.r), r.backward_error, r.steps, r.schur_rcond};
    }
    std::vector<Held>& held = held_[static_cast<std::size_t>(lane)];
    const int self = find_anchor(first.shift, first.J);
    const int anchor = self >= 0 ? self : anchor_of(first.shift, first.J);
    if (anchor >= 0) {
      // This shift's anchor (itself, or the one plan_group gave it), held by this lane or made now.
      auto it = std::find_if(held.begin(), held.end(), [&](const Held& h) { return h.anchor == anchor; });
      if (it == held.end()) {
        if (static_cast<int>(held.size()) >= anchors_per_lane_) {
          op_.lane(lane).clear();
          held.clear();
        }
        const Anchor& x = anchors_[static_cast<std::size_t>(anchor)];
        held.push_back({anchor, bordered_.eliminate_at(x.shift, x.J, what, lane, options_.block_solves)});
        it = std::prev(held.end());
      }
      if (self >= 0) {
        BorderedSolver::Result r = bordered_.solve(first.shift, first.J, B, Cb, what, lane, options_.block_solves, &it->elimination);
        return {std::move(r.w), std::move(r.r), r.backward_error, r.steps, r.schur_rcond};
      }
      long iterations = 0;
      const auto t0 = Clock::now();
      std::optional<BorderedSolver::Result> r =
          bordered_.solve_near(first.shift, it->elimination, B, Cb, lane, options_.nearby_shift_iterations, &iterations);
      nearby_iterations_ += iterations;
      add_nearby_seconds(seconds_since(t0));
      if (r) {
        ++nearby_solves_;
        return {std::move(r->w), std::move(r->r), r->backward_error, r->steps, r->schur_rcond};
      }
      ++nearby_fallbacks_;
    }
    // No anchor (a shift the plan never saw), or GMRES missed: a factor of its own, not kept.
    BorderedSolver::Result r = bordered_.solve(first.shift, first.J, B, Cb, what, lane, options_.block_solves);
    op_.release(first.shift, lane);
    return {std::move(r.w), std::move(r.r), r.backward_error, r.steps, r.schur_rcond};
  }

 private:
  void progress(const std::string& line) const {
    if (options_.progress) options_.progress(line);
  }

  /// An anchor: a shift factorised for itself and for the nearby shifts plan_group gives it.
  struct Anchor {
    cd shift;
    std::vector<int> J;
    double distance;  ///< to the nearest eigenvalue outside J (spectral_distance)
  };
  struct Member {
    cd shift;
    std::vector<int> J;
    int anchor;
  };
  /// An anchor's elimination held by a lane (its factor in the lane's cache).
  struct Held {
    int anchor;
    BorderedSolver::Elimination elimination;
  };

  /// Whether a GMRES solve has cost less than a factorisation so far: before four of them, yes; then the
  /// average seconds of a nearby solve (misses included) against the average factorisation's, both on one
  /// lane. Where factorisations are cheap against solves (a slender beam's banded factor: one costs about
  /// 15 solves) the Omega nodes' shifts are factorised; where they are dear (plates, solids, and shifts near
  /// a resonance, whose pivoting is slow) they are solved near their anchors. A measurement, like the
  /// automatic backend's probe: which of the two serves a shift can differ between runs, the coefficients by
  /// the solve tolerance.
  [[nodiscard]] bool nearby_pays() const {
    const long calls = nearby_solves_.load() + nearby_fallbacks_.load();
    if (calls < 4) return true;
    const ShiftedSolverStats st = op_.stats();
    if (st.factorizations == 0) return true;
    return nearby_seconds_.load() / static_cast<double>(calls) < st.factor_seconds / static_cast<double>(st.factorizations);
  }
  void add_nearby_seconds(double s) {
    double old = nearby_seconds_.load();
    while (!nearby_seconds_.compare_exchange_weak(old, old + s)) {
    }
  }

  [[nodiscard]] int find_anchor(cd s, const std::vector<int>& J) const {
    for (std::size_t a = 0; a < anchors_.size(); ++a)
      if (anchors_[a].shift == s && anchors_[a].J == J) return static_cast<int>(a);
    return -1;
  }
  [[nodiscard]] int anchor_of(cd s, const std::vector<int>& J) const {
    for (const Member& m : members_)
      if (m.shift == s && m.J == J) return m.anchor;
    return -1;
  }
  /// The distance from s to the eigenvalues outside J: the computed ones (conjugates included:
  /// the spectrum lists both values of a pair) and the first uncomputed one, no nearer than
  /// covered - |s|; 0 (no neighbour may use it) when the spectrum is unknown.
  [[nodiscard]] double spectral_distance(cd s, const std::vector<int>& J) const {
    if (spectrum_.size() == 0 || !(covered_ > 0)) return 0;
    double d = std::max(0.0, covered_ - std::abs(s));
    for (Eigen::Index i = 0; i < spectrum_.size(); ++i) {
      const cd mu = spectrum_(i);
      const bool kept = std::any_of(J.begin(), J.end(), [&](int j) {
        return std::abs(mu - master_(j)) <= 1e-12 * std::abs(master_(j));
      });
      if (!kept) d = std::min(d, std::abs(s - mu));
    }
    return d;
  }

  ShiftedOperator& op_;
  BorderedSolver& bordered_;
  const MechanicalSsmOptions& options_;
  Eigen::VectorXcd master_, spectrum_;
  double covered_ = 0;
  bool nearby_ = false;
  int anchors_per_lane_ = 1;
  std::vector<Anchor> anchors_;
  std::vector<Member> members_;
  std::vector<std::vector<Held>> held_;  ///< per lane
  std::atomic<long> nearby_solves_{0}, nearby_iterations_{0}, nearby_fallbacks_{0};
  std::atomic<double> nearby_seconds_{0};
  BlasInfo blas_ = blas_info();
  bool blas_warned_ = false, mumps_lane_said_ = false;
  bool analysed_real_ = false, analysed_complex_ = false;  // a shift of that arithmetic was factorised (analysis made)
};

}  // namespace ssmkit::ssm::detail
