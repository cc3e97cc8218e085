// SSMTool's (YetAnotherFEcode's) flat shell triangle: Felippa-template membrane, Allman's hybrid
// cubic bending, HRZ-lumped Allman mass, A/3 load. See the header for the formulation.
#include <ssmkit/fem/yafec_shell_triangle.hpp>

#include "triangle_quadrature.hpp"

#include <ssmkit/core/error.hpp>

#include <Eigen/Dense>

#include <array>
#include <cmath>

namespace ssmkit::fem {

namespace {

constexpr int kDofs = 18;
constexpr int kU = 0, kV = 1, kW = 2, kThx = 3, kThy = 4, kThz = 5;
int dof(int node, int component) { return 6 * node + component; }
using Row = Eigen::Matrix<double, 1, kDofs>;

Eigen::Matrix3d plane_stress(double e, double nu, double thickness_factor) {
  Eigen::Matrix3d d;
  d << 1, nu, 0, nu, 1, 0, 0, 0, (1 - nu) / 2;
  return e * thickness_factor / (1 - nu * nu) * d;
}

Row unit(int k) {
  Row r = Row::Zero();
  r(k) = 1;
  return r;
}
// grad w at node i as functionals of the local DOF: w_x = -thy, w_y = thx.
Row slope_x(int i) { return -unit(dof(i, kThy)); }
Row slope_y(int i) { return unit(dof(i, kThx)); }

// Integral tables over the triangle (area a) of Phi = (L0, L1, L2) and the six edge functions
// Psi = (L0 L1, L1 L2, L2 L0, L0 L1 (L1 - L0), L1 L2 (L2 - L1), L2 L0 (L0 - L2)), exact (degree 6).
struct MassTables {
  Eigen::Matrix3d nn;
  Eigen::Matrix<double, 3, 6> n_psi;
  Eigen::Matrix<double, 6, 6> psi_psi;
};

MassTables mass_tables(double area) {
  const detail::TriangleRule rule = detail::triangle_rule_collapsed(6);
  MassTables t;
  t.nn.setZero();
  t.n_psi.setZero();
  t.psi_psi.setZero();
  for (Eigen::Index q = 0; q < rule.weights.size(); ++q) {
    const double l[3] = {1 - rule.points(q, 0) - rule.points(q, 1), rule.points(q, 0), rule.points(q, 1)};
    Eigen::Vector3d phi(l[0], l[1], l[2]);
    Eigen::Matrix<double, 6, 1> psi;
    for (int e = 0; e < 3; ++e) {
      const int i = e, j = (e + 1) % 3;
      psi(e) = l[i] * l[j];
      psi(3 + e) = l[i] * l[j] * (l[j] - l[i]);
    }
    const double w = 2 * area * rule.weights(q);
    t.nn += w * phi * phi.transpose();
    t.n_psi += w * phi * psi.transpose();
    t.psi_psi += w * psi * psi.transpose();
  }
  // YetAnotherFEcode's tables carry the opposite sign of ∫ L0 Psi_5 (1/180 A); kept, it is
  // part of SSMTool's model (it breaks the symmetry of the lumped w masses of the three nodes).
  t.n_psi(0, 5) = -t.n_psi(0, 5);
  return t;
}

// Diagonal of Phi-and-Psi consistent mass: for a field f = Phi^T (B q) + Psi^T (Ba q),
// diag of B^T NN B + B^T NPsi Ba + Ba^T NPsi^T B + Ba^T PsiPsi Ba.
Eigen::Matrix<double, kDofs, 1> field_mass_diagonal(const Eigen::Matrix<double, 3, kDofs>& b,
                                                    const Eigen::Matrix<double, 6, kDofs>& ba,
                                                    const MassTables& t, const Eigen::Matrix<double, 6, 6>& psi_psi) {
  const Eigen::Matrix<double, kDofs, kDofs> m = b.transpose() * t.nn * b + b.transpose() * t.n_psi * ba +
                                                 ba.transpose() * t.n_psi.transpose() * b + ba.transpose() * psi_psi * ba;
  return m.diagonal();
}

// Basic (constant) membrane strain of the boundary field with Allman's drilling terms, alpha_b = 1.
Eigen::Matrix<double, 3, kDofs> basic_membrane_strain(const Eigen::Matrix<double, 3, 2>& xy, double a) {
  const auto x = [&](int i, int j) { return xy(i, 0) - xy(j, 0); };  // x_ij = x_i - x_j
  const auto y = [&](int i, int j) { return xy(i, 1) - xy(j, 1); };
  constexpr double alpha_b = 1.0;
  Eigen::Matrix<double, 3, kDofs> bb = Eigen::Matrix<double, 3, kDofs>::Zero();
  for (int i = 0; i < 3; ++i) {
    const int j = (i + 1) % 3, k = (i + 2) % 3;
    bb.col(dof(i, kU)) << y(j, k) / (2 * a), 0, x(k, j) / (2 * a);
    bb.col(dof(i, kV)) << 0, x(k, j) / (2 * a), y(j, k) / (2 * a);
    bb.col(dof(i, kThz)) << y(j, k) * (y(i, k) - y(j, i)), x(k, j) * (x(k, i) - x(i, j)),
        2 * (x(k, i) * y(i, k) - x(i, j) * y(j, i));
    bb.col(dof(i, kThz)) *= alpha_b / (12 * a);
  }
  return bb;
}

}  // namespace

YafecShellTriangle::YafecShellTriangle(const Eigen::Matrix3d& nodes, const Material& material, double thickness)
    : material_(material), thickness_(thickness) {
  material.validate();
  require(std::isfinite(thickness) && thickness > 0, "yafec_trishell.thickness", thickness, "need a finite thickness > 0 (m)");
  const Eigen::Vector3d p0 = nodes.row(0).transpose(), p1 = nodes.row(1).transpose(), p2 = nodes.row(2).transpose();
  const Eigen::Vector3d d1 = p1 - p0, d2 = p2 - p0, normal = d1.cross(d2);
  const double scale = std::max({d1.norm(), d2.norm(), (p2 - p1).norm()});
  require(normal.norm() > 1e-12 * scale * scale, "yafec_trishell.nodes", "collinear nodes", "need a non-degenerate triangle");
  frame_.row(0) = d1.normalized().transpose();
  frame_.row(2) = normal.normalized().transpose();
  frame_.row(1) = frame_.row(2).cross(frame_.row(0));
  Eigen::Matrix3d local = nodes * frame_.transpose();  // rows: node coordinates in the element frame
  const Eigen::RowVector3d centroid = local.colwise().mean();
  for (int i = 0; i < 3; ++i) xy_.row(i) = (local.row(i) - centroid).head<2>();
  area_ = 0.5 * normal.norm();
  rotation_ = Eigen::MatrixXd::Zero(kDofs, kDofs);
  for (int b = 0; b < 6; ++b) rotation_.block<3, 3>(3 * b, 3 * b) = frame_;
}

Eigen::MatrixXd YafecShellTriangle::local_membrane_stiffness() const {
  const auto x = [&](int i, int j) { return xy_(i, 0) - xy_(j, 0); };  // x_ij = x_i - x_j
  const auto y = [&](int i, int j) { return xy_(i, 1) - xy_(j, 1); };
  const double a = area_;
  const Eigen::Matrix3d am = plane_stress(material_.youngs_modulus, material_.poisson_ratio, thickness_);
  const Eigen::Matrix<double, 3, kDofs> bb = basic_membrane_strain(xy_, a);
  Eigen::MatrixXd k = a * bb.transpose() * am * bb;
  // Higher-order part on the deviatoric rotations thz_i - omega_0 (Felippa 2003, eqs. for the
  // template with the ALL-3I signature).
  constexpr double beta0 = 4.0 / 9.0;
  constexpr std::array<double, 10> beta = {0, 1.0 / 12, 5.0 / 12, 0.5, 0, 1.0 / 3, -1.0 / 3, -1.0 / 12, -0.5, -5.0 / 12};
  Eigen::Matrix<double, 3, kDofs> deviatoric = Eigen::Matrix<double, 3, kDofs>::Zero();
  for (int i = 0; i < 3; ++i) {
    deviatoric(i, dof(i, kThz)) = 1;
    for (int m = 0; m < 3; ++m) {  // - omega_0 = sum_m (x_kj u_m + y_kj v_m) / 4A
      const int j = (m + 1) % 3, kk = (m + 2) % 3;
      deviatoric(i, dof(m, kU)) = x(kk, j) / (4 * a);
      deviatoric(i, dof(m, kV)) = y(kk, j) / (4 * a);
    }
  }
  // Edge c joins nodes (c, c+1); its opposite node is c+2. Squared lengths of edges 01, 12, 20.
  double ll[3];
  for (int c = 0; c < 3; ++c) ll[c] = x(c, (c + 1) % 3) * x(c, (c + 1) % 3) + y(c, (c + 1) % 3) * y(c, (c + 1) % 3);
  Eigen::Matrix3d te;  // natural strains (along the edges) -> Cartesian strains
  for (int c = 0; c < 3; ++c) {
    const int i = c, j = (c + 1) % 3, k = (c + 2) % 3;
    te.col(c) << y(j, k) * y(i, k) * ll[c], x(j, k) * x(i, k) * ll[c], (y(j, k) * x(k, i) + x(k, j) * y(i, k)) * ll[c];
  }
  te /= 4 * a * a;
  const Eigen::Matrix3d enat = te.transpose() * am * te;
  // Natural strains at the corners from the deviatoric rotations; rows = edges, entries beta_k.
  const int q_index[3][3][3] = {{{1, 2, 3}, {4, 5, 6}, {7, 8, 9}},
                                {{9, 7, 8}, {3, 1, 2}, {6, 4, 5}},
                                {{5, 6, 4}, {8, 9, 7}, {2, 3, 1}}};
  Eigen::Matrix3d q[3];
  for (int n = 0; n < 3; ++n)
    for (int r = 0; r < 3; ++r)
      for (int c = 0; c < 3; ++c) q[n](r, c) = (2 * a / 3) * beta[q_index[n][r][c]] / ll[r];
  Eigen::Matrix3d kq = Eigen::Matrix3d::Zero();
  for (int n = 0; n < 3; ++n) {  // edge midpoints
    const Eigen::Matrix3d qm = 0.5 * (q[n] + q[(n + 1) % 3]);
    kq += qm.transpose() * enat * qm;
  }
  kq *= 0.75 * beta0 * a;
  k += deviatoric.transpose() * kq * deviatoric;
  return k;
}

Eigen::MatrixXd YafecShellTriangle::local_bending_stiffness() const {
  const double h = thickness_;
  const Eigen::Matrix3d db = plane_stress(material_.youngs_modulus, material_.poisson_ratio, h * h * h / 12);
  // Curvature [w_xx, w_yy, 2 w_xy] of the 7 modes X^2, XY, Y^2, X^3, X^2 Y, X Y^2, Y^3 (X, Y
  // about the centroid): kappa_k(X, Y) = c0.col(k) + cx.col(k) X + cy.col(k) Y.
  Eigen::Matrix<double, 3, 7> c0 = Eigen::Matrix<double, 3, 7>::Zero(), cx = c0, cy = c0;
  c0(0, 0) = 2;
  c0(2, 1) = 2;
  c0(1, 2) = 2;
  cx(0, 3) = 6;
  cy(0, 4) = 2, cx(2, 4) = 4;
  cx(1, 5) = 2, cy(2, 5) = 4;
  cy(1, 6) = 6;
  const auto kappa = [&](const Eigen::Vector2d& p) -> Eigen::Matrix<double, 3, 7> { return c0 + cx * p.x() + cy * p.y(); };
  // H = ∫ kappa^T Db kappa: degree 2, the 3-point rule at (2/3, 1/6, 1/6) is exact.
  Eigen::Matrix<double, 7, 7> hh = Eigen::Matrix<double, 7, 7>::Zero();
  for (int g = 0; g < 3; ++g) {
    Eigen::Vector2d p = Eigen::Vector2d::Zero();
    for (int i = 0; i < 3; ++i) p += (i == g ? 2.0 / 3 : 1.0 / 6) * xy_.row(i).transpose();
    const Eigen::Matrix<double, 3, 7> kp = kappa(p);
    hh += (area_ / 3) * kp.transpose() * db * kp;
  }
  // G q = ∫ M(p_k) : grad grad w by Green's formula on the boundary field of q.
  Eigen::Matrix<double, 7, kDofs> gg = Eigen::Matrix<double, 7, kDofs>::Zero();
  for (int i = 0; i < 3; ++i) {
    const int j = (i + 1) % 3;
    const Eigen::Vector2d pi = xy_.row(i).transpose(), pj = xy_.row(j).transpose();
    const double len = (pj - pi).norm();
    const Eigen::Vector2d t = (pj - pi) / len, n(t.y(), -t.x());  // n outward (counter-clockwise nodes)
    const auto along = [&](const Eigen::Vector2d& v, int node) -> Row {
      return v.x() * slope_x(node) + v.y() * slope_y(node);
    };
    const Row wi = unit(dof(i, kW)), wj = unit(dof(j, kW));
    const Row ws_i = along(t, i), ws_j = along(t, j), wn_i = along(n, i), wn_j = along(n, j);
    const Row w_integral = len / 2 * (wi + wj) + len * len / 12 * (ws_i - ws_j);
    for (int k = 0; k < 7; ++k) {
      const auto moment = [&](const Eigen::Vector2d& p) {  // moment tensor of mode k at p
        const Eigen::Vector3d m = db * (c0.col(k) + cx.col(k) * p.x() + cy.col(k) * p.y());
        Eigen::Matrix2d mt;
        mt << m(0), m(2), m(2), m(1);
        return mt;
      };
      const Eigen::Vector3d mx = db * cx.col(k), my = db * cy.col(k);  // d/dX, d/dY of [m_xx, m_yy, m_xy]
      const Eigen::Vector2d divergence(mx(0) + my(2), mx(2) + my(1));
      const Eigen::Matrix2d mi = moment(pi), mj = moment(pj);
      const double mnn_i = n.dot(mi * n), mnn_j = n.dot(mj * n), mnt_i = t.dot(mi * n), mnt_j = t.dot(mj * n);
      const double shear = divergence.dot(n) + (mnt_j - mnt_i) / len;  // Kirchhoff shear, constant on the edge
      gg.row(k) += mnn_i * (len / 3 * wn_i + len / 6 * wn_j) + mnn_j * (len / 6 * wn_i + len / 3 * wn_j) -
                   shear * w_integral + mnt_j * wj - mnt_i * wi;
    }
  }
  const Eigen::MatrixXd k = gg.transpose() * hh.ldlt().solve(gg);
  return 0.5 * (k + k.transpose());
}

Eigen::MatrixXd YafecShellTriangle::local_mass() const {
  const double a = area_, rho_h = material_.density * thickness_, total = rho_h * a;
  const MassTables t = mass_tables(a);
  Eigen::Matrix<double, kDofs, 1> diagonal = Eigen::Matrix<double, kDofs, 1>::Zero();
  // Bending: w = Phi^T w_nodes + Psi^T (a_e, b_e), the Hermite cubic along each edge.
  {
    Eigen::Matrix<double, 3, kDofs> bw = Eigen::Matrix<double, 3, kDofs>::Zero();
    Eigen::Matrix<double, 6, kDofs> baw = Eigen::Matrix<double, 6, kDofs>::Zero();
    for (int e = 0; e < 3; ++e) {
      const int i = e, j = (e + 1) % 3;
      bw(e, dof(e, kW)) = 1;
      const Eigen::Vector2d d = (xy_.row(j) - xy_.row(i)).transpose();
      const Row di = d.x() * slope_x(i) + d.y() * slope_y(i), dj = d.x() * slope_x(j) + d.y() * slope_y(j);
      baw.row(e) = 0.5 * (di - dj);
      baw.row(3 + e) = unit(dof(j, kW)) - unit(dof(i, kW)) - 0.5 * (di + dj);
    }
    const Eigen::Matrix<double, kDofs, 1> m = rho_h * field_mass_diagonal(bw, baw, t, t.psi_psi);
    const double s = m(dof(0, kW)) + m(dof(1, kW)) + m(dof(2, kW));
    for (int i = 0; i < 3; ++i)
      for (int c : {kW, kThx, kThy}) diagonal(dof(i, c)) = m(dof(i, c)) * total / s;
  }
  // Membrane: [u, v] = Phi^T [u, v]_nodes + Psi^T (Allman's drilling terms), the Psi-Psi table
  // with halved off-diagonal entries as in YetAnotherFEcode.
  {
    Eigen::Matrix<double, 6, 6> psi_psi = 0.5 * t.psi_psi;
    psi_psi.diagonal() = t.psi_psi.diagonal();
    Row omega0 = Row::Zero();  // (v_x - u_y) / 2 of the linear field
    for (int m = 0; m < 3; ++m) {
      const int j = (m + 1) % 3, k = (m + 2) % 3;
      omega0(dof(m, kU)) = -(xy_(k, 0) - xy_(j, 0)) / (4 * a);
      omega0(dof(m, kV)) = (xy_(j, 1) - xy_(k, 1)) / (4 * a);
    }
    Eigen::Matrix<double, kDofs, 1> m = Eigen::Matrix<double, kDofs, 1>::Zero();
    for (int c = 0; c < 2; ++c) {  // u (c = 0), v (c = 1)
      Eigen::Matrix<double, 3, kDofs> bu = Eigen::Matrix<double, 3, kDofs>::Zero();
      Eigen::Matrix<double, 6, kDofs> bau = Eigen::Matrix<double, 6, kDofs>::Zero();
      for (int e = 0; e < 3; ++e) {
        const int i = e, j = (e + 1) % 3;
        bu(e, dof(e, c == 0 ? kU : kV)) = 1;
        // l n = (y_j - y_i, x_i - x_j): the outward normal times the edge length.
        const double ln = c == 0 ? xy_(j, 1) - xy_(i, 1) : xy_(i, 0) - xy_(j, 0);
        bau.row(e) = 0.5 * ln * (unit(dof(j, kThz)) - unit(dof(i, kThz)));
        bau.row(3 + e) = ln * (0.5 * (unit(dof(i, kThz)) + unit(dof(j, kThz))) - omega0);
      }
      m += rho_h * field_mass_diagonal(bu, bau, t, psi_psi);
    }
    const double s = m(dof(0, kV)) + m(dof(1, kV)) + m(dof(2, kV));
    for (int i = 0; i < 3; ++i)
      for (int c : {kU, kV, kThz}) diagonal(dof(i, c)) = m(dof(i, c)) * total / s;
  }
  return diagonal.asDiagonal();
}

Eigen::MatrixXd YafecShellTriangle::mass() const { return rotation_.transpose() * local_mass() * rotation_; }

Eigen::MatrixXd YafecShellTriangle::stiffness() const {
  return rotation_.transpose() * (local_membrane_stiffness() + local_bending_stiffness()) * rotation_;
}

std::vector<VonKarmanPoint> YafecShellTriangle::von_karman_points() const {
  // [w_x, w_y, u_x, u_y, v_x, v_y] of the linear interpolation (VonKarmanKind::plate_with_inplane_shear)
  Eigen::Matrix<double, 6, kDofs> slopes = Eigen::Matrix<double, 6, kDofs>::Zero();
  for (int i = 0; i < 3; ++i) {
    const int j = (i + 1) % 3, k = (i + 2) % 3;
    const double dx = (xy_(j, 1) - xy_(k, 1)) / (2 * area_), dy = (xy_(k, 0) - xy_(j, 0)) / (2 * area_);
    int row = 0;
    for (int c : {kW, kU, kV}) {
      slopes(row++, dof(i, c)) = dx;
      slopes(row++, dof(i, c)) = dy;
    }
  }
  const Eigen::Matrix<double, 3, kDofs> bb = basic_membrane_strain(xy_, area_);
  const Eigen::Matrix3d dm = plane_stress(material_.youngs_modulus, material_.poisson_ratio, thickness_);
  return {{area_, bb * rotation_, slopes * rotation_, dm}};
}

Eigen::VectorXd YafecShellTriangle::transverse_load(double load_per_unit_area) const {
  require(std::isfinite(load_per_unit_area), "yafec_trishell.transverse_load", load_per_unit_area, "need a finite load (Pa)");
  Eigen::VectorXd local = Eigen::VectorXd::Zero(kDofs);
  for (int i = 0; i < 3; ++i) local(dof(i, kW)) = load_per_unit_area * area_ / 3;
  return rotation_.transpose() * local;
}

}  // namespace ssmkit::fem
