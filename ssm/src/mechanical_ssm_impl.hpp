// Private: the state the large-scale SSM builder shares between the autonomous expansion
// (mechanical_ssm.cpp) and its O(eps) parts (mechanical_parametric.cpp), and their helpers.
#pragma once

#include <ssmkit/ssm/mechanical_ssm.hpp>

#include <ssmkit/core/blas.hpp>
#include <ssmkit/core/error.hpp>
#include <ssmkit/core/lanes.hpp>
#include <ssmkit/core/timing.hpp>

#include "bordered_solver.hpp"
#include "shifted_operator.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <complex>
#include <functional>
#include <optional>
#include <span>
#include <string>
#include <vector>

namespace ssmkit::ssm::detail {

using cd = std::complex<double>;

inline constexpr double kMb = 1024.0 * 1024.0;

inline std::string multi_index_text(std::span<const int> m) {
  std::string s = "(";
  for (std::size_t j = 0; j < m.size(); ++j) {
    if (j) s += ',';
    s += std::to_string(m[j]);
  }
  return s + ")";
}


/// Indices of items grouped by (kept set J, shift): items h and g share a group when their J are
/// equal and |shift_h - shift_g| <= 1e-13 max(floor, |shift_g|). One factorisation and one block
/// solve serve a group. Item needs members `shift` and `J`.
template <class Item>
std::vector<std::vector<std::size_t>> group_by_shift(const std::vector<Item>& items, double floor = 0) {
  std::vector<std::vector<std::size_t>> groups;
  std::vector<bool> done(items.size(), false);
  for (std::size_t g = 0; g < items.size(); ++g) {
    if (done[g]) continue;
    std::vector<std::size_t> group;
    for (std::size_t h = g; h < items.size(); ++h)
      if (!done[h] && items[h].J == items[g].J &&
          std::abs(items[h].shift - items[g].shift) <= 1e-13 * std::max(floor, std::abs(items[g].shift))) {
        group.push_back(h);
        done[h] = true;
      }
    groups.push_back(std::move(group));
  }
  return groups;
}

}  // namespace ssmkit::ssm::detail

namespace ssmkit::ssm {

// The builder's state (mechanical_ssm.cpp documents the recursion).
struct MechanicalSsmBuilder::Impl {
  using cd = detail::cd;
  const MechanicalSystem& sys;
  const MechanicalSpectrum& spectrum;
  std::vector<int> master, conj;
  Eigen::VectorXcd lambda;
  Eigen::MatrixXcd phi;
  MechanicalSsmOptions options;
  Eigen::SparseMatrix<double> C;
  std::optional<detail::ShiftedOperator> op;
  std::optional<detail::BorderedSolver> bordered;

  Impl(const MechanicalSystem& s, const MechanicalSpectrum& sp, std::vector<int> m, MechanicalSsmOptions o)
      : sys(s), spectrum(sp), master(std::move(m)), options(std::move(o)) {}

  void progress(const std::string& line) const {
    if (options.progress) options.progress(line);
  }

  /// The master directions kept in R at shift s.
  std::vector<int> kept(cd s) const {
    std::vector<int> J;
    for (int j = 0; j < static_cast<int>(master.size()); ++j)
      if (options.style == ParametrizationStyle::graph ||
          std::abs(s - lambda(j)) <= options.normal_form_tolerance * std::abs(lambda(j)))
        J.push_back(j);
    return J;
  }

  BlasInfo blas = blas_info();
  bool blas_warned = false, mumps_lane_said = false;
  bool analysed_real = false, analysed_complex = false;  // a shift of that arithmetic was factorised (analysis made)

  /// The lanes lanes_for() starts from, before the memory budget: threads, at most one per
  /// group, one with MUMPS or a BLAS unsafe for concurrent calls (plan_lanes). No side effects.
  int planned_lanes(int groups) const {
    return plan_lanes(groups, {.threads = options.threads,
                               .serialised_backend = options.solver.backend == FactorizationBackend::mumps,
                               .concurrent_blas = blas.concurrent_calls_safe})
        .lanes;
  }

