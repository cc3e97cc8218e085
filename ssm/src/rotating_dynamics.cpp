#include <ssmkit/ssm/rotating_dynamics.hpp>

#include <ssmkit/core/error.hpp>

#include <algorithm>
#include <cmath>
#include <numbers>
#include <string>
#include <utility>

namespace ssmkit::ssm {

namespace {

using cd = std::complex<double>;

bool finite(cd z) { return std::isfinite(z.real()) && std::isfinite(z.imag()); }

std::string exponents_text(const std::vector<int>& e) {
  std::string s = "[";
  for (std::size_t k = 0; k < e.size(); ++k) {
    if (k) s += ' ';
    s += std::to_string(e[k]);
  }
  return s + "]";
}

std::string ratios_text(const std::vector<int>& r) {
  std::string s;
  for (std::size_t k = 0; k < r.size(); ++k) {
    if (k) s += ':';
    s += std::to_string(r[k]);
  }
  return s;
}

// The 2m complex variables (w_0, conj w_0, ...) of x, and their powers up to each one's largest exponent.
class Powers {
 public:
  Powers(const Eigen::VectorXd& x, const std::vector<int>& max_exponent) : table_(max_exponent.size()) {
    for (std::size_t v = 0; v < max_exponent.size(); ++v) {
      const std::size_t l = v / 2;
      const cd w(x(static_cast<Eigen::Index>(2 * l)), x(static_cast<Eigen::Index>(2 * l + 1)));
      const cd base = v % 2 == 0 ? w : std::conj(w);
      auto& row = table_[v];
      row.resize(static_cast<std::size_t>(max_exponent[v]) + 1);
      row[0] = 1;
      for (std::size_t p = 1; p < row.size(); ++p) row[p] = row[p - 1] * base;
    }
  }
  // base_v^p, p >= 0.
  [[nodiscard]] cd at(std::size_t v, int p) const { return table_[v][static_cast<std::size_t>(p)]; }

