// Private: the sparse bordered N x N cohomological solve of second-order systems behind the
// order recursion (order_recursion.hpp): each group of equal (s, J) is one bordered block solve
// (bordered_solver.hpp) through one factorisation of K + s C + s^2 M on its lane's sibling
// ShiftedSolver, the factor dropped after it. The lanes follow MechanicalSsmOptions.threads, the
// backend, the BLAS and the memory budget (core's plan_lanes).
#pragma once

#include <ssmkit/core/blas.hpp>
#include <ssmkit/core/lanes.hpp>
#include <ssmkit/ssm/mechanical_ssm_options.hpp>

#include "bordered_solver.hpp"
#include "order_recursion.hpp"
#include "shifted_operator.hpp"

#include <fmt/format.h>

#include <span>
#include <string>

namespace ssmkit::ssm::detail {

class SparseCohomologicalSolver final : public CohomologicalSolver {
 public:
  /// op, bordered and options are referenced and must outlive the solver.
  SparseCohomologicalSolver(ShiftedOperator& op, BorderedSolver& bordered, const MechanicalSsmOptions& options)
      : op_(op), bordered_(bordered), options_(options) {}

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

  CohomologicalSolution solve(std::span<const Equation* const> group, const std::string& what, int lane) override {
    const Equation& first = *group.front();
    const Eigen::Index n = first.b.size();
    const auto kJ = static_cast<Eigen::Index>(first.J.size()), width = static_cast<Eigen::Index>(group.size());
    Eigen::MatrixXcd B(n, width), Cb(kJ, width);
    for (Eigen::Index a = 0; a < width; ++a) {
      B.col(a) = group[static_cast<std::size_t>(a)]->b;
      Cb.col(a) = group[static_cast<std::size_t>(a)]->c;
    }
    BorderedSolver::Result r = bordered_.solve(first.shift, first.J, B, Cb, what, lane, options_.block_solves);
    op_.lane(lane).clear();  // each shift serves one group; keep only the symbolic analyses
    return {std::move(r.w), std::move(r.r), r.backward_error, r.steps, r.schur_rcond};
  }

 private:
  void progress(const std::string& line) const {
    if (options_.progress) options_.progress(line);
  }

  ShiftedOperator& op_;
  BorderedSolver& bordered_;
  const MechanicalSsmOptions& options_;
  BlasInfo blas_ = blas_info();
  bool blas_warned_ = false, mumps_lane_said_ = false;
  bool analysed_real_ = false, analysed_complex_ = false;  // a shift of that arithmetic was factorised (analysis made)
};

}  // namespace ssmkit::ssm::detail
