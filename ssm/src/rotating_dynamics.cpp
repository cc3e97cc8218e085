#include <ssmkit/ssm/rotating_dynamics.hpp>

#include <ssmkit/core/error.hpp>

#include <algorithm>
#include <cmath>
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

}  // namespace

void PhaseRotatedNormalForm::validate() const {
  Violations v;
  const std::size_t m = ratios.size();
  v.require(m >= 1, "PhaseRotatedNormalForm.ratios", "[]", "one ratio r_j >= 1 per master pair");
  for (std::size_t j = 0; j < m; ++j)
    v.require(ratios[j] >= 1, "PhaseRotatedNormalForm.ratios[" + std::to_string(j) + "]", ratios[j], "an integer >= 1");
  v.require(forcing.size() == m, "PhaseRotatedNormalForm.forcing", "size " + std::to_string(forcing.size()),
            "one entry per row: size " + std::to_string(m));
  for (std::size_t j = 0; j < forcing.size(); ++j)
    v.require(finite(forcing[j]), "PhaseRotatedNormalForm.forcing[" + std::to_string(j) + "]", forcing[j], "finite");
  for (std::size_t k = 0; k < monomials.size(); ++k) {
    const ResonantMonomial& t = monomials[k];
    const std::string name = "PhaseRotatedNormalForm.monomials[" + std::to_string(k) + "]";
    const bool row_ok = t.row >= 0 && static_cast<std::size_t>(t.row) < m;
    v.require(row_ok, name + ".row", t.row, "in [0, " + std::to_string(m) + ")");
    v.require(finite(t.coefficient), name + ".coefficient", t.coefficient, "finite");
    const bool size_ok = t.exponents.size() == 2 * m;
    v.require(size_ok, name + ".exponents", exponents_text(t.exponents),
              "2m = " + std::to_string(2 * m) + " powers of (q_0, conj q_0, ...)");
    const bool signs_ok = std::all_of(t.exponents.begin(), t.exponents.end(), [](int e) { return e >= 0; });
    v.require(signs_ok, name + ".exponents", exponents_text(t.exponents), "every power >= 0");
    if (!row_ok || !size_ok || !signs_ok || m == 0) continue;
    long phase = 0;
    for (std::size_t l = 0; l < m; ++l) phase += static_cast<long>(ratios[l]) * (t.exponents[2 * l] - t.exponents[2 * l + 1]);
    const long target = ratios[static_cast<std::size_t>(t.row)];
    if (phase != target)
      v.add(name, "row " + std::to_string(t.row) + ", exponents " + exponents_text(t.exponents),
            "a term resonant at the ratios " + ratios_text(ratios) + ": its phase sum_l r_l (a_l - b_l) = " +
                std::to_string(phase) + ", row " + std::to_string(t.row) + " needs r = " + std::to_string(target));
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
  return out;
}

}  // namespace

Eigen::VectorXd RotatingDynamics::vector_field(const Eigen::VectorXd& x, double omega, double eps) const {
  const int m = modes();
  check_state(x, m);
  const PhaseRotatedNormalForm& f = *form_;
  std::vector<cd> rhs(static_cast<std::size_t>(m));
  for (int j = 0; j < m; ++j) {
    const cd w(x(2 * j), x(2 * j + 1));
    rhs[static_cast<std::size_t>(j)] = cd(0, -f.ratios[static_cast<std::size_t>(j)] * omega) * w + eps * f.forcing[static_cast<std::size_t>(j)];
  }
  const Powers p(x, max_exponents(f));
  for (const ResonantMonomial& t : f.monomials) {
    cd value = t.coefficient;
    for (std::size_t v = 0; v < t.exponents.size(); ++v) value *= p.at(v, t.exponents[v]);
    rhs[static_cast<std::size_t>(t.row)] += value;
  }
  Eigen::VectorXd out(2 * m);
  for (int j = 0; j < m; ++j) {
    out(2 * j) = rhs[static_cast<std::size_t>(j)].real();
    out(2 * j + 1) = rhs[static_cast<std::size_t>(j)].imag();
  }
  return out;
}

Eigen::MatrixXd RotatingDynamics::jacobian(const Eigen::VectorXd& x, double omega, double /*eps*/) const {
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
  const std::size_t vars = 2 * static_cast<std::size_t>(m);
  for (const ResonantMonomial& t : f.monomials) {
    // d/dw_l and d/dconj(w_l) of c prod_v base_v^{e_v}; then d/dRe w_l = d/dw + d/dconj w, d/dIm w_l = i (d/dw - d/dconj w).
    for (std::size_t l = 0; l < static_cast<std::size_t>(m); ++l) {
      cd partial[2] = {0, 0};
      for (int c = 0; c < 2; ++c) {
        const std::size_t v = 2 * l + static_cast<std::size_t>(c);
        if (t.exponents[v] == 0) continue;
        cd value = t.coefficient * static_cast<double>(t.exponents[v]);
        for (std::size_t u = 0; u < vars; ++u) value *= p.at(u, u == v ? t.exponents[u] - 1 : t.exponents[u]);
        partial[c] = value;
      }
      const cd d_re = partial[0] + partial[1], d_im = cd(0, 1) * (partial[0] - partial[1]);
      const auto row = static_cast<Eigen::Index>(2 * t.row), col = static_cast<Eigen::Index>(2 * l);
      jac(row, col) += d_re.real();
      jac(row + 1, col) += d_re.imag();
      jac(row, col + 1) += d_im.real();
      jac(row + 1, col + 1) += d_im.imag();
    }
  }
  return jac;
}

Eigen::VectorXd RotatingDynamics::d_omega(const Eigen::VectorXd& x) const {
  const int m = modes();
  check_state(x, m);
  Eigen::VectorXd out(2 * m);
  for (int j = 0; j < m; ++j) {
    const double r = form_->ratios[static_cast<std::size_t>(j)];
    out(2 * j) = r * x(2 * j + 1);   // Re(-i r w) = r Im w
    out(2 * j + 1) = -r * x(2 * j);  // Im(-i r w) = -r Re w
  }
  return out;
}

Eigen::VectorXd RotatingDynamics::d_epsilon() const {
  const int m = modes();
  Eigen::VectorXd out(2 * m);
  for (int j = 0; j < m; ++j) {
    out(2 * j) = form_->forcing[static_cast<std::size_t>(j)].real();
    out(2 * j + 1) = form_->forcing[static_cast<std::size_t>(j)].imag();
  }
  return out;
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
    j.col(x.size()) = self.d_omega(x);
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
    j.col(x.size()) = self.d_epsilon();
    return j;
  };
  return p;
}

}  // namespace ssmkit::ssm
