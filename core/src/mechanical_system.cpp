#include <ssmkit/core/mechanical_system.hpp>

#include <ssmkit/core/error.hpp>
#include <ssmkit/core/symmetry.hpp>

#include <algorithm>
#include <cmath>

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
double max_abs(const Eigen::SparseMatrix<double>& a) {
  double m = 0;
  for (Eigen::Index k = 0; k < a.outerSize(); ++k)
    for (Eigen::SparseMatrix<double>::InnerIterator it(a, k); it; ++it) m = std::max(m, std::abs(it.value()));
  return m;
}
}  // namespace

void check_strain_form(const Eigen::SparseMatrix<double>& M, const Eigen::SparseMatrix<double>& C,
                       const Eigen::SparseMatrix<double>& K, const StrainForm& sf, const std::string& where) {
  using Sparse = Eigen::SparseMatrix<double>;
  const Eigen::Index n = K.rows();
  require(sf.B.cols() == n, where + ".B columns", sf.B.cols(), "N = " + std::to_string(n));
  require(sf.B.rows() >= n, where + ".B rows", sf.B.rows(), "at least N = " + std::to_string(n) + " (K = B^T B regular)");
  require_finite(sf.B, where + ".B");
  require(std::isfinite(sf.alpha), where + ".alpha", sf.alpha, "a finite Rayleigh coefficient");
  require(std::isfinite(sf.beta), where + ".beta", sf.beta, "a finite Rayleigh coefficient");
  const Sparse absB = sf.B.cwiseAbs();
  const Sparse Bt = sf.B.transpose(), absBt = absB.transpose();
  const Sparse BtB = Bt * sf.B, scaleK = absBt * absB;
  const Sparse gapK = K - BtB;
  const double k_gap = max_abs(gapK), k_scale = std::max(max_abs(scaleK), 1e-300);
  require(k_gap <= 1e-10 * k_scale, where + ".B", to_display(k_gap / k_scale) + " = max|K - B^T B| / max(|B^T| |B|)",
          "K = B^T B to rounding (the strain operator of this system's K)");
  const Sparse c = C.rows() == 0 ? Sparse(n, n) : C;
  const Sparse gapC = c - (sf.alpha * M + sf.beta * K);
  const double c_scale = std::max({max_abs(c), std::abs(sf.alpha) * max_abs(M), std::abs(sf.beta) * max_abs(K), 1e-300});
  const double c_gap = max_abs(gapC);
  require(c_gap <= 1e-10 * c_scale, where + " (alpha, beta)", to_display(c_gap / c_scale) + " = max|C - alpha M - beta K| / max entry",
          "C = alpha M + beta K to rounding (the system's Rayleigh damping)");
}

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
  if (strain.enabled()) {
    require(strain.B.cols() == n, "MechanicalSystem.strain.B.cols", strain.B.cols(), "need N = " + std::to_string(n));
    require(std::isfinite(strain.alpha) && std::isfinite(strain.beta), "MechanicalSystem.strain (alpha, beta)",
            to_display(strain.alpha) + ", " + to_display(strain.beta), "finite Rayleigh coefficients");
  }
  if (rayleigh)
    require(std::isfinite(rayleigh->alpha) && std::isfinite(rayleigh->beta), "MechanicalSystem.rayleigh (alpha, beta)",
            to_display(rayleigh->alpha) + ", " + to_display(rayleigh->beta), "finite Rayleigh coefficients");
  require(std::isfinite(amplitude_scale) && amplitude_scale >= 0, "MechanicalSystem.amplitude_scale", amplitude_scale,
          "a finite typical amplitude >= 0 (0: unknown)");
}

}  // namespace ssmkit
