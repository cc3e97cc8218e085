// Shape functions (solid_element.hpp): hex8 and hex27 as tensor products of the 1-D linear and
// quadratic Lagrange polynomials at the nodes' reference coordinates; hex20 the serendipity
// functions (corner: 1/8 prod(1 + a_d x_d) (sum a_d x_d - 2), edge with a_d = 0:
// 1/4 (1 - x_d^2) prod_{e != d}(1 + a_e x_e)); tet4 the barycentric L_0 = 1 - xi - eta - zeta,
// L_1..3 = xi, eta, zeta; tet10 L_i (2 L_i - 1) at corners and 4 L_i L_j on edges.
// Voigt order of strains and stresses: xx, yy, zz, yz, xz, xy (engineering shears).
#include <ssmkit/fem/solid_element.hpp>

#include <ssmkit/core/error.hpp>
#include "gauss_rules.hpp"

#include <Eigen/Cholesky>
#include <Eigen/LU>

#include <array>
#include <cmath>

namespace ssmkit::fem {

namespace {

constexpr std::array<std::array<int, 2>, 12> kHexEdges{{{0, 1}, {1, 2}, {2, 3}, {3, 0}, {4, 5}, {5, 6},
                                                        {6, 7}, {7, 4}, {0, 4}, {1, 5}, {2, 6}, {3, 7}}};
constexpr std::array<std::array<int, 2>, 6> kTetEdges{{{0, 1}, {1, 2}, {2, 0}, {0, 3}, {1, 3}, {2, 3}}};

Eigen::MatrixXd hex_nodes(int count) {
  Eigen::MatrixXd x(count, 3);
  const double corners[8][3] = {{-1, -1, -1}, {1, -1, -1}, {1, 1, -1}, {-1, 1, -1}, {-1, -1, 1}, {1, -1, 1}, {1, 1, 1}, {-1, 1, 1}};
  for (int i = 0; i < 8; ++i) x.row(i) << corners[i][0], corners[i][1], corners[i][2];
  if (count == 8) return x;
  for (int e = 0; e < 12; ++e) x.row(8 + e) = (x.row(kHexEdges[e][0]) + x.row(kHexEdges[e][1])) / 2;
  if (count == 20) return x;
  const double faces[7][3] = {{-1, 0, 0}, {1, 0, 0}, {0, -1, 0}, {0, 1, 0}, {0, 0, -1}, {0, 0, 1}, {0, 0, 0}};
  for (int f = 0; f < 7; ++f) x.row(20 + f) << faces[f][0], faces[f][1], faces[f][2];
  return x;
}

Eigen::MatrixXd tet_nodes(int count) {
  Eigen::MatrixXd x = Eigen::MatrixXd::Zero(count, 3);
  x(1, 0) = x(2, 1) = x(3, 2) = 1;
  if (count == 10)
    for (int e = 0; e < 6; ++e) x.row(4 + e) = (x.row(kTetEdges[e][0]) + x.row(kTetEdges[e][1])) / 2;
  return x;
}

// 1-D Lagrange polynomial of the node at a in {-1, 0, 1} (quadratic) and its derivative.
void quadratic_1d(double a, double t, double& value, double& slope) {
  if (a < -0.5) value = t * (t - 1) / 2, slope = t - 0.5;
  else if (a > 0.5) value = t * (t + 1) / 2, slope = t + 0.5;
  else value = 1 - t * t, slope = -2 * t;
}

double jacobian_and_inverse(const Eigen::MatrixXd& x, const Eigen::MatrixXd& dN, Eigen::Matrix3d& inverse) {
  const Eigen::Matrix3d J = x.transpose() * dN;  // J_iK = dx_i / dxi_K
  const double det = J.determinant();
  inverse = J.inverse();
  return det;
}

// 6 x 3n Voigt strain operator of the gradients g (n x 3).
Eigen::MatrixXd voigt_strain(const Eigen::MatrixXd& g) {
  const Eigen::Index n = g.rows();
  Eigen::MatrixXd B = Eigen::MatrixXd::Zero(6, 3 * n);
  for (Eigen::Index a = 0; a < n; ++a) {
    const double gx = g(a, 0), gy = g(a, 1), gz = g(a, 2);
    B(0, 3 * a) = gx;
    B(1, 3 * a + 1) = gy;
    B(2, 3 * a + 2) = gz;
    B(3, 3 * a + 1) = gz, B(3, 3 * a + 2) = gy;
    B(4, 3 * a) = gz, B(4, 3 * a + 2) = gx;
    B(5, 3 * a) = gy, B(5, 3 * a + 1) = gx;
  }
  return B;
}

Eigen::Matrix<double, 6, 6> elasticity(const Material& m) {
  const LameConstants l = lame_constants(m);
  Eigen::Matrix<double, 6, 6> D = Eigen::Matrix<double, 6, 6>::Zero();
  D.topLeftCorner<3, 3>().setConstant(l.lambda);
  for (int i = 0; i < 3; ++i) D(i, i) += 2 * l.mu, D(3 + i, 3 + i) = l.mu;
  return D;
}

}  // namespace

std::string solid_kind_name(SolidKind kind) {
  switch (kind) {
    case SolidKind::hex8: return "hex8";
    case SolidKind::hex20: return "hex20";
    case SolidKind::hex27: return "hex27";
    case SolidKind::tet4: return "tet4";
    case SolidKind::tet10: return "tet10";
  }
  return "?";
}

std::vector<std::string> solid_kind_names() { return {"hex8", "hex20", "hex27", "tet4", "tet10"}; }

SolidKind solid_kind_from_string(const std::string& name, const std::string& key) {
  for (SolidKind k : {SolidKind::hex8, SolidKind::hex20, SolidKind::hex27, SolidKind::tet4, SolidKind::tet10}) {
    const std::string full = solid_kind_name(k);
    const std::string shorthand = full.substr(0, 1) + full.substr(3);  // h8, h20, h27, t4, t10
    if (name == full || name == shorthand) return k;
  }
  throw Error(key, name, "unknown solid element; expected one of {hex8, hex20, hex27, tet4, tet10} (or h8, h20, h27, t4, t10)");
}

int solid_node_count(SolidKind kind) {
  switch (kind) {
    case SolidKind::hex8: return 8;
    case SolidKind::hex20: return 20;
    case SolidKind::hex27: return 27;
    case SolidKind::tet4: return 4;
    case SolidKind::tet10: return 10;
  }
  return 0;
}

Eigen::MatrixXd solid_reference_nodes(SolidKind kind) {
  const int n = solid_node_count(kind);
  return kind == SolidKind::tet4 || kind == SolidKind::tet10 ? tet_nodes(n) : hex_nodes(n);
}

void solid_shape(SolidKind kind, const Eigen::Vector3d& xi, Eigen::VectorXd& N, Eigen::MatrixXd& dN) {
  const int n = solid_node_count(kind);
  N.resize(n);
  dN.resize(n, 3);
  const Eigen::MatrixXd& ref = kind == SolidKind::tet4 || kind == SolidKind::tet10 ? tet_nodes(n) : hex_nodes(n);
  switch (kind) {
    case SolidKind::hex8:
      for (int a = 0; a < n; ++a) {
        double f[3], g[3];
        for (int d = 0; d < 3; ++d) f[d] = (1 + ref(a, d) * xi(d)) / 2, g[d] = ref(a, d) / 2;
        N(a) = f[0] * f[1] * f[2];
        dN.row(a) << g[0] * f[1] * f[2], f[0] * g[1] * f[2], f[0] * f[1] * g[2];
      }
      return;
    case SolidKind::hex27:
      for (int a = 0; a < n; ++a) {
        double f[3], g[3];
        for (int d = 0; d < 3; ++d) quadratic_1d(ref(a, d), xi(d), f[d], g[d]);
        N(a) = f[0] * f[1] * f[2];
        dN.row(a) << g[0] * f[1] * f[2], f[0] * g[1] * f[2], f[0] * f[1] * g[2];
      }
      return;
    case SolidKind::hex20:
      for (int a = 0; a < n; ++a) {
        const Eigen::Vector3d r = ref.row(a).transpose();
        if (a < 8) {
          double f[3];
          for (int d = 0; d < 3; ++d) f[d] = 1 + r(d) * xi(d);
          const double s = r.dot(xi) - 2;
          N(a) = f[0] * f[1] * f[2] * s / 8;
          for (int d = 0; d < 3; ++d) {
            const double others = f[(d + 1) % 3] * f[(d + 2) % 3];
            dN(a, d) = (r(d) * others * s + f[0] * f[1] * f[2] * r(d)) / 8;
          }
        } else {
          int zero = 0;  // the direction in which the edge node sits at the middle
          for (int d = 0; d < 3; ++d)
            if (r(d) == 0) zero = d;
          const int d1 = (zero + 1) % 3, d2 = (zero + 2) % 3;
          const double q = 1 - xi(zero) * xi(zero), f1 = 1 + r(d1) * xi(d1), f2 = 1 + r(d2) * xi(d2);
          N(a) = q * f1 * f2 / 4;
          dN(a, zero) = -2 * xi(zero) * f1 * f2 / 4;
          dN(a, d1) = q * r(d1) * f2 / 4;
          dN(a, d2) = q * f1 * r(d2) / 4;
        }
      }
      return;
    case SolidKind::tet4:
    case SolidKind::tet10: {
      const double L[4] = {1 - xi(0) - xi(1) - xi(2), xi(0), xi(1), xi(2)};
      const double dL[4][3] = {{-1, -1, -1}, {1, 0, 0}, {0, 1, 0}, {0, 0, 1}};
      if (kind == SolidKind::tet4) {
        for (int a = 0; a < 4; ++a) N(a) = L[a], dN.row(a) << dL[a][0], dL[a][1], dL[a][2];
        return;
      }
      for (int a = 0; a < 4; ++a) {
        N(a) = L[a] * (2 * L[a] - 1);
        for (int d = 0; d < 3; ++d) dN(a, d) = (4 * L[a] - 1) * dL[a][d];
      }
      for (int e = 0; e < 6; ++e) {
        const int i = kTetEdges[e][0], j = kTetEdges[e][1];
        N(4 + e) = 4 * L[i] * L[j];
        for (int d = 0; d < 3; ++d) dN(4 + e, d) = 4 * (dL[i][d] * L[j] + L[i] * dL[j][d]);
      }
      return;
    }
  }
}

LameConstants lame_constants(const Material& m) {
  const double E = m.youngs_modulus, nu = m.poisson_ratio;
  return {E * nu / ((1 + nu) * (1 - 2 * nu)), E / (2 * (1 + nu))};
}

SolidRule solid_rule(SolidKind kind, bool force, int points_per_direction) {
  const bool tet = kind == SolidKind::tet4 || kind == SolidKind::tet10;
  require(points_per_direction >= 0 && points_per_direction <= 10, "solid quadrature points per direction", points_per_direction,
          "need 0 (exact for affine elements) or 1..10");
  int n = points_per_direction;
  if (n == 0) {
    switch (kind) {
      case SolidKind::hex8: n = force ? 3 : 2; break;
      case SolidKind::hex20:
      case SolidKind::hex27: n = force ? 5 : 3; break;
      case SolidKind::tet4: n = force ? 1 : 2; break;
      case SolidKind::tet10: n = 3; break;
    }
  }
  // tet10 by default: the symmetric 14-point rule, exact for the same degree 5 as the 27-point
  // conical one (mass degree 4, cubic force degree 4 on affine elements) at half the points.
  const detail::QuadratureRule q = kind == SolidKind::tet10 && points_per_direction == 0 ? detail::tetrahedron_rule_degree5()
                                   : tet                                                 ? detail::tetrahedron_rule(n)
                                                                                         : detail::hexahedron_rule(n);
  SolidRule rule;
  rule.points = static_cast<int>(q.points.size());
  rule.weights = q.weights;
  const int nodes = solid_node_count(kind);
  rule.values.resize(rule.points, nodes);
  rule.gradients.resize(static_cast<Eigen::Index>(rule.points) * nodes, 3);
  Eigen::VectorXd N;
  Eigen::MatrixXd dN;
  for (int p = 0; p < rule.points; ++p) {
    solid_shape(kind, q.points[static_cast<std::size_t>(p)], N, dN);
    rule.values.row(p) = N.transpose();
    rule.gradients.middleRows(static_cast<Eigen::Index>(p) * nodes, nodes) = dN;
  }
  return rule;
}

SolidElement::SolidElement(SolidKind kind, const Eigen::MatrixXd& coordinates, const Material& material, const SolidRule& linear_rule,
                           const SolidRule& force_rule)
    : kind_(kind), x_(coordinates), material_(material), linear_(&linear_rule) {
  const int n = solid_node_count(kind);
  require(coordinates.rows() == n && coordinates.cols() == 3, "solid element coordinates", std::to_string(coordinates.rows()) + " x " + std::to_string(coordinates.cols()),
          "need " + std::to_string(n) + " x 3 for " + solid_kind_name(kind));
  const auto check = [&](double det) {
    if (!(det > 0))
      throw Error("element", solid_kind_name(kind) + " with det J = " + to_display(det) + " at a quadrature point",
                  "need det J > 0 (this element is inverted or degenerate: check its node order and coordinates)");
  };
  Eigen::Matrix3d inverse, first_inverse;
  double spread = 0;
  for (int p = 0; p < force_rule.points; ++p) {
    const auto dN = force_rule.gradients.middleRows(static_cast<Eigen::Index>(p) * n, n);
    const double det = jacobian_and_inverse(x_, dN, inverse);
    check(det);
    if (p == 0) first_inverse = inverse;
    spread = std::max(spread, (inverse - first_inverse).lpNorm<Eigen::Infinity>());
    force_weights_.push_back(force_rule.weights[static_cast<std::size_t>(p)] * det);
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j < 3; ++j) force_inverse_jacobians_.push_back(inverse(i, j));
  }
  // An affine element (constant J) integrates M and K exactly with the linear rule; any other
  // takes the force rule, so that K is the linear part of the force at the same points.
  affine_ = spread <= 1e-12 * first_inverse.lpNorm<Eigen::Infinity>();
  if (!affine_) linear_ = &force_rule;
  const SolidRule& rule = *linear_;
  for (int p = 0; p < rule.points; ++p) {
    const auto dN = rule.gradients.middleRows(static_cast<Eigen::Index>(p) * n, n);
    const double det = jacobian_and_inverse(x_, dN, inverse);
    check(det);
    linear_weights_.push_back(rule.weights[static_cast<std::size_t>(p)] * det);
    linear_gradients_.push_back(dN * inverse);
  }
}

