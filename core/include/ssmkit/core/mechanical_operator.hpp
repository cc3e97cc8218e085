// The linear part of a mechanical system M x'' + C x' + K x (docs/ARCHITECTURE.md, Systems), as
// products and shifted solves, in one of two forms:
//  - assembled: K, C, M as given;
//  - strain form (StrainForm: K = B^T B, C = alpha M + beta K): K x = B^T (B x) and
//    C v = alpha M v + beta B^T (B v), never through the assembled K, whose own rounding moves the
//    slow (bending) modes by eps cond(K); and L(s) = K + s C + s^2 M solved by the augmented system
//        [ -g I      B      ] [e]   [          0           ]
//        [  B^T   (mu/g) M  ] [w] = [ b / (g (1 + beta s)) ],   mu = (alpha s + s^2) / (1 + beta s),
//    whose Schur complement of -g I is (K + mu M) / g: one ShiftedSolver of K_aug + t C_aug with
//    t = mu / g, backward stable for B itself (the slow components lose eps sqrt(cond K)). g =
//    |lambda_ref| sqrt(max diag M) puts the strain block on the scale of the slow modes' B w.
// Every consumer of the linear part uses it: the time integrator's right-hand side
// (integrate(MechanicalOde)), the SSM's shifted solves and invariance residuals. The matrices
// are referenced, not copied; they must outlive the operator. Products are const and may run on
// several threads; linear_force_negated uses a workspace (one thread).
#pragma once

#include <ssmkit/core/mechanical_system.hpp>
#include <ssmkit/core/shifted_solver.hpp>

#include <Eigen/Core>
#include <Eigen/SparseCore>

#include <complex>
#include <memory>

namespace ssmkit {

/// y = A x for a real sparse A and a complex block x (real and imaginary parts apart).
inline Eigen::MatrixXcd multiply(const Eigen::SparseMatrix<double>& A, const Eigen::MatrixXcd& x) {
  Eigen::MatrixXcd y(A.rows(), x.cols());
  y.real() = A * x.real();
  y.imag() = A * x.imag();
  return y;
}

struct MechanicalOperatorOptions {
  /// linear_force_negated sums every row in compensated (twice-working-precision) arithmetic,
  /// about 3x the flops of a plain product (MechanicalOde::compensated_linear_force says why).
  bool compensated = false;
  /// Allow magnitude() (|K|, |C|, |M|, strain form |B|, |B|^T, |M|, applied from the matrices
  /// themselves: no copies kept).
  bool magnitudes = false;
  /// A typical eigenvalue of the system (the slowest master mode's), rad/s: scales the strain
  /// block of the augmented solve, g = |lambda_ref| sqrt(max diag M) (g = 1 when that is 0 or
  /// not finite). Unused in the assembled form.
  std::complex<double> reference_eigenvalue = 0;
};

class MechanicalOperator {
 public:
  /// Strain form when strain.enabled(), assembled otherwise. C may be 0 x 0 (zero). Throws
  /// ssmkit::Error when the sizes do not match (K = B^T B itself is check_strain_form's).
  MechanicalOperator(const Eigen::SparseMatrix<double>& M, const Eigen::SparseMatrix<double>& C,
                     const Eigen::SparseMatrix<double>& K, const StrainForm& strain = {},
                     MechanicalOperatorOptions options = {});
  /// The system's M, C, K and its strain form when it has one.
  explicit MechanicalOperator(const MechanicalSystem& system, MechanicalOperatorOptions options = {});
  ~MechanicalOperator();
  MechanicalOperator(MechanicalOperator&&) noexcept;
  MechanicalOperator& operator=(MechanicalOperator&&) noexcept;

  [[nodiscard]] bool strain_form() const;
  [[nodiscard]] Eigen::Index size() const;

  /// K x, C x (complex blocks: real and imaginary parts apart).
  [[nodiscard]] Eigen::MatrixXcd stiffness(const Eigen::MatrixXcd& x) const;
  [[nodiscard]] Eigen::MatrixXcd damping(const Eigen::MatrixXcd& x) const;
  [[nodiscard]] Eigen::VectorXd stiffness(const Eigen::VectorXd& x) const;
  [[nodiscard]] Eigen::VectorXd damping(const Eigen::VectorXd& v) const;
  /// L(s) x = (K + s C + s^2 M) x (strain form: (1 + beta s) K x + (alpha s + s^2) M x).
  [[nodiscard]] Eigen::MatrixXcd shifted(std::complex<double> s, const Eigen::MatrixXcd& x) const;
  /// A componentwise bound of the rounding in shifted(s, x) for ax = |x|: |K| ax + |s| |C| ax +
  /// |s|^2 |M| ax (strain form: |1 + beta s| |B|^T |B| ax + |alpha s + s^2| |M| ax). Needs
  /// MechanicalOperatorOptions::magnitudes (throws ssmkit::Error otherwise).
  [[nodiscard]] Eigen::MatrixXd magnitude(std::complex<double> s, const Eigen::MatrixXd& ax) const;
  /// M a + C v + K x, each product apart and summed in that order (invariance residuals).
  [[nodiscard]] Eigen::VectorXd inertia_damping_stiffness(const Eigen::VectorXd& x, const Eigen::VectorXd& v,
                                                          const Eigen::VectorXd& a) const;
  /// r = -(K x + C v) for z = [x; v] (2N entries, r N): the time integrator's linear force, in
  /// strain form in one pass, -(B^T (B (x + beta v)) + (alpha M) v); compensated when the options
  /// say so. Uses a workspace: not for concurrent calls.
  void linear_force_negated(const Eigen::Ref<const Eigen::VectorXd>& z, Eigen::Ref<Eigen::VectorXd> r);

  /// A ShiftedSolver for solve() and static_solve(): of K, C, M (assembled), or of the augmented
  /// pencil above (strain form; size rows(B) + N, UMFPACK's unsymmetric strategy, UMFPACK unless
  /// options.backend is mumps: the augmented matrix is indefinite).
  [[nodiscard]] ShiftedSolver shifted_solver(ShiftedSolverOptions options) const;
  /// The shift the solver sees for s: s itself, or t = mu / g of the augmented strain form.
  [[nodiscard]] std::complex<double> solver_shift(std::complex<double> s) const;
  /// L(s)^{-1} b through `solver` (shifted_solver() or a sibling of it). Throws ssmkit::Error in
  /// strain form at 1 + beta s = 0.
  [[nodiscard]] Eigen::MatrixXcd solve(ShiftedSolver& solver, std::complex<double> s, const Eigen::MatrixXcd& b) const;
  /// K^{-1} b for real b (s = 0, real arithmetic) through `solver` as above.
  [[nodiscard]] Eigen::VectorXd static_solve(ShiftedSolver& solver, const Eigen::VectorXd& b) const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace ssmkit
