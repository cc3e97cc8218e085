// The full-model closed loop (control::simulate_mechanical_closed_loop) on the von Karman
// cantilever of data/configs/ssmtool-vonkarman-beam.yaml: a tip force u = a cos(Omega t) + g v_tip
// (collocated velocity feedback), Omega = 0.95 w_1 estimated from the tip static compliance and
// mass, integrated over a number of periods with output-only storage. Three runs in one process:
//   before:  the settings of the first version (plain K x + C v sums, scalar atol 1e-10, rtol
//            1e-8), stopped by a wall-time budget, so it reports how far it got;
//   after:   compensated K x + C v, tolerances scaled by the displacement amplitude (rtol R);
//   refined: the same at rtol R / 10, the tolerance-refinement check of the tip displacement;
//   strain:  the "after" run with the linear force in strain form B^T (B (x + beta v)) + alpha M v
//            (MechanicalPlant::strain), as `ssmkit control` runs it: its cost per period against
//            the assembled K x + C v, and how far the two tip motions part (the assembled K's
//            rounding moves w_1 by -0.27 % at 3,334 elements).
// Prints one JSON object: DOF, per-run CVODE statistics, seconds per simulated period, the
// speed-up ratio before/after and the tip displacement's change under refinement relative to
// its amplitude (over the whole run and over the last period). Progress lines go to stderr.
//
// Run: build/benchmarks/bench_control_beam_closed_loop [elements = 3334 (10^4 DOF)] [periods = 25]
//        [rtol R = 1e-6] [before budget s = 60; 0 skips the before run] [a = 0.05 N] [g = -0.2 N s/m]
//        [frequency scale W of the velocity tolerances, rad/s; 0 = Omega]
#include "bench_support.hpp"

#include <ssmkit/control/mechanical_closed_loop.hpp>
#include <ssmkit/core/timing.hpp>
#include <ssmkit/fem/model.hpp>

#include <nlohmann/json.hpp>

#include <cmath>
#include <cstdlib>
#include <iostream>
#include <numbers>
#include <string>

