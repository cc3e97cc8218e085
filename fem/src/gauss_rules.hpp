// Gauss rules for the solid elements (solid_element.hpp): Gauss-Jacobi points by Golub-Welsch,
// tensor rules on the reference hexahedron [-1, 1]^3 and conical (collapsed) product rules on
// the reference tetrahedron {xi, eta, zeta >= 0, xi + eta + zeta <= 1}, and a symmetric 14-point
// rule there (private header).
#pragma once

#include <Eigen/Core>

#include <vector>

namespace ssmkit::fem::detail {

struct QuadratureRule {
  std::vector<Eigen::Vector3d> points;  ///< reference coordinates
  std::vector<double> weights;          ///< > 0, sum = reference volume (8 resp. 1/6)
};

/// n-point Gauss-Jacobi rule for the weight (1 - t)^alpha on [-1, 1] (alpha > -1, n >= 1): exact
/// for polynomials of degree 2 n - 1 times the weight. Nodes ascending, weights > 0.
void gauss_jacobi(int n, double alpha, std::vector<double>& nodes, std::vector<double>& weights);

/// n x n x n Gauss-Legendre points: exact for degree 2 n - 1 in each variable.
QuadratureRule hexahedron_rule(int n);
/// n^3 points, the tetrahedron as the collapsed cube (xi = u, eta = v (1 - u), zeta = w (1 - u)(1 - v))
/// with Gauss-Jacobi weights (1 - u)^2, (1 - v) absorbing the Jacobian: exact for total degree 2 n - 1.
QuadratureRule tetrahedron_rule(int n);
/// The 14-point symmetric rule exact for total degree 5 on the tetrahedron (two 4-point orbits
/// (a, a, a, 1 - 3a) and one 6-point orbit (b, b, 1/2 - b, 1/2 - b) in barycentric coordinates,
/// positive weights, interior points): what tetrahedron_rule(3) integrates exactly, with 14
/// points instead of 27. The orbit parameters solve the rule's moment equations (to 1e-40, then
/// rounded): tests/fem/solid_element_test.cpp checks every monomial of degree <= 5.
QuadratureRule tetrahedron_rule_degree5();

}  // namespace ssmkit::fem::detail
