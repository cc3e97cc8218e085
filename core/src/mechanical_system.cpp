#include <ssmkit/core/mechanical_system.hpp>

#include <ssmkit/core/error.hpp>
#include <ssmkit/core/symmetry.hpp>


namespace ssmkit {

namespace {
void require_square(const Eigen::SparseMatrix<double>& a, const char* name, Eigen::Index n, bool allow_empty) {
  if (allow_empty && a.rows() == 0 && a.cols() == 0) return;
  require(a.rows() == n && a.cols() == n, name, std::to_string(a.rows()) + " x " + std::to_string(a.cols()),
          "need an N x N matrix with N = " + std::to_string(n));
  require_finite(a, name);
}

void require_symmetric(const Eigen::SparseMatrix<double>& a, const char* name) {
  if (a.rows() == 0) return;
  require(is_symmetric(a), name, "||A - A^T||_F / ||A||_F = " + to_display(relative_asymmetry(a)),
          "need a symmetric matrix (relative asymmetry <= ssmkit::symmetry_tolerance = " + to_display(symmetry_tolerance) + ")");
}
}  // namespace

void MechanicalSystem::validate() const {
  const Eigen::Index n = M.rows();
  require(n > 0, "MechanicalSystem.M", std::to_string(M.rows()) + " x " + std::to_string(M.cols()),
          "need at least one degree of freedom");
  require_square(M, "MechanicalSystem.M", n, false);
  require_square(K, "MechanicalSystem.K", n, false);
  require_square(C, "MechanicalSystem.C", n, true);
  require_symmetric(M, "MechanicalSystem.M");
  require_symmetric(K, "MechanicalSystem.K");
  if (force)
    require(force->dof() == n, "MechanicalSystem.force.dof", force->dof(), "need the system's N = " + std::to_string(n));
  if (actuators.size() > 0) {
    require(actuators.rows() == n, "MechanicalSystem.actuators.rows", actuators.rows(), "need N = " + std::to_string(n));
    require_finite(actuators, "MechanicalSystem.actuators");
  }
  if (outputs.size() > 0) {
    require(outputs.cols() == n, "MechanicalSystem.outputs.cols", outputs.cols(), "need N = " + std::to_string(n));
    require_finite(outputs, "MechanicalSystem.outputs");
  }
  require(actuator_names.empty() || static_cast<Eigen::Index>(actuator_names.size()) == actuators.cols(),
          "MechanicalSystem.actuator_names.size", actuator_names.size(), "need one name per actuator column or none");
  require(output_names.empty() || static_cast<Eigen::Index>(output_names.size()) == outputs.rows(),
          "MechanicalSystem.output_names.size", output_names.size(), "need one name per output row or none");
}

}  // namespace ssmkit
