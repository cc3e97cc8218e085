// A computed (time-periodic) spectral submanifold as a Taylor-Fourier expansion
//   W(p, phi; D) = sum_{m, h} W_{m,h} p^{m_p} D^{m_D} e^{i h phi},   R(p, phi; D) likewise,
// over the master coordinates p (d of them) and the control coefficients D (n_p, treated as
// parameters with zero eigenvalue: their degree is the eps order), with the invariance equation
//   B (DW R + Omega dW/dphi) = A W + F(W) + sum_i f_i(W) kappa_i(H W, phi; D).
// Autonomous SSMs are the case n_p = 0 (one harmonic, h = 0).
#pragma once

#include <ssmkit/ssm/feedback_law.hpp>
#include <ssmkit/ssm/first_order_system.hpp>
#include <ssmkit/ssm/spectrum.hpp>

#include <Eigen/Core>

#include <complex>
#include <string>
#include <utility>
#include <vector>

namespace ssmkit::ssm {

enum class ParametrizationStyle {
  graph,        ///< every master component into R: W has no master component beyond order 1, p = U_E^* B z
  normal_form,  ///< only (near-)resonant components into R (the simplest reduced dynamics)
};
/// "graph" | "normal_form", the names configs and results.json use.
std::string to_string(ParametrizationStyle style);

struct SsmOptions {
  int order = 5;      ///< Taylor order in p, 1..60
  int eps_order = 1;  ///< highest degree in D (periodic_ssm only), 0..8; harmonics |h| <= eps_order * law harmonics
  ParametrizationStyle style = ParametrizationStyle::graph;
  double normal_form_tolerance = 0.1;  ///< normal form keeps (m, h, j) in R when |s - lambda_j| <= tol |lambda_j|
  ResonanceOptions resonance;          ///< outer (near-)resonance reporting; a violation throws
  void validate() const;
};

struct SsmSummary {
  ResonanceReport resonance;  ///< outer resonances of every shift used
  long coefficients = 0;      ///< (m, h) pairs solved
  long factorizations = 0;    ///< distinct (shift, kept set) factorised
  double min_rcond = 1;       ///< worst reciprocal condition of a bordered solve
  double seconds = 0;
};

class SsmExpansion {
 public:
  struct Point {
    Eigen::VectorXcd W;      ///< N
    Eigen::MatrixXcd DW;     ///< N x d, dW/dp
    Eigen::VectorXcd W_phi;  ///< N, dW/dphi
    Eigen::VectorXcd R;      ///< d
  };

  [[nodiscard]] int dimension() const { return d_; }
  [[nodiscard]] int state_dimension() const { return n_; }
  [[nodiscard]] int parameter_count() const { return np_; }
  [[nodiscard]] int order() const { return p_order_; }
  [[nodiscard]] int eps_order() const { return eps_order_; }
  [[nodiscard]] int max_harmonic() const { return max_harmonic_; }
  [[nodiscard]] double omega() const { return law_.omega; }
  [[nodiscard]] ParametrizationStyle style() const { return style_; }
  [[nodiscard]] const MasterSubspace& master() const { return master_; }
  [[nodiscard]] const PeriodicFeedbackLaw& law() const { return law_; }
  [[nodiscard]] const SsmSummary& summary() const { return summary_; }

  // Coefficient access. Monomial i has exponents (m_p, m_D) = exponents(i) (d + n_p entries,
  // ordered by total order, index 0 = constant); harmonic h in -max_harmonic..max_harmonic.
  [[nodiscard]] Eigen::Index monomial_count() const { return static_cast<Eigen::Index>(p_orders_.size()); }
  [[nodiscard]] std::vector<int> exponents(Eigen::Index i) const;
  [[nodiscard]] int d_order(Eigen::Index i) const { return orders_[static_cast<std::size_t>(i)] - p_orders_[static_cast<std::size_t>(i)]; }
  [[nodiscard]] int p_order(Eigen::Index i) const { return p_orders_[static_cast<std::size_t>(i)]; }
  /// (parent, variable): monomial i = monomial parent * x_variable, x = (p, D); (-1, -1) for i = 0.
  [[nodiscard]] std::pair<Eigen::Index, int> parent(Eigen::Index i) const { return parents_[static_cast<std::size_t>(i)]; }
  [[nodiscard]] Eigen::Ref<const Eigen::MatrixXcd> W(int harmonic) const { return W_[slot(harmonic)]; }  ///< N x monomials
  [[nodiscard]] Eigen::Ref<const Eigen::MatrixXcd> R(int harmonic) const { return R_[slot(harmonic)]; }  ///< d x monomials

  /// W, dW/dp, dW/dphi and R at (p, phi, D); p complex (conjugate pairs for complex masters).
  [[nodiscard]] Point evaluate(const Eigen::VectorXcd& p, double phi, const Eigen::VectorXd& D) const;
  [[nodiscard]] Eigen::VectorXcd parametrization(const Eigen::VectorXcd& p, double phi = 0, const Eigen::VectorXd& D = {}) const;
  [[nodiscard]] Eigen::VectorXcd reduced_dynamics(const Eigen::VectorXcd& p, double phi = 0, const Eigen::VectorXd& D = {}) const;
  /// B (DW R + Omega W_phi) - A W - F(W) - sum_i f_i(W) kappa_i(H W, phi; D), with the system's
  /// own (Taylor) F: zero up to the truncation orders.
  [[nodiscard]] Eigen::VectorXcd invariance_residual(const FirstOrderSystem& system, const Eigen::VectorXcd& p,
                                                     double phi = 0, const Eigen::VectorXd& D = {}) const;

 private:
  friend class SsmBuilder;
  [[nodiscard]] std::size_t slot(int h) const;

  int n_ = 0, d_ = 0, np_ = 0, p_order_ = 0, eps_order_ = 0, max_harmonic_ = 0, law_harmonic_ = 0;
  ParametrizationStyle style_ = ParametrizationStyle::graph;
  MasterSubspace master_;
  PeriodicFeedbackLaw law_;
  std::vector<int> exponents_, orders_, p_orders_;
  std::vector<std::pair<Eigen::Index, int>> parents_;
  std::vector<Eigen::Index> lowered_p_;  ///< monomial x d: index of m - e_j (-1 if m_j = 0)
  std::vector<Eigen::MatrixXcd> W_, R_;  ///< one per harmonic slot h + max_harmonic
  SsmSummary summary_;
};

/// The autonomous SSM tangent to the master subspace: W(p), R(p) to Taylor order options.order
/// ((A - Lambda_m B) W_m = B V_E R_m - h_m, docs/ARCHITECTURE.md, Autonomous SSM). Throws ssmkit::Error for invalid
/// options/system, an unstable spectrum, or an outer resonance up to the order.
SsmExpansion autonomous_ssm(const FirstOrderSystem& system, const Spectrum& spectrum, const MasterSubspace& master,
                            const SsmOptions& options = {});

/// The time-periodic SSM of the closed loop B z' = A z + F(z) + sum_i f_i(z) kappa_i(Hz, Omega t; D):
/// Taylor in p to options.order, in D to options.eps_order, Fourier in phi (|h| <= eps_order x
/// law harmonics), shifts Lambda_m + i h Omega. Throws as autonomous_ssm, plus for an invalid law.
SsmExpansion periodic_ssm(const FirstOrderSystem& system, const Spectrum& spectrum, const MasterSubspace& master,
                          const PeriodicFeedbackLaw& law, const SsmOptions& options = {});

}  // namespace ssmkit::ssm
