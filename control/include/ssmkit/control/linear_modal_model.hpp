// The linear modal ROM of a mechanical closed loop, the baseline the SSM ROM is judged against:
// the same master modes, the same dimension, the same law, no nonlinearity.
// For masters v_j = (phi_j, lambda_j phi_j) with phi_j^T (C + 2 lambda_j M) phi_j = 1
// (docs/ARCHITECTURE.md, Systems: v_j is its own left eigenvector, so the projection of
// B z' = A z + G is q_j' = lambda_j q_j + phi_j^T g, no second eigen solve), the closed loop
//     M x'' + C x' + K x = sum_i b_i kappa_i(y, Omega t; D),   y = Hx x + Hv v,
// truncated to x = sum_j phi_j q_j, v = sum_j lambda_j phi_j q_j, is, in the real coordinates of
// ssm::MechanicalControlledModel (a pair (q, conj q) -> p = (Re q, Im q), a real master itself),
//     x = Phi p,  v = Phi Lambda p,  p' = Lambda p + Psi^T B kappa(Y p, phi; D),
// with Phi = [2 Re phi, -2 Im phi], Lambda = [[Re l, -Im l], [Im l, Re l]], Psi = [Re phi, Im phi]
// per pair. kappa is the law's own evaluation (double and ceres::Jet), so the ROM is exact in the
// law and linear only in the structure. Its "full state" is the stored outputs [y; observed]
// (o + r rows), the same as the SSM ROM's: both satisfy control::ReducedModel and serve the same
// fit, shooting and reports.
#pragma once

#include <ssmkit/control/feedback_law.hpp>
#include <ssmkit/ssm/mechanical_control.hpp>
#include <ssmkit/ssm/mechanical_spectrum.hpp>

#include <Eigen/Core>

#include <vector>

namespace ssmkit::control {

class LinearModalModel {
 public:
  LinearModalModel() = default;

  [[nodiscard]] int dimension() const { return d_; }
  [[nodiscard]] int parameter_count() const { return law_.parameter_count(); }
  [[nodiscard]] double omega() const { return law_.omega; }
  /// o + r: the stored outputs [y; observed].
  [[nodiscard]] int full_dimension() const { return static_cast<int>(outputs_.rows()); }
  [[nodiscard]] int output_count() const { return o_; }
  [[nodiscard]] int observed_count() const { return full_dimension() - o_; }
  [[nodiscard]] const PeriodicFeedbackLaw& law() const { return law_; }

  /// Lambda (d x d), Psi^T B (d x inputs), [Y; O] (o + r x d): p' = Lambda p + Psi^T B u, z = [Y; O] p.
  [[nodiscard]] const Eigen::MatrixXd& state_matrix() const { return lambda_; }
  [[nodiscard]] const Eigen::MatrixXd& input_matrix() const { return input_; }
  [[nodiscard]] const Eigen::MatrixXd& output_matrix() const { return outputs_; }
  /// Phi (N x d): x = Phi p.
  [[nodiscard]] const Eigen::MatrixXd& displacement_basis() const { return phi_; }

  /// dp/dt = Lambda p + Psi^T B kappa(Y p, phi; D), d entries. T: double or ceres::Jet.
  template <class T>
  void reduced_rhs(const T* p, double phi, const T* D, T* dpdt) const {
    thread_local std::vector<T> y, u;
    y.assign(static_cast<std::size_t>(o_), T(0.0));
    u.assign(static_cast<std::size_t>(law_.inputs), T(0.0));
    for (int r = 0; r < o_; ++r)
      for (int j = 0; j < d_; ++j) y[static_cast<std::size_t>(r)] += outputs_(r, j) * p[j];
    law_.evaluate(y.data(), phi, D, u.data());
    for (int i = 0; i < d_; ++i) {
      T s(0.0);
      for (int j = 0; j < d_; ++j) s += lambda_(i, j) * p[j];
      for (int k = 0; k < law_.inputs; ++k) s += input_(i, k) * u[static_cast<std::size_t>(k)];
      dpdt[i] = s;
    }
  }
  /// z = [y; observed] = [Y; O] p, full_dimension() entries.
  template <class T>
  void full_state(const T* p, double /*phi*/, const T* /*D*/, T* z) const {
    for (Eigen::Index r = 0; r < outputs_.rows(); ++r) {
      T s(0.0);
      for (int j = 0; j < d_; ++j) s += outputs_(r, j) * p[j];
      z[r] = s;
    }
  }
  /// p with [Y; O] p = z0 in the least-squares sense (exact for z0 = 0). Throws ssmkit::Error when
  /// the outputs do not see every reduced coordinate (rank < d) or z0 has the wrong size.
  [[nodiscard]] Eigen::VectorXd reduce(const Eigen::VectorXd& z0, double phi, const Eigen::VectorXd& D) const;

 private:
  friend LinearModalModel linear_modal_model(const ssm::MechanicalSpectrum&, const std::vector<int>&,
                                             const PeriodicFeedbackLaw&, const ssm::MechanicalControlPorts&);
  int d_ = 0, o_ = 0;
  PeriodicFeedbackLaw law_;
  Eigen::MatrixXd lambda_, input_, outputs_, phi_;
};

/// The linear modal ROM on the masters `master` (eigenvalue indices into spectrum, closed under
/// conjugation, as for ssm::MechanicalSsmBuilder) for `law` acting through `ports`. Throws
/// ssmkit::Error on bad input: an unknown or repeated index, a pair split, sizes of ports against
/// N and the law (inputs N x law.inputs, Hx/Hv law.outputs x N or empty, Ox/Ov r x N or empty),
/// non-finite entries, a law that does not validate.
LinearModalModel linear_modal_model(const ssm::MechanicalSpectrum& spectrum, const std::vector<int>& master,
                                    const PeriodicFeedbackLaw& law, const ssm::MechanicalControlPorts& ports);

}  // namespace ssmkit::control
