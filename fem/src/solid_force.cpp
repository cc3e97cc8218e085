// SolidForce (solid_force.hpp): point by point, gather H = (u^T dN/dxi) J^-1 from the element's
// DOF, form the first Piola stress's nonlinear part, scatter w P J^-T dN/dxi. The multilinear
// forms polarise the quadratic and cubic parts of P:
//   P2(a, b)    = 1/2 [H_a S(sym H_b) + H_b S(sym H_a)] + S(sym(H_a^T H_b)) / 2,
//   P3(a, b, c) = 1/3 [H_a S(sym(H_b^T H_c)) + H_b S(sym(H_c^T H_a)) + H_c S(sym(H_a^T H_b))] / 2.
#include <ssmkit/fem/solid_force.hpp>

#include <ssmkit/core/error.hpp>
#include "solid_composer.hpp"
#include "solid_point.hpp"

#include <Eigen/Dense>

#include <complex>
#include <string>

namespace ssmkit::fem {

namespace {

using detail::Mat3;
using detail::solid_gradient;
using detail::solid_scatter;

// S(E) = lambda tr(E) I + 2 mu E for symmetric E.
template <class T>
Mat3<T> stress(const LameConstants& l, const Mat3<T>& e) {
  Mat3<T> s = (2 * l.mu) * e;
  const T trace = e.trace();
  for (int i = 0; i < 3; ++i) s(i, i) += l.lambda * trace;
  return s;
}

template <class T>
Mat3<T> sym(const Mat3<T>& a) {
  return (a + a.transpose()) / 2;
}

}  // namespace

SolidForce::SolidForce(Data data) : d_(std::move(data)) {
  n_ = solid_node_count(d_.kind);
  const int points = d_.rule.points;
  require(points >= 1 && d_.rule.gradients.rows() == static_cast<Eigen::Index>(points) * n_ && d_.rule.gradients.cols() == 3,
          "SolidForce rule", points, "need a rule of the element kind (solid_rule)");
  require(d_.element_dofs.size() % static_cast<std::size_t>(3 * n_) == 0, "SolidForce element_dofs size", d_.element_dofs.size(),
          "need element_count x 3 x " + std::to_string(n_));
  elements_ = static_cast<Eigen::Index>(d_.element_dofs.size() / static_cast<std::size_t>(3 * n_));
  require(d_.weights.size() == static_cast<std::size_t>(elements_ * points), "SolidForce weights size", d_.weights.size(),
          "need element_count x points = " + std::to_string(elements_ * points));
  require(d_.inverse_jacobians.size() == 9 * d_.weights.size(), "SolidForce inverse_jacobians size", d_.inverse_jacobians.size(),
          "need 9 per point");
  for (int k : d_.element_dofs) require(k >= -1 && k < d_.dof, "SolidForce element DOF", k, "need -1 (fixed) or a free index below N");
  reference_.resize(static_cast<std::size_t>(points) * n_ * 3);
  for (int g = 0; g < points; ++g)
    for (int a = 0; a < n_; ++a)
      for (int K = 0; K < 3; ++K) reference_[(static_cast<std::size_t>(g) * n_ + a) * 3 + K] = d_.rule.gradients(g * n_ + a, K);
}

void SolidForce::evaluate(const Eigen::Ref<const Eigen::VectorXd>& x, Eigen::Ref<Eigen::VectorXd> f) const {
  require(x.size() == d_.dof && f.size() == d_.dof, "SolidForce::evaluate size", x.size(), "need N = " + std::to_string(d_.dof));
  f.setZero();
  const double* xs = x.data();
  double* out = f.data();
  for (Eigen::Index e = 0; e < elements_; ++e)
    for (int g = 0; g < d_.rule.points; ++g) {
      const Eigen::Matrix3d H = solid_gradient<double>(*this, e, g, xs);
      const Eigen::Matrix3d eps = sym(H);
      const Eigen::Matrix3d S = stress(d_.lame, Eigen::Matrix3d(eps + H.transpose() * H / 2));
      const Eigen::Matrix3d P = S + H * S - stress(d_.lame, eps);
      solid_scatter<double>(*this, e, g, P, out);
    }
}

double SolidForce::energy(const Eigen::Ref<const Eigen::VectorXd>& x) const {
  require(x.size() == d_.dof, "SolidForce::energy size", x.size(), "need N = " + std::to_string(d_.dof));
  const double* xs = x.data();
  double total = 0;
  for (Eigen::Index e = 0; e < elements_; ++e)
    for (int g = 0; g < d_.rule.points; ++g) {
      const Eigen::Matrix3d H = solid_gradient<double>(*this, e, g, xs);
      const Eigen::Matrix3d eps = sym(H);
      const Eigen::Matrix3d E = eps + H.transpose() * H / 2;
      // 1/2 E:S(E) - 1/2 eps:S(eps) = 1/2 (E - eps):S(E + eps) by the symmetry of C
      const double w = d_.weights[static_cast<std::size_t>(e * d_.rule.points + g)];
      total += w * 0.5 * ((E - eps).cwiseProduct(stress(d_.lame, Eigen::Matrix3d(E + eps)))).sum();
    }
  return total;
}

Eigen::SparseMatrix<double> SolidForce::tangent(const Eigen::Ref<const Eigen::VectorXd>& x) const {
  require(x.size() == d_.dof, "SolidForce::tangent size", x.size(), "need N = " + std::to_string(d_.dof));
  const int n = n_, nd = 3 * n_;
  const double lambda = d_.lame.lambda, mu = d_.lame.mu;
  std::vector<Eigen::Triplet<double>> triplets;
  triplets.reserve(static_cast<std::size_t>(elements_) * nd * nd);
  Eigen::MatrixXd ke(nd, nd), bg(9, nd);
  Eigen::Matrix<double, 9, 9> A;
  const double* xs = x.data();
  for (Eigen::Index e = 0; e < elements_; ++e) {
    ke.setZero();
    for (int g = 0; g < d_.rule.points; ++g) {
      const std::size_t point = static_cast<std::size_t>(e * d_.rule.points + g);
      const Eigen::Matrix3d H = solid_gradient<double>(*this, e, g, xs);
      const Eigen::Matrix3d F = Eigen::Matrix3d::Identity() + H;
      const Eigen::Matrix3d S = stress(d_.lame, Eigen::Matrix3d(sym(H) + H.transpose() * H / 2));
      const Eigen::Matrix3d FFt = F * F.transpose();
      for (int i = 0; i < 3; ++i)
        for (int J = 0; J < 3; ++J)
          for (int k = 0; k < 3; ++k)
            for (int L = 0; L < 3; ++L) {
              const double di = i == k, dJ = J == L;
              const double total = di * S(J, L) + lambda * F(i, J) * F(k, L) + mu * (FFt(i, k) * dJ + F(i, L) * F(k, J));
              const double linear = lambda * (i == J) * (k == L) + mu * (di * dJ + (i == L) * (k == J));
              A(3 * i + J, 3 * k + L) = total - linear;
            }
      // bg maps the element DOF to H: row (i, J), column (b, k): delta_ik dN_b/dX_J
      const Eigen::Map<const Eigen::Matrix<double, Eigen::Dynamic, 3, Eigen::RowMajor>> dN(reference_gradients(g), n, 3);
      const Eigen::Map<const Eigen::Matrix<double, 3, 3, Eigen::RowMajor>> Jinv(d_.inverse_jacobians.data() + point * 9);
      const Eigen::MatrixXd gX = dN * Jinv;
      bg.setZero();
      for (int b = 0; b < n; ++b)
        for (int i = 0; i < 3; ++i)
          for (int J = 0; J < 3; ++J) bg(3 * i + J, 3 * b + i) = gX(b, J);
      ke.noalias() += d_.weights[point] * bg.transpose() * (A * bg);
    }
    const int* dofs = d_.element_dofs.data() + e * nd;
    for (int r = 0; r < nd; ++r) {
      if (dofs[r] < 0) continue;
      for (int c = 0; c < nd; ++c)
        if (dofs[c] >= 0) triplets.emplace_back(dofs[r], dofs[c], ke(r, c));
    }
  }
  Eigen::SparseMatrix<double> t(d_.dof, d_.dof);
  t.setFromTriplets(triplets.begin(), triplets.end());
  return t;
}

void SolidForce::quadratic(const Eigen::Ref<const Eigen::VectorXcd>& a, const Eigen::Ref<const Eigen::VectorXcd>& b,
                           Eigen::Ref<Eigen::VectorXcd> out) const {
  require(a.size() == d_.dof && b.size() == d_.dof && out.size() == d_.dof, "SolidForce::quadratic size", a.size(),
          "need N = " + std::to_string(d_.dof));
  out.setZero();
  const std::complex<double>* pa = a.data();
  const std::complex<double>* pb = b.data();
  std::complex<double>* o = out.data();
  for (Eigen::Index e = 0; e < elements_; ++e)
    for (int g = 0; g < d_.rule.points; ++g) {
      const Eigen::Matrix3cd Ha = solid_gradient<std::complex<double>>(*this, e, g, pa);
      const Eigen::Matrix3cd Hb = solid_gradient<std::complex<double>>(*this, e, g, pb);
      const Eigen::Matrix3cd P = (Ha * stress(d_.lame, Eigen::Matrix3cd(sym(Hb))) + Hb * stress(d_.lame, Eigen::Matrix3cd(sym(Ha)))) / 2.0 +
                                 stress(d_.lame, Eigen::Matrix3cd(sym(Eigen::Matrix3cd(Ha.transpose() * Hb)))) / 2.0;
      solid_scatter<std::complex<double>>(*this, e, g, P, o);
    }
}

void SolidForce::cubic(const Eigen::Ref<const Eigen::VectorXcd>& a, const Eigen::Ref<const Eigen::VectorXcd>& b,
                       const Eigen::Ref<const Eigen::VectorXcd>& c, Eigen::Ref<Eigen::VectorXcd> out) const {
  require(a.size() == d_.dof && b.size() == d_.dof && c.size() == d_.dof && out.size() == d_.dof, "SolidForce::cubic size", a.size(),
          "need N = " + std::to_string(d_.dof));
  out.setZero();
  const std::complex<double>* pa = a.data();
  const std::complex<double>* pb = b.data();
  const std::complex<double>* pc = c.data();
  std::complex<double>* o = out.data();
  const auto half_green = [this](const Eigen::Matrix3cd& x, const Eigen::Matrix3cd& y) -> Eigen::Matrix3cd {
    return stress(d_.lame, Eigen::Matrix3cd(sym(Eigen::Matrix3cd(x.transpose() * y)))) / 2.0;
  };
  for (Eigen::Index e = 0; e < elements_; ++e)
    for (int g = 0; g < d_.rule.points; ++g) {
      const Eigen::Matrix3cd Ha = solid_gradient<std::complex<double>>(*this, e, g, pa);
      const Eigen::Matrix3cd Hb = solid_gradient<std::complex<double>>(*this, e, g, pb);
      const Eigen::Matrix3cd Hc = solid_gradient<std::complex<double>>(*this, e, g, pc);
      const Eigen::Matrix3cd P = (Ha * half_green(Hb, Hc) + Hb * half_green(Hc, Ha) + Hc * half_green(Ha, Hb)) / 3.0;
      solid_scatter<std::complex<double>>(*this, e, g, P, o);
    }
}

std::size_t SolidForce::memory_bytes() const {
  return d_.element_dofs.size() * sizeof(int) + (d_.weights.size() + d_.inverse_jacobians.size() + reference_.size()) * sizeof(double);
}

std::unique_ptr<ForceComposer> SolidForce::make_composer() const { return make_solid_composer(*this); }

}  // namespace ssmkit::fem
