// What the tests of an O(eps) part on the full model share (forced_expansion_test.cpp: a periodic
// load; mechanical_control_test.cpp: a feedback law): the residual's two halves, the rate of the
// monomials along the reduced flow, the exact derivative of a residual cubic in its scale, and the
// residual relative to the part's own displacement and velocity at p, at p = 0 and along a ray.
#pragma once

#include <ssmkit/ssm/mechanical_ssm.hpp>

#include <Eigen/Dense>

#include <algorithm>
#include <complex>
#include <tuple>
#include <utility>
#include <vector>

namespace ssmkit::ssm::test {

/// The kinematic residual DW R + Omega W_phi - V and the force residual (as the static
/// displacement K^{-1} r it causes) of the full model at a point of the SSM.
struct Residual {
  Eigen::VectorXd kinematic, force;
};

/// d/dt p^m for p' = R, with mono = e.monomials(p): sum_j m_j p^(m - e_j) R_j.
inline Eigen::VectorXcd monomial_rate(const MechanicalSsm& e, const Eigen::VectorXcd& mono, const Eigen::VectorXcd& R) {
  const MultiIndexSet& set = e.index_set();
  Eigen::VectorXcd rate = Eigen::VectorXcd::Zero(set.size());
  for (Eigen::Index i = 1; i < set.size(); ++i)
    for (int j = 0; j < e.dimension(); ++j)
      if (const int m = set.exponents(i)[static_cast<std::size_t>(j)]; m > 0)
        rate(i) += static_cast<double>(m) * mono(set.lowered(i, j)) * R(j);
  return rate;
}

/// d/ds at s = 0 of at(s), a residual that is a cubic polynomial in s (W, V, R affine in the
/// O(eps) scale, the force cubic): the five-point difference is exact up to rounding.
template <class At>
Residual derivative_at_zero(const At& at) {
  const Residual a = at(1.0), b = at(-1.0), a2 = at(2.0), b2 = at(-2.0);
  return {(8 * (a.kinematic - b.kinematic) - (a2.kinematic - b2.kinematic)) / 12,
          (8 * (a.force - b.force) - (a2.force - b2.force)) / 12};
}

/// The point p = (r e^{0.7i}, r e^{-0.7i}) of a 2-D SSM whose master mode moves the tip DOF by
/// tip_amplitude.
inline Eigen::VectorXcd tip_point(const MechanicalSsm& e, Eigen::Index tip, double tip_amplitude) {
  const double r = tip_amplitude / (2 * std::abs(e.master_vectors()(tip, 0)));
  Eigen::VectorXcd p(2);
  p << std::polar(r, 0.7), std::polar(r, -0.7);
  return p;
}

/// An O(eps) part's residual (derivative(p, phi) at phi = 0.4) relative to the largest
/// displacement and velocity its responses give at p: at p = 0 (`at_origin`, which the p^0 part
/// solves to the solves' backward error) and at p = tip_point(amplitude) for each amplitude.
struct RelativeResiduals {
  double force_at_origin = 0, kinematic_at_origin = 0;
  std::vector<double> force, kinematic;
};

template <class Part, class Derivative>
RelativeResiduals relative_residuals(const MechanicalSsm& e, Eigen::Index tip, const Part& part, const Derivative& derivative,
                                     const std::vector<double>& amplitudes) {
  const auto relative = [&](const Eigen::VectorXcd& p) {
    const Eigen::VectorXcd mono = e.monomials(p).head(part.columns);
    double sx = 0, sv = 0;
    for (const auto& X : part.responses) sx = std::max(sx, (X.w * mono).norm()), sv = std::max(sv, (X.u * mono).norm());
    const Residual r = derivative(p, 0.4);
    return std::pair{r.force.norm() / sx, r.kinematic.norm() / sv};
  };
  RelativeResiduals out;
  std::tie(out.force_at_origin, out.kinematic_at_origin) = relative(Eigen::VectorXcd::Zero(2));
  for (const double a : amplitudes) {
    const auto [force, kinematic] = relative(tip_point(e, tip, a));
    out.force.push_back(force);
    out.kinematic.push_back(kinematic);
  }
  return out;
}

}  // namespace ssmkit::ssm::test
