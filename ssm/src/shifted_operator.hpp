// Private: L(s) = K + s C + s^2 M of the large-scale SSM (mechanical_ssm.hpp) as the bordered
// solver needs it: products L(s) w, C w, K w, a componentwise bound |L(s)| |w| for backward
// errors, and solves L(s) w = b. Two forms:
//  - assembled: K, C, M as given, solves through one ShiftedSolver of them;
//  - strain form (K = B^T B, C = alpha M + beta K): products as B^T (B w), and
//        L(s) w = b   <=>   [ -g I      B      ] [e]   [          0           ]
//                           [  B^T   (mu/g) M  ] [w] = [ b / (g (1 + beta s)) ],   mu = (alpha s + s^2) / (1 + beta s)
//    (e = B w / g: the strains, the Schur complement of -g I is (K + mu M) / g). The augmented
//    matrix is symmetric in B, so its LU (complex UMFPACK; one ShiftedSolver of
//    K_aug + t C_aug with t = mu / g: one symbolic analysis for every shift, conj(s) gives conj(t))
//    is backward stable for B itself: the slow (bending) components lose ~ eps cond(B) =
//    eps sqrt(cond K), where any factor of the assembled K (cond ~ N^4 on a beam, 1e18 at 1e5
//    DOF) loses eps cond(K), all of them. g = |lambda_ref| sqrt(max diag M) puts the strain
//    block on the scale of the slow modes' B w (sigma(B) ~ omega sqrt(m)), so the augmented
//    condition stays ~ cond(B) instead of cond(B) sigma_max / g^2 when g is badly off.
#pragma once

#include <ssmkit/core/error.hpp>
#include <ssmkit/core/shifted_solver.hpp>
#include <ssmkit/core/timing.hpp>

#include <Eigen/Core>
#include <Eigen/SparseCore>

#include <algorithm>
#include <cmath>
#include <complex>
#include <optional>
#include <utility>
#include <vector>

namespace ssmkit::ssm::detail {

/// y = A x for a real sparse A and a complex block x.
inline Eigen::MatrixXcd multiply(const Eigen::SparseMatrix<double>& A, const Eigen::MatrixXcd& x) {
  Eigen::MatrixXcd y(A.rows(), x.cols());
  y.real() = A * x.real();
  y.imag() = A * x.imag();
  return y;
}

class ShiftedOperator {
 public:
  /// Assembled form. The matrices are referenced, not copied: they must outlive the operator.
  ShiftedOperator(const Eigen::SparseMatrix<double>& K, const Eigen::SparseMatrix<double>& C,
                  const Eigen::SparseMatrix<double>& M, ShiftedSolverOptions options)
      : K_(&K), C_(&C), M_(&M) {
    absK_ = K.cwiseAbs();
    absC_ = C.cwiseAbs();
    absM_ = M.cwiseAbs();
    solver_.emplace(K, C, M, options);
  }

  /// Strain form: K = B^T B, C = alpha M + beta K; lambda_ref a typical eigenvalue (the slowest
  /// master). B and M are referenced: they must outlive the operator.
  ShiftedOperator(const Eigen::SparseMatrix<double>& B, double alpha, double beta, const Eigen::SparseMatrix<double>& M,
                  std::complex<double> lambda_ref, ShiftedSolverOptions options)
      : M_(&M), B_(&B), alpha_(alpha), beta_(beta), strain_(true) {
    const Eigen::Index n = M.rows(), r = B.rows();
    absM_ = M.cwiseAbs();
    absB_ = B.cwiseAbs();
    absBt_ = absB_.transpose();
    Bt_ = B.transpose();
    const double mmax = M.diagonal().cwiseAbs().maxCoeff();
    g_ = std::abs(lambda_ref) * std::sqrt(mmax);
    if (!(g_ > 0 && std::isfinite(g_))) g_ = 1;
    std::vector<Eigen::Triplet<double>> k, c;
    k.reserve(static_cast<std::size_t>(r + 2 * B.nonZeros()));
    for (Eigen::Index i = 0; i < r; ++i) k.emplace_back(i, i, -g_);
    for (Eigen::Index j = 0; j < B.outerSize(); ++j)
      for (Eigen::SparseMatrix<double>::InnerIterator it(B, j); it; ++it) {
        k.emplace_back(it.row(), r + it.col(), it.value());
        k.emplace_back(r + it.col(), it.row(), it.value());
      }
    for (Eigen::Index j = 0; j < M.outerSize(); ++j)
      for (Eigen::SparseMatrix<double>::InnerIterator it(M, j); it; ++it) c.emplace_back(r + it.row(), r + it.col(), it.value());
    Eigen::SparseMatrix<double> Ka(r + n, r + n), Ca(r + n, r + n);
    Ka.setFromTriplets(k.begin(), k.end());
    Ca.setFromTriplets(c.begin(), c.end());
    // The augmented matrix is indefinite: CHOLMOD would only fail on it. MUMPS factorises it
    // as it is, symmetric indefinite LDL^T (SYM = 2) with 2x2 pivots.
    if (options.backend != FactorizationBackend::mumps) options.backend = FactorizationBackend::umfpack;
    // UMFPACK's symmetric strategy (its choice for this symmetric pattern) wants diagonal
    // pivots, which here are the small -g and (mu/g) M: delayed pivots fill the factor densely
    // (5 s per factor at 9000 unknowns); the unsymmetric strategy pivots across the blocks.
    options.umfpack_unsymmetric_strategy = true;
    solver_.emplace(std::move(Ka), std::move(Ca), Eigen::SparseMatrix<double>(), options);
  }

