// The SSM over the load's phase variables (MechanicalSsmBuilder::phase_expansion) and the superharmonic
// resonance model built on it (superharmonic.hpp): the expansion solves the forced invariance equation on the
// full model to its order (the residual falls as the amplitude to the power order + 1), and the superharmonic
// peaks of Duffing oscillators at Omega ~ omega / 3 and omega / 2 agree with converged periodic orbits of the full
// model (shooting) to the truncation error the expansion's orders estimate; bad input names its key.
#include <ssmkit/ssm/superharmonic.hpp>

#include <ssmkit/core/error.hpp>
#include <ssmkit/core/tensor_force.hpp>
#include <ssmkit/ssm/mechanical_spectrum.hpp>
#include <ssmkit/ssm/shooting.hpp>
#include <ssmkit/ssm/ssm_response.hpp>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <Eigen/SparseLU>

#include <cmath>
#include <complex>
#include <memory>

namespace ssmkit::ssm {
namespace {

using ::testing::HasSubstr;
using cd = std::complex<double>;

// x'' + 2 zeta x' + x + a2 x^2 + a3 x^3 = eps cos(Omega t) on DOF 0 (omega = 1 rad/s), beside an uncoupled
// linear oscillator at 7.3 rad/s (above every shift of the expansions below) that the load does not touch.
MechanicalSystem duffing(double a2, double a3, double zeta = 0.02) {
  const int n = 2;
  MechanicalSystem s;
  s.M = Eigen::MatrixXd::Identity(n, n).sparseView();
  Eigen::MatrixXd K = Eigen::MatrixXd::Zero(n, n), C = Eigen::MatrixXd::Zero(n, n);
  K(0, 0) = 1;
  K(1, 1) = 7.3 * 7.3;
  C(0, 0) = 2 * zeta;
  C(1, 1) = 2 * 0.02 * 7.3;
  s.K = K.sparseView();
  s.C = C.sparseView();
  std::vector<QuadraticEntry> q;
  std::vector<CubicEntry> c;
  if (a2 != 0) q.push_back({0, 0, 0, a2});
  c.push_back({0, 0, 0, 0, a3});
  s.force = std::make_shared<TensorForce>(n, q, c);
  s.actuators = Eigen::VectorXd::Unit(n, 0);
  s.outputs.resize(1, n);
  s.outputs.insert(0, 0) = 1.0;
  return s;
}

struct Case {
  MechanicalSystem system;
  MechanicalSpectrum spectrum;
  std::unique_ptr<MechanicalSsmBuilder> builder;
  MechanicalSsm ssm;
  PeriodicLoad load;
  Case(MechanicalSystem s, int order, double eps) : system(std::move(s)) {
    MechanicalSpectrumOptions o;
    o.count = 2;
    spectrum = mechanical_spectrum(system, o);
    MechanicalSsmOptions mo;
    mo.order = order;
    mo.threads = 1;
    builder = std::make_unique<MechanicalSsmBuilder>(system, spectrum, eigenvalues_of_modes(spectrum, {0}), mo);
    ssm = builder->compute();
    load = PeriodicLoad::cosine(Eigen::VectorXd::Unit(2, 0), eps);
  }
};

// The forced invariance residual of the phase expansion at z = (p, u, conj u), u = eps e^{i Omega t}:
//   kinematic DW z' - V and force M DV z' + C V + K W + f(W) - (c u + conj(c) conj u), z' = (R(z), i Omega u, -i Omega conj u),
// the force residual as the static displacement K^{-1} r it causes; the larger relative to |W|.
double phase_residual(const Case& c, const PhaseExpansion& e, const Eigen::VectorXcd& p, double t) {
  const MultiIndexSet& set = *e.set;
  const Eigen::VectorXcd mono = e.monomials(p, t);
  Eigen::VectorXcd z(4), zdot(4);
  z << p, std::polar(e.eps, e.omega * t), std::polar(e.eps, -e.omega * t);
  const Eigen::VectorXcd R = e.R * mono;
  zdot << R, cd(0, e.omega) * z(2), cd(0, -e.omega) * z(3);
  Eigen::VectorXcd rate = Eigen::VectorXcd::Zero(set.size());  // d/dt z^n
  for (Eigen::Index i = 1; i < set.size(); ++i)
    for (int v = 0; v < 4; ++v)
      if (const int a = set.exponents(i)[static_cast<std::size_t>(v)]; a > 0) rate(i) += static_cast<double>(a) * mono(set.lowered(i, v)) * zdot(v);
  const Eigen::VectorXd x = (e.w * mono).real(), v = (e.u * mono).real();
  const Eigen::VectorXd xdot = (e.w * rate).real(), vdot = (e.u * rate).real();
  Eigen::VectorXd f = Eigen::VectorXd::Zero(2);
  c.system.force->evaluate(x, f);
  const Eigen::VectorXd g = (c.load.coefficients.col(0) * z(2) + c.load.coefficients.col(0).conjugate() * z(3)).real();
  const Eigen::VectorXd force = c.system.M * vdot + c.system.C * v + c.system.K * x + f - g;
  Eigen::SparseLU<Eigen::SparseMatrix<double>> K(c.system.K);
  return std::max((xdot - v).norm() / v.norm(), Eigen::VectorXd(K.solve(force)).norm() / x.norm());
}

TEST(PhaseExpansion, SolvesTheForcedInvarianceToItsOrder) {
  // A truncation at total degree P in (p, u, conj u) (eps_order = P: no other cap) leaves a residual of degree
  // P + 1: scaling p and eps by 1/2 divides it by 2^(P+1) = 16 at P = 3, up to the degree P + 2 terms (relative
  // size ~ the amplitude, 0.05 here): the ratio is 16 (1 +- 0.2) at least (12 bounds it).
  Case c(duffing(0.3, 1.0), 3, 0.1);
  const double omega = 1.0 / 3;
  double previous = 0;
  for (const double s : {1.0, 0.5, 0.25}) {
    Case scaled(duffing(0.3, 1.0), 3, 0.1 * s);
    const PhaseExpansion e = scaled.builder->phase_expansion(scaled.ssm, scaled.load, omega, 3, omega);
    ASSERT_EQ(e.set->variables(), 4);
    double worst = 0;
    for (const double t : {0.0, 1.1, 4.0}) {
      const cd q = std::polar(0.05 * s, 0.7);
      worst = std::max(worst, phase_residual(scaled, e, (Eigen::VectorXcd(2) << q, std::conj(q)).finished(), t));
    }
    if (previous > 0) EXPECT_GT(previous / worst, 12.0) << "amplitude scale " << s << ": residual " << worst;
    previous = worst;
  }
  // The drive of the 1:3 resonance is kept in R: u^3 at Omega_ref = omega / 3, and no O(eps) term (u alone).
  const PhaseExpansion e = c.builder->phase_expansion(c.ssm, c.load, omega, 3, omega);
  const MultiIndexSet& set = *e.set;
  const int q = c.ssm.master_eigenvalues()(0).imag() > 0 ? 0 : 1;
  std::vector<int> u3(4, 0), u1(4, 0);
  u3[2] = 3;
  u1[2] = 1;
  EXPECT_NE(e.R(q, set.index_of(u3)), cd(0));
  EXPECT_EQ(e.R(q, set.index_of(u1)), cd(0));
}

}  // namespace
}  // namespace ssmkit::ssm
