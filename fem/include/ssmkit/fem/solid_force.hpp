// The St. Venant-Kirchhoff internal force of a solid mesh, total Lagrangian, in quadrature form
// (no global tensors). At each force-rule point p of element e, with H = grad_X u (3 x 3),
//     F = I + H,  E = (H + H^T + H^T H) / 2,  S = lambda tr(E) I + 2 mu E,  P = F S,
// the internal force is f_int(a, i) = sum_p w_p P_iJ dN_a/dX_J; K x is its linear part
// (P_lin = S(sym H)) and this class holds the rest,
//     f(x) = f2 + f3,   P - P_lin = H S(sym H) + S(H^T H / 2)  [quadratic]  +  H S(H^T H / 2)  [cubic],
// the gradient of sum_p w_p [1/2 E:C:E - 1/2 sym H:C:sym H] (energy()). H is computed from the
// shared reference gradients and each point's inverse Jacobian: grad_X N = (dN/dxi) J^-1.
// Memory: 10 doubles per point plus 3 n ints per element (n nodes): for hex27 with the exact
// 5 x 5 x 5 rule about 1.0 kB per element, ~30 bytes per DOF on a 27-node brick mesh.
#pragma once

#include <ssmkit/core/nonlinear_force.hpp>
#include <ssmkit/fem/solid_element.hpp>

#include <Eigen/SparseCore>

#include <memory>
#include <vector>

namespace ssmkit::fem {

class SolidForce final : public NonlinearForce {
 public:
  struct Data {
    SolidKind kind = SolidKind::hex27;
    LameConstants lame;
    SolidRule rule;                          ///< the force rule (solid_element.hpp)
    Eigen::Index dof = 0;                    ///< N free DOF
    std::vector<int> element_dofs;           ///< element_count x 3 n: free index of node a, component i at a 3 + i; -1 fixed
    std::vector<double> weights;             ///< element_count x points: rule weight x det J
    std::vector<double> inverse_jacobians;   ///< element_count x points x 9, row-major J^-1
  };
  /// Throws ssmkit::Error on inconsistent sizes or a DOF index outside [-1, dof).
  explicit SolidForce(Data data);

  Eigen::Index dof() const override { return d_.dof; }
  void evaluate(const Eigen::Ref<const Eigen::VectorXd>& x, Eigen::Ref<Eigen::VectorXd> f) const override;
  /// df/dx at x (without K): per point dP/dH - dP_lin/dH, A_iJkL = delta_ik S_JL + lambda F_iJ F_kL
  /// + mu ((F F^T)_ik delta_JL + F_iL F_kJ) minus its value at F = I, S = 0. Symmetric.
  Eigen::SparseMatrix<double> tangent(const Eigen::Ref<const Eigen::VectorXd>& x) const override;
  void quadratic(const Eigen::Ref<const Eigen::VectorXcd>& a, const Eigen::Ref<const Eigen::VectorXcd>& b,
                 Eigen::Ref<Eigen::VectorXcd> out) const override;
  void cubic(const Eigen::Ref<const Eigen::VectorXcd>& a, const Eigen::Ref<const Eigen::VectorXcd>& b,
             const Eigen::Ref<const Eigen::VectorXcd>& c, Eigen::Ref<Eigen::VectorXcd> out) const override;
  std::size_t memory_bytes() const override;
  /// The quadrature-point composer: per added index m it keeps H_m and S_m = S(sym H_m + Q_m) at
  /// the points, Q_m = 1/2 sum_{(a,b)} H_a^T H_b, so that
  ///     [f∘x]_m = sum_p w_p [S(Q_m) + sum_{(a,b)} H_a S_b] : grad N,
  /// which holds the cubic part through the S_b of composed b (it ignores `triples`; its pairs
  /// must list (a, b) with (b, a)). One scatter per m; each unordered pair is one pass over the
  /// points. Memory per index 30 doubles per point (hex27, 5^3 points: 30 kB per element).
  /// add_conjugate conjugates the source's point data (no composition).
  std::unique_ptr<ForceComposer> make_composer() const override;

  /// The nonlinear part of the strain energy (its gradient is f(x)).
  double energy(const Eigen::Ref<const Eigen::VectorXd>& x) const;

  const Data& data() const { return d_; }
  int nodes_per_element() const { return n_; }
  int points_per_element() const { return d_.rule.points; }
  Eigen::Index element_count() const { return elements_; }
  Eigen::Index point_count() const { return elements_ * d_.rule.points; }
  /// Reference gradient dN_a/dxi_K at rule point g (row-major, n x 3 per point).
  const double* reference_gradients(int g) const { return reference_.data() + static_cast<std::size_t>(g) * n_ * 3; }

 private:
  Data d_;
  int n_ = 0;
  Eigen::Index elements_ = 0;
  std::vector<double> reference_;  // points x n x 3, row-major
};

}  // namespace ssmkit::fem
