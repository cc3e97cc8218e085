#include <ssmkit/ssm/ssm_response.hpp>

#include <ssmkit/core/error.hpp>

#include <cmath>
#include <numbers>

namespace ssmkit::ssm {
namespace {

using cd = std::complex<double>;

void require_pair(const MechanicalSsm& ssm, const char* who) {
  require(ssm.dimension() == 2 && ssm.master_eigenvalues()(0).imag() > 0 && ssm.conjugate_coordinate()[0] == 1,
          std::string(who) + ": SSM", std::to_string(ssm.dimension()) + "-D",
          "a 2-D SSM of one complex-conjugate pair (q, conj q)");
}

/// max over a 2 pi-periodic phase of |g(phi)|: 256 samples, then golden-section refinement of the best.
template <class F>
double max_over_phase(F&& g) {
  constexpr int samples = 256;
  const double step = 2 * std::numbers::pi / samples;
  int best = 0;
  double best_value = -1;
  for (int i = 0; i < samples; ++i) {
    const double v = std::abs(g(i * step));
    if (v > best_value) best_value = v, best = i;
  }
  double a = (best - 1) * step, b = (best + 1) * step;
  const double r = (std::sqrt(5.0) - 1) / 2;
  double c = b - r * (b - a), d = a + r * (b - a), fc = std::abs(g(c)), fd = std::abs(g(d));
  for (int it = 0; it < 60 && b - a > 1e-12; ++it) {
    if (fc > fd) b = d, d = c, fd = fc, c = b - r * (b - a), fc = std::abs(g(c));
    else a = c, c = d, fc = fd, d = a + r * (b - a), fd = std::abs(g(d));
  }
  return std::max({best_value, fc, fd});
}

/// Real output of the autonomous rows at q = rho e^{i theta}: sum_m Y_m rho^|m| e^{i (m1 - m2) theta}.
double autonomous_output(const MechanicalSsm& ssm, const Eigen::RowVectorXcd& Y, double rho, double theta, int order) {
  Eigen::VectorXcd p(2);
  p << std::polar(rho, theta), std::polar(rho, -theta);
  return (Y * ssm.monomials(p, order))(0).real();
}

double forced_output(const ForcedPart& part, const Eigen::RowVectorXcd& Y1, double phase) {
  double y = 0;
  for (std::size_t h = 0; h < part.harmonics.size(); ++h) {
    const int k = part.harmonics[h];
    const cd term = Y1(static_cast<Eigen::Index>(h)) * std::polar(1.0, k * phase);
    y += k == 0 ? term.real() : 2 * term.real();
  }
  return part.eps * y;
}

}  // namespace

NormalFormCoefficients normal_form_coefficients(const MechanicalSsm& ssm, int order) {
  require_pair(ssm, "normal_form_coefficients");
  require(ssm.style() == ParametrizationStyle::normal_form, "normal_form_coefficients: SSM style", "graph",
          "a normal-form SSM (the backbone and the polar forced response need it)");
  const int top = order <= 0 ? ssm.order() : std::min(order, ssm.order());
  NormalFormCoefficients nf;
  nf.lambda = ssm.master_eigenvalues()(0);
  for (int k = 1; 2 * k + 1 <= top; ++k) nf.gamma.push_back(ssm.reduced()(0, ssm.index_set().index_of({k + 1, k})));
  return nf;
}

Eigen::RowVectorXcd output_coefficients(const MechanicalSsm& ssm, const Eigen::SparseMatrix<double>& H, int row) {
  require(row >= 0 && row < H.rows() && H.cols() == ssm.dof(), "output row", row, "a row of the N-column output matrix H");
  const Eigen::RowVectorXd h = H.row(row);
  return h.cast<cd>() * ssm.displacement();
}

Eigen::RowVectorXcd output_coefficients(const ForcedPart& part, const Eigen::SparseMatrix<double>& H, int row) {
  require(row >= 0 && row < H.rows() && H.cols() == part.w.rows(), "output row", row, "a row of the N-column output matrix H");
  const Eigen::RowVectorXd h = H.row(row);
  return h.cast<cd>() * part.w;
}

double backbone_amplitude(const MechanicalSsm& ssm, const Eigen::RowVectorXcd& Y, double rho, int order) {
  require_pair(ssm, "backbone_amplitude");
  return max_over_phase([&](double theta) { return autonomous_output(ssm, Y, rho, theta, order); });
}

double orbit_amplitude(const MechanicalSsm& ssm, const Eigen::RowVectorXcd& Y, const ForcedPart& part,
                       const Eigen::RowVectorXcd& Y1, double rho, double psi, int order) {
  require_pair(ssm, "orbit_amplitude");
  return max_over_phase([&](double phase) { return autonomous_output(ssm, Y, rho, phase + psi, order) + forced_output(part, Y1, phase); });
}

void orbit_state(const MechanicalSsm& ssm, const ForcedPart& part, double rho, double psi, int order, Eigen::VectorXd& x,
                 Eigen::VectorXd& v) {
  require_pair(ssm, "orbit_state");
  Eigen::VectorXcd p(2);
  p << std::polar(rho, psi), std::polar(rho, -psi);
  // On the orbit q(t) = rho e^{i (Omega t + psi)}, so at t = 0 the master coordinates are p; the
  // velocity is the SSM's own V(p) plus the forced part's velocity coefficients.
  x = ssm.displacement_at(p, order).real();
  v = ssm.velocity_at(p, order).real();
  for (std::size_t h = 0; h < part.harmonics.size(); ++h) {
    const double weight = part.harmonics[h] == 0 ? 1.0 : 2.0;
    x += part.eps * weight * part.w.col(static_cast<Eigen::Index>(h)).real();
    v += part.eps * weight * part.u.col(static_cast<Eigen::Index>(h)).real();
  }
}

}  // namespace ssmkit::ssm
