// The study's stages (ssm/study.hpp) against what they promise: the spectrum grown from its first
// solve is the spectrum of one solve with the cover frequency; the normal form's reduced dynamics
// holds only resonant monomials, its cubic one the normal form's gamma_1; the masters' ratios
// are found with their detuning; bad input names the option.
#include <ssmkit/ssm/study.hpp>

#include <ssmkit/core/error.hpp>
#include <ssmkit/fem/model.hpp>
#include <ssmkit/ssm/ssm_response.hpp>

#include "../cantilever.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>

namespace ssmkit::ssm {
namespace {

using ::testing::HasSubstr;

using fixtures::cantilever;

TEST(SpectrumForOrder, GrowsToTheCoverFrequencyAsOneSolveWould) {
  const fem::FemModel model = cantilever(12);
  SpectrumForOrderOptions so;
  so.order = 7;
  so.count = 2;  // far short of 1.1 x 7 x w_1: the growth path
  const StudySpectrum grown = spectrum_for_order(model.system, so);
  const double cover = 1.1 * 7 * grown.spectrum.frequencies(0);
  EXPECT_GT(grown.spectrum.frequencies(grown.spectrum.mode_count() - 1), cover);
  // The reference: one mechanical_spectrum call asked for the cover frequency from the start.
  MechanicalSpectrumOptions o;
  o.count = 2;
  o.cover_frequency = cover;
  o.max_count = 400;
  o.rayleigh = model.system.rayleigh;
  const MechanicalSpectrum once = mechanical_spectrum(model.system, o, model.system.strain.B);
  ASSERT_EQ(once.eigenvalues.size(), grown.spectrum.eigenvalues.size());
  // Same Lanczos run at the same final count: the same numbers, not just close ones.
  EXPECT_EQ((once.eigenvalues - grown.spectrum.eigenvalues).cwiseAbs().maxCoeff(), 0.0);
  EXPECT_EQ(grown.master_modes, std::vector<int>{0});
  EXPECT_EQ(grown.master, (std::vector<int>{0, 1}));
}

TEST(SpectrumForOrder, BadMastersNameTheOption) {
  const fem::FemModel model = cantilever(6);
  SpectrumForOrderOptions so;
  so.where = "case: ssm";
  so.master_modes = {30};
  try {
    (void)spectrum_for_order(model.system, so);
    ADD_FAILURE() << "a master beyond the computed modes was accepted";
  } catch (const Error& e) {
    EXPECT_THAT(e.what(), HasSubstr("case: ssm.master_modes"));
  }
  so.master_modes = {0, 1, 2, 3, 4, 5, 6, 7, 8};
  so.count = 12;
  EXPECT_THROW((void)spectrum_for_order(model.system, so), Error);  // more than 8 masters
}

TEST(ReducedDynamics, NormalFormKeepsOnlyResonantMonomials) {
  const fem::FemModel model = cantilever(8);
  SpectrumForOrderOptions so;
  so.order = 5;
  const StudySpectrum spectrum = spectrum_for_order(model.system, so);
  MechanicalSsmOptions mo;
  mo.order = 5;
  const SsmStudy study = study_ssm(model.system, spectrum, mo);
  ReducedDynamicsOptions ro;
  ro.orders = {3, 5};
  const ReducedDynamicsStudy rd = study_reduced_dynamics(model.system, spectrum, study, ro);
  ASSERT_TRUE(rd.polar);
  ASSERT_FALSE(rd.reduced_dynamics.empty());
  // q' = lambda q + gamma_1 q^2 conj(q) + gamma_2 q^3 conj(q)^2 (+ the conjugate row): row 0 keeps
  // the exponents (k + 1, k), row 1 (k, k + 1); nothing else survives the normal form.
  int cubic = 0;
  for (const ReducedMonomial& m : rd.reduced_dynamics) {
    ASSERT_EQ(m.exponents.size(), 2u);
    EXPECT_EQ(m.exponents[0] - m.exponents[1], m.row == 0 ? 1 : -1) << "row " << m.row << " exponents " << m.exponents[0] << ", "
                                                                    << m.exponents[1];
    if (m.row == 0 && m.exponents == std::vector<int>{2, 1}) {
      ++cubic;
      EXPECT_EQ(m.coefficient, rd.gamma.at(0));  // the same number: R's coefficient is gamma_1
    }
    if (m.row == 0 && m.exponents == std::vector<int>{1, 0}) EXPECT_EQ(m.coefficient, study.ssm.master_eigenvalues()(0));
  }
  EXPECT_EQ(cubic, 1);
  EXPECT_TRUE(rd.inner_resonances.empty());  // one master mode
  EXPECT_THAT(rd.to_json(), HasSubstr("\"reduced_dynamics\""));
}

TEST(MasterRatios, FindsTheSmallestRatioWithinTheTolerance) {
  MechanicalSpectrum s;
  // modes 1..4 at 1, 3.0006, 1.005, 1.3 rad/s.
  s.frequencies = (Eigen::VectorXd(4) << 1.0, 3.0006, 1.005, 1.3).finished();
  const std::vector<MasterRatio> r = master_ratios(s, {0, 1}, 0.02, 5);
  ASSERT_EQ(r.size(), 1u);
  EXPECT_EQ(r[0].label(), "1:3");
  EXPECT_EQ(r[0].mode_a, 1);
  EXPECT_EQ(r[0].mode_b, 2);
  EXPECT_NEAR(r[0].detuning, 0.0006 / 3.0006, 1e-15);  // |3 w_a - w_b| / w_b
  const std::vector<MasterRatio> one = master_ratios(s, {2, 0}, 0.02, 5);
  ASSERT_EQ(one.size(), 1u);
  EXPECT_EQ(one[0].label(), "1:1");
  EXPECT_EQ(one[0].mode_a, 1);  // ordered by frequency
  // 1 : 1.3: 3:4 is 2.56 % off (|4 - 3 x 1.3| / 3.9), 4:5 3.8 %: none within 2 %, 3:4 within 3 %.
  EXPECT_TRUE(master_ratios(s, {0, 3}, 0.02, 5).empty());
  const std::vector<MasterRatio> near = master_ratios(s, {0, 3}, 0.03, 5);
  ASSERT_EQ(near.size(), 1u);
  EXPECT_EQ(near[0].label(), "3:4");
  EXPECT_TRUE(master_ratios(s, {0, 3}, 0.03, 3).empty());  // 3:4 needs integers up to 4
  EXPECT_THROW((void)master_ratios(s, {0, 1}, -1, 5), Error);
}

}  // namespace
}  // namespace ssmkit::ssm
