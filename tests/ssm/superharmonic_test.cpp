// The SSM over the load's phase variables (MechanicalSsmBuilder::phase_expansion) and the superharmonic
// resonance model built on it (superharmonic.hpp): the expansion solves the forced invariance equation on the
// full model to its order (the residual falls as the amplitude to the power order + 1), and the superharmonic
// peaks of Duffing oscillators at Omega ~ omega / 3 and omega / 2 agree with converged periodic orbits of the full
// model (shooting) to the truncation error the expansion's orders estimate; bad input names its key.
#include <ssmkit/ssm/superharmonic.hpp>

#include "../cantilever.hpp"

#include <ssmkit/core/error.hpp>
#include <ssmkit/core/tensor_force.hpp>
#include <ssmkit/ssm/mechanical_spectrum.hpp>
#include <ssmkit/ssm/shooting.hpp>
#include <ssmkit/ssm/ssm_response.hpp>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <Eigen/LU>
#include <Eigen/SparseLU>

#include <cmath>
#include <complex>
#include <cstdio>
#include <memory>
#include <span>
#include <string>
#include <tuple>

namespace ssmkit::ssm {
namespace {

using ::testing::HasSubstr;
using cd = std::complex<double>;

std::string detail_text(std::span<const int> m) {
  std::string s;
  for (int a : m) s += std::to_string(a);
  return s;
}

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
    o.count = 1;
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
  // P + 1, relative to |W| (degree 1) of degree P: scaling p and eps by 1/2 divides it by 2^P, up to the next
  // degree's share (relative size ~ the amplitude, here <= 0.1): the ratio must exceed 0.85 x 2^P.
  const double omega = 1.0 / 3;
  for (const int P : {3, 5}) {
    double previous = 0;
    for (const double s : {1.0, 0.5, 0.25}) {
      Case scaled(duffing(0.3, 1.0), P, 0.1 * s);
      const PhaseExpansion e = scaled.builder->phase_expansion(scaled.ssm, scaled.load, omega, P, omega);
      ASSERT_EQ(e.set->variables(), 4);
      double worst = 0;
      for (const double t : {0.0, 1.1, 4.0}) {
        const cd q = std::polar(0.05 * s, 0.7);
        worst = std::max(worst, phase_residual(scaled, e, (Eigen::VectorXcd(2) << q, std::conj(q)).finished(), t));
      }
      if (previous > 0) EXPECT_GT(previous / worst, 0.85 * std::pow(2.0, P)) << "order " << P << ", scale " << s << ": residual " << worst;
      previous = worst;
    }
  }
  Case c(duffing(0.3, 1.0), 3, 0.1);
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

// Newton on the rotated field at fixed Omega from x (analytic Jacobian).
Eigen::VectorXd fixed_point(const RotatingDynamics& f, Eigen::VectorXd x, double omega, double eps) {
  for (int it = 0; it < 50; ++it) {
    const Eigen::VectorXd r = f.vector_field(x, omega, eps);
    if (r.norm() < 1e-15 * (1 + x.norm()) * omega) break;
    x -= f.jacobian(x, omega, eps).partialPivLu().solve(r);
  }
  return x;
}

// The peak of samples y(Omega_i) (equally spaced, the largest inside): the parabola through the top three.
std::pair<double, double> parabola_peak(const std::vector<double>& omega, const std::vector<double>& y) {
  std::size_t top = 1;
  for (std::size_t i = 1; i + 1 < y.size(); ++i)
    if (y[i] > y[top]) top = i;
  const double h = omega[1] - omega[0], a = y[top - 1], b = y[top], c = y[top + 1];
  const double shift = 0.5 * (a - c) / (a - 2 * b + c);
  return {omega[top] + shift * h, b - 0.25 * (a - c) * shift};
}

struct PeakCheck {
  double rom_omega = 0, rom_height = 0, full_omega = 0, full_height = 0, worst_defect = 0;
  double height_error() const { return std::abs(rom_height - full_height) / full_height; }
  double omega_error() const { return std::abs(rom_omega - full_omega); }
};

// The ROM's response curve over the range, its peak in harmonic k of the output located on a grid of 7 points
// (spacing `h`) around the branch's maximum, and the full model's converged orbits (shooting from the ROM's state,
// defect <= 1e-9) at the same frequencies, located the same way.
PeakCheck check_peak(const MechanicalSystem& system, MechanicalSsmBuilder& builder, const MechanicalSsm& ssm, const PeriodicLoad& load,
                     const SuperharmonicOptions& options, double h, bool full_model = true) {
  const SuperharmonicDynamics model = superharmonic_dynamics(ssm, builder, load, options);
  const ContinuationBranch branch = superharmonic_sweep(model);
  EXPECT_FALSE(branch.points.empty()) << branch.summary.message;
  const int k = options.ratio;
  std::size_t top = 0;
  double best = 0;
  for (std::size_t i = 0; i < branch.points.size(); ++i) {
    const double a = model.harmonic_amplitudes(branch.points[i].u, branch.points[i].mu, k)(0);
    if (a > best) best = a, top = i;
  }
  const double centre = branch.points[top].mu;
  std::vector<double> omega, rom, full;
  PeakCheck out;
  ShootingOptions so;
  so.solver = system.dof() > 4 ? ShootingSolver::krylov : ShootingSolver::dense;  // the study's choice past a few DOF
  FullModelShooting shooting(system, load, so);
  Eigen::VectorXd x = branch.points[top].u;
  for (int i = -3; i <= 3; ++i) {
    const double w = centre + i * h;
    x = fixed_point(model.dynamics(), x, w, load.eps);
    omega.push_back(w);
    rom.push_back(model.harmonic_amplitudes(x, w, k)(0));
    if (!full_model) continue;
    Eigen::VectorXd x0, v0;
    model.full_state(builder, x, w, x0, v0);
    const FullModelOrbit orbit = shooting.orbit(x0, v0, w, 0);
    EXPECT_TRUE(orbit.converged) << "Omega " << w << ": " << orbit.message;
    out.worst_defect = std::max(out.worst_defect, orbit.defect);
    Eigen::VectorXd z(x0.size() * 2);
    z << orbit.x0, orbit.v0;
    full.push_back(shooting.harmonic_amplitude(z, w, 0, k));
  }
  std::tie(out.rom_omega, out.rom_height) = parabola_peak(omega, rom);
  if (full_model) std::tie(out.full_omega, out.full_height) = parabola_peak(omega, full);
  return out;
}

struct PeakPair {
  PeakCheck p3, p5;
};

// The peaks of the (3, eps^3) and (5, eps^5) models of duffing(quadratic, 1) under eps cos(Omega t) (options
// o but for the order in eps), the full model's at the frequencies of the (5, 5) one, printed under `name`.
// The (5, 5) model converges: its errors are below the (3, 3) model's, and within that model's error estimate
// (the difference of the two models).
PeakPair duffing_peaks(const char* name, double quadratic, double eps, SuperharmonicOptions o, double h) {
  Case low(duffing(quadratic, 1.0), 3, eps);
  o.eps_order = 3;
  const PeakCheck p3 = check_peak(low.system, *low.builder, low.ssm, low.load, o, h, false);
  Case high(duffing(quadratic, 1.0), 5, eps);
  o.eps_order = 5;
  const PeakCheck p5 = check_peak(high.system, *high.builder, high.ssm, high.load, o, h);
  std::printf("%s Duffing peak: full model Omega %.6f height %.6e (defect <= %.1e); O(3, eps^3) Omega %.6f height %.6e; "
              "O(5, eps^5) Omega %.6f height %.6e\n",
              name, p5.full_omega, p5.full_height, p5.worst_defect, p3.rom_omega, p3.rom_height, p5.rom_omega, p5.rom_height);
  EXPECT_LT(p5.worst_defect, 1e-8);
  EXPECT_LT(p5.height_error(), std::abs(p3.rom_height - p5.full_height) / p5.full_height);
  EXPECT_LT(p5.omega_error(), std::abs(p3.rom_omega - p5.full_omega));
  EXPECT_LT(std::abs(p5.rom_height - p5.full_height), std::abs(p3.rom_height - p5.rom_height));
  EXPECT_LT(p5.omega_error(), std::abs(p3.rom_omega - p5.rom_omega));
  return {p3, p5};
}

TEST(Superharmonic, DuffingOneToThreePeakAgreesWithTheFullModel) {
  // x'' + 0.04 x' + x + x^3 = 0.18 cos(Omega t): the linear response at omega / 3 has amplitude 0.2, its cube
  // drives the master at 3 Omega; the peak of harmonic 3 (~0.05) sits ~3 % above omega / 3 (the hardening by the
  // eps^2 term q u conj(u) of R), 1.5 half-widths: a purely nonlinear resonance, shifted by the nonlinearity.
  // The truncation error of the expansion at total degree P is of relative size ~ (amplitude)^(P - 2) against its
  // leading terms; the errors of the (3, 3) model estimate it at P = 3 and must fall at (5, 5) (the method
  // converges), and the (5, 5) peak must lie within the (3, 3) model's error of the full model's (its error
  // estimate bounds it).
  SuperharmonicOptions o;
  o.omega_low = 0.32;
  o.omega_high = 0.355;
  o.omega_reference = 1.0 / 3;
  o.ratio = 3;
  const double h = 0.0015;  // a fifth of the peak's half-width zeta omega / 3
  const PeakPair peaks = duffing_peaks("1:3", 0, 0.18, o, h);
  EXPECT_GT(peaks.p5.full_omega, 1.0 / 3 + 0.005);  // clearly shifted by the nonlinearity
}

TEST(Superharmonic, BadInputNamesTheKey) {
  Case c(duffing(0, 1.0), 3, 0.18);
  SuperharmonicOptions o;
  o.omega_low = 0.32;
  o.omega_high = 0.35;
  o.ratio = 1;
  EXPECT_THAT([&] { (void)superharmonic_dynamics(c.ssm, *c.builder, c.load, o); },
              ::testing::ThrowsMessage<Error>(HasSubstr(".k")));
  o.ratio = 3;
  o.eps_order = 2;
  EXPECT_THAT([&] { (void)superharmonic_dynamics(c.ssm, *c.builder, c.load, o); },
              ::testing::ThrowsMessage<Error>(HasSubstr("order_in_eps")));
  o.eps_order = 5;  // above the SSM's order 3
  EXPECT_THAT([&] { (void)superharmonic_dynamics(c.ssm, *c.builder, c.load, o); },
              ::testing::ThrowsMessage<Error>(HasSubstr("order_in_eps")));
  o.eps_order = 3;
  o.omega_low = 0.48;  // omega / 2, not omega / 3
  o.omega_high = 0.52;
  EXPECT_THAT([&] { (void)superharmonic_dynamics(c.ssm, *c.builder, c.load, o); },
              ::testing::ThrowsMessage<Error>(HasSubstr("omega_range")));
}

TEST(Superharmonic, DuffingOneToTwoPeakAgreesWithTheFullModel) {
  // x'' + 0.04 x' + x + 0.3 x^2 + x^3 = 0.12 cos(Omega t) near omega / 2: the quadratic force drives the master at
  // 2 Omega with the square of the linear response (amplitude 0.16): the eps^2 term u^2 of R. Tolerances as for 1:3.
  SuperharmonicOptions o;
  o.omega_low = 0.47;
  o.omega_high = 0.53;
  o.omega_reference = 0.5;
  o.ratio = 2;
  const double h = 0.002;  // a fifth of the half-width zeta omega / 2
  (void)duffing_peaks("1:2", 0.3, 0.12, o, h);
}

// The SSMTool beam (10 elements, 30 DOF; omega_1 = 5.16806 rad/s, zeta_1 = 3.7e-4) under eps = 0.025 x the uniform
// unit load near omega_1 / 3: the linear response there has a tip amplitude of 0.6 mm (0.6 h), the drive
// eps^3 u^3 raises a harmonic-3 peak whose position is moved by the eps^2 term q u conj(u) (17.7 eps^2 rad/s on the
// master's frequency: 0.2 % of omega_1 / 3, ~6 half-widths of the peak), and its height is set by the backbone
// term |q|^2 q too: clearly nonlinear. Quadratic terms give no 1:2 resonance here: by the beam's symmetry
// (w -> -w) the transverse master has no even harmonics, and the u^2 coefficient of R is rounding (1e-23 against
// 0.08 of u^3 per eps^3), which the test checks. Tolerances as for the Duffing oscillator (orders 3 and 5).
TEST(Superharmonic, BeamOneToThreePeakAgreesWithTheFullModel) {
  fem::FemModel model = fixtures::cantilever(10);
  MechanicalSpectrumOptions so;
  so.count = 4;
  so.rayleigh = model.system.rayleigh;
  const MechanicalSpectrum spectrum = mechanical_spectrum(model.system, so);
  const double w1 = std::abs(spectrum.eigenvalues(0).imag());
  const PeriodicLoad load = PeriodicLoad::cosine(model.system.actuators.col(0), 0.025);
  SuperharmonicOptions o;
  o.omega_low = w1 / 3 * 0.995;
  o.omega_high = w1 / 3 * 1.01;
  o.omega_reference = w1 / 3;
  o.ratio = 3;
  const double h = 0.2 * std::abs(spectrum.eigenvalues(0).real()) / 3;  // a fifth of the peak's half-width
  PeakCheck p[2];
  for (const int order : {3, 5}) {
    MechanicalSsmOptions mo;
    mo.order = order;
    mo.threads = 1;
    MechanicalSsmBuilder builder(model.system, spectrum, eigenvalues_of_modes(spectrum, {0}), mo);
    const MechanicalSsm ssm = builder.compute();
    o.eps_order = 3;
    p[order == 5] = check_peak(model.system, builder, ssm, load, o, h, order == 5);
    if (order == 5) {
      SuperharmonicOptions o2 = o;
      o2.ratio = 2;
      o2.omega_low = w1 / 2 * 0.99;
      o2.omega_high = w1 / 2 * 1.01;
      o2.omega_reference = w1 / 2;
      const SuperharmonicDynamics m2 = superharmonic_dynamics(ssm, builder, load, o2);
      for (const ForcingMonomial& f : m2.dynamics().form().forcing)
        if (f.exponents[0] == 0 && f.exponents[1] == 0 && f.harmonic == 2) EXPECT_LT(std::abs(f.coefficient.value(w1 / 2)), 1e-15);
    }
  }
  std::printf("1:3 beam peak (tip w, harmonic 3): full model Omega %.7f height %.6e m (defect <= %.1e); O(3) Omega %.7f height %.6e; "
              "O(5) Omega %.7f height %.6e; omega_1 / 3 = %.7f\n",
              p[1].full_omega, p[1].full_height, p[1].worst_defect, p[0].rom_omega, p[0].rom_height, p[1].rom_omega, p[1].rom_height, w1 / 3);
  EXPECT_LT(p[1].worst_defect, 1e-7);
  EXPECT_GT(p[1].full_omega - w1 / 3, 3 * h * 5);  // shifted by more than 3 half-widths
  EXPECT_LT(p[1].height_error(), std::abs(p[0].rom_height - p[1].full_height) / p[1].full_height);
  EXPECT_LT(p[1].omega_error(), std::abs(p[0].rom_omega - p[1].full_omega));
}

}  // namespace
}  // namespace ssmkit::ssm
