// The forced response model of a 4-D normal-form SSM (forced_dynamics.hpp) against what it stands for:
// the rotated field, turned back to the fixed frame, is the SSM's R(p) plus the load's R1 (at any state and
// time, and zero-detuned on a fixed point: q' = i r Omega q); the p^0 forcing is the load's modal projection
// (exact for proportional damping); outputs and the full-model state are the SSM's own rows; the sampled
// amplitude is the maximum over the period; bad input names its cause.
#include <ssmkit/ssm/forced_dynamics.hpp>

#include "../one_to_one_masses.hpp"

#include <ssmkit/core/error.hpp>
#include <ssmkit/core/tensor_force.hpp>
#include <ssmkit/ssm/mechanical_spectrum.hpp>
#include <ssmkit/ssm/ssm_response.hpp>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <Eigen/QR>

#include <cmath>
#include <limits>
#include <numbers>
#include <random>

namespace ssmkit::ssm {
namespace {

using ::testing::HasSubstr;
using cd = std::complex<double>;


struct Case {
  MechanicalSystem system = fixtures::one_to_one_masses();
  MechanicalSpectrum spectrum = [this] {
    MechanicalSpectrumOptions o;
    o.count = 4;
    o.rayleigh = system.rayleigh;
    return mechanical_spectrum(system, o);
  }();
  std::unique_ptr<MechanicalSsmBuilder> builder;
  MechanicalSsm ssm;
  PeriodicLoad load = PeriodicLoad::cosine(system.actuators.col(0), 0.05);
  explicit Case(std::vector<int> modes = {0, 1}, ParametrizationStyle style = ParametrizationStyle::normal_form) {
    MechanicalSsmOptions mo;
    mo.order = 5;
    mo.style = style;
    mo.threads = 1;
    builder = std::make_unique<MechanicalSsmBuilder>(system, spectrum, eigenvalues_of_modes(spectrum, modes), mo);
    ssm = builder->compute();
  }
  ForcedDynamicsOptions options() const {
    ForcedDynamicsOptions o;
    o.omega_low = 9.5;
    o.omega_high = 10.6;
    o.nodes = 7;
    return o;
  }
};

cd complex_of(const Eigen::VectorXd& x, int j) { return {x(2 * j), x(2 * j + 1)}; }

// Newton on the rotated field at fixed Omega from x (the Jacobian is analytic: quadratic convergence).
Eigen::VectorXd fixed_point(const RotatingDynamics& f, Eigen::VectorXd x, double omega, double eps) {
  for (int it = 0; it < 50; ++it) {
    const Eigen::VectorXd r = f.vector_field(x, omega, eps);
    if (r.norm() < 1e-14 * (1 + x.norm()) * omega) break;
    x -= f.jacobian(x, omega, eps).partialPivLu().solve(r);
  }
  return x;
}

TEST(ForcedDynamics, RotatedFieldIsTheSsmsReducedDynamicsInTheFixedFrame) {
  Case c;
  const ForcedDynamics fd = forced_dynamics(c.ssm, *c.builder, c.load, c.options());
  ASSERT_EQ(fd.modes(), 2);
  EXPECT_EQ(fd.form().ratios, (std::vector<int>{1, 1}));
  const double node = OmegaSeries::nodes(9.5, 10.6, 7)[2];
  const Eigen::VectorXd x = (Eigen::VectorXd(4) << 0.03, -0.02, 0.01, 0.025).finished();
  // At a Chebyshev node the forcing coefficient is the builder's own number; between nodes it is
  // interpolated, but for this proportionally damped model R1 is constant in Omega (see below), so
  // both agree with the directly solved R1 to rounding: 1e-11 of the field's size.
  for (double omega : {node, 10.02}) {
    const ForcedPart part = c.builder->forced(c.load, omega, fd.omega_reference());
    const Eigen::VectorXd F = fd.dynamics().vector_field(x, omega, c.load.eps);
    for (double t : {0.0, 0.13, 0.41, 1.7}) {
      const Eigen::VectorXcd p = fd.coordinates(x, omega, t);
      const Eigen::VectorXcd R = c.ssm.reduced_at(p, 5);
      for (int j = 0; j < 2; ++j) {
        const int coordinate = fd.pair_coordinates()[static_cast<std::size_t>(j)];
        const cd fixed = R(coordinate) + c.load.eps * part.R(coordinate, 0) * std::polar(1.0, omega * t);
        // q_j = w_j e^{i r_j Omega t}: q_j' = (w_j' + i r_j Omega w_j) e^{i r_j Omega t}.
        const cd rotated = (complex_of(F, j) + cd(0, omega) * complex_of(x, j)) * std::polar(1.0, omega * t);
        EXPECT_LT(std::abs(fixed - rotated), 1e-11 * (std::abs(fixed) + omega * x.norm())) << "Omega " << omega << " t " << t << " pair " << j;
      }
    }
  }
}

TEST(ForcedDynamics, FixedPointIsAPeriodicOrbitOfTheSsmsReducedDynamics) {
  Case c;
  const ForcedDynamics fd = forced_dynamics(c.ssm, *c.builder, c.load, c.options());
  const double omega = 10.04, eps = c.load.eps;
  // From the linear response (the origin's Newton step) to the nonlinear fixed point.
  const Eigen::VectorXd x = fixed_point(fd.dynamics(), Eigen::VectorXd::Zero(4), omega, eps);
  ASSERT_LT(fd.dynamics().vector_field(x, omega, eps).norm(), 1e-12 * omega * x.norm());
  ASSERT_GT(x.norm(), 1e-3);  // a response, not the origin
  const ForcedPart part = c.builder->forced(c.load, omega, fd.omega_reference());
  const Eigen::MatrixXd H(c.system.outputs);
  for (double t : {0.0, 0.2, 0.5}) {
    const Eigen::VectorXcd p = fd.coordinates(x, omega, t);
    // The load's R1: eps R1_c e^{i Omega t} in the row of q_c, its conjugate in the row of conj q_c.
    Eigen::VectorXcd qdot = c.ssm.reduced_at(p, 5);
    for (int coordinate : fd.pair_coordinates()) {
      qdot(coordinate) += eps * part.R(coordinate, 0) * std::polar(1.0, omega * t);
      qdot(c.ssm.conjugate_coordinate()[static_cast<std::size_t>(coordinate)]) +=
          eps * std::conj(part.R(coordinate, 0)) * std::polar(1.0, -omega * t);
    }
    // On the orbit p(t) = (w e^{i Omega t}, conj): p' = i Omega p for q, -i Omega for conj q.
    for (int j = 0; j < 2; ++j) {
      const int coordinate = fd.pair_coordinates()[static_cast<std::size_t>(j)];
      EXPECT_LT(std::abs(qdot(coordinate) - cd(0, omega) * p(coordinate)), 1e-10 * omega * p.norm());
      const int conj = c.ssm.conjugate_coordinate()[static_cast<std::size_t>(coordinate)];
      EXPECT_LT(std::abs(qdot(conj) + cd(0, omega) * p(conj)), 1e-10 * omega * p.norm());
    }
    // The output rows are H x(t) with x = W(p) + eps (w1 e^{i Omega t} + c.c.), the forced part solved at
    // Omega itself; its interpolation on 7 nodes is exact to ~ the Chebyshev tail (R1 constant, w1
    // analytic, poles at the other modes far from the range): 1e-9 of the amplitude.
    const Eigen::VectorXd xt = c.ssm.displacement_at(p, 5).real() + 2 * eps * (part.w.col(0) * std::polar(1.0, omega * t)).real();
    const Eigen::VectorXd y = fd.outputs_at(x, omega, t);
    EXPECT_LT((y.head(2) - H * xt).norm(), 1e-9 * xt.norm());
    // The modal rows: the real M-normalised mode shapes' projections of x(t).
    for (int j = 0; j < 2; ++j) {
      const Eigen::VectorXd shape = c.spectrum.modes.col(j);
      EXPECT_NEAR(std::abs(y(2 + j)), std::abs(shape.dot(xt)), 1e-9 * xt.norm());
    }
  }
  // The full-model state at t = 0 is that x(0) and its velocity.
  Eigen::VectorXd x0, v0;
  fd.full_state(*c.builder, x, omega, x0, v0);
  EXPECT_LT((H * x0 - fd.outputs_at(x, omega, 0).head(2)).norm(), 1e-9 * x0.norm());
  // v0 is the SSM's velocity V(p(0)) plus the forced part's u1 (= i Omega w1 + phi R1 at p^0: the velocity
  // the p^0 part carries; its O(eps p) terms belong to the order > 0 part in p).
  const Eigen::VectorXcd p0 = fd.coordinates(x, omega, 0);
  const Eigen::VectorXd v_expected = c.ssm.velocity_at(p0, 5).real() + 2 * eps * part.u.col(0).real();
  EXPECT_LT((v0 - v_expected).norm(), 1e-9 * v0.norm());
}

TEST(ForcedDynamics, ForcingIsTheLoadsModalProjection) {
  // With proportional damping phi_j^T K = -phi_j^T (lambda_j C + lambda_j^2 M), so phi_j^T times the bordered
  // system's first row plus the gauge row gives R1_j = phi_j^T c exactly at every Omega (phi_j^T (C + 2
  // lambda_j M) phi_j = 1); only the M-orthogonality of the two 1:1 shapes (Lanczos: 1e-10) limits it.
  Case c;
  const ForcedDynamics fd = forced_dynamics(c.ssm, *c.builder, c.load, c.options());
  ASSERT_EQ(fd.form().forcing.size(), 2u);
  for (const ForcingMonomial& f : fd.form().forcing) {
    EXPECT_EQ(f.harmonic, 1);
    EXPECT_EQ(f.exponents, std::vector<int>(4, 0));
    const Eigen::VectorXcd phi = c.ssm.master_vectors().col(fd.pair_coordinates()[static_cast<std::size_t>(f.row)]);
    const cd projection = phi.transpose() * c.load.coefficients.col(0);
    for (double omega : {9.5, 9.9, 10.1, 10.6})
      EXPECT_LT(std::abs(f.coefficient.value(omega) - projection), 1e-8 * std::abs(projection)) << "row " << f.row;
    EXPECT_LT(std::abs(f.coefficient.derivative(10.0)) * 1.1, 1e-7 * std::abs(projection));
  }
}

TEST(ForcedDynamics, AmplitudeIsTheMaximumOverThePeriod) {
  Case c;
  const ForcedDynamics fd = forced_dynamics(c.ssm, *c.builder, c.load, c.options());
  const double omega = 10.1;
  const Eigen::VectorXd x = fixed_point(fd.dynamics(), Eigen::VectorXd::Zero(4), omega, c.load.eps);
  const Eigen::VectorXd a = fd.amplitudes(x, omega);
  // Brute force: 20000 samples are within K^2 (pi / 20000)^2 / 2 = 3e-7 (K = 5: harmonics up to order 5) of
  // the maximum, from below; the refined maximum is a value of |y| too, so it cannot exceed the true one.
  const int n = 20000;
  Eigen::VectorXd brute = Eigen::VectorXd::Zero(a.size());
  for (int i = 0; i < n; ++i)
    brute = brute.cwiseMax(fd.outputs_at(x, omega, 2 * std::numbers::pi / omega * i / n).cwiseAbs());
  for (Eigen::Index r = 0; r < a.size(); ++r) {
    EXPECT_GE(a(r), brute(r) * (1 - 1e-12)) << fd.output_map().names[static_cast<std::size_t>(r)];
    EXPECT_LE(a(r), brute(r) * (1 + 5e-7)) << fd.output_map().names[static_cast<std::size_t>(r)];
  }
  EXPECT_EQ(fd.output_map().names.size(), 4u);
  EXPECT_EQ(fd.output_map().names[2], "pair 1");
}

TEST(ForcedDynamics, BadInputNamesTheCause) {
  Case c;
  const auto message = [&](const Case& k, const PeriodicLoad& load, const ForcedDynamicsOptions& o) -> std::string {
    try {
      (void)forced_dynamics(k.ssm, *k.builder, load, o);
    } catch (const Error& e) {
      return e.what();
    }
    return "no error";
  };
  ForcedDynamicsOptions o = c.options();
  o.omega_high = 9.0;
  EXPECT_THAT(message(c, c.load, o), HasSubstr("ForcedDynamicsOptions.omega_high = 9"));
  o = c.options();
  o.nonautonomous_order = 5;  // the SSM's order is 5: the O(eps) part goes to p^4 at most
  EXPECT_THAT(message(c, c.load, o), HasSubstr("ForcedDynamicsOptions.nonautonomous_order = 5"));
  o = c.options();
  o.order = 7;
  EXPECT_THAT(message(c, c.load, o), HasSubstr("ForcedDynamicsOptions.order = 7"));
  // cos(2 Omega t) at Omega ~ w_1: the second harmonic is resonant with no master.
  EXPECT_THAT(message(c, PeriodicLoad::cosine(c.system.actuators.col(0), 0.05, 2), c.options()),
              HasSubstr("resonant with no master"));
  // Modes 1 and 3: w_3 / Omega_ref = 3.6 is no integer.
  const Case third({0, 2});
  EXPECT_THAT(message(third, third.load, c.options()), HasSubstr("lack the ratio"));
  const Case graph({0, 1}, ParametrizationStyle::graph);
  EXPECT_THAT(message(graph, graph.load, c.options()), HasSubstr("normal-form SSM"));
}

// The branches' solutions at Omega: Newton at exactly Omega from the chord of every segment that brackets it.
std::vector<Eigen::VectorXd> branch_solutions(const FrequencySweep& sweep, const RotatingDynamics& f, double omega, double eps) {
  std::vector<Eigen::VectorXd> out;
  for (const ContinuationBranch& b : sweep.branches)
    for (std::size_t k = 0; k + 1 < b.points.size(); ++k) {
      const ContinuationPoint &p = b.points[k], &q = b.points[k + 1];
      if ((p.mu - omega) * (q.mu - omega) > 0 || p.mu == q.mu) continue;
      out.push_back(fixed_point(f, p.u + (omega - p.mu) / (q.mu - p.mu) * (q.u - p.u), omega, eps));
    }
  return out;
}

TEST(FrequencySweep, LinearLimitIsTheModalFrequencyResponse) {
  Case c;
  c.load.eps = 1e-8;  // |w| ~ 1e-5: the cubic terms shift the response by ~ |gamma| |w|^2 / |Re lambda| ~ 1e-8 of it
  const ForcedDynamics fd = forced_dynamics(c.ssm, *c.builder, c.load, c.options());
  const FrequencySweep sweep = frequency_sweep(fd);
  ASSERT_EQ(sweep.branches.size(), 1u) << "the linear response is one curve";
  const ContinuationBranch& b = sweep.branches.front();
  EXPECT_TRUE(b.bifurcations.empty());
  EXPECT_EQ(b.points.front().mu, 9.5);
  EXPECT_EQ(b.points.back().mu, 10.6);
  for (const ContinuationPoint& p : b.points) {
    EXPECT_TRUE(p.stable);
    const Eigen::VectorXd a = fd.dynamics().amplitudes(p.u);
    for (const ForcingMonomial& f : fd.form().forcing) {
      // w_j = -eps f_j / (lambda_j - i Omega): the modal FRF (the normal form's linear part is diag(lambda)).
      const cd lambda = c.ssm.master_eigenvalues()(fd.pair_coordinates()[static_cast<std::size_t>(f.row)]);
      const double linear = c.load.eps * std::abs(f.coefficient.value(p.mu)) / std::abs(lambda - cd(0, p.mu));
      EXPECT_NEAR(a(f.row), linear, 1e-6 * linear) << "Omega " << p.mu;
    }
  }
}

TEST(FrequencySweep, EveryFixedPointLiesOnABranch) {
  Case c;
  c.load.eps = 2.0;  // strongly nonlinear: the response bends over its folds
  const ForcedDynamics fd = forced_dynamics(c.ssm, *c.builder, c.load, c.options());
  const FrequencySweep sweep = frequency_sweep(fd);
  ASSERT_FALSE(sweep.branches.empty());
  int folds = 0;
  for (const ContinuationBranch& b : sweep.branches) {
    for (const ContinuationPoint& p : b.points)
      EXPECT_LT(fd.dynamics().vector_field(p.u, p.mu, c.load.eps).norm(), 1e-8 * p.mu * sweep.scale);
    for (const Bifurcation& e : b.bifurcations) folds += e.type == BifurcationType::fold;
  }
  EXPECT_GE(folds, 2) << "the test needs a response with folds to be a test of completeness";
  // Brute force at three frequencies: Newton from 600 random states within 2 U; every solution within the
  // sweep's amplitude bound (4 U) is on a branch (to Newton's precision, 1e-9 U, after correcting the chord).
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> u(-2, 2);
  for (double omega : {9.8, 10.05, 10.3}) {
    const std::vector<Eigen::VectorXd> known = branch_solutions(sweep, fd.dynamics(), omega, c.load.eps);
    int found = 0;
    for (int k = 0; k < 600; ++k) {
      Eigen::VectorXd x(4);
      for (int i = 0; i < 4; ++i) x(i) = sweep.scale * u(rng);
      x = fixed_point(fd.dynamics(), x, omega, c.load.eps);
      if (!(fd.dynamics().vector_field(x, omega, c.load.eps).norm() < 1e-10 * omega * sweep.scale) || x.norm() > 4 * sweep.scale) continue;
      ++found;
      double nearest = std::numeric_limits<double>::infinity();
      for (const Eigen::VectorXd& y : known) nearest = std::min(nearest, (y - x).norm());
      EXPECT_LT(nearest, 1e-7 * sweep.scale) << "a fixed point at Omega = " << omega << " off every branch: " << x.transpose();
    }
    EXPECT_GT(found, 0);
  }
}

TEST(BackboneFamilies, OfOnePairIsThePolarBackbone) {
  // m = 1: 0 = (lambda + sum gamma_k a^{2k} - i Omega) a - kappa Re(lambda) a, so Omega = Im lambda + sum Im gamma_k a^{2k}
  // = b(a) and kappa Re lambda = a(rho) / rho: the polar backbone, to Newton's precision along the continuation.
  const Case c({0});
  ForcedDynamicsOptions o = c.options();
  const ForcedDynamics model = unforced_dynamics(c.ssm, c.system, o);
  ASSERT_EQ(model.modes(), 1);
  BackboneFamilyOptions bo;
  bo.max_amplitude = 0.05;
  const BackboneFamilies families = backbone_families(model, bo);
  ASSERT_EQ(families.branches.size(), 1u);
  EXPECT_EQ(families.branches[0].family, "pair 1");
  const NormalFormCoefficients nf = normal_form_coefficients(c.ssm);
  ASSERT_GE(families.branches[0].points.size(), 10u);
  for (const BackboneFamilyPoint& p : families.branches[0].points) {
    const double a = std::hypot(p.state(0), p.state(1));
    cd shift = nf.lambda;
    for (std::size_t k = 0; k < nf.gamma.size(); ++k) shift += nf.gamma[k] * std::pow(a, 2.0 * (k + 1));
    EXPECT_NEAR(p.omega, shift.imag(), 1e-9 * shift.imag()) << "a = " << a;
    EXPECT_NEAR(p.damping, -shift.real() / p.omega, 1e-9 * std::abs(shift.real() / p.omega)) << "a = " << a;
  }
}

TEST(BackboneFamilies, BalanceTheRotatedFieldAndStartAtTheLinearFrequencies) {
  const Case c;
  const ForcedDynamics model = unforced_dynamics(c.ssm, c.system, c.options());
  BackboneFamilyOptions bo;
  bo.max_amplitude = 0.05;
  const BackboneFamilies families = backbone_families(model, bo);
  ASSERT_GE(families.branches.size(), 2u);  // one from each pair at least
  Eigen::VectorXd damping(4);
  for (int j = 0; j < 2; ++j) damping(2 * j) = damping(2 * j + 1) = c.ssm.master_eigenvalues()(model.pair_coordinates()[static_cast<std::size_t>(j)]).real();
  for (std::size_t b = 0; b < families.branches.size(); ++b) {
    const BackboneFamily& f = families.branches[b];
    for (const BackboneFamilyPoint& p : f.points) {
      // Each point is a periodic orbit of the damping-balanced field (to the continuation's 1e-10 relative residual).
      const Eigen::VectorXd r = model.dynamics().vector_field(p.state, p.omega, 0) - p.kappa * damping.cwiseProduct(p.state);
      EXPECT_LT(r.norm(), 1e-8 * p.omega * p.state.norm()) << "branch " << b;
    }
    if (b < 2) {
      // The branches started on each pair: at the smallest amplitude the linear frequency of their pair and kappa ~ 1
      // (the nonlinear terms are O(a^2) = 1e-6 there relative).
      const BackboneFamilyPoint& low = f.points.front();
      const double w = c.ssm.master_eigenvalues()(model.pair_coordinates()[static_cast<std::size_t>(f.gauge)]).imag();
      EXPECT_NEAR(low.omega, w, 1e-3 * w);
      EXPECT_NEAR(low.kappa, 1.0, 0.05);
    }
  }
}

}  // namespace
}  // namespace ssmkit::ssm