int main(int argc, char** argv) {
  using namespace ssmkit;
  const int elements = argc > 1 ? std::atoi(argv[1]) : 3334;
  const int periods = argc > 2 ? std::atoi(argv[2]) : 25;
  const double rtol = argc > 3 ? std::atof(argv[3]) : 1e-6;
  const double before_budget = argc > 4 ? std::atof(argv[4]) : 60;
  const double a = argc > 5 ? std::atof(argv[5]) : 0.05;
  const double g = argc > 6 ? std::atof(argv[6]) : -0.2;
  const double frequency_scale = argc > 7 ? std::atof(argv[7]) : 0;  // 0: Omega
  const auto t0 = Clock::now();
  const fem::FemModel model = fem::build_model(fem::load_model_config(
      std::string(SSMKIT_SOURCE_DIR) + "/data/configs/ssmtool-vonkarman-beam.yaml",
      {"mesh.elements=" + std::to_string(elements)}));
  const double build_s = seconds_since(t0);
  const int n = static_cast<int>(model.system.dof());
  int tip = -1;
  for (int k = 0; k < model.system.outputs.outerSize() && tip < 0; ++k)
    for (Eigen::SparseMatrix<double>::InnerIterator it(model.system.outputs, k); it; ++it) tip = static_cast<int>(it.col());

  control::MechanicalLoop loop;
  loop.plant = MechanicalOde::of(model.system);
  loop.plant.strain = {};  // the assembled K, C; the "strain" run below puts the strain form back
  loop.actuators = {control::Actuator::point_force(n, tip, 1.0, "tip force")};
  loop.feedback = control::OutputMap::of_dofs(n, {{control::OutputKind::velocity, tip}});
  loop.observed = control::OutputMap::of_dofs(n, {{control::OutputKind::displacement, tip}});
  // Cantilever: w_1 = 1.875^2 sqrt(EI / (rho A L^4)) with the config's strip (E = 70 GPa, h = 1 mm, b = L = 1 m).
  const double EI = 70e9 * 1.0 * 1e-9 / 12, rhoA = 2700 * 1e-3;
  const double w1 = 1.8751 * 1.8751 * std::sqrt(EI / rhoA), omega = 0.95 * w1;
  const auto law = control::PeriodicFeedbackLaw::taylor_fourier(omega, 1, 1);
  Eigen::VectorXd D = Eigen::VectorXd::Zero(6);
  D[law.index(0, 1, control::Harmonic::cosine)] = a;       // N
  D[law.index(1, 0, control::Harmonic::constant)] = g;     // N s/m
  const double T = 2 * std::numbers::pi / omega;
  const int per_period = 100;
  const Eigen::VectorXd times = Eigen::VectorXd::LinSpaced(per_period * periods + 1, 0.0, periods * T);
  const Eigen::VectorXd zero = Eigen::VectorXd::Zero(n);
  // The tip displacement scale: a / (k_tip * 2 zeta) would be the linear resonant amplitude; the
  // static tip deflection a L^3 / (3 EI) times 10 is a safe order of magnitude for the error scale.
  const double scale = 10 * std::abs(a) / (3 * EI);

  struct Run {
    control::MechanicalClosedLoopResult result;
    double seconds = 0;
  };
  auto run = [&](const std::string& name, control::MechanicalClosedLoopOptions options,
                 const control::MechanicalLoop& the_loop) {
    options.progress = [&, name](const OdeProgress& p) {
      std::cerr << name << ": " << control::progress_line(p, n) << '\n';
    };
    const auto start = Clock::now();
    Run r{control::simulate_mechanical_closed_loop(the_loop, law, D, zero, zero, times, options), 0};
    r.seconds = seconds_since(start);
    return r;
  };
  auto report = [&](const Run& r) {
    const auto& s = r.result.summary;
    const double simulated_periods = (s.reached_time - times[0]) / T;
    return nlohmann::json{{"success", s.success},
                          {"message", s.message},
                          {"reached_periods", simulated_periods},
                          {"steps", s.steps},
                          {"steps_per_period", simulated_periods > 0 ? s.steps / simulated_periods : 0.0},
                          {"rhs_evaluations", s.rhs_evaluations},
                          {"nonlinear_iterations", s.nonlinear_iterations},
                          {"error_test_failures", s.error_test_failures},
                          {"jacobian_evaluations", s.jacobian_evaluations},
                          {"factorizations", s.factorizations},
                          {"wall_time_limit", s.wall_time_limit},
                          {"seconds", r.seconds},
                          {"seconds_per_period", simulated_periods > 0 ? r.seconds / simulated_periods : 0.0}};
  };

  control::MechanicalClosedLoopOptions after;
  after.relative_tolerance = rtol;
  after.displacement_scale = scale;
  after.frequency_scale = frequency_scale;
  control::MechanicalClosedLoopOptions refined = after;
  refined.relative_tolerance = rtol / 10;

  nlohmann::json out = {{"dof", n}, {"periods", periods}, {"omega_rad_s", omega}, {"period_s", T},
                        {"displacement_scale_m", scale}, {"relative_tolerance", rtol}, {"build_s", build_s}};
  double before_spp = 0;
  if (before_budget > 0) {
    control::MechanicalClosedLoopOptions before;
    before.relative_tolerance = 1e-8;
    before.absolute_tolerance = 1e-10;
    before.compensated_linear_force = false;
    before.max_wall_seconds = before_budget;
    const Run b = run("before", before, loop);
    out["before"] = report(b);
    before_spp = out["before"]["seconds_per_period"].get<double>();
  }
  const Run r1 = run("after", after, loop);
  out["after"] = report(r1);
  const Run r2 = run("refined", refined, loop);
  out["refined"] = report(r2);
  control::MechanicalLoop strain_loop = loop;
  strain_loop.plant.strain = {model.system.strain.B, model.config.damping.alpha, model.config.damping.beta};
  const Run r3 = run("strain", after, strain_loop);
  out["strain"] = report(r3);
  if (r1.result.summary.success && r3.result.summary.success) {
    const Eigen::RowVectorXd tip1 = r1.result.observed.row(0), tip3 = r3.result.observed.row(0);
    const double amplitude = tip3.tail(per_period + 1).cwiseAbs().maxCoeff();
    out["tip_gap_strain_vs_assembled_last_period_rel"] =
        (tip1 - tip3).tail(per_period + 1).cwiseAbs().maxCoeff() / amplitude;
    out["seconds_per_period_strain_over_assembled"] =
        out["strain"]["seconds_per_period"].get<double>() / out["after"]["seconds_per_period"].get<double>();
  }
  if (r1.result.summary.success && r2.result.summary.success) {
    const Eigen::RowVectorXd tip1 = r1.result.observed.row(0), tip2 = r2.result.observed.row(0);
    const Eigen::Index last = tip1.size() - per_period - 1;
    const double amplitude = tip2.tail(per_period + 1).cwiseAbs().maxCoeff();
    out["tip_amplitude_last_period_m"] = amplitude;
    out["tip_change_under_refinement_rel"] = (tip1 - tip2).cwiseAbs().maxCoeff() / amplitude;
    out["tip_change_under_refinement_last_period_rel"] = (tip1 - tip2).tail(tip1.size() - last).cwiseAbs().maxCoeff() / amplitude;
  }
  const double after_spp = out["after"]["seconds_per_period"].get<double>();
  if (before_spp > 0 && after_spp > 0) out["speedup_before_over_after"] = before_spp / after_spp;
  std::cout << out.dump(2) << '\n';
  return r1.result.summary.success && r2.result.summary.success && r3.result.summary.success ? 0 : 1;
}
