// SSMTool's flat shell triangle: the TriShellElement of YetAnotherFEcode (J. Marconi, S. Jain et
// al., used by SSMTool's examples/vonKarmanPlate), reimplemented so that the plate config can be
// the same discrete model as SSMTool's (config key element_variant: yafec_trishell).
//
// Everything is formed in the element frame of YetAnotherFEcode's rotation_matrix: e_x along
// node 0 -> node 1, e_z the normal (p1 - p0) x (p2 - p0), e_y = e_z x e_x; the 18 x 18 local
// matrices are rotated with T = blockdiag(R, ..., R) (R rows e_x, e_y, e_z), M = T^T M_loc T.
// DOF per node (u, v, w, thx, thy, thz), thx = dw/dy, thy = -dw/dx as in ShellTriangle. The
// node order matters (the frame and the mass tables below): plate_mesh's "falling" triangles
// start at the node SSMTool's RectangularMesh starts them at.
//
//  * membrane stiffness: Felippa's template for triangles with drilling freedoms (C.A. Felippa,
//    "A study of optimal membrane triangles with drilling freedoms", CMAME 192 (2003) 2125-2168):
//    basic part A Bb^T Am Bb with alpha_b = 1 (Bb = the mean strain of Allman's field, the same
//    as ShellTriangle's), higher-order part on the deviatoric corner rotations with YetAnotherFEcode's
//    beta_0 = 4/9, (beta_1..beta_9) = (1/12, 5/12, 1/2, 0, 1/3, -1/3, -1/12, -1/2, -5/12), natural
//    strains averaged at the edge midpoints. It passes the patch test and has no spurious mode,
//    but it is not ShellTriangle's exactly integrated Allman membrane (the higher-order parts
//    differ by a rank-3 matrix). No drilling stabilisation.
//  * bending stiffness: D.J. Allman, "A simple cubic displacement element for plate bending",
//    IJNME 10 (1976) 263-281: a hybrid element. The interior w is cubic (7 curvature modes
//    p_k: X^2, XY, Y^2, X^3, X^2 Y, X Y^2, Y^3 about the centroid), the boundary w is the Hermite
//    cubic of the corner w and tangential slopes, the normal slope linear; with
//    H = ∫ kappa(p)^T Db kappa(p) and G q = ∮ boundary work of the mode moments on the boundary
//    field (Green's formula: M_nn w_n, the Kirchhoff shear Q_n + dM_nt/ds against w, corner
//    jumps of M_nt), K_b = G^T H^{-1} G.
//  * mass: YetAnotherFEcode's lumping of Allman's cubic fields (D.J. Allman, Comput. Struct. 59
//    (1996) 657-663): w = sum L_i w_i + sum over edges (i, j) of a_ij L_i L_j + b_ij L_i L_j
//    (L_j - L_i) (the Hermite cubic along each edge), [u, v] = sum L_i [u_i, v_i] + Allman's
//    drilling terms (l n)(thz_j - thz_i)/2 L_i L_j and (l n)((thz_i + thz_j)/2 - omega_0) L_i L_j
//    (L_j - L_i). Of the consistent matrices only the diagonal is kept, scaled so the w (for the
//    membrane: v) diagonal sums to rho h A (HRZ lumping). Two details of YetAnotherFEcode's
//    integral tables are reproduced because they change the model: the table entry ∫ L_0 N_5
//    (N_5 = L_2 L_0 (L_0 - L_2)) enters with the opposite sign, and the membrane's ∫ N_a N_b
//    table has its off-diagonal entries halved (it symmetrises an upper-triangular table by
//    1/2 (T + T^T)). With the first, node 0 carries 107/349 of the w mass and nodes 1, 2 121/349
//    each (121/363 without it). The membrane scaling is fixed by the v diagonal alone, so a rigid
//    translation along the element's e_x carries slightly more than rho h A (2.2 % on the
//    triangles of the SSMTool mesh). No rotary inertia beyond what these fields carry.
//  * uniform transverse load: A/3 per node on w, no moments.
//  * von Kármán: as YetAnotherFEcode, one point (weight A): eps = Bb q + 1/2 [w_x^2, w_y^2,
//    2 w_x w_y + 2 (u_x u_y + v_x v_y)], Bb the basic membrane strain (the higher-order part
//    stays linear), all gradients those of the linear interpolation of the nodal u, v, w in the
//    element frame. The u_x u_y + v_x v_y term (the in-plane part of the Green-Lagrange shear,
//    without its normal-strain counterparts) is YetAnotherFEcode's; it makes the strain depend on
//    the element frame, so the node order matters here too (VonKarmanKind::plate_with_inplane_shear).
//    Without it, eps is exactly ShellTriangle's single-point form (same Bb: Allman's mean strain).
#pragma once

#include <ssmkit/fem/element.hpp>
#include <ssmkit/fem/material.hpp>

#include <Eigen/Core>

#include <vector>

namespace ssmkit::fem {

class YafecShellTriangle final : public Element {
 public:
  /// nodes: 3 x 3 coordinates (rows = nodes), not collinear; thickness in m, > 0.
  /// Throws ssmkit::Error for a bad material or thickness and degenerate triangles.
  YafecShellTriangle(const Eigen::Matrix3d& nodes, const Material& material, double thickness);

  int node_count() const override { return 3; }
  int dofs_per_node() const override { return 6; }
  VonKarmanKind von_karman_kind() const override { return VonKarmanKind::plate_with_inplane_shear; }

  Eigen::MatrixXd mass() const override;  ///< lumped as described above (not diagonal globally: rotations are rotated)
  Eigen::MatrixXd stiffness() const override;
  std::vector<VonKarmanPoint> von_karman_points() const override;
  Eigen::VectorXd transverse_load(double load_per_unit_area) const override;

  /// Element-frame parts, 18 x 18 in local DOF: membrane (basic + higher order), bending.
  Eigen::MatrixXd local_membrane_stiffness() const;
  Eigen::MatrixXd local_bending_stiffness() const;
  Eigen::MatrixXd local_mass() const;  ///< diagonal
  /// 18 x 18 rotation T: local DOF = T global DOF.
  const Eigen::MatrixXd& rotation() const { return rotation_; }
  double area() const { return area_; }

 private:
  Eigen::Matrix3d frame_;                  // rows e_x, e_y, e_z
  Eigen::Matrix<double, 3, 2> xy_;         // node coordinates in the element frame, about the centroid
  double area_ = 0;
  Material material_;
  double thickness_ = 0;
  Eigen::MatrixXd rotation_;
};

}  // namespace ssmkit::fem