  /// Lanes for an order with `groups` independent shifts: options.threads (0: the hardware's
  /// threads), at most one per group, and no more than the memory budget holds when every lane
  /// keeps one factor of the largest size seen so far next to the coefficients (plan_lanes).
  int lanes_for(int groups, double coefficients_mb) {
    const auto chosen = op->solver().auto_choice(true);
    const bool mumps = options.solver.backend == FactorizationBackend::mumps ||
                       (chosen && chosen->backend == FactorizationBackend::mumps);
    const double factor_mb = op->stats().largest_factor_mb;
    const LanePlan plan = plan_lanes(groups, {.threads = options.threads,
                                              .serialised_backend = mumps,
                                              .concurrent_blas = blas.concurrent_calls_safe,
                                              .memory_mb = options.memory_budget_mb - coefficients_mb,
                                              .lane_mb = factor_mb});
    switch (plan.limit) {
      case LanePlan::Limit::backend:
        // MUMPS calls are serialised process-wide (MPI_THREAD_SERIALIZED, core/src/mpi_session.hpp):
        // more lanes would only wait for each other and hold more factors.
        if (!mumps_lane_said)
          progress("1 thread: the MUMPS backend factorises one shift at a time (its calls are serialised)");
        mumps_lane_said = true;
        break;
      case LanePlan::Limit::blas:
        if (!blas_warned)
          progress(fmt::format("1 thread: {} is not safe for concurrent calls (install the reference BLAS or a threaded "
                               "OpenBLAS to factorise shifts concurrently)",
                               blas.name));
        blas_warned = true;
        break;
      case LanePlan::Limit::memory:
        progress(fmt::format("{} threads instead of {}: each holds a factor of about {:.0f} MB and the memory budget is "
                             "{:.0f} MB (MechanicalSsmOptions.memory_budget_mb)",
                             plan.lanes, plan.wanted, factor_mb, options.memory_budget_mb));
        break;
      case LanePlan::Limit::none:
        break;
    }
    if (op->lanes() < plan.lanes) op->set_lanes(plan.lanes);
    return plan.lanes;
  }

  /// One bordered solve per group of `items` (shift, kept set J, right-hand sides b and c; see
  /// group_by_shift) on `lanes` threads, each group's factor dropped after it; the results in
  /// group order, so the coefficients do not depend on the lane count. The groups must be
  /// independent (their right-hand sides from lower orders only). `what(item)` names a solve in
  /// its errors. The symbolic analysis of each arithmetic is made from the first matrix
  /// factorised in it, and UMFPACK's analysis reads the values: so the first real and the first
  /// complex shift run alone, first, as they do on one thread, and the analysis (with it every
  /// coefficient) does not depend on which thread would have won the race.
  template <class Item>
  std::vector<detail::BorderedSolver::Result> solve_groups(const std::vector<Item>& items,
                                                           const std::vector<std::vector<std::size_t>>& groups, int lanes,
                                                           const std::function<std::string(const Item&)>& what) {
    std::vector<detail::BorderedSolver::Result> results(groups.size());
    std::vector<bool> serial_first(groups.size(), false);
    for (std::size_t g = 0; g < groups.size(); ++g) {
      bool& analysed = items[groups[g].front()].shift.imag() == 0 ? analysed_real : analysed_complex;
      if (!analysed) serial_first[g] = analysed = true;
    }
    const Eigen::Index n = sys.dof();
    run_on_lanes(lanes, groups.size(), serial_first, [&](std::size_t g, int lane) {
      const std::vector<std::size_t>& group = groups[g];
      const Item& first = items[group.front()];
      const auto kJ = static_cast<Eigen::Index>(first.J.size()), width = static_cast<Eigen::Index>(group.size());
      Eigen::MatrixXcd B(n, width), Cb(kJ, width);
      for (std::size_t a = 0; a < group.size(); ++a) {
        B.col(static_cast<Eigen::Index>(a)) = items[group[a]].b;
        Cb.col(static_cast<Eigen::Index>(a)) = items[group[a]].c;
      }
      results[g] = bordered->solve(first.shift, first.J, B, Cb, what(first), lane, options.block_solves);
      op->lane(lane).clear();  // each shift serves one group; keep only the symbolic analyses
    });
    return results;
  }

  double bytes_per_index() const {
    const double composer = sys.force ? static_cast<double>(sys.force->make_composer()->bytes_per_index()) : 0.0;
    return 2.0 * static_cast<double>(sys.dof()) * sizeof(cd) + composer;
  }
};

}  // namespace ssmkit::ssm
