// Principal parametric resonance (parametric_dynamics.hpp) of the von Karman cantilever under a periodic
// axial end load: the stiffness eps cos(Omega t) K_G, K_G the geometric stiffness of a unit axial tip load.
// The instability tongue of the ROM against its closed form, the trivial response's growth and decay
// against the full model's Floquet multipliers, a non-trivial branch's amplitude against converged
// full-model periodic orbits (shooting), and the bad input.
#include "cantilever_ssm.hpp"

#include <ssmkit/core/error.hpp>
#include <ssmkit/core/symmetry.hpp>
#include <ssmkit/fem/model.hpp>
#include <ssmkit/ssm/mechanical_spectrum.hpp>
#include <ssmkit/ssm/parametric_dynamics.hpp>
#include <ssmkit/ssm/shooting.hpp>

#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>

#include <cmath>
#include <complex>
#include <iomanip>
#include <iostream>
#include <numbers>
#include <vector>

namespace ssmkit::ssm {
namespace {

using cd = std::complex<double>;

/// The shared cantilever (tests/cantilever.hpp) with an axial point load at its tip instead of the uniform load.
fem::FemModel axial_cantilever(int elements) {
  return ssmkit::fixtures::cantilever(elements, {"actuators=[{name: axial, type: point, x: 1.0, direction: u, magnitude: 1.0}]"});
}

struct ParametricCase : test::CantileverSsm {
  ParametricCase() : CantileverSsm(axial_cantilever(4)) {}  // 12 DOF: the full-model runs (dense monodromies) take seconds
  cd lambda = spectrum.eigenvalues(0).imag() > 0 ? spectrum.eigenvalues(0) : std::conj(spectrum.eigenvalues(0));
  double omega = std::abs(lambda);
  Eigen::SparseMatrix<double> KG = geometric_stiffness(model.system, model.system.actuators.col(0), "test");
  /// phi^T K_G phi with phi the real M-normalised first mode.
  double modal_stiffness = [this] {
    Eigen::VectorXcd phi = ssm.master_vectors().col(0);
    Eigen::Index k = 0;
    phi.cwiseAbs().maxCoeff(&k);
    Eigen::VectorXd s = (phi * std::polar(1.0, -std::arg(phi(k)))).real();
    s /= std::sqrt(s.dot(model.system.M * s));
    return s.dot(KG * s);
  }();
  /// The tongue's tip: the least eps of instability (leading order).
  double eps_min = leading_order_tongue(lambda, modal_stiffness, 2 * lambda.imag());
  ForcedDynamicsOptions options(int K) const {
    ForcedDynamicsOptions o;
    o.omega_low = 0.98 * lambda.imag();
    o.omega_high = 1.03 * lambda.imag();
    o.nodes = 5;
    o.nonautonomous_order = K;
    return o;
  }
  PeriodicStiffness stiffness(double eps) const { return {KG, eps, 2}; }
};

ParametricCase& shared_case() {
  static ParametricCase c;
  return c;
}

TEST(ParametricDynamics, GeometricStiffnessOfAnAxialLoadIsPIntegralOfSlopes) {
  // A tension P = 1 N stiffens the bending modes: phi^T K_G phi = P int phi'^2 dx > 0, symmetric.
  const fem::FemModel model = axial_cantilever(8);
  const Eigen::SparseMatrix<double> KG = geometric_stiffness(model.system, model.system.actuators.col(0), "test");
  EXPECT_LE(relative_asymmetry(KG), symmetry_tolerance);
  MechanicalSpectrumOptions o;
  o.count = 2;
  const MechanicalSpectrum spectrum = mechanical_spectrum(model.system, o);
  Eigen::VectorXd s = spectrum.modes.col(0);
  s /= std::sqrt(s.dot(model.system.M * s));
  // The first cantilever mode's int phi'^2 dx / int phi^2 dx = 4.64778 / L^2 (the exact clamped-free shape, beta L =
  // 1.87510, integrated numerically); M-normalised, int rho A phi^2 = 1 with rho A = 2.7 kg/m. Eight cubic Hermite
  // elements: the mode's error in energy is O(h^4) = 2.4e-4 relative, a few times that allowed.
  EXPECT_NEAR(s.dot(KG * s) * 2.7, 4.64778, 1e-3 * 4.64778);
  EXPECT_GT(shared_case().modal_stiffness, 0.0);
}

TEST(ParametricDynamics, PointStiffnessIsTheOutputForcingYAlphaOne) {
  // A point stiffness k at DOF i as a stiffness forcing -k e_i e_i^T W0(p) is the output forcing shape y^1 with
  // shape = -k e_i and y = x_i (the control forcings' form): the same right-hand sides at every multi-index, so the
  // same O(eps) part to rounding (the solves' backward error, 1e-10 at most).
  ParametricCase& c = shared_case();
  const Eigen::Index n = c.model.system.dof();
  int tip = 0;
  for (int k = 0; k < c.model.system.outputs.outerSize(); ++k)
    for (Eigen::SparseMatrix<double>::InnerIterator it(c.model.system.outputs, k); it; ++it) tip = static_cast<int>(it.col());
  const double k = 3.0;
  ParametricForcing matrix;
  matrix.stiffness = point_stiffness(n, tip, k, "test");
  matrix.harmonic = 2;
  ParametricForcing output;
  output.shape = -k * Eigen::VectorXd::Unit(n, tip);
  output.powers = {1};
  output.harmonic = 2;
  Eigen::SparseMatrix<double> H(1, n);
  H.insert(0, tip) = 1.0;
  const double nu = c.lambda.imag();
  const ParametricPart a = c.builder.parametric(c.ssm, {matrix}, {}, {}, nu, 3, nu);
  const ParametricPart b = c.builder.parametric(c.ssm, {output}, H, {}, nu, 3, nu);
  const ParametricResponse& x = a.responses[0];
  const ParametricResponse& y = b.responses[0];
  EXPECT_LE((x.w - y.w).norm(), 1e-9 * y.w.norm());
  EXPECT_LE((x.R - y.R).norm(), 1e-9 * y.R.norm());
  EXPECT_GT(y.R.norm(), 0.0);
}

TEST(ParametricDynamics, TongueOfTheRomIsTheClosedForm) {
  ParametricCase& c = shared_case();
  const ForcedDynamics model = parametric_dynamics(c.ssm, c.builder, c.stiffness(3 * c.eps_min), c.options(2));
  // The kept O(eps) terms: conj(q) e^{2 i nu t} (the resonant one), q |q|^2-type terms of degree 3 > K = 2 absent.
  bool linear = false;
  for (const ForcingMonomial& f : model.form().forcing) {
    if (f.exponents[0] == 0 && f.exponents[1] == 1 && f.harmonic == 2) linear = true;
    // Resonant at the ratio 1: harmonic + (a - b) = 1.
    EXPECT_EQ(f.harmonic + f.exponents[0] - f.exponents[1], 1);
  }
  EXPECT_TRUE(linear);
  // With C = beta K the bordered solve's linear coefficient is phi^T b / (lambda - conj lambda) at every shift (the
  // modal equations decouple), so the ROM's tongue is the closed form to the solves' rounding (backward error 1e-10,
  // amplified by the cancellation |lambda - i nu| at the tip by at most 1 / zeta ~ 3e3).
  for (const TonguePoint& p : instability_tongue(model, 41)) {
    const double closed = leading_order_tongue(c.lambda, c.modal_stiffness, p.omega);
    EXPECT_NEAR(p.eps, closed, 1e-7 * closed) << "Omega " << p.omega;
  }
}

TEST(ParametricDynamics, TrivialResponseGrowsInsideTheTongueAndDecaysOutsideOnTheFullModel) {
  ParametricCase& c = shared_case();
  const double eps = 3 * c.eps_min;
  const ForcedDynamics model = parametric_dynamics(c.ssm, c.builder, c.stiffness(eps), c.options(1));
  ShootingOptions so;
  so.solver = ShootingSolver::dense;
  so.monodromy_tolerance = 1e-7;
  const FullModelShooting full(c.model.system, PeriodicLoad::cosine(Eigen::VectorXd::Zero(c.model.system.dof()), 0.0),
                               c.stiffness(eps), so);
  const double wd = c.lambda.imag();
  const double half_width = eps * c.modal_stiffness / (4 * wd);  // in nu, undamped
  // h = eps phi^T K_G phi / omega^2 = 12 zeta. The ROM keeps O(eps); the O(eps^2) terms it leaves out shift the
  // detuning by delta_2 <= h^2 omega / 8 (the Mathieu equation's second-order shift of the tongue is h^2 omega / 32; a
  // factor 4 for the other modes' coupling, weaker: ~ h^2 omega^3 / omega_2^2). At the tongue's centre the exponent
  // sqrt(eps^2 |c|^2 - delta^2) is stationary in delta, so it moves by delta_2^2 / (eps |c|) <= h^3 omega / 16; outside
  // the multipliers are a complex pair of modulus e^{Re lambda T} (Liouville, one mode), so only the coupling's
  // O(h^2 zeta) moves it, below the same bound. The monodromy's tolerance 1e-7 adds 1e-7 / T.
  const double h = eps * c.modal_stiffness / (c.omega * c.omega);
  for (const double nu : {wd, wd + 3 * half_width, wd - 3 * half_width}) {
    const Eigen::VectorXcd mu = trivial_exponents(model, nu, eps);
    const double rom = std::max(mu(0).real(), mu(1).real());
    Eigen::MatrixXd phi;
    (void)full.flow(Eigen::VectorXd::Zero(2 * c.model.system.dof()), nu, &phi);
    const double T = 2 * std::numbers::pi / nu;
    const double rho = phi.eigenvalues().cwiseAbs().maxCoeff();
    const double exponent = std::log(rho) / T;
    std::cout << std::setprecision(10) << "nu/omega_d " << nu / wd << " exponent full " << exponent << " ROM " << rom
              << " bound " << h * h * h * c.omega / 16 + 1e-7 / T << "\n";
    EXPECT_NEAR(exponent, rom, h * h * h * c.omega / 16 + 1e-7 / T) << "nu " << nu;
    if (nu == wd) {
      EXPECT_GT(exponent, 0.0);  // inside: grows
    } else {
      EXPECT_LT(exponent, 0.0);  // outside: decays, at the linear rate Re lambda
      EXPECT_NEAR(rom, c.lambda.real(), 1e-12 * std::abs(c.lambda));
    }
  }
}

/// Newton on the rotated field at fixed (nu, eps) from x (the fixed point of a lower-order model near the given one).
Eigen::VectorXd fixed_point(const ForcedDynamics& model, Eigen::VectorXd x, double nu, double eps) {
  for (int it = 0; it < 30; ++it) {
    const Eigen::VectorXd F = model.dynamics().vector_field(x, nu, eps);
    const Eigen::VectorXd dx = model.dynamics().jacobian(x, nu, eps).partialPivLu().solve(F);
    x -= dx;
    if (dx.norm() <= 1e-14 * x.norm()) break;
  }
  return x;
}

TEST(ParametricDynamics, NonTrivialBranchesAgainstFullModelOrbits) {
  ParametricCase& c = shared_case();
  const double eps = 3 * c.eps_min;
  const ForcedDynamics model5 = parametric_dynamics(c.ssm, c.builder, c.stiffness(eps), c.options(4));
  const ForcedDynamics model3 = model5.truncated(3, 2);
  const double phi_tip = std::abs((c.model.system.outputs * c.ssm.master_vectors().col(0))(0));
  const double scale = 0.01 / (2 * phi_tip);  // |w| of a 1 cm tip amplitude
  const FrequencySweep sweep = parametric_sweep(model5, scale);
  for (const std::string& w : sweep.warnings) std::cout << "warning: " << w << "\n";
  // The trivial branch's branch points are the tongue's boundaries at this eps: nu = omega_d +- sqrt(eps^2 |c|^2 -
  // Re lambda^2), |c| = phi^T K_G phi / (4 omega_d) (exact: the tongue test). On the symmetric branch the bisection is
  // exact to the event tolerance (1e-10 in arclength, 1e-10 (hi - lo) in nu).
  const double wd = c.lambda.imag(), cabs = c.modal_stiffness / (4 * wd);
  const double root = std::sqrt(eps * eps * cabs * cabs - c.lambda.real() * c.lambda.real());
  int found = 0;
  std::vector<const ContinuationPoint*> nontrivial;
  for (const ContinuationBranch& b : sweep.branches) {
    bool trivial = true;
    for (const ContinuationPoint& p : b.points) trivial = trivial && p.u.norm() <= 1e-12 * scale;
    for (const Bifurcation& e : b.bifurcations)
      if (trivial && e.type == BifurcationType::branch_point) {
        ++found;
        EXPECT_NEAR(std::abs(e.mu - wd), root, 1e-8 * wd) << "branch point at nu " << e.mu;
      }
    if (!trivial)
      for (const ContinuationPoint& p : b.points) nontrivial.push_back(&p);
  }
  EXPECT_EQ(found, 2);
  ASSERT_FALSE(nontrivial.empty());
  // Full-model orbits at a stable and an unstable non-trivial point near nu = 1.01 omega_d (both branches reach past
  // the tongue for a hardening pair), by shooting from the ROM's orbit.
  ShootingOptions so;
  so.solver = ShootingSolver::dense;
  const FullModelShooting full(c.model.system, PeriodicLoad::cosine(Eigen::VectorXd::Zero(c.model.system.dof()), 0.0),
                               c.stiffness(eps), so);
  for (const bool stable : {true, false}) {
    const ContinuationPoint* best = nullptr;
    for (const ContinuationPoint* p : nontrivial)
      if (p->stable == stable && (!best || std::abs(p->mu - 1.01 * wd) < std::abs(best->mu - 1.01 * wd))) best = p;
    if (!best) {
      ADD_FAILURE() << "no " << (stable ? "stable" : "unstable") << " non-trivial point";
      continue;
    }
    const double nu = best->mu;
    const Eigen::VectorXd x5 = fixed_point(model5, best->u, nu, eps);
    const Eigen::VectorXd x3 = fixed_point(model3, x5, nu, eps);
    const double a5 = model5.amplitudes(x5, nu)(0), a3 = model3.amplitudes(x3, nu)(0);
    Eigen::VectorXd x0, v0;
    model5.full_state(c.builder, x5, nu, x0, v0);
    const FullModelOrbit orbit = full.orbit(x0, v0, nu, 0);
    std::cout << (stable ? "stable" : "unstable") << " nu/omega_d " << nu / wd << " ROM O(3) " << a3 << " O(5) " << a5
              << " full " << orbit.amplitude << " defect " << orbit.defect << " Newton " << orbit.iterations << " |mu|max "
              << orbit.floquet_multipliers.cwiseAbs().maxCoeff() << "\n";
    ASSERT_TRUE(orbit.converged) << orbit.message;
    EXPECT_EQ(orbit.stable, stable);
    // The truncation error falls with the order and the O(5) error is below the last increment |a5 - a3| (the series
    // in the amplitude converges geometrically inside the trusted domain).
    const double e5 = std::abs(a5 - orbit.amplitude), e3 = std::abs(a3 - orbit.amplitude);
    EXPECT_LT(e5, e3);
    EXPECT_LT(e5, std::abs(a5 - a3));
  }
}

TEST(ParametricDynamics, BadInputNamesTheField) {
  ParametricCase& c = shared_case();
  const Eigen::Index n = c.model.system.dof();
  // Wrong size.
  PeriodicStiffness wrong{Eigen::SparseMatrix<double>(n - 1, n - 1), 1.0, 2};
  wrong.matrix.insert(0, 0) = 1.0;
  try {
    (void)parametric_dynamics(c.ssm, c.builder, wrong, c.options(1));
    FAIL() << "a stiffness of the wrong size";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("matrix"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find(std::to_string(n)), std::string::npos) << e.what();
  }
  // Not symmetric.
  PeriodicStiffness asym{Eigen::SparseMatrix<double>(n, n), 1.0, 2};
  asym.matrix.insert(0, 1) = 1.0;
  try {
    (void)parametric_dynamics(c.ssm, c.builder, asym, c.options(1));
    FAIL() << "an asymmetric stiffness";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("symmetric"), std::string::npos) << e.what();
  }
  // A DOF out of range.
  EXPECT_THROW((void)point_stiffness(n, n, 1.0, "parametric"), Error);
  EXPECT_THROW((void)point_stiffness(n, -1, 1.0, "parametric"), Error);
  // K = 0: the forcing has no p^0 term.
  EXPECT_THROW((void)parametric_dynamics(c.ssm, c.builder, c.stiffness(1.0), c.options(0)), Error);
  // A range far from 2 omega: nu = Omega / 2 must be near the master frequency.
  ForcedDynamicsOptions far = c.options(1);
  far.omega_low = 1.8 * c.lambda.imag();
  far.omega_high = 2.2 * c.lambda.imag();
  EXPECT_THROW((void)parametric_dynamics(c.ssm, c.builder, c.stiffness(1.0), far), Error);
}

}  // namespace
}  // namespace ssmkit::ssm
