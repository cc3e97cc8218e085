// A second-order mechanical system on its free DOF (DESIGN.md "Systems"):
//     M x'' + C x' + K x + f(x) = B u(t),   y = H x
// with sparse symmetric M (positive definite), C, K, a nonlinear internal force f (may be
// absent: linear model), actuators B (N x m, one column per input) and outputs H (o x N).
#pragma once

#include <ssmkit/core/nonlinear_force.hpp>

#include <Eigen/Core>
#include <Eigen/SparseCore>

#include <memory>
#include <string>
#include <vector>

namespace ssmkit {

struct MechanicalSystem {
  Eigen::SparseMatrix<double> M, C, K;         ///< N x N
  std::shared_ptr<const NonlinearForce> force;  ///< f(x); null for a linear model
  Eigen::MatrixXd actuators;                    ///< N x m input matrix B
  Eigen::SparseMatrix<double> outputs;          ///< o x N output matrix H
  std::vector<std::string> actuator_names;      ///< m labels (may be empty)
  std::vector<std::string> output_names;        ///< o labels (may be empty)

  Eigen::Index dof() const { return M.rows(); }
  /// Throws ssmkit::Error on empty/non-square/mismatched matrices, non-finite entries, asymmetric
  /// M or K (ssmkit::is_symmetric, symmetry.hpp), a force of the wrong size, or label counts that do not match.
  void validate() const;
};

}  // namespace ssmkit