Eigen::MatrixXd SolidElement::mass() const {
  const int n = node_count();
  Eigen::MatrixXd scalar = Eigen::MatrixXd::Zero(n, n);
  for (int p = 0; p < linear_->points; ++p) {
    const Eigen::RowVectorXd N = linear_->values.row(p);
    scalar += linear_weights_[static_cast<std::size_t>(p)] * N.transpose() * N;
  }
  scalar *= material_.density;
  Eigen::MatrixXd m = Eigen::MatrixXd::Zero(3 * n, 3 * n);
  for (int a = 0; a < n; ++a)
    for (int b = 0; b < n; ++b)
      for (int i = 0; i < 3; ++i) m(3 * a + i, 3 * b + i) = scalar(a, b);
  return m;
}

Eigen::MatrixXd SolidElement::stiffness() const {
  const Eigen::Matrix<double, 6, 6> D = elasticity(material_);
  Eigen::MatrixXd k = Eigen::MatrixXd::Zero(dof_count(), dof_count());
  for (std::size_t p = 0; p < linear_gradients_.size(); ++p) {
    const Eigen::MatrixXd B = voigt_strain(linear_gradients_[p]);
    k.noalias() += linear_weights_[p] * B.transpose() * D * B;
  }
  return k;
}

Eigen::MatrixXd SolidElement::strain_operator() const {
  // D = L L^T (Cholesky; D is positive definite for nu in (-1, 1/2)): rows sqrt(w) L^T B.
  const Eigen::Matrix<double, 6, 6> D = elasticity(material_);
  const Eigen::Matrix<double, 6, 6> Lt = D.llt().matrixU();
  Eigen::MatrixXd rows(6 * static_cast<Eigen::Index>(linear_gradients_.size()), dof_count());
  for (std::size_t p = 0; p < linear_gradients_.size(); ++p)
    rows.middleRows(6 * static_cast<Eigen::Index>(p), 6) = std::sqrt(linear_weights_[p]) * Lt * voigt_strain(linear_gradients_[p]);
  return rows;
}

Eigen::VectorXd SolidElement::body_load(const Eigen::Vector3d& b) const {
  const int n = node_count();
  Eigen::VectorXd f = Eigen::VectorXd::Zero(3 * n);
  for (int p = 0; p < linear_->points; ++p)
    for (int a = 0; a < n; ++a) f.segment<3>(3 * a) += linear_weights_[static_cast<std::size_t>(p)] * linear_->values(p, a) * b;
  return f;
}

double SolidElement::volume() const {
  double v = 0;
  for (double w : linear_weights_) v += w;
  return v;
}

}  // namespace ssmkit::fem
