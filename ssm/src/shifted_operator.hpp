// Private: L(s) = K + s C + s^2 M of the large-scale SSM (mechanical_ssm.hpp) as the bordered
// solver needs it: core's MechanicalOperator (its products L(s) w, C w, K w, the componentwise
// bound |L(s)| |w| for backward errors, and its solves, assembled or through the augmented strain
// system, mechanical_operator.hpp) with one ShiftedSolver and its sibling lanes for threads.
#pragma once

#include <ssmkit/core/mechanical_operator.hpp>
#include <ssmkit/core/shifted_solver.hpp>
#include <ssmkit/core/timing.hpp>

#include <Eigen/Core>
#include <Eigen/SparseCore>

#include <algorithm>
#include <complex>
#include <optional>
#include <utility>
#include <vector>

namespace ssmkit::ssm::detail {

using ssmkit::multiply;

class ShiftedOperator {
 public:
  /// Assembled when strain is disabled, strain form otherwise; lambda_ref a typical eigenvalue
  /// (the slowest master: MechanicalOperatorOptions::reference_eigenvalue). The matrices are
  /// referenced, not copied: they must outlive the operator.
  ShiftedOperator(const Eigen::SparseMatrix<double>& K, const Eigen::SparseMatrix<double>& C,
                  const Eigen::SparseMatrix<double>& M, const StrainForm& strain, std::complex<double> lambda_ref,
                  const ShiftedSolverOptions& options)
      : op_(M, C, K, strain, {.magnitudes = true, .reference_eigenvalue = lambda_ref}) {
    solver_.emplace(op_.shifted_solver(options));
  }

  [[nodiscard]] const MechanicalOperator& mechanical() const { return op_; }
  [[nodiscard]] bool strain_form() const { return op_.strain_form(); }
  [[nodiscard]] Eigen::Index size() const { return op_.size(); }
  [[nodiscard]] ShiftedSolver& solver() { return *solver_; }
  [[nodiscard]] const ShiftedSolver& solver() const { return *solver_; }

  /// Lanes: lane 0 is solver(), lanes 1.. its siblings (ShiftedSolver::sibling), so that
  /// solves at different shifts may run on different threads, one lane per thread.
  void set_lanes(int count) {
    while (static_cast<int>(siblings_.size()) + 1 < count) siblings_.push_back(solver_->sibling());
    while (static_cast<int>(siblings_.size()) + 1 > std::max(count, 1)) siblings_.pop_back();
  }
  [[nodiscard]] int lanes() const { return 1 + static_cast<int>(siblings_.size()); }
  [[nodiscard]] ShiftedSolver& lane(int i) { return i == 0 ? *solver_ : siblings_[static_cast<std::size_t>(i - 1)]; }
  /// The statistics of every lane added up (seconds are summed over lanes: work, not wall time).
  [[nodiscard]] ShiftedSolverStats stats() const {
    ShiftedSolverStats t = solver_->stats();
    for (const ShiftedSolver& s : siblings_) t += s.stats();
    return t;
  }
  /// The per-shift records of every lane, lane 0 first (ShiftedSolver::accuracies). In strain
  /// form a record's shift is the augmented solver's t = mu / g (solver_shift), not s.
  [[nodiscard]] std::vector<ShiftAccuracy> records() const {
    std::vector<ShiftAccuracy> all = solver_->accuracies();
    for (const ShiftedSolver& s : siblings_) all.insert(all.end(), s.accuracies().begin(), s.accuracies().end());
    return all;
  }
  /// Factorises L(s) on the lane now (no-op when it holds the factor).
  void factor(std::complex<double> s, int lane_index) { lane(lane_index).factor(solver_shift(s)); }
  /// Drops lane's cached factor of s (or conj s), if it holds one.
  void release(std::complex<double> s, int lane_index) { lane(lane_index).release(solver_shift(s)); }
  /// Drops the cached factors of every lane.
  void clear() {
    solver_->clear();
    for (ShiftedSolver& s : siblings_) s.clear();
  }

  [[nodiscard]] Eigen::MatrixXcd stiffness(const Eigen::MatrixXcd& x) const { return op_.stiffness(x); }
  [[nodiscard]] Eigen::MatrixXcd damping(const Eigen::MatrixXcd& x) const { return op_.damping(x); }
  /// L(s) x.
  [[nodiscard]] Eigen::MatrixXcd apply(std::complex<double> s, const Eigen::MatrixXcd& x) const { return op_.shifted(s, x); }
  /// A componentwise bound of the rounding in L(s) x (MechanicalOperator::magnitude).
  [[nodiscard]] Eigen::MatrixXd magnitude(std::complex<double> s, const Eigen::MatrixXd& ax) const { return op_.magnitude(s, ax); }
  /// L(s)^{-1} b, through the given lane.
  [[nodiscard]] Eigen::MatrixXcd solve(std::complex<double> s, const Eigen::MatrixXcd& b, int lane_index = 0) {
    return op_.solve(lane(lane_index), s, b);
  }

  /// Seconds of one numeric factorisation of L(s) (the matrix formed as the solves form it),
  /// on a fresh sibling solver that shares the symbolic analysis: the unit of the
  /// physical-limit line (bench). The factor is dropped.
  [[nodiscard]] double factorisation_seconds(std::complex<double> s) const {
    ShiftedSolver probe = solver_->sibling();
    const std::complex<double> t = solver_shift(s);
    probe.factor(t);  // a first factor: the analysis if nobody made it yet
    probe.clear();
    const auto t0 = Clock::now();
    probe.factor(t);
    return seconds_since(t0);
  }

  /// One factorisation at s on a fresh sibling: the MB its factor holds and the MB it held
  /// while it ran (ShiftedSolverStats::largest_factor_mb, largest_factorization_peak_mb).
  [[nodiscard]] std::pair<double, double> factor_megabytes(std::complex<double> s) const {
    ShiftedSolver probe = solver_->sibling();
    probe.factor(solver_shift(s));
    return {probe.stats().largest_factor_mb, probe.stats().largest_factorization_peak_mb};
  }

  /// The shift the solver sees for s: s itself, or t = mu / g of the augmented strain form.
  [[nodiscard]] std::complex<double> solver_shift(std::complex<double> s) const { return op_.solver_shift(s); }

  /// K^{-1} b for real b (s = 0: real arithmetic), through lane 0.
  [[nodiscard]] Eigen::VectorXd static_solve(const Eigen::VectorXd& b) { return op_.static_solve(*solver_, b); }

 private:
  MechanicalOperator op_;
  std::optional<ShiftedSolver> solver_;
  std::vector<ShiftedSolver> siblings_;
};

}  // namespace ssmkit::ssm::detail
