// First-order control-affine systems (paper eq. FOM; docs/ARCHITECTURE.md, Systems):
//   B z' = A z + F(z) + sum_i f_i(z) u_i,    y = H z,
// with F a polynomial of degree >= 2 and the input fields f_i polynomials of any degree
// (degree 0: a constant actuator vector). Dense matrices: this is the small-system path.
#pragma once

#include <ssmkit/ssm/polynomial_field.hpp>

#include <Eigen/Core>

#include <vector>

namespace ssmkit::ssm {

struct FirstOrderSystem {
  Eigen::MatrixXd B;                   ///< N x N, invertible; empty (0 x 0) = identity
  Eigen::MatrixXd A;                   ///< N x N linear part
  PolynomialField F;                   ///< R^N -> R^N, every term of degree >= 2; default = zero
  std::vector<PolynomialField> inputs; ///< f_i: R^N -> R^N, one per input u_i
  Eigen::MatrixXd H;                   ///< o x N output matrix

  [[nodiscard]] int dimension() const { return static_cast<int>(A.rows()); }
  [[nodiscard]] int input_count() const { return static_cast<int>(inputs.size()); }
  [[nodiscard]] int output_count() const { return static_cast<int>(H.rows()); }
  /// B, or the identity when B is empty.
  [[nodiscard]] Eigen::MatrixXd mass() const;
  [[nodiscard]] bool has_nonlinearity() const { return !F.empty(); }

  /// Every violation in one ssmkit::Error: square A with N >= 1, B N x N (or empty) and
  /// invertible, all entries finite, F and f_i fields R^N -> R^N, F without terms of degree
  /// < 2 (those belong in A), H with N columns.
  void validate() const;

  /// A z + F(z) + sum_i f_i(z) u_i (the right-hand side of B z' = ...). u has input_count() entries.
  [[nodiscard]] Eigen::VectorXd rhs(const Eigen::VectorXd& z, const Eigen::VectorXd& u) const;
  [[nodiscard]] Eigen::VectorXd output(const Eigen::VectorXd& z) const { return H * z; }
};

}  // namespace ssmkit::ssm
