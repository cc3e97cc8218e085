// What the large-scale SSM builder (mechanical_ssm_builder.hpp) computes: the autonomous SSM
// x = W(p), x' = V(p), p' = R(p) as coefficient tables over a graded multi-index set, with what
// each order cost and how accurately it was solved, and the memory estimate made before it starts.
#pragma once

#include <ssmkit/core/mechanical_operator.hpp>
#include <ssmkit/core/mechanical_system.hpp>
#include <ssmkit/core/multi_index_set.hpp>
#include <ssmkit/core/shifted_solver.hpp>
#include <ssmkit/ssm/spectrum.hpp>
#include <ssmkit/ssm/ssm_expansion.hpp>

#include <Eigen/Core>

#include <algorithm>
#include <complex>
#include <vector>

namespace ssmkit::ssm {

/// The cost and accuracy of one order of the expansion.
struct OrderStatistics {
  int order = 0;
  long coefficients = 0;          ///< multi-indices of this order
  long solved = 0;                ///< of them solved (the others are conjugates)
  long shifts = 0;                ///< distinct shifts L (up to conjugation)
  long factorizations = 0, solves = 0, rhs_columns = 0;
  double factor_seconds = 0, solve_seconds = 0, nonlinearity_seconds = 0, seconds = 0;
  double max_backward_error = 0;  ///< worst bordered-solve backward error after refinement
  int refinement_steps = 0;       ///< most refinement steps one solve needed
  double memory_mb = 0;           ///< coefficients + composer data held after the order
  int threads = 1;                ///< lanes that factorised and solved this order's shifts concurrently
  /// Evaluations of a black-box force (NonlinearForce::evaluation_count) made by this order's
  /// compositions; -1 for a force that does not count them (a built composer).
  long force_calls = -1;
  /// seconds / (factor_seconds + solve_seconds): how close the order is to its (serial) physical
  /// limit. factor_seconds and solve_seconds add up the work of every thread, so with several
  /// threads the ratio can fall below 1 (to about 1 / threads).
  [[nodiscard]] double overhead_ratio() const;
};

/// One bordered solve's worst outcome, kept for the report.
struct ShiftReport {
  std::complex<double> shift;
  std::vector<int> multi_index;
  std::vector<int> kept;          ///< master directions in R
  double backward_error = 0;
  double schur_rcond = 1;         ///< reciprocal condition of the border's Schur complement (1 without border)
};

/// What compute() will hold at its peak, known before it starts (MechanicalSsmBuilder::
/// memory_estimate): the coefficients and composer data to options.order, and one shifted
/// factor per lane, its size measured by one numeric factorisation at a representative shift.
struct SsmMemoryEstimate {
  double coefficients_mb = 0;  ///< MechanicalSsmBuilder::estimated_memory_mb()
  double workspace_mb = 0;     ///< right-hand sides and solves of the widest order: twice its coefficients' w_m, u_m
  double factor_mb = 0;        ///< one factor (L + U values and indices, and the matrix kept for the solve checks)
  /// What one factorisation holds while it runs (factor + the backend's working memory,
  /// SparseFactorization::peak_megabytes, + the shifted matrix it is given;
  /// ShiftedSolverStats::largest_factorization_peak_mb): >= factor_mb.
  double factorization_peak_mb = 0;
  int lanes = 1;               ///< factors held at once: the threads compute() plans (threads, shifts per order, backend, BLAS)
  [[nodiscard]] double total_mb() const {
    return coefficients_mb + workspace_mb + lanes * std::max(factor_mb, factorization_peak_mb);
  }
};

class MechanicalSsmBuilder;

class MechanicalSsm {
 public:
  [[nodiscard]] Eigen::Index dof() const { return n_; }
  [[nodiscard]] int dimension() const { return d_; }
  [[nodiscard]] int order() const { return order_; }
  [[nodiscard]] ParametrizationStyle style() const { return style_; }
  [[nodiscard]] const MultiIndexSet& index_set() const { return set_; }
  [[nodiscard]] const Eigen::VectorXcd& master_eigenvalues() const { return lambda_; }
  [[nodiscard]] const Eigen::MatrixXcd& master_vectors() const { return phi_; }  ///< N x d, phi_j
  [[nodiscard]] const std::vector<int>& master_indices() const { return master_; }  ///< into the spectrum
  /// conj_[j]: the master coordinate conjugate to j (j itself for a real eigenvalue).
  [[nodiscard]] const std::vector<int>& conjugate_coordinate() const { return conj_; }
  [[nodiscard]] const Eigen::MatrixXcd& displacement() const { return w_; }  ///< N x |set|, w_m
  [[nodiscard]] const Eigen::MatrixXcd& velocity() const { return u_; }      ///< N x |set|, u_m
  [[nodiscard]] const Eigen::MatrixXcd& reduced() const { return R_; }       ///< d x |set|, R_m
  [[nodiscard]] const std::vector<OrderStatistics>& statistics() const { return stats_; }
  [[nodiscard]] const ResonanceReport& resonance() const { return resonance_; }
  [[nodiscard]] const std::vector<ShiftReport>& worst_solves() const { return worst_; }
  [[nodiscard]] int spectral_quotient() const { return spectral_quotient_; }
  [[nodiscard]] double quotient_ratio() const { return quotient_ratio_; }