 private:
  std::vector<std::vector<cd>> table_;
};

// Every term's powers of (w_0, conj w_0, ...) and its row, whichever list it comes from.
template <class Term>
void validate_term(Violations& v, const Term& t, const std::string& name, const std::vector<int>& ratios, int harmonic) {
  const std::size_t m = ratios.size();
  const bool row_ok = t.row >= 0 && static_cast<std::size_t>(t.row) < m;
  v.require(row_ok, name + ".row", t.row, "in [0, " + std::to_string(m) + ")");
  const bool size_ok = t.exponents.size() == 2 * m;
  v.require(size_ok, name + ".exponents", exponents_text(t.exponents),
            "2m = " + std::to_string(2 * m) + " powers of (q_0, conj q_0, ...)");
  const bool signs_ok = std::all_of(t.exponents.begin(), t.exponents.end(), [](int e) { return e >= 0; });
  v.require(signs_ok, name + ".exponents", exponents_text(t.exponents), "every power >= 0");
  if (!row_ok || !size_ok || !signs_ok || m == 0) return;
  long phase = harmonic;
  for (std::size_t l = 0; l < m; ++l) phase += static_cast<long>(ratios[l]) * (t.exponents[2 * l] - t.exponents[2 * l + 1]);
  const long target = ratios[static_cast<std::size_t>(t.row)];
  if (phase != target)
    v.add(name, "row " + std::to_string(t.row) + ", exponents " + exponents_text(t.exponents) +
                    (harmonic ? ", harmonic " + std::to_string(harmonic) : std::string()),
          "a term resonant at the ratios " + ratios_text(ratios) + ": its phase sum_l r_l (a_l - b_l)" +
              (harmonic ? " + h" : "") + " = " + std::to_string(phase) + ", row " + std::to_string(t.row) +
              " needs r = " + std::to_string(target));
}

void check_range(double lo, double hi, const char* where) {
  require(std::isfinite(lo) && std::isfinite(hi) && lo < hi, std::string(where) + ": [lo, hi]",
          "[" + std::to_string(lo) + ", " + std::to_string(hi) + "]", "finite with lo < hi");
}

}  // namespace

// ---- OmegaSeries ------------------------------------------------------------------------------

OmegaSeries OmegaSeries::constant(std::complex<double> c) {
  OmegaSeries s;
  s.c_ = {c};
  return s;
}

std::vector<double> OmegaSeries::nodes(double lo, double hi, int n) {
  check_range(lo, hi, "OmegaSeries::nodes");
  require(n >= 1, "OmegaSeries::nodes: n", n, ">= 1");
  std::vector<double> out(static_cast<std::size_t>(n));
  for (int k = 0; k < n; ++k) out[static_cast<std::size_t>(k)] = 0.5 * (lo + hi) + 0.5 * (hi - lo) * std::cos(std::numbers::pi * (k + 0.5) / n);
  return out;
}

OmegaSeries OmegaSeries::interpolate(double lo, double hi, const std::vector<std::complex<double>>& values) {
  check_range(lo, hi, "OmegaSeries::interpolate");
  require(!values.empty(), "OmegaSeries::interpolate: values", "none", "at least one value");
  for (std::size_t k = 0; k < values.size(); ++k)
    require(finite(values[k]), "OmegaSeries::interpolate: values[" + std::to_string(k) + "]", values[k], "finite");
  // Discrete orthogonality of T_j on the first-kind points: c_j = (2 / n) sum_k f_k T_j(s_k), c_0 halved.
  const int n = static_cast<int>(values.size());
  OmegaSeries s;
  s.lo_ = lo;
  s.hi_ = hi;
  s.c_.assign(values.size(), 0.0);
  for (int j = 0; j < n; ++j) {
    cd sum = 0;
    for (int k = 0; k < n; ++k) sum += values[static_cast<std::size_t>(k)] * std::cos(std::numbers::pi * j * (k + 0.5) / n);
    s.c_[static_cast<std::size_t>(j)] = (j == 0 ? 1.0 : 2.0) * sum / static_cast<double>(n);
  }
  return s;
}

namespace {

// Clenshaw's recurrence for sum_n c_n T_n(s).
cd clenshaw(const std::vector<cd>& c, double s) {
  cd b1 = 0, b2 = 0;
  for (std::size_t k = c.size(); k-- > 1;) {
    const cd b0 = 2 * s * b1 - b2 + c[k];
    b2 = b1;
    b1 = b0;
  }
  return s * b1 - b2 + c[0];
}

}  // namespace

std::complex<double> OmegaSeries::value(double omega) const {
  if (c_.size() == 1) return c_[0];
  return clenshaw(c_, (2 * omega - lo_ - hi_) / (hi_ - lo_));
}

std::complex<double> OmegaSeries::derivative(double omega) const {
  const std::size_t n = c_.size();
  if (n == 1) return 0;
  // d/ds sum c_k T_k = sum d_k T_k with d_{k-1} = d_{k+1} + 2 k c_k (d_n = d_{n+1} = 0), d_0 halved.
  std::vector<cd> d(n, 0.0);
  for (std::size_t k = n - 1; k >= 1; --k) d[k - 1] = (k + 1 < n ? d[k + 1] : cd(0)) + 2.0 * static_cast<double>(k) * c_[k];
  d[0] *= 0.5;
  d.pop_back();
  return clenshaw(d, (2 * omega - lo_ - hi_) / (hi_ - lo_)) * (2 / (hi_ - lo_));
}

ForcingMonomial PhaseRotatedNormalForm::constant_forcing(int row, int modes, std::complex<double> c, int harmonic) {
  return {row, std::vector<int>(static_cast<std::size_t>(2 * std::max(modes, 0)), 0), harmonic, OmegaSeries::constant(c)};
}

// ---- PhaseRotatedNormalForm ---------------------------------------------------------------------

void PhaseRotatedNormalForm::validate() const {
  Violations v;
  const std::size_t m = ratios.size();
  v.require(m >= 1, "PhaseRotatedNormalForm.ratios", "[]", "one ratio r_j >= 1 per master pair");
  for (std::size_t j = 0; j < m; ++j)
    v.require(ratios[j] >= 1, "PhaseRotatedNormalForm.ratios[" + std::to_string(j) + "]", ratios[j], "an integer >= 1");
  for (std::size_t k = 0; k < monomials.size(); ++k) {
    const std::string name = "PhaseRotatedNormalForm.monomials[" + std::to_string(k) + "]";
    v.require(finite(monomials[k].coefficient), name + ".coefficient", monomials[k].coefficient, "finite");
    validate_term(v, monomials[k], name, ratios, 0);
  }
  for (std::size_t k = 0; k < forcing.size(); ++k) {
    const std::string name = "PhaseRotatedNormalForm.forcing[" + std::to_string(k) + "]";
    const auto& c = forcing[k].coefficient.coefficients();
    v.require(std::all_of(c.begin(), c.end(), finite), name + ".coefficient", "a non-finite Chebyshev coefficient", "finite");
    validate_term(v, forcing[k], name, ratios, forcing[k].harmonic);
    v.require(forcing[k].eps_power >= 1, name + ".eps_power", forcing[k].eps_power, "an integer >= 1");
  }
  v.throw_if_any("PhaseRotatedNormalForm");
}

RotatingDynamics::RotatingDynamics(PhaseRotatedNormalForm form) {
  form.validate();
  form_ = std::make_shared<const PhaseRotatedNormalForm>(std::move(form));
}

int RotatingDynamics::modes() const { return static_cast<int>(form_->ratios.size()); }

const PhaseRotatedNormalForm& RotatingDynamics::form() const { return *form_; }

namespace {

void check_state(const Eigen::VectorXd& x, int m) {
  if (x.size() != 2 * m)
    throw Error("RotatingDynamics: x", "a vector of size " + std::to_string(x.size()),
                "size 2m = " + std::to_string(2 * m) + " (Re w_0, Im w_0, ...)");
}

std::vector<int> max_exponents(const PhaseRotatedNormalForm& f) {
  std::vector<int> out(2 * f.ratios.size(), 0);
  for (const ResonantMonomial& t : f.monomials)
    for (std::size_t v = 0; v < out.size(); ++v) out[v] = std::max(out[v], t.exponents[v]);
  for (const ForcingMonomial& t : f.forcing)
    for (std::size_t v = 0; v < out.size(); ++v) out[v] = std::max(out[v], t.exponents[v]);
  return out;
}

/// eps^n of a forcing term of power n.
double eps_power(double eps, const ForcingMonomial& t) { return t.eps_power == 1 ? eps : std::pow(eps, t.eps_power); }

cd term_value(const std::vector<int>& exponents, cd coefficient, const Powers& p) {
  for (std::size_t v = 0; v < exponents.size(); ++v) coefficient *= p.at(v, exponents[v]);
  return coefficient;
}

// Adds the Jacobian of Re, Im of c prod_v base_v^{e_v} (row `row`) to jac: the Wirtinger derivatives d/dw_l and
// d/dconj(w_l), then d/dRe w_l = d/dw + d/dconj w and d/dIm w_l = i (d/dw - d/dconj w).
void add_term_jacobian(Eigen::MatrixXd& jac, int row, const std::vector<int>& exponents, cd coefficient, const Powers& p) {
  const std::size_t vars = exponents.size();
  for (std::size_t l = 0; 2 * l < vars; ++l) {
    cd partial[2] = {0, 0};
    for (int c = 0; c < 2; ++c) {
      const std::size_t v = 2 * l + static_cast<std::size_t>(c);
      if (exponents[v] == 0) continue;
      cd value = coefficient * static_cast<double>(exponents[v]);
      for (std::size_t u = 0; u < vars; ++u) value *= p.at(u, u == v ? exponents[u] - 1 : exponents[u]);
      partial[c] = value;
    }
    const cd d_re = partial[0] + partial[1], d_im = cd(0, 1) * (partial[0] - partial[1]);
    const auto r = static_cast<Eigen::Index>(2 * row), col = static_cast<Eigen::Index>(2 * l);
    jac(r, col) += d_re.real();
    jac(r + 1, col) += d_re.imag();
    jac(r, col + 1) += d_im.real();
    jac(r + 1, col + 1) += d_im.imag();
  }
}

Eigen::VectorXd to_real(const std::vector<cd>& rows) {
  Eigen::VectorXd out(2 * static_cast<Eigen::Index>(rows.size()));
  for (std::size_t j = 0; j < rows.size(); ++j) {
    out(2 * static_cast<Eigen::Index>(j)) = rows[j].real();
    out(2 * static_cast<Eigen::Index>(j) + 1) = rows[j].imag();
  }
  return out;
}

}  // namespace

Eigen::VectorXd RotatingDynamics::vector_field(const Eigen::VectorXd& x, double omega, double eps) const {
  const int m = modes();
  check_state(x, m);
  const PhaseRotatedNormalForm& f = *form_;
  std::vector<cd> rhs(static_cast<std::size_t>(m));
  for (int j = 0; j < m; ++j)
    rhs[static_cast<std::size_t>(j)] = cd(0, -f.ratios[static_cast<std::size_t>(j)] * omega) * cd(x(2 * j), x(2 * j + 1));
  const Powers p(x, max_exponents(f));
  for (const ResonantMonomial& t : f.monomials) rhs[static_cast<std::size_t>(t.row)] += term_value(t.exponents, t.coefficient, p);
  for (const ForcingMonomial& t : f.forcing)
    rhs[static_cast<std::size_t>(t.row)] += eps_power(eps, t) * term_value(t.exponents, t.coefficient.value(omega), p);
  return to_real(rhs);
}

Eigen::MatrixXd RotatingDynamics::jacobian(const Eigen::VectorXd& x, double omega, double eps) const {
  const int m = modes();
  check_state(x, m);
  const PhaseRotatedNormalForm& f = *form_;
  Eigen::MatrixXd jac = Eigen::MatrixXd::Zero(2 * m, 2 * m);
  // -i r Omega w: a rotation of (Re w, Im w) at rate r Omega.
  for (int j = 0; j < m; ++j) {
    const double rate = f.ratios[static_cast<std::size_t>(j)] * omega;
    jac(2 * j, 2 * j + 1) = rate;
    jac(2 * j + 1, 2 * j) = -rate;
  }
  const Powers p(x, max_exponents(f));
  for (const ResonantMonomial& t : f.monomials) add_term_jacobian(jac, t.row, t.exponents, t.coefficient, p);
  for (const ForcingMonomial& t : f.forcing) add_term_jacobian(jac, t.row, t.exponents, eps_power(eps, t) * t.coefficient.value(omega), p);
  return jac;
}

Eigen::VectorXd RotatingDynamics::d_omega(const Eigen::VectorXd& x, double omega, double eps) const {
  const int m = modes();
  check_state(x, m);
  const PhaseRotatedNormalForm& f = *form_;
  std::vector<cd> rhs(static_cast<std::size_t>(m));
  for (int j = 0; j < m; ++j)
    rhs[static_cast<std::size_t>(j)] = cd(0, -f.ratios[static_cast<std::size_t>(j)]) * cd(x(2 * j), x(2 * j + 1));
  const Powers p(x, max_exponents(f));
  for (const ForcingMonomial& t : f.forcing)
    rhs[static_cast<std::size_t>(t.row)] += eps_power(eps, t) * term_value(t.exponents, t.coefficient.derivative(omega), p);
  return to_real(rhs);
}

Eigen::VectorXd RotatingDynamics::d_epsilon(const Eigen::VectorXd& x, double omega, double eps) const {
  const int m = modes();
  check_state(x, m);
  const PhaseRotatedNormalForm& f = *form_;
  std::vector<cd> rhs(static_cast<std::size_t>(m), 0.0);
  const Powers p(x, max_exponents(f));
  for (const ForcingMonomial& t : f.forcing)
    rhs[static_cast<std::size_t>(t.row)] +=
        (t.eps_power == 1 ? 1.0 : t.eps_power * std::pow(eps, t.eps_power - 1)) * term_value(t.exponents, t.coefficient.value(omega), p);
  return to_real(rhs);
}

Eigen::VectorXd RotatingDynamics::amplitudes(const Eigen::VectorXd& x) const {
  const int m = modes();
  check_state(x, m);
  Eigen::VectorXd out(m);
  for (int j = 0; j < m; ++j) out(j) = std::hypot(x(2 * j), x(2 * j + 1));
  return out;
}

ContinuationProblem RotatingDynamics::frequency_response(double eps) const {
  require(std::isfinite(eps), "RotatingDynamics::frequency_response: eps", eps, "finite");
  const RotatingDynamics self = *this;
  ContinuationProblem p;
  p.residual = [self, eps](const Eigen::VectorXd& x, double omega) { return self.vector_field(x, omega, eps); };
  p.jacobian = [self, eps](const Eigen::VectorXd& x, double omega) {
    Eigen::MatrixXd j(x.size(), x.size() + 1);
    j.leftCols(x.size()) = self.jacobian(x, omega, eps);
    j.col(x.size()) = self.d_omega(x, omega, eps);
    return j;
  };
  return p;
}

ContinuationProblem RotatingDynamics::amplitude_response(double omega) const {
  require(std::isfinite(omega), "RotatingDynamics::amplitude_response: omega", omega, "finite");
  const RotatingDynamics self = *this;
  ContinuationProblem p;
  p.residual = [self, omega](const Eigen::VectorXd& x, double eps) { return self.vector_field(x, omega, eps); };
  p.jacobian = [self, omega](const Eigen::VectorXd& x, double eps) {
    Eigen::MatrixXd j(x.size(), x.size() + 1);
    j.leftCols(x.size()) = self.jacobian(x, omega, eps);
    j.col(x.size()) = self.d_epsilon(x, omega, eps);
    return j;
  };
  return p;
}

}  // namespace ssmkit::ssm
