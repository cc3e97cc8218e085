// Golub-Welsch: the nodes of the n-point Gauss rule of a weight are the eigenvalues of the
// symmetric tridiagonal Jacobi matrix of its orthogonal polynomials' three-term recurrence, the
// weights mu_0 v_0k^2 (v_k the normalised eigenvectors, mu_0 the weight's integral). For the
// Jacobi weight (1 - t)^a (1 + t)^b with b = 0 the recurrence coefficients are
//   diag_k = (b^2 - a^2) / ((2k + a + b)(2k + a + b + 2)),
//   off_k  = sqrt(4 k (k + a)(k + b)(k + a + b) / ((2k + a + b)^2 (2k + a + b + 1)(2k + a + b - 1))).
#include "gauss_rules.hpp"

#include <array>
#include <utility>

#include <ssmkit/core/error.hpp>

#include <Eigen/Eigenvalues>

#include <cmath>

namespace ssmkit::fem::detail {

void gauss_jacobi(int n, double alpha, std::vector<double>& nodes, std::vector<double>& weights) {
  require(n >= 1, "gauss_jacobi points", n, "need at least 1");
  require(alpha > -1, "gauss_jacobi alpha", alpha, "need alpha > -1");
  const double a = alpha, b = 0.0, ab = a + b;
  Eigen::MatrixXd jacobi = Eigen::MatrixXd::Zero(n, n);
  for (int k = 0; k < n; ++k) {
    const double s = 2.0 * k + ab;
    jacobi(k, k) = k == 0 ? (b - a) / (ab + 2) : (b * b - a * a) / (s * (s + 2));
    if (k >= 1) {
      const double off = std::sqrt(4.0 * k * (k + a) * (k + b) * (k + ab) / (s * s * (s + 1) * (s - 1)));
      jacobi(k, k - 1) = jacobi(k - 1, k) = off;
    }
  }
  const double mu0 = std::pow(2.0, ab + 1) * std::tgamma(a + 1) * std::tgamma(b + 1) / std::tgamma(ab + 2);
  const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eig(jacobi);
  nodes.resize(static_cast<std::size_t>(n));
  weights.resize(static_cast<std::size_t>(n));
  for (int k = 0; k < n; ++k) {
    nodes[static_cast<std::size_t>(k)] = eig.eigenvalues()(k);
    weights[static_cast<std::size_t>(k)] = mu0 * eig.eigenvectors()(0, k) * eig.eigenvectors()(0, k);
  }
}

QuadratureRule hexahedron_rule(int n) {
  std::vector<double> t, w;
  gauss_jacobi(n, 0.0, t, w);
  QuadratureRule rule;
  for (int k = 0; k < n; ++k)
    for (int j = 0; j < n; ++j)
      for (int i = 0; i < n; ++i) {
        rule.points.emplace_back(t[i], t[j], t[k]);
        rule.weights.push_back(w[i] * w[j] * w[k]);
      }
  return rule;
}

QuadratureRule tetrahedron_rule(int n) {
  // t in [-1, 1] -> s = (1 + t)/2 in [0, 1]: (1 - s)^a ds = (1 - t)^a dt / 2^(a + 1).
  std::vector<double> tu, wu, tv, wv, tw, ww;
  gauss_jacobi(n, 2.0, tu, wu);
  gauss_jacobi(n, 1.0, tv, wv);
  gauss_jacobi(n, 0.0, tw, ww);
  QuadratureRule rule;
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j)
      for (int k = 0; k < n; ++k) {
        const double u = (1 + tu[i]) / 2, v = (1 + tv[j]) / 2, s = (1 + tw[k]) / 2;
        rule.points.emplace_back(u, v * (1 - u), s * (1 - u) * (1 - v));
        rule.weights.push_back(wu[i] / 8 * wv[j] / 4 * ww[k] / 2);
      }
  return rule;
}

QuadratureRule tetrahedron_rule_degree5() {
  // Barycentric orbits (L0, L1, L2, L3) with the reference point (L1, L2, L3); weights sum to 1/6.
  constexpr double a1 = 0.09273525031089122640, w1 = 0.01224884051939365826;
  constexpr double a2 = 0.31088591926330060980, w2 = 0.01878132095300264180;
  constexpr double b = 0.04550370412564964949, w3 = 0.007091003462846911073;
  QuadratureRule rule;
  const auto add = [&](const std::array<double, 4>& L, double w) {
    rule.points.emplace_back(L[1], L[2], L[3]);
    rule.weights.push_back(w);
  };
  for (const auto& [a, w] : {std::pair{a1, w1}, std::pair{a2, w2}})
    for (int k = 0; k < 4; ++k) {
      std::array<double, 4> L{a, a, a, a};
      L[static_cast<std::size_t>(k)] = 1 - 3 * a;
      add(L, w);
    }
  for (int i = 0; i < 4; ++i)
    for (int j = i + 1; j < 4; ++j) {
      std::array<double, 4> L{b, b, b, b};
      L[static_cast<std::size_t>(i)] = L[static_cast<std::size_t>(j)] = 0.5 - b;
      add(L, w3);
    }
  return rule;
}

}  // namespace ssmkit::fem::detail
