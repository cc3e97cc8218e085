// A second-order mechanical system on its free DOF (docs/ARCHITECTURE.md "Systems"):
//     M x'' + C x' + K x + f(x) = B u(t),   y = H x
// with sparse symmetric M (positive definite), C, K, a nonlinear internal force f (may be
// absent: linear model), actuators B (N x m, one column per input) and outputs H (o x N).
#pragma once

#include <ssmkit/core/nonlinear_force.hpp>

#include <Eigen/Core>
#include <Eigen/SparseCore>

#include <memory>
#include <optional>
#include <string>
#include <vector>

namespace ssmkit {

/// K = B^T B and C = alpha M + beta K through the strain operator B (fem's element strain rows,
/// sqrt-weighted strains at the quadrature points). Products and solves through B keep the slow
/// (bending) components to ~ eps sqrt(cond K) instead of eps cond(K): on a cantilever of 10^4
/// DOF the assembled K's rounding already moves the first frequency by 0.27 % (5.15411 against
/// 5.16806 rad/s at 3,334 elements; the two agree to 1e-6 at 1,000). Empty B (0 x 0, the
/// default): the assembled K, C.
struct StrainForm {
  Eigen::SparseMatrix<double> B;  ///< rows >= N, N columns; K = B^T B
  double alpha = 0, beta = 0;     ///< Rayleigh damping C = alpha M + beta K (finite)
  [[nodiscard]] bool enabled() const { return B.rows() > 0; }
};

/// C = alpha M + beta K, known exactly: the modal damping of mode k is then alpha + beta w_k^2
/// without probing C mode by mode (phi^T K phi from the assembled K loses eps lambda_max(K, M)
/// ||phi||^2 to rounding: at 10^5 beam DOF more than w_1^2 itself).
struct RayleighDamping {
  double alpha = 0;  ///< 1/s
  double beta = 0;   ///< s
};

struct MechanicalSystem {
  Eigen::SparseMatrix<double> M, C, K;         ///< N x N
  std::shared_ptr<const NonlinearForce> force;  ///< f(x); null for a linear model
  Eigen::MatrixXd actuators;                    ///< N x m input matrix B
  Eigen::SparseMatrix<double> outputs;          ///< o x N output matrix H
  std::vector<std::string> actuator_names;      ///< m labels (may be empty)
  std::vector<std::string> output_names;        ///< o labels (may be empty)
  /// K = B^T B and C = alpha M + beta K through the model's strain operator, when it has one
  /// (fem's builders fill it for elements that provide B; disabled otherwise). Every stage that
  /// takes a whole system (spectrum_for_order, the study, MechanicalOde::of) computes with it.
  StrainForm strain;
  /// C = alpha M + beta K exactly (fem's builders and user models with Rayleigh damping); none
  /// for C given as a matrix or zero.
  std::optional<RayleighDamping> rayleigh;
  /// A typical displacement amplitude of the structure (units of x, >= 0; 0: unknown): a built
  /// model's thickness, a user's model.amplitude_scale. It bounds searches that have no other
  /// scale (the trusted domain of an SSM whose normal form gives no ratio-test radius).
  double amplitude_scale = 0;

  Eigen::Index dof() const { return M.rows(); }
  /// Throws ssmkit::Error on empty/non-square/mismatched matrices, non-finite entries, asymmetric
  /// M or K (ssmkit::is_symmetric, symmetry.hpp), a force of the wrong size, label counts that do
  /// not match, a strain operator without N columns, non-finite Rayleigh coefficients or a negative
  /// amplitude_scale (K = B^T B itself is checked where the strain form is used: check_strain_form).
  void validate() const;
};

/// Throws ssmkit::Error (field `where`) unless B has N columns and >= N rows, alpha and beta are
/// finite, K = B^T B and C = alpha M + beta K entrywise to 1e-10 of the largest entry's magnitude
/// (assembly sums a few element products per entry, ~1e-15 relative). C may be 0 x 0 (zero).
void check_strain_form(const Eigen::SparseMatrix<double>& M, const Eigen::SparseMatrix<double>& C,
                       const Eigen::SparseMatrix<double>& K, const StrainForm& strain, const std::string& where);

}  // namespace ssmkit
