// Isoparametric solid elements for the total-Lagrangian St. Venant-Kirchhoff solid: element
// physics only (STYLE.md habit 5); solid_assembly.hpp owns DOF maps, triplets and constraints.
//
// Kinds and node order (VTK's, so a mesh writes to .vtu unchanged):
//   hex8   trilinear hexahedron, corners 0-7 at (-1,-1,-1), (1,-1,-1), (1,1,-1), (-1,1,-1), then z = +1;
//   hex20  serendipity: + edge midpoints 8-19 on (0,1) (1,2) (2,3) (3,0) (4,5) (5,6) (6,7) (7,4)
//          (0,4) (1,5) (2,6) (3,7);
//   hex27  triquadratic Lagrange: + face centres 20-25 (x = -1, x = +1, y = -1, y = +1, z = -1,
//          z = +1) and the centre 26;
//   tet4   linear tetrahedron, corners at (0,0,0), (1,0,0), (0,1,0), (0,0,1);
//   tet10  quadratic: + edge midpoints 4-9 on (0,1) (1,2) (2,0) (0,3) (1,3) (2,3).
// Three displacement components per node (u, v, w), local DOF node * 3 + component.
//
// Quadrature (gauss_rules.hpp): for an element whose geometry is affine (straight edges,
// parallelepipeds / flat tetrahedra) the rules are exact. The linear rule (M and K: integrands
// N N and grad N grad N) has 2 points a direction on hex8, 3 on hex20/hex27, and a conical
// rule of degree 3 (tet4), or the symmetric 14-point rule of degree 5 (tet10; the conical rule of
// that degree has 27 points). The force rule integrates the cubic internal force
// (grad u)^3 grad N exactly: 3 points a direction on hex8, 5 on hex20/hex27 (integrand of degree
// 8 in each variable), 1 point on tet4 (constant), the 14-point rule on tet10 (integrand of degree 4).
// Non-affine elements (curved, or not parallelepipeds) take the force rule for M and K as well,
// so that K is the linear part of the internal force at the same points; their integrands are
// rational and every rule approximates them.
#pragma once

#include <ssmkit/fem/material.hpp>

#include <Eigen/Core>

#include <string>
#include <vector>

namespace ssmkit::fem {

enum class SolidKind { hex8, hex20, hex27, tet4, tet10 };

/// "hex8", "hex20", "hex27", "tet4", "tet10".
std::string solid_kind_name(SolidKind kind);
/// The kind of a name of solid_kind_names() (also h8, h20, h27, t4, t10); throws ssmkit::Error naming `key`.
SolidKind solid_kind_from_string(const std::string& name, const std::string& key);
std::vector<std::string> solid_kind_names();
int solid_node_count(SolidKind kind);
/// Reference coordinates of the nodes (node_count x 3), in the order above.
Eigen::MatrixXd solid_reference_nodes(SolidKind kind);
/// Shape functions N (node_count) and their reference gradients dN (node_count x 3) at xi.
void solid_shape(SolidKind kind, const Eigen::Vector3d& xi, Eigen::VectorXd& N, Eigen::MatrixXd& dN);

/// Lame constants of an isotropic material: lambda = E nu / ((1 + nu)(1 - 2 nu)), mu = E / (2 (1 + nu)).
struct LameConstants {
  double lambda = 0, mu = 0;
};
LameConstants lame_constants(const Material& material);

/// Reference data of one quadrature rule of a kind: per point the shape-function gradients
/// (node_count x 3, stacked: rows p n .. p n + n - 1), values and weights.
struct SolidRule {
  int points = 0;
  std::vector<double> weights;
  Eigen::MatrixXd values;     ///< points x node_count
  Eigen::MatrixXd gradients;  ///< (points node_count) x 3
};

/// `points_per_direction` 0: the rule the file header names (linear: force = false; force rule:
/// force = true); else that many Gauss points a direction (hexahedra, 1..10) or a conical rule
/// of degree 2 n - 1 (tetrahedra; n^3 points).
SolidRule solid_rule(SolidKind kind, bool force, int points_per_direction = 0);

class SolidElement {
 public:
  /// coordinates: node_count x 3 in the kind's node order; the rules (solid_rule of the same
  /// kind) are lent and must outlive the element. Throws ssmkit::Error ("element with
  /// det J = ... <= 0 at a quadrature point: inverted or degenerate") when the Jacobian of the
  /// map from the reference element is not positive at a point of either rule.
  SolidElement(SolidKind kind, const Eigen::MatrixXd& coordinates, const Material& material, const SolidRule& linear_rule,
               const SolidRule& force_rule);

  SolidKind kind() const { return kind_; }
  int node_count() const { return static_cast<int>(x_.rows()); }
  int dof_count() const { return 3 * node_count(); }

  Eigen::MatrixXd mass() const;       ///< consistent mass rho int N N^T (x) I_3, n x n
  Eigen::MatrixXd stiffness() const;  ///< int B^T D B, n x n (B: 6 x n Voigt strain operator)
  /// sqrt-weighted strain rows (6 per point of the rule of K, see affine()): rows^T rows = stiffness() to rounding
  /// (element.hpp, Element::strain_operator).
  Eigen::MatrixXd strain_operator() const;
  /// Consistent nodal force of a uniform body force b (per unit reference volume): int N b.
  Eigen::VectorXd body_load(const Eigen::Vector3d& b) const;
  double volume() const;
  /// True when the Jacobian is the same at every force point (straight edges, flat faces,
  /// parallelepiped or tetrahedron): M and K then use the linear rule; else the force rule, so
  /// that K stays the exact linear part of the internal force at the same points.
  bool affine() const { return affine_; }

  /// Force-rule data: per point weight x det J and the inverse Jacobian (row-major, 9 values),
  /// so that grad_X N = (reference gradient) J^-1.
  const std::vector<double>& force_weights() const { return force_weights_; }
  const std::vector<double>& force_inverse_jacobians() const { return force_inverse_jacobians_; }

 private:
  SolidKind kind_;
  Eigen::MatrixXd x_;  // node coordinates, n x 3
  Material material_;
  const SolidRule* linear_;  // the rule of M and K: the linear rule on affine elements, else the force rule
  bool affine_ = true;
  std::vector<double> linear_weights_;  // weight x det J
  std::vector<Eigen::MatrixXd> linear_gradients_;  // grad_X N per linear point, n x 3
  std::vector<double> force_weights_, force_inverse_jacobians_;
};

}  // namespace ssmkit::fem
