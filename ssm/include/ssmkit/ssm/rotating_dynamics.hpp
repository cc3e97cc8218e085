// The reduced dynamics of a 2m-D normal form under resonant forcing, made autonomous by rotating each
// master coordinate with its share of the forcing frequency:
//   q_j' = sum over row j's monomials c prod_l q_l^{a_l} conj(q_l)^{b_l}
//        + eps sum over row j's forcing terms c_F(Omega) prod_l q_l^{a_l} conj(q_l)^{b_l} e^{i h Omega t},  j = 0..m-1,
// with the linear terms (lambda_j q_j, and any resonant q_k) among the monomials. The forcing terms are the kept
// (near-resonant) part of the non-autonomous SSM's R_1(p, Omega t): the p^0 term (all exponents 0) is the load's
// projection on the master, higher ones come from the O(eps) part to order > 0 in p; their coefficients depend on
// Omega (the O(eps) part is solved at the Chebyshev points of the sweep's range: OmegaSeries).
// With w_j = q_j e^{-i r_j Omega t}
//   w_j' = -i r_j Omega w_j + sum c prod_l w_l^{a_l} conj(w_l)^{b_l} + eps sum c_F(Omega) prod_l w_l^{a_l} conj(w_l)^{b_l},
// autonomous because every kept term of row j is resonant at the ratios: sum_l r_l (a_l - b_l) (+ h) = r_j.
// This is the one forced-response model of every normal-form SSM (2-D and 2m-D, any order of the
// non-autonomous part): docs/ARCHITECTURE.md, "Forced response".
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

/// A coefficient's dependence on the forcing frequency Omega over [lo, hi]: the Chebyshev series
/// sum_n c_n T_n(s), s = (2 Omega - lo - hi) / (hi - lo), interpolating values given at nodes(lo, hi, n).
/// A constant has one coefficient. Outside [lo, hi] the polynomial extrapolates (the forced response keeps
/// Omega inside the range it was built for).
class OmegaSeries {
 public:
  OmegaSeries() = default;  ///< the constant 0
  static OmegaSeries constant(std::complex<double> c);
  /// The interpolant through values[k] at nodes(lo, hi, values.size())[k]. Throws ssmkit::Error unless
  /// lo < hi are finite and the values are non-empty and finite.
  static OmegaSeries interpolate(double lo, double hi, const std::vector<std::complex<double>>& values);
  /// The n Chebyshev points of the first kind on [lo, hi]: (lo + hi) / 2 + (hi - lo) / 2 cos(pi (k + 1/2) / n),
  /// k = 0..n-1 (descending). Throws ssmkit::Error unless n >= 1 and lo < hi are finite.
  static std::vector<double> nodes(double lo, double hi, int n);

  [[nodiscard]] std::complex<double> value(double omega) const;
  [[nodiscard]] std::complex<double> derivative(double omega) const;  ///< d/dOmega
  /// c_0, c_1, ...: the series' coefficients. The last ones' size estimates the interpolation error
  /// (geometric decay for a coefficient analytic around [lo, hi]).
  [[nodiscard]] const std::vector<std::complex<double>>& coefficients() const { return c_; }
  [[nodiscard]] double low() const { return lo_; }
  [[nodiscard]] double high() const { return hi_; }

 private:
  double lo_ = -1, hi_ = 1;
  std::vector<std::complex<double>> c_{std::complex<double>(0)};
};

/// One forcing term eps^n c(Omega) prod_l q_l^{a_l} conj(q_l)^{b_l} e^{i harmonic Omega t} of row `row` (n = 1: the
/// O(eps) part; n > 1: products of the load, e.g. the eps^3 e^{3 i Omega t} term of a superharmonic resonance).
struct ForcingMonomial {
  int row = 0;                  ///< j in [0, m)
  std::vector<int> exponents;   ///< 2m entries >= 0 (all 0: the p^0 term, the load's projection)
  int harmonic = 1;             ///< h, any integer: the term turns as e^{i h Omega t} (a conjugate load harmonic: h < 0)
  OmegaSeries coefficient;      ///< per unit eps^n, finite
  int eps_power = 1;            ///< n >= 1: the power of eps the term carries
};

struct PhaseRotatedNormalForm {
  std::vector<int> ratios;                    ///< r_j >= 1, one per master pair: q_j answers at r_j Omega (r_j Omega ~ omega_j)
  std::vector<ResonantMonomial> monomials;    ///< the kept autonomous terms, linear ones included; each resonant at the ratios
  std::vector<ForcingMonomial> forcing;       ///< the kept O(eps) terms, each resonant at the ratios (empty: unforced)

  /// The p^0 forcing eps c e^{i h Omega t} of row j, constant in Omega.
  static ForcingMonomial constant_forcing(int row, int modes, std::complex<double> c, int harmonic);

  /// Throws ssmkit::Error naming every violation: sizes, exponents, non-finite values, and each term not
  /// resonant at the ratios (with its phase sum_l r_l (a_l - b_l) (+ h) against r_j).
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
  /// dx'/dOmega: (Re, Im of -i r_j w_j) plus eps times the forcing terms with their coefficients' derivatives.
  [[nodiscard]] Eigen::VectorXd d_omega(const Eigen::VectorXd& x, double omega, double eps) const;
  /// dx'/deps: the forcing terms at (x, Omega), each times n eps^{n-1} (terms of power n = 1 do not depend on eps).
  [[nodiscard]] Eigen::VectorXd d_epsilon(const Eigen::VectorXd& x, double omega, double eps = 1) const;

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
