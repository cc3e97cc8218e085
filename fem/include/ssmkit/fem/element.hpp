// The element interface of ssmkit::fem: element physics only (STYLE.md habit 5). An element
// knows its geometry and material and returns local matrices; the assembler (assembly.hpp)
// owns the DOF maps, the triplets and the constraints, so adding an element never touches it.
//
// Nonlinear (von Kármán) physics is handed over in factored quadrature form: at each
// integration point p the membrane strain is
//     eps_p(q) = Bm_p q + 1/2 S(G_p q),
// S(theta) = theta^2 for a beam (r = s = 1) and [thx^2, thy^2, 2 thx thy] for a plate
// (r = 3, s = 2), and the membrane energy is sum_p weight_p/2 eps_p^T Dm_p eps_p. This is exact
// quadrature of 1/2 ∫ eps^T Dm eps when the element integrates with enough points (the beam:
// u' linear, w'^2 quartic -> eps^2 of degree 8 -> 5 Gauss points). The assembler stacks the
// points of every element into global sparse Bm, G (VonKarmanForce) and derives the quadratic
// and cubic coefficient tensors from them.
#pragma once

#include <ssmkit/fem/material.hpp>

#include <Eigen/Core>

#include <string>
#include <vector>

namespace ssmkit::fem {

/// Von Kármán data at one integration point. n = Element::dof_count().
struct VonKarmanPoint {
  double weight = 0;   ///< quadrature weight times Jacobian (length or area measure), > 0
  Eigen::MatrixXd Bm;  ///< r x n, linear membrane strain operator
  Eigen::MatrixXd G;   ///< s x n, slope (rotation) operator: theta = G q
  Eigen::MatrixXd Dm;  ///< r x r membrane stiffness: beam EA (1x1); plate E h/(1-nu^2) [[1,nu,0],[nu,1,0],[0,0,(1-nu)/2]]
};

/// Strain-slope coupling kind, fixes S(theta) and the sizes r, s.
///  * plate_with_inplane_shear (r = 3, s = 6): theta = [w_x, w_y, u_x, u_y, v_x, v_y],
///    S = [t0^2, t1^2, 2 t0 t1 + 2 (t2 t3 + t4 t5)]: the strain of YetAnotherFEcode's
///    TriShellElement, which adds the in-plane part of the Green-Lagrange shear (only the shear)
///    to von Kármán's (yafec_shell_triangle.hpp).
enum class VonKarmanKind { beam /* r = s = 1 */, plate /* r = 3, s = 2 */, plate_with_inplane_shear /* r = 3, s = 6 */ };

class Element {
 public:
  virtual ~Element() = default;

  virtual int node_count() const = 0;      ///< beam 2, triangle 3
  virtual int dofs_per_node() const = 0;   ///< beam 3 (u, w, theta); flat shell 6 (u, v, w, thx, thy, thz)
  /// n local DOF, node-major: local DOF k = node * dofs_per_node() + component.
  int dof_count() const { return node_count() * dofs_per_node(); }
  virtual VonKarmanKind von_karman_kind() const = 0;

  virtual Eigen::MatrixXd mass() const = 0;       ///< consistent mass, n x n, symmetric
  /// Linear stiffness, n x n, symmetric: membrane + bending (+ drilling). The von Kármán points
  /// must describe the same membrane strain operator Bm; the assembled force removes their
  /// linear part (1/2 a^T W a), so a rule that is exact only for the nonlinear terms is enough.
  virtual Eigen::MatrixXd stiffness() const = 0;
  /// Strain operator in sqrt-weighted form: rows x n with rows^T rows == stiffness() (to
  /// rounding), one row per strain component and integration point, scaled by
  /// sqrt(weight x modulus). Lets the eigen solver factor K = B^T B by a QR of B without forming
  /// K (eigen_solver.hpp, symmetric_eigenpairs_strain_form). Empty (0 x 0): not available.
  virtual Eigen::MatrixXd strain_operator() const { return {}; }
  /// Quadrature of the von Kármán membrane energy 1/2 ∫ eps^T Dm eps (see file header), exact
  /// at least for its cubic and quartic terms.
  virtual std::vector<VonKarmanPoint> von_karman_points() const = 0;
  /// Consistent nodal load vector (n) of a uniform transverse load, per unit length (beam) or
  /// per unit area (plate), positive in +w.
  virtual Eigen::VectorXd transverse_load(double load_per_unit) const = 0;
};

/// Names of the per-node DOF components, used by outputs/actuators ("w", "theta", ...).
/// beam: {"u", "w", "theta"}; plate: {"u", "v", "w", "thx", "thy", "thz"}.
std::vector<std::string> dof_component_names(VonKarmanKind kind);

}  // namespace ssmkit::fem
