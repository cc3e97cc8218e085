// The control study's stages (control/study.hpp) on the shipped control config at 30 elements
// (90 DOF): the law's velocity gain gives the study's linear ROM the asked closed-loop damping,
// the feedforward start is the exact inverse of that ROM, and on the full model the SSM design
// tracks where the linear one fails (the beam's nonlinear damping at 5 mm), while both track
// near the linear limit (0.5 mm). Bad input names the option.
#include <ssmkit/control/study.hpp>
#include <ssmkit/core/error.hpp>
#include <ssmkit/fem/model.hpp>
#include <ssmkit/fem/model_config.hpp>
#include <ssmkit/ssm/study.hpp>

#include <Eigen/Eigenvalues>
#include <gtest/gtest.h>

#include <algorithm>
#include <complex>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

namespace ssmkit::control {
namespace {

fem::FemModel beam(int elements) {
  return fem::build_model(fem::load_model_config(std::string(SSMKIT_SOURCE_DIR) + "/data/configs/vonkarman-beam-control.yaml",
                                                 {"mesh.elements=" + std::to_string(elements)}));
}

/// The collocated tip pair of the config: force tip_force, y = (w_tip, v_tip), w_tip tracked.
TrackingPortsOptions tip_ports() {
  TrackingPortsOptions o;
  o.actuator = 0;
  o.feedback_displacements = {0};
  o.feedback_velocities = {0};
  o.tracked = 0;
  o.where = "test: control";
  return o;
}

ssm::StudySpectrum spectrum_of(const MechanicalSystem& system, int order) {
  ssm::SpectrumForOrderOptions so;
  so.order = order;
  so.count = 10;
  return ssm::spectrum_for_order(system, so);
}

TEST(TrackingStudy, SsmDesignTracksTheNonlinearBeamWhereTheLinearDesignDoesNot) {
  const fem::FemModel model = beam(30);
  const MechanicalSystem& sys = model.system;
  const TrackingPorts ports = tracking_ports(sys, tip_ports());
  ASSERT_EQ(ports.outputs(), 2);
  const ssm::StudySpectrum spectrum = spectrum_of(sys, 3);
  ssm::MechanicalSsmOptions mo;
  mo.order = 3;
  const ssm::SsmStudy study = ssm::study_ssm(sys, spectrum, mo);

  TrackingLawOptions lo;
  lo.damping_ratio = 0.1;
  const TrackingLaw law = tracking_law(spectrum, ports, lo);
  ASSERT_GE(law.gain_index, 0);
  EXPECT_LT(law.gain, 0.0);  // collocated: a negative velocity gain removes energy
  TrackingRomsOptions ro;
  ro.parametric_order = 1;
  const TrackingRoms roms = tracking_roms(spectrum, study, law, ports, ro);
  ASSERT_EQ(roms.linear.dimension(), 2);
  ASSERT_EQ(roms.ssm.dimension(), 2);

  // The gain on y_1 (the tip velocity) closes the linear ROM's loop: p' = (Lambda + Psi^T b g Y_1) p
  // has the pair's damping ratio 0.1 exactly (modal formula, one mode), to rounding.
  const Eigen::MatrixXd closed =
      roms.linear.state_matrix() + roms.linear.input_matrix() * law.gain * roms.linear.output_matrix().row(ports.displacements);
  for (const std::complex<double>& z : Eigen::VectorXcd(closed.eigenvalues())) EXPECT_NEAR(-z.real() / std::abs(z), 0.1, 1e-10);

  TrackingSweepOptions wo;
  wo.amplitudes = {0.005, 0.0005};  // run small to large
  wo.fit.periodicity_weight = 1000;
  wo.check.periods = 12;
  wo.check.measure_periods = 2;
  wo.check.relative_tolerance = 1e-6;
  int checkpoints = 0;
  wo.checkpoint = [&checkpoints](const std::string&) { ++checkpoints; };
  const TrackingSweep sweep = sweep_tracking(sys, ports, law, roms, wo);
  ASSERT_EQ(sweep.cases.size(), 2u);
  EXPECT_EQ(checkpoints, 2);
  const TrackingCase& small = sweep.cases[0];
  const TrackingCase& large = sweep.cases[1];
  ASSERT_DOUBLE_EQ(small.amplitude, 0.0005);
  for (const TrackingCase* c : {&small, &large})
    for (const TrackingDesign* d : {&c->ssm, &c->linear}) {
      ASSERT_TRUE(d->checked) << d->rom << " at A = " << c->amplitude << ": " << d->status << " " << d->message;
      EXPECT_EQ(d->status, "ok");
    }
  // The linear ROM is the first mode's m y'' + c y' + k y = u with the loop's damping: the
  // feedforward start is its exact inverse, so the fit ends at the RK4 grid's rounding.
  EXPECT_LT(small.linear.fit.summary.relative_rmse, 1e-6);
  EXPECT_LT(large.linear.fit.summary.relative_rmse, 1e-6);
  // 0.5 mm (half the thickness): the beam is nearly linear; after 10 periods at 10 % damping the
  // transient from rest is e^-6.3 = 0.2 % of the start, so both designs track within 2 %.
  EXPECT_LT(small.linear.performance.relative_rmse, 0.02);
  EXPECT_LT(small.ssm.performance.relative_rmse, 0.02);
  // 5 mm: the slaved membrane motion's damping (Rayleigh beta K) the linear ROM lacks leaves its
  // design ~9 % off; the order-3 SSM ROM carries it (0.16 % measured), an order of magnitude better.
  EXPECT_GT(large.linear.performance.relative_rmse, 0.05);
  EXPECT_LT(large.ssm.performance.relative_rmse, 0.1 * large.linear.performance.relative_rmse);
  // The tracking CSV is the largest amplitude's run: one row per stored output time.
  const std::string csv = sweep.tracking_csv();
  EXPECT_EQ(std::count(csv.begin(), csv.end(), '\n'), 1 + 12 * 64 + 1);
}

TEST(TrackingStudy, BadInputNamesTheOption) {
  const fem::FemModel model = beam(10);
  TrackingPortsOptions po = tip_ports();
  po.tracked = 3;  // the config has one output
  try {
    (void)tracking_ports(model.system, po);
    FAIL() << "an output row out of range was accepted";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("test: control.tracked = 3"), std::string::npos) << e.what();
  }
  const TrackingPorts ports = tracking_ports(model.system, tip_ports());
  const ssm::StudySpectrum spectrum = spectrum_of(model.system, 3);
  TrackingLawOptions lo;
  lo.where = "test: control";
  lo.taylor_order = 0;  // no term on the velocity for the damping gain
  try {
    (void)tracking_law(spectrum, ports, lo);
    FAIL() << "a damping ratio without a velocity term was accepted";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("test: control.damping_ratio"), std::string::npos) << e.what();
  }
}

