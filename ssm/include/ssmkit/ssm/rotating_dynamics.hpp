// The reduced dynamics of a 2m-D normal form under resonant forcing, made autonomous by rotating each
// master coordinate with its share of the forcing frequency:
//   q_j' = sum over row j's monomials c prod_l q_l^{a_l} conj(q_l)^{b_l} + eps f_j e^{i r_j Omega t},  j = 0..m-1,
// with the linear terms (lambda_j q_j, and any resonant q_k) among the monomials. With w_j = q_j e^{-i r_j Omega t}
//   w_j' = -i r_j Omega w_j + sum c prod_l w_l^{a_l} conj(w_l)^{b_l} + eps f_j,
// autonomous because every kept monomial of row j is resonant at the ratios: sum_l r_l (a_l - b_l) = r_j.
// Fixed points are the periodic responses q_j(t) = w_j e^{i r_j Omega t}; the Jacobian's eigenvalues their
// stability (a Hopf point of this system is a torus bifurcation of the response). The state is Cartesian,
// x = (Re w_0, Im w_0, ..., Re w_{m-1}, Im w_{m-1}): regular where a mode is at rest (w_j = 0), where polar
// coordinates are singular. The Jacobian is analytic (Wirtinger derivatives of each monomial).
#pragma once

#include <ssmkit/ssm/continuation.hpp>

#include <Eigen/Core>

#include <complex>
#include <memory>
#include <vector>

namespace ssmkit::ssm {

/// One term c prod_l q_l^{a_l} conj(q_l)^{b_l} of row `row`.
struct ResonantMonomial {
  int row = 0;                          ///< j in [0, m): the equation of q_j
  std::vector<int> exponents;           ///< 2m entries >= 0: the powers of (q_0, conj q_0, ..., q_{m-1}, conj q_{m-1})
  std::complex<double> coefficient{};   ///< finite
};

struct PhaseRotatedNormalForm {
  std::vector<int> ratios;                    ///< r_j >= 1, one per master pair: q_j answers at r_j Omega (r_j Omega ~ omega_j)
  std::vector<ResonantMonomial> monomials;    ///< the kept terms, linear ones included; each resonant at the ratios
  std::vector<std::complex<double>> forcing;  ///< f_j per unit eps at e^{i r_j Omega t}, one per row (0: unforced), finite

  /// Throws ssmkit::Error naming every violation: sizes, exponents, non-finite values, and each monomial
  /// not resonant at the ratios (with its phase sum_l r_l (a_l - b_l) against r_j).
  void validate() const;
};

/// The vector field above in x, with its derivatives. Cheap to copy (shares the form).
class RotatingDynamics {
 public:
  /// Validates the form (throws ssmkit::Error).
  explicit RotatingDynamics(PhaseRotatedNormalForm form);

  [[nodiscard]] int modes() const;  ///< m; the state has 2m entries
  [[nodiscard]] const PhaseRotatedNormalForm& form() const;

  /// x' at (x, Omega, eps). x must have 2m entries (ssmkit::Error otherwise).
  [[nodiscard]] Eigen::VectorXd vector_field(const Eigen::VectorXd& x, double omega, double eps) const;
  /// dx'/dx, 2m x 2m.
  [[nodiscard]] Eigen::MatrixXd jacobian(const Eigen::VectorXd& x, double omega, double eps) const;
  /// dx'/dOmega = (Re, Im of -i r_j w_j).
  [[nodiscard]] Eigen::VectorXd d_omega(const Eigen::VectorXd& x) const;
  /// dx'/deps = (Re f_j, Im f_j).
  [[nodiscard]] Eigen::VectorXd d_epsilon() const;

  /// |w_j| per mode: the normal-form amplitude of each master pair on the periodic response.
  [[nodiscard]] Eigen::VectorXd amplitudes(const Eigen::VectorXd& x) const;

  /// F(x, Omega) at fixed eps, for continue_branch (mu = Omega, rad/s).
  [[nodiscard]] ContinuationProblem frequency_response(double eps) const;
  /// F(x, eps) at fixed Omega (mu = eps: a response-amplitude curve).
  [[nodiscard]] ContinuationProblem amplitude_response(double omega) const;

 private:
  std::shared_ptr<const PhaseRotatedNormalForm> form_;
};

}  // namespace ssmkit::ssm