  [[nodiscard]] bool strain_form() const { return strain_; }
  [[nodiscard]] Eigen::Index size() const { return M_->rows(); }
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
  /// Drops the cached factors of every lane.
  void clear() {
    solver_->clear();
    for (ShiftedSolver& s : siblings_) s.clear();
  }

  [[nodiscard]] Eigen::MatrixXcd stiffness(const Eigen::MatrixXcd& x) const {
    return strain_ ? multiply(Bt_, multiply(*B_, x)) : multiply(*K_, x);
  }
  [[nodiscard]] Eigen::MatrixXcd damping(const Eigen::MatrixXcd& x) const {
    if (!strain_) return multiply(*C_, x);
    Eigen::MatrixXcd y = Eigen::MatrixXcd::Zero(x.rows(), x.cols());
    if (alpha_ != 0) y += alpha_ * multiply(*M_, x);
    if (beta_ != 0) y += beta_ * stiffness(x);
    return y;
  }
  /// L(s) x.
  [[nodiscard]] Eigen::MatrixXcd apply(std::complex<double> s, const Eigen::MatrixXcd& x) const {
    if (!strain_) return multiply(*K_, x) + s * multiply(*C_, x) + (s * s) * multiply(*M_, x);
    return (1.0 + beta_ * s) * stiffness(x) + (alpha_ * s + s * s) * multiply(*M_, x);
  }
  /// A componentwise bound of the rounding in L(s) x: |K| |x| + |s| |C| |x| + |s|^2 |M| |x|
  /// (strain form: |1 + beta s| |B^T| |B| |x| + |alpha s + s^2| |M| |x|).
  [[nodiscard]] Eigen::MatrixXd magnitude(std::complex<double> s, const Eigen::MatrixXd& ax) const {
    if (!strain_) return absK_ * ax + std::abs(s) * (absC_ * ax) + std::norm(s) * (absM_ * ax);
    const Eigen::MatrixXd bx = absB_ * ax;
    return std::abs(1.0 + beta_ * s) * (absBt_ * bx) + std::abs(alpha_ * s + s * s) * (absM_ * ax);
  }
  /// L(s)^{-1} b, through the given lane.
  [[nodiscard]] Eigen::MatrixXcd solve(std::complex<double> s, const Eigen::MatrixXcd& b, int lane_index = 0) {
    ShiftedSolver& solver = lane(lane_index);
    if (!strain_) return solver.solve(s, b);
    const std::complex<double> denom = 1.0 + beta_ * s;
    require(std::abs(denom) > 0, "strain-form shift 1 + beta s", denom, "nonzero (s = -1/beta is not a shift the strain form can take)");
    const std::complex<double> mu = (alpha_ * s + s * s) / denom;
    const Eigen::Index r = B_->rows(), n = M_->rows();
    Eigen::MatrixXcd rhs = Eigen::MatrixXcd::Zero(r + n, b.cols());
    rhs.bottomRows(n) = b / (g_ * denom);
    return solver.solve(mu / g_, rhs).bottomRows(n);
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
  [[nodiscard]] std::complex<double> solver_shift(std::complex<double> s) const {
    if (!strain_) return s;
    return (alpha_ * s + s * s) / (1.0 + beta_ * s) / g_;
  }

  /// K^{-1} b for real b (s = 0: real arithmetic).
  [[nodiscard]] Eigen::VectorXd static_solve(const Eigen::VectorXd& b) {
    if (!strain_) return solver_->solve(0.0, Eigen::MatrixXd(b));
    const Eigen::Index r = B_->rows(), n = M_->rows();
    Eigen::MatrixXd rhs = Eigen::MatrixXd::Zero(r + n, 1);
    rhs.bottomRows(n) = b / g_;
    return solver_->solve(0.0, rhs).bottomRows(n);
  }

 private:
  const Eigen::SparseMatrix<double>* K_ = nullptr;
  const Eigen::SparseMatrix<double>* C_ = nullptr;
  const Eigen::SparseMatrix<double>* M_ = nullptr;
  const Eigen::SparseMatrix<double>* B_ = nullptr;
  Eigen::SparseMatrix<double> absK_, absC_, absM_, Bt_, absB_, absBt_;
  double alpha_ = 0, beta_ = 0, g_ = 1;
  bool strain_ = false;
  std::optional<ShiftedSolver> solver_;
  std::vector<ShiftedSolver> siblings_;
};

}  // namespace ssmkit::ssm::detail
