// Multi-harmonic loads and base excitation in the study (study.hpp: StudyForcing::loads, ::base, study_load) on the
// von Karman cantilever: the single harmonic given as a list is the `harmonic` load to the bit; a two-harmonic load
// (cos Omega t + a small cos 3 Omega t) against converged full-model orbits, harmonic by harmonic; a base excitation
// is the study of its inertial load given explicitly (the same load, to the bit), and its absolute outputs are the
// relative ones plus the base's displacement (exact); bad harmonics, base directions and singular shifts name the key.
#include <ssmkit/ssm/study.hpp>

#include <ssmkit/core/error.hpp>
#include <ssmkit/core/ode.hpp>
#include <ssmkit/ssm/shooting.hpp>

#include <Eigen/LU>

#include "../cantilever.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <iostream>
#include <iomanip>
#include <numbers>
#include <sstream>
#include <string>

namespace ssmkit::ssm {
namespace {

using ::testing::HasSubstr;
using cd = std::complex<double>;

struct Beam {
  explicit Beam(int elements, int order, std::vector<std::string> overrides = {})
      : model(fixtures::cantilever(elements, overrides)), order(order) {
    SpectrumForOrderOptions so;
    so.order = order;
    spectrum = spectrum_for_order(model.system, so);
    MechanicalSsmOptions mo;
    mo.order = order;
    mo.threads = 1;
    study = study_ssm(model.system, spectrum, mo);
  }
  fem::FemModel model;
  int order;
  StudySpectrum spectrum;
  SsmStudy study;
  ReducedDynamicsOptions options(const StudyForcing& f, std::vector<int> orders) const {
    ReducedDynamicsOptions ro;
    ro.orders = std::move(orders);
    ro.forcing = f;
    ro.where = "case: ssm";
    return ro;
  }
  ReducedDynamicsStudy reduced(const StudyForcing& f, std::vector<int> orders) const {
    return study_reduced_dynamics(model.system, spectrum, study, options(f, std::move(orders)));
  }
  StudyForcing cosine(double eps, double lo = 0.95, double hi = 1.05) const {
    return StudyForcing{model.system.actuators.col(0), "load", eps, 1, lo, hi};
  }
};

Beam& small_beam() {
  static Beam b(4, 5);
  return b;
}

double max_relative_difference(const std::vector<ReducedDynamicsStudy::FrcPoint>& a, const std::vector<ReducedDynamicsStudy::FrcPoint>& b) {
  double worst = 0;
  for (std::size_t k = 0; k < std::min(a.size(), b.size()); ++k)
    worst = std::max({worst, std::abs(a[k].omega - b[k].omega) / a[k].omega, std::abs(a[k].amplitude - b[k].amplitude) / a[k].amplitude});
  return worst;
}

TEST(StudyHarmonics, SingleHarmonicListIsTheHarmonicLoad) {
  Beam& b = small_beam();
  const StudyForcing plain = b.cosine(5e-4);
  StudyForcing listed = plain;
  listed.loads.push_back({plain.shape, "load", {{1, 1.0, 0.0}}});
  // The same load coefficients, bit for bit (c_1 = shape (cos - i sin) / 2), so the same arithmetic after them.
  const PeriodicLoad a = study_load(plain, b.model.system, "case"), c = study_load(listed, b.model.system, "case");
  ASSERT_EQ(a.harmonics, c.harmonics);
  EXPECT_EQ((a.coefficients - c.coefficients).cwiseAbs().maxCoeff(), 0.0);
  for (int K : {0, -1}) {
    StudyForcing p = plain, l = listed;
    p.nonautonomous_order = l.nonautonomous_order = K;
    const ReducedDynamicsStudy rp = b.reduced(p, {3, 5}), rl = b.reduced(l, {3, 5});
    ASSERT_EQ(rp.frc.size(), rl.frc.size()) << "K = " << K;
    ASSERT_FALSE(rp.frc.empty());
    EXPECT_EQ(max_relative_difference(rp.frc, rl.frc), 0.0) << "K = " << K;
  }
}

TEST(StudyHarmonics, HarmonicsOfTheOrbitAreItsFourierSeries) {
  // Two harmonics of one load: the reported C(r, h) rebuild y(t) (a trigonometric polynomial: the DFT is exact), the
  // largest |y| over the period is the reported amplitude, and the kept set is m1 - m2 + k = 1 (2-D, rotating frame).
  Beam& b = small_beam();
  StudyForcing f = b.cosine(5e-4);
  f.loads.push_back({f.shape, "load", {{1, 1.0, 0.0}, {3, 0.2, 0.1}}});
  f.output_harmonics = 5;
  const ReducedDynamicsStudy r = b.reduced(f, {5});
  ASSERT_TRUE(r.forced_model);
  EXPECT_EQ(r.forced_model->load_harmonics(), (std::vector<int>{1, 3}));
  bool third_kept = false;
  for (const ForcingMonomial& t : r.forced_model->form().forcing) {
    EXPECT_EQ(t.exponents[0] - t.exponents[1] + t.harmonic, 1) << "a kept term not autonomous in the rotating frame";
    third_kept |= std::abs(t.harmonic) == 3;
  }
  // conj(q)^2 e^{3 i Omega t} (|m| = 2 <= K = 4) is resonant: the third harmonic enters the reduced dynamics.
  EXPECT_TRUE(third_kept);
  ASSERT_FALSE(r.frc.empty());
  for (std::size_t k = 0; k < r.frc.size(); k += r.frc.size() / 7 + 1) {
    const auto& p = r.frc[k];
    ASSERT_EQ(p.harmonics.rows(), 1);
    ASSERT_EQ(p.harmonics.cols(), 6);
    double top = 0;
    for (int j = 0; j < 64; ++j) {
      const double t = 2 * std::numbers::pi / p.omega * j / 64;
      double y = p.harmonics(0, 0).real();
      for (int h = 1; h < 6; ++h) y += (p.harmonics(0, h) * std::polar(1.0, h * p.omega * t)).real();
      // Harmonics above 5 are left out: bounded by the orbit's (degree order + K) tail, below 1e-3 of y here.
      EXPECT_NEAR(y, r.forced_model->outputs_at(p.state, p.omega, t)(0), 1e-3 * p.amplitude);
      top = std::max(top, std::abs(y));
    }
    EXPECT_LE(top, p.amplitude * (1 + 1e-3));
    EXPECT_GE(top, p.amplitude * (1 - 1e-2));  // 64 samples: within (5 pi / 64)^2 / 2 = 3 % of the maximum, measured < 1 %
  }
}

/// Harmonics 0..count of output row 0 on the full model's periodic orbit from (x0, v0): one period (CVODE, relative
/// tolerance 1e-11) at 256 samples, a DFT.
Eigen::VectorXcd full_harmonics(const MechanicalSystem& system, const PeriodicLoad& load, double omega, const Eigen::VectorXd& x0,
                                const Eigen::VectorXd& v0, int count) {
  MechanicalOde ode = MechanicalOde::of(system);
  ode.external = [&](double t, const Eigen::Ref<const Eigen::VectorXd>&, const Eigen::Ref<const Eigen::VectorXd>&, Eigen::Ref<Eigen::VectorXd> g) {
    g.setZero();
    for (std::size_t h = 0; h < load.harmonics.size(); ++h)
      g += load.eps * 2.0 * (load.coefficients.col(static_cast<Eigen::Index>(h)) * std::polar(1.0, load.harmonics[h] * omega * t)).real();
  };
  constexpr int n = 256;
  OdeOptions o;
  o.relative_tolerance = 1e-11;
  o.absolute_tolerance = 1e-14 * x0.cwiseAbs().maxCoeff();
  const Trajectory tr = integrate(ode, x0, v0, Eigen::VectorXd::LinSpaced(n + 1, 0.0, 2 * std::numbers::pi / omega), o);
  EXPECT_TRUE(tr.summary.success);
  Eigen::VectorXcd C = Eigen::VectorXcd::Zero(count + 1);
  for (int j = 0; j < n; ++j) {
    const double y = (system.outputs * tr.states.col(j).head(system.dof()))(0);
    for (int h = 0; h <= count; ++h) C(h) += (h ? 2.0 : 1.0) / n * y * std::polar(1.0, -2 * std::numbers::pi * h * j / n);
  }
  return C;
}

TEST(StudyHarmonics, TwoHarmonicLoadMatchesConvergedFullModelOrbits) {
  // SSMTool's 10-element beam at eps = 5e-4, the load cos(Omega t) + 0.5 cos(3 Omega t), O(3, 5, 7) with K = order - 1,
  // against the full model's periodic orbits converged by shooting (defect <= 1e-8) at the check's three points.
  // The tolerance is the method's error for the resonant harmonic alone, measured here: at each point the same beam
  // and order under cos(Omega t) only, its ROM orbit against its converged full orbit. The non-resonant 3 Omega load
  // adds its W1 (the shift 3 i Omega solved exactly, its p^m terms to K) and O(eps^2) cross terms, both small
  // beside the resonant truncation error, so the two-harmonic ROM's errors stay within twice the one-harmonic ones,
  // plus the full orbit's own error, defect / (1 - |mu|) of it (|mu| = e^{-2 pi zeta} of the slow mode). The third
  // harmonic that the 3 Omega load adds, C3(two) - C3(one), is its own check: its p-dependent part has the resonant
  // amplitude's relative error, so within twice the one-harmonic C1 error, plus the orbits' error on a part
  // |C3| / |C1| of the signal. Measured: errors two vs one 4.8e-5 vs 4.9e-5 (the peak), 4.0e-6 vs 4.3e-6, 2.1e-6 vs
  // 2.4e-6; the added C3 4.4e-5, 1.4e-6, 2.5e-7 off.
  static Beam b(10, 7);
  StudyForcing one = b.cosine(5e-4, 0.97, 1.03);
  one.interpolation_nodes = 9;  // the O(eps) part's Chebyshev tails at rounding on +-3 % (docs/BENCHMARKS.md)
  StudyForcing two = one;
  two.loads.push_back({one.shape, "load", {{1, 1.0, 0.0}, {3, 0.5, 0.0}}});
  const ReducedDynamicsStudy r2 = b.reduced(two, {3, 5, 7}), r1 = b.reduced(one, {3, 5, 7});
  FullModelCheckOptions co;
  co.frequencies = 3;
  co.method = SteadyStateMethod::shooting;
  co.free_decay = false;
  const FullModelCheck check = check_on_full_model(b.model.system, b.study, r2, co);
  ASSERT_EQ(check.forced.size(), 3u);
  ShootingOptions so;
  so.solver = ShootingSolver::krylov;
  so.defect_tolerance = 1e-10;
  const FullModelShooting shoot1(b.model.system, *r1.load, so);
  const ForcedDynamics& m1 = *r1.forced_model;
  const double w1 = b.spectrum.spectrum.frequencies(0);
  for (const auto& s : check.forced) {
    ASSERT_TRUE(s.integrator_success) << s.integrator_message;
    ASSERT_LE(s.periodicity_defect, 1e-8);
    ASSERT_EQ(s.harmonics_rom.size(), 4);
    ASSERT_EQ(s.harmonics_full.size(), 4);
    // The one-harmonic ROM's orbit at the same Omega: Newton on its rotated field from the two-harmonic orbit's
    // nearest point of the same study (the 3 Omega load moves the resonant orbit by ~1e-3 of it).
    const ReducedDynamicsStudy::FrcPoint* near = nullptr;
    for (const auto& p : r2.frc)
      if (p.order == 7 && std::abs(p.amplitude - s.amplitude_rom) <= 0.05 * s.amplitude_rom &&
          (!near || std::abs(p.omega - s.omega) < std::abs(near->omega - s.omega)))
        near = &p;
    ASSERT_NE(near, nullptr);
    Eigen::VectorXd x = near->state;
    for (int it = 0; it < 40; ++it) x -= m1.dynamics().jacobian(x, s.omega, m1.eps()).partialPivLu().solve(m1.dynamics().vector_field(x, s.omega, m1.eps()));
    ASSERT_LT(m1.dynamics().vector_field(x, s.omega, m1.eps()).norm(), 1e-10 * s.omega * x.norm());
    Eigen::VectorXd x0, v0;
    m1.full_state(*b.study.builder, x, s.omega, x0, v0);
    const FullModelOrbit orbit = shoot1.orbit(x0, v0, s.omega, 0);
    ASSERT_TRUE(orbit.converged) << orbit.message;
    const Eigen::VectorXcd c1_full = full_harmonics(b.model.system, *r1.load, s.omega, orbit.x0, orbit.v0, 3);
    // The one-harmonic ROM's harmonics: the DFT of its orbit's output (exact for the trigonometric polynomial).
    Eigen::VectorXcd c1_rom = Eigen::VectorXcd::Zero(4);
    const int n = m1.samples_per_period();
    for (int j = 0; j < n; ++j) {
      const double y = m1.outputs_at(x, s.omega, 2 * std::numbers::pi / s.omega * j / n)(0);
      for (int h = 0; h <= 3; ++h) c1_rom(h) += (h ? 2.0 : 1.0) / n * y * std::polar(1.0, -2 * std::numbers::pi * h * j / n);
    }
    const double one_amplitude = std::abs(m1.amplitudes(x, s.omega)(0) - orbit.amplitude) / orbit.amplitude;
    const double one_h1 = std::abs(c1_rom(1) - c1_full(1)) / std::abs(c1_full(1));
    const double two_h1 = std::abs(s.harmonics_rom(1) - s.harmonics_full(1)) / std::abs(s.harmonics_full(1));
    const double two_h3 = std::abs(s.harmonics_rom(3) - s.harmonics_full(3)) / std::abs(s.harmonics_full(3));
    const cd added_rom = s.harmonics_rom(3) - c1_rom(3), added_full = s.harmonics_full(3) - c1_full(3);
    const double added = std::abs(added_rom - added_full) / std::abs(added_full);
    std::cerr << "Omega/w1 " << s.omega / w1 << ": amplitude error two " << s.relative_error << " one " << one_amplitude << "; h1 two "
              << two_h1 << " one " << one_h1 << "; h3 two " << two_h3 << "; |C3|/|C1| " << std::abs(s.harmonics_full(3)) / std::abs(s.harmonics_full(1))
              << "; the 3 Omega load's C3: |added| / |C1| " << std::abs(added_full) / std::abs(s.harmonics_full(1)) << ", error " << added << "\n";
    RecordProperty("errors_at_" + std::to_string(s.omega / w1),
                   testing::PrintToString(std::vector<double>{s.relative_error, one_amplitude, two_h1, one_h1, two_h3, added}));
    const double slow = 1 - std::exp(-2 * std::numbers::pi * b.spectrum.spectrum.damping_ratios(0));
    const double shooting = (s.periodicity_defect + orbit.defect) / slow;
    EXPECT_LE(s.relative_error, 2 * one_amplitude + shooting);
    EXPECT_LE(two_h1, 2 * one_h1 + shooting);
    EXPECT_LE(added, 2 * one_h1 + shooting * std::abs(s.harmonics_full(1)) / std::abs(added_full));
  }
}

TEST(StudyHarmonics, BaseExcitationIsItsInertialLoad) {
  Beam& b = small_beam();
  const fem::BaseTranslation r = fem::base_translation(b.model, "w", "case.direction");
  // A uniform beam translated along w: M r is the consistent load of the distributed inertia rho A (Hermite shape
  // functions sum to 1 on a rigid translation), to rounding; the free-DOF block M_ff r_f alone misses the clamp's
  // coupling to the first free node.
  const double rho_a = 2700.0 * 1e-3 * 1.0;
  EXPECT_LT((r.inertia - rho_a * b.model.transverse_load).norm(), 1e-13 * r.inertia.norm());
  EXPECT_GT((r.inertia - b.model.system.M * r.field).norm(), 1e-3 * r.inertia.norm());

  StudyForcing base;
  base.eps = 0.2;  // m/s^2
  base.omega_low = 0.95;
  base.omega_high = 1.05;
  base.base = StudyBase{r.field, r.inertia, {{1, 1.0, 0.0}, {3, 0.0, 0.5}}, "w", false};
  StudyForcing load = base;
  load.base.reset();
  load.loads.push_back({-r.inertia, "-M r", {{1, 1.0, 0.0}, {3, 0.0, 0.5}}});
  const PeriodicLoad lb = study_load(base, b.model.system, "case"), ll = study_load(load, b.model.system, "case");
  ASSERT_EQ(lb.harmonics, ll.harmonics);
  EXPECT_EQ((lb.coefficients - ll.coefficients).cwiseAbs().maxCoeff(), 0.0);
  EXPECT_EQ(lb.eps, ll.eps);
  const ReducedDynamicsStudy rb = b.reduced(base, {5}), rl = b.reduced(load, {5});
  ASSERT_EQ(rb.frc.size(), rl.frc.size());
  ASSERT_FALSE(rb.frc.empty());
  EXPECT_EQ(max_relative_difference(rb.frc, rl.frc), 0.0);

  // Absolute outputs: the same orbits, every harmonic shifted by the base's displacement (H r) d_k with
  // d_k = -eps (cos - i sin) / (k Omega)^2 (here the tip's w: H r = 1): the same DFT plus d_k, so exact to the
  // rounding of that addition (1e-15 of |C| + |d|).
  StudyForcing absolute = base;
  absolute.base->absolute = true;
  const ReducedDynamicsStudy ra = b.reduced(absolute, {5});
  ASSERT_EQ(ra.frc.size(), rb.frc.size());
  for (std::size_t k = 0; k < ra.frc.size(); ++k) {
    const auto &pa = ra.frc[k], &pr = rb.frc[k];
    ASSERT_EQ(pa.omega, pr.omega);
    const Eigen::VectorXcd shift = (pa.harmonics - pr.harmonics).row(0).transpose();
    const cd d1 = -0.2 * cd(1.0, 0.0) / std::pow(pa.omega, 2), d3 = -0.2 * cd(0.0, -0.5) / std::pow(3 * pa.omega, 2);
    const auto size = [&](int h) { return std::abs(pr.harmonics(0, h)) + std::abs(pa.harmonics(0, h)); };
    EXPECT_LE(std::abs(shift(1) - d1), 1e-15 * (size(1) + std::abs(d1)));
    EXPECT_LE(std::abs(shift(3) - d3), 1e-15 * (size(3) + std::abs(d3)));
    EXPECT_EQ(shift(0), 0.0);
    EXPECT_EQ(shift(2), 0.0);
    // Its amplitude is the largest |y_abs| over the period: at least each harmonic's share allows.
    EXPECT_GE(pa.amplitude * (1 + 1e-12), std::abs(pa.harmonics(0, 1)) - std::abs(pa.harmonics(0, 3)) - std::abs(pa.harmonics(0, 2)) -
                                               std::abs(pa.harmonics(0, 0)));
  }
}

TEST(StudyHarmonics, BadHarmonicsAndBaseDirectionsNameTheKey) {
  Beam& b = small_beam();
  const auto fails = [&](const StudyForcing& f, const std::string& key, const std::string& what) {
    try {
      (void)b.reduced(f, {3});
      ADD_FAILURE() << "accepted: " << key;
    } catch (const Error& e) {
      EXPECT_THAT(e.what(), HasSubstr(key));
      EXPECT_THAT(e.what(), HasSubstr(what));
    }
  };
  StudyForcing f = b.cosine(5e-4);
  f.loads.push_back({f.shape, "load", {{0, 1.0, 0.0}}});
  fails(f, "case: ssm.forcing.loads[0].harmonics[0].k = 0", "k >= 1");
  f.loads[0].harmonics = {{1, 1.0, 0.0}, {-2, 1.0, 0.0}};
  fails(f, "case: ssm.forcing.loads[0].harmonics[1].k = -2", "k >= 1");
  f.loads[0].harmonics = {{1, 1.0, 0.0}, {3, 1.0, 0.0}, {1, 0.0, 1.0}};
  fails(f, "case: ssm.forcing.loads[0].harmonics[2].k = 1", "a harmonic not given before");
  StudyForcing base = b.cosine(0.2);
  base.base = StudyBase{Eigen::VectorXd::Zero(b.model.system.dof()), {}, {{1, 1.0, 0.0}}, "w", false};
  fails(base, "case: ssm.forcing.base.direction = w", "constrained everywhere");

  for (const auto& [direction, what] : {std::pair<std::string, std::string>{"theta", "a translation direction"}, {"v", "unknown DOF direction"}}) {
    try {
      (void)fem::base_translation(b.model, direction, "case: ssm.forcing.base.direction");
      ADD_FAILURE() << "accepted base direction " << direction;
    } catch (const Error& e) {
      EXPECT_THAT(e.what(), HasSubstr("case: ssm.forcing.base.direction = " + direction));
      EXPECT_THAT(e.what(), HasSubstr(what));
    }
  }
}

TEST(StudyHarmonics, SingularShiftNamesTheHarmonicAndTheFrequency) {
  // Mass-proportional damping C = alpha M: every mode decays at Re lambda = -alpha / 2, so the shift
  // Lambda_m + 5 i Omega at m = (1, 0) (Lambda_m = lambda_1) equals lambda_2 exactly where 5 Omega = Im lambda_2 - Im lambda_1,
  // Omega = 1.054 omega_1, inside the range: the p^1 part of the fifth harmonic has a pole there (a singular shifted
  // system), an error before any O(eps) solve.
  Beam b(4, 3, {"damping.alpha=0.01", "damping.beta=0"});
  StudyForcing f = b.cosine(5e-4, 0.9, 1.1);
  f.loads.push_back({f.shape, "load", {{1, 1.0, 0.0}, {5, 0.1, 0.0}}});
  const Eigen::VectorXcd& lambda = b.spectrum.spectrum.eigenvalues;
  std::vector<double> up;
  for (const cd& l : lambda)
    if (l.imag() > 0) up.push_back(l.imag());
  std::sort(up.begin(), up.end());
  const double expected = (up[1] - up[0]) / 5;
  try {
    (void)b.reduced(f, {3});
    ADD_FAILURE() << "a singular shift accepted";
  } catch (const Error& e) {
    const std::string message = e.what();
    const std::string head = "case: ssm.forcing.harmonics = k = 5 at Omega = ";
    ASSERT_THAT(message, HasSubstr(head));
    EXPECT_THAT(message, HasSubstr("m = (1,0)"));
    const double omega = std::stod(message.substr(message.find(head) + head.size()));
    EXPECT_NEAR(omega, expected, 1e-7 * expected);  // printed to 8 digits
  }
}

}  // namespace
}  // namespace ssmkit::ssm