// tracking_study is the stages above in their order: its checkpoints come before the spectrum, the
// SSM, the reduced models and each amplitude; a checkpoint that throws stops the study there (the
// CLI's and Python's Ctrl-C); bad input carries the study's prefix.
TEST(TrackingStudy, OneCallRunsTheStagesInOrderAndStopsAtACheckpoint) {
  const fem::FemModel model = beam(10);
  TrackingStudyOptions o;
  o.ports = tip_ports();
  o.spectrum.order = 3;
  o.law.damping_ratio = 0.1;
  o.roms.parametric_order = 1;
  o.sweep.amplitudes = {0.0005};
  o.sweep.fit.periodicity_weight = 1000;
  o.sweep.check.periods = 6;
  o.sweep.check.measure_periods = 2;
  o.sweep.check.relative_tolerance = 1e-6;
  o.where = "test: study";
  std::vector<std::string> stages;
  o.checkpoint = [&stages](const std::string& next) { stages.push_back(next); };
  const std::unique_ptr<TrackingStudy> study = tracking_study(model.system, o);
  EXPECT_EQ(stages, (std::vector<std::string>{"the spectrum", "the SSM", "the reduced models", "the designs for A = 0.0005"}));
  ASSERT_TRUE(study->law && study->roms);
  EXPECT_EQ(study->ssm.ssm.order(), 3);
  ASSERT_EQ(study->sweep.cases.size(), 1u);
  EXPECT_EQ(study->sweep.cases[0].ssm.status, "ok") << study->sweep.cases[0].ssm.message;
  EXPECT_EQ(study->json_parts().size(), 3u);

  stages.clear();
  o.checkpoint = [&stages](const std::string& next) {
    if (next == "the reduced models") throw std::runtime_error("stopped");
    stages.push_back(next);
  };
  EXPECT_THROW((void)tracking_study(model.system, o), std::runtime_error);
  EXPECT_EQ(stages, (std::vector<std::string>{"the spectrum", "the SSM"}));

  o.checkpoint = {};
  o.ports.tracked = 3;
  try {
    (void)tracking_study(model.system, o);
    FAIL() << "an output row out of range was accepted";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("test: study.tracked = 3"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace ssmkit::control