  /// p^m for every multi-index of order <= max_order (0: all), others 0.
  [[nodiscard]] Eigen::VectorXcd monomials(const Eigen::VectorXcd& p, int max_order = 0) const;
  /// W(p), V(p) and R(p) truncated at max_order (0: the whole expansion). Real for conjugate p.
  [[nodiscard]] Eigen::VectorXcd displacement_at(const Eigen::VectorXcd& p, int max_order = 0) const;
  [[nodiscard]] Eigen::VectorXcd velocity_at(const Eigen::VectorXcd& p, int max_order = 0) const;
  [[nodiscard]] Eigen::VectorXcd reduced_at(const Eigen::VectorXcd& p, int max_order = 0) const;
  /// Relative invariance residual of the truncation at max_order at p, on the full model:
  ///   max(||K^{-1} (M DV R + C V + K W + f(W))|| / ||W||,  ||DW R - V|| / ||V||),
  /// the force residual as the static displacement it would cause, relative to the displacement
  /// (force norms are no scale: slaved membrane DOF sit in a static balance K W + f ~ 0 thousands
  /// of times above the dynamic forces), with f the system's own force (not a Taylor expansion).
  /// `solver` is a ShiftedSolver of this system (MechanicalSsmBuilder::solver()); K is its s = 0.
  [[nodiscard]] double invariance_residual(const MechanicalSystem& system, ShiftedSolver& solver, const Eigen::VectorXcd& p,
                                           int max_order = 0) const;
  /// The same through the builder's operator: in strain form K x = B^T (B x), C v = alpha M v +
  /// beta K v and K^{-1} by the augmented solve, so its floor is ~ eps sqrt(cond K), not eps cond(K).
  [[nodiscard]] double invariance_residual(MechanicalSsmBuilder& builder, const Eigen::VectorXcd& p, int max_order = 0) const;

 private:
  friend class MechanicalSsmBuilder;
  [[nodiscard]] double residual_with(const MechanicalSystem& system, const Eigen::VectorXcd& p, int max_order,
                                     const MechanicalOperator& linear, ShiftedSolver& solver) const;
  Eigen::Index n_ = 0;
  int d_ = 0, order_ = 0;
  ParametrizationStyle style_ = ParametrizationStyle::normal_form;
  MultiIndexSet set_{1, 0};
  Eigen::VectorXcd lambda_;
  Eigen::MatrixXcd phi_;
  std::vector<int> master_, conj_;
  Eigen::MatrixXcd w_, u_, R_;
  std::vector<OrderStatistics> stats_;
  ResonanceReport resonance_;
  std::vector<ShiftReport> worst_;
  int spectral_quotient_ = 0;
  double quotient_ratio_ = 0;
};

}  // namespace ssmkit::ssm
