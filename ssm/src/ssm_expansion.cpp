#include <ssmkit/ssm/ssm_expansion.hpp>

#include <ssmkit/core/error.hpp>

#include <cmath>

namespace ssmkit::ssm {

using cd = std::complex<double>;

std::string to_string(ParametrizationStyle style) { return style == ParametrizationStyle::graph ? "graph" : "normal_form"; }

std::size_t SsmExpansion::slot(int h) const {
  require(h >= -max_harmonic_ && h <= max_harmonic_, "SsmExpansion harmonic", h,
          "|h| <= " + std::to_string(max_harmonic_));
  return static_cast<std::size_t>(h + max_harmonic_);
}

std::vector<int> SsmExpansion::exponents(Eigen::Index i) const {
  require(i >= 0 && i < monomial_count(), "SsmExpansion monomial", i, "an index in 0.." + std::to_string(monomial_count() - 1));
  const int nv = d_ + np_;
  return {exponents_.begin() + i * nv, exponents_.begin() + (i + 1) * nv};
}

SsmExpansion::Point SsmExpansion::evaluate(const Eigen::VectorXcd& p, double phi, const Eigen::VectorXd& D) const {
  require(p.size() == d_, "SsmExpansion::evaluate p length", p.size(), std::to_string(d_));
  require(D.size() == np_, "SsmExpansion::evaluate D length", D.size(), std::to_string(np_));
  const auto S = monomial_count();
  Eigen::VectorXcd x(d_ + np_);
  x.head(d_) = p;
  x.tail(np_) = D.cast<cd>();
  Eigen::VectorXcd mono(S);
  mono(0) = 1.0;
  for (Eigen::Index i = 1; i < S; ++i) mono(i) = mono(parents_[static_cast<std::size_t>(i)].first) * x(parents_[static_cast<std::size_t>(i)].second);
  Point pt;
  pt.W = Eigen::VectorXcd::Zero(n_);
  pt.W_phi = Eigen::VectorXcd::Zero(n_);
  pt.R = Eigen::VectorXcd::Zero(d_);
  pt.DW = Eigen::MatrixXcd::Zero(n_, d_);
  // dp_j p^m = m_j p^{m - e_j}
  Eigen::MatrixXcd dmono = Eigen::MatrixXcd::Zero(S, d_);
  for (Eigen::Index i = 1; i < S; ++i)
    for (int j = 0; j < d_; ++j) {
      const auto lo = lowered_p_[static_cast<std::size_t>(i * d_ + j)];
      if (lo >= 0) dmono(i, j) = static_cast<double>(exponents_[static_cast<std::size_t>(i * (d_ + np_) + j)]) * mono(lo);
    }
  for (int h = -max_harmonic_; h <= max_harmonic_; ++h) {
    const cd e = std::exp(cd(0, h * phi));
    const auto& Wh = W_[slot(h)];
    const Eigen::VectorXcd Wm = Wh * mono;
    pt.W += e * Wm;
    pt.W_phi += cd(0, h) * e * Wm;
    pt.DW += e * (Wh * dmono);
    pt.R += e * (R_[slot(h)] * mono);
  }
  return pt;
}

Eigen::VectorXcd SsmExpansion::parametrization(const Eigen::VectorXcd& p, double phi, const Eigen::VectorXd& D) const {
  return evaluate(p, phi, D.size() == 0 && np_ > 0 ? Eigen::VectorXd::Zero(np_) : D).W;
}

Eigen::VectorXcd SsmExpansion::reduced_dynamics(const Eigen::VectorXcd& p, double phi, const Eigen::VectorXd& D) const {
  return evaluate(p, phi, D.size() == 0 && np_ > 0 ? Eigen::VectorXd::Zero(np_) : D).R;
}

Eigen::VectorXcd SsmExpansion::invariance_residual(const FirstOrderSystem& system, const Eigen::VectorXcd& p, double phi,
                                                    const Eigen::VectorXd& D_in) const {
  require(system.dimension() == n_, "invariance_residual system dimension", system.dimension(), std::to_string(n_));
  const Eigen::VectorXd D = D_in.size() == 0 && np_ > 0 ? Eigen::VectorXd::Zero(np_) : D_in;
  const Point pt = evaluate(p, phi, D);
  const Eigen::MatrixXcd B = system.mass().cast<cd>();
  Eigen::VectorXcd res = B * (pt.DW * pt.R + law_.omega * pt.W_phi) - system.A.cast<cd>() * pt.W;
  if (!system.F.empty()) res -= system.F.evaluate<cd>(pt.W);
  const Eigen::VectorXcd y = system.H.cast<cd>() * pt.W;
  for (int q = 0; q < np_; ++q) {
    const auto& t = law_.terms[static_cast<std::size_t>(q)];
    cd basis = t.trig == Trig::cosine ? std::cos(t.harmonic * phi) : std::sin(t.harmonic * phi);
    for (std::size_t r = 0; r < t.output_powers.size(); ++r)
      for (int k = 0; k < t.output_powers[r]; ++k) basis *= y(static_cast<Eigen::Index>(r));
    res -= system.inputs[static_cast<std::size_t>(t.input)].evaluate<cd>(pt.W) * (D(q) * basis);
  }
  return res;
}

}  // namespace ssmkit::ssm
