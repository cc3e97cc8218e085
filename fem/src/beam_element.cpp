#include <ssmkit/fem/beam_element.hpp>

#include <ssmkit/core/error.hpp>

#include <array>
#include <cmath>

namespace ssmkit::fem {

void BeamSection::validate() const {
  Violations v;
  v.require(std::isfinite(thickness) && thickness > 0, "geometry.thickness", thickness, "need a thickness > 0 (m)");
  v.require(std::isfinite(width) && width > 0, "geometry.width", width, "need a width > 0 (m)");
  v.throw_if_any("BeamSection");
}

VonKarmanBeamElement::VonKarmanBeamElement(double x1, double x2, const Material& material, const BeamSection& section)
    : length_(x2 - x1), material_(material), section_(section) {
  require(std::isfinite(length_) && length_ > 0, "VonKarmanBeamElement length", length_,
          "need node abscissae x1 < x2 (a positive element length)");
  material_.validate();
  section_.validate();
}

Eigen::MatrixXd VonKarmanBeamElement::mass() const {
  const double l = length_, m = material_.density * section_.area() * l;
  Eigen::MatrixXd me = Eigen::MatrixXd::Zero(6, 6);
  // axial: linear shape functions
  me(0, 0) = me(3, 3) = m / 3.0;
  me(0, 3) = me(3, 0) = m / 6.0;
  // bending: Hermite cubic (w1, th1, w2, th2) at local (1, 2, 4, 5)
  const std::array<int, 4> b{1, 2, 4, 5};
  const double mb[4][4] = {{156, 22 * l, 54, -13 * l},
                           {22 * l, 4 * l * l, 13 * l, -3 * l * l},
                           {54, 13 * l, 156, -22 * l},
                           {-13 * l, -3 * l * l, -22 * l, 4 * l * l}};
  for (int i = 0; i < 4; ++i)
    for (int j = 0; j < 4; ++j) me(b[i], b[j]) = m / 420.0 * mb[i][j];
  return me;
}

Eigen::MatrixXd VonKarmanBeamElement::stiffness() const {
  const double l = length_, ea = material_.youngs_modulus * section_.area();
  const double ei = material_.youngs_modulus * section_.second_moment();
  Eigen::MatrixXd ke = Eigen::MatrixXd::Zero(6, 6);
  ke(0, 0) = ke(3, 3) = ea / l;
  ke(0, 3) = ke(3, 0) = -ea / l;
  const std::array<int, 4> b{1, 2, 4, 5};
  const double kb[4][4] = {{12, 6 * l, -12, 6 * l},
                           {6 * l, 4 * l * l, -6 * l, 2 * l * l},
                           {-12, -6 * l, 12, -6 * l},
                           {6 * l, 2 * l * l, -6 * l, 4 * l * l}};
  const double c = ei / (l * l * l);
  for (int i = 0; i < 4; ++i)
    for (int j = 0; j < 4; ++j) ke(b[i], b[j]) = c * kb[i][j];
  return ke;
}

namespace {
// 5-point Gauss-Legendre on [-1, 1]: exact to degree 9.
constexpr double xi[5] = {0.0, -0.5384693101056831, 0.5384693101056831, -0.9061798459386640, 0.9061798459386640};
constexpr double wt[5] = {0.5688888888888889, 0.4786286704993665, 0.4786286704993665, 0.2369268850561891,
                          0.2369268850561891};
}  // namespace

Eigen::MatrixXd VonKarmanBeamElement::strain_operator() const {
  // EI ∫ w''^2 dx: w'' is linear, its square quadratic, so 2 Gauss points are exact (degree 3);
  // the rows are the Hermite second derivatives at s = (xi + 1) / 2 scaled by sqrt(weight EI).
  // Two bending rows and one membrane row: B is square on the free DOF of a cantilever (3 rows
  // per element, the fewest for K = B^T B), which keeps augmented strain-form systems small.
  const double l = length_, ea = material_.youngs_modulus * section_.area();
  const double ei = material_.youngs_modulus * section_.second_moment();
  constexpr double xi2[2] = {-0.57735026918962576, 0.57735026918962576};  // -+1/sqrt(3), weights 1
  Eigen::MatrixXd b = Eigen::MatrixXd::Zero(3, 6);
  for (int p = 0; p < 2; ++p) {
    const double s = 0.5 * (xi2[p] + 1.0), c = std::sqrt(0.5 * l * ei);
    b(p, 1) = c * (-6 + 12 * s) / (l * l);
    b(p, 2) = c * (-4 + 6 * s) / l;
    b(p, 4) = c * (6 - 12 * s) / (l * l);
    b(p, 5) = c * (-2 + 6 * s) / l;
  }
  const double a = std::sqrt(ea * l);  // EA ∫ u'^2 dx with u' = (u2 - u1) / l
  b(2, 0) = -a / l;
  b(2, 3) = a / l;
  return b;
}

std::vector<VonKarmanPoint> VonKarmanBeamElement::von_karman_points() const {
  // 5 Gauss points: exact to degree 9 >= 8 = degree of eps^2.
  const double l = length_, ea = material_.youngs_modulus * section_.area();
  std::vector<VonKarmanPoint> points(5);
  for (int p = 0; p < 5; ++p) {
    const double s = 0.5 * (xi[p] + 1.0);  // in [0, 1], x = x1 + s l
    VonKarmanPoint& q = points[p];
    q.weight = 0.5 * wt[p] * l;
    q.Bm = Eigen::MatrixXd::Zero(1, 6);
    q.Bm(0, 0) = -1.0 / l;
    q.Bm(0, 3) = 1.0 / l;
    q.G = Eigen::MatrixXd::Zero(1, 6);  // dw/dx of the Hermite shape functions
    q.G(0, 1) = (-6 * s + 6 * s * s) / l;
    q.G(0, 2) = 1 - 4 * s + 3 * s * s;
    q.G(0, 4) = (6 * s - 6 * s * s) / l;
    q.G(0, 5) = -2 * s + 3 * s * s;
    q.Dm = Eigen::MatrixXd::Constant(1, 1, ea);
  }
  return points;
}

Eigen::VectorXd VonKarmanBeamElement::transverse_load(double load_per_unit) const {
  const double l = length_, q = load_per_unit;
  Eigen::VectorXd f = Eigen::VectorXd::Zero(6);
  f(1) = f(4) = q * l / 2;
  f(2) = q * l * l / 12;
  f(5) = -q * l * l / 12;
  return f;
}

}  // namespace ssmkit::fem
