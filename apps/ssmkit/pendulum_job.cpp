#include "pendulum_job.hpp"
#include "report_values.hpp"

#include "output_files.hpp"

#include <ssmkit/control/closed_loop.hpp>
#include <ssmkit/control/design_steps.hpp>
#include <ssmkit/control/model_simulation.hpp>
#include <ssmkit/control/periodic_orbit.hpp>
#include <ssmkit/control/tracking_fit.hpp>
#include <ssmkit/core/error.hpp>
#include <ssmkit/ssm/controlled_rom.hpp>
#include <ssmkit/ssm/pendulum.hpp>
#include <ssmkit/ssm/spectrum.hpp>
#include <ssmkit/ssm/ssm_expansion.hpp>

#include <fmt/format.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <numbers>
#include <optional>
#include <sstream>
#include <ostream>

#include <csignal>
#include <spawn.h>
#include <sys/wait.h>

extern char** environ;

namespace ssmkit::cli::pendulum {

namespace fs = std::filesystem;
using control::FitOptions;
using control::FitResult;
using control::FullPendulumModel;
using control::PendulumPlant;
using control::PeriodicFeedbackLaw;
using control::PeriodicReference;
using control::TrackingObjective;

namespace {

constexpr double kPi = std::numbers::pi;
constexpr double kDeg = 180.0 / kPi;
constexpr double kOmega = kPi;      // phi = pi t (paper)
constexpr double kPeriod = 2.0;     // T
constexpr double kWindowBegin = 2 * kPeriod, kWindowEnd = 5 * kPeriod;
constexpr double kOutputStep = 0.005;  // s, CSV and RMSE samples (1201 in the window)
constexpr int kFitStepsPerPeriod = 100;  // RK4 step 20 ms in the fits (the closed-loop slow rate is ~2/s)


/// control::PendulumPlant is ssm::PendulumParameters (one pendulum definition).
const ssm::PendulumParameters& parameters_of(const PendulumPlant& plant) { return plant; }

struct Spectral {
  Eigen::VectorXcd eigenvalues;
  int spectral_quotient = 0;
};

Spectral pendulum_spectrum(const PendulumPlant& plant, int sin_order) {
  const ssm::FirstOrderSystem system = ssm::pendulum_system(parameters_of(plant), sin_order);
  const ssm::Spectrum spectrum = ssm::dense_spectrum(system);
  const ssm::MasterSubspace master = ssm::select_master(spectrum);
  return {spectrum.eigenvalues, master.spectral_quotient};
}

/// The pendulum's first-order system with a linear feedback gain k0 moved into A:
/// thetadot' gets + k0 theta / (m l^2), so the law's D4 is then the deviation c4 - k0.
ssm::FirstOrderSystem pendulum_with_gain(const PendulumPlant& plant, int sin_order, double k0) {
  ssm::FirstOrderSystem system = ssm::pendulum_system(parameters_of(plant), sin_order);
  system.A(1, 0) += k0 / (plant.mass * plant.length * plant.length);
  return system;
}

/// The ROM of the controlled pendulum on its slow time-periodic SSM (ssm/, graph style).
ssm::ControlledReducedModel build_rom(const PendulumPlant& plant, int ssm_order, int eps_order, int sin_order,
                                      double k0 = 0.0) {
  ssm::ControlledModelOptions options;
  options.ssm.order = ssm_order;
  options.ssm.eps_order = eps_order;
  options.ssm.style = ssm::ParametrizationStyle::graph;
  return ssm::build_controlled_model(pendulum_with_gain(plant, sin_order, k0),
                                     PeriodicFeedbackLaw::paper_pendulum(kOmega), options);
}

Eigen::VectorXd output_grid() {
  const int n = static_cast<int>(std::lround(kWindowEnd / kOutputStep));
  return Eigen::VectorXd::LinSpaced(n + 1, 0.0, n * kOutputStep);
}

/// theta* through the linearised inverse dynamics u = m l^2 theta*'' + b theta*' + m g l theta*:
/// a start for the fit with zero gains (control::feedforward_guess).
Eigen::VectorXd feedforward_guess(const PendulumPlant& plant, const PeriodicReference& ref) {
  const double ml2 = plant.mass * plant.length * plant.length, mgl = plant.mass * plant.gravity * plant.length;
  return control::feedforward_guess(PeriodicFeedbackLaw::paper_pendulum(kOmega), {ml2, plant.damping, mgl}, ref);
}

struct FomCheck {
  control::ClosedLoopTrajectory trajectory;
  control::TrackingError error;
};

FomCheck check_on_fom(const PendulumPlant& plant, const Eigen::VectorXd& D, double theta0,
                      const PeriodicReference& ref) {
  FomCheck check;
  check.trajectory = control::simulate_closed_loop(plant, PeriodicFeedbackLaw::paper_pendulum(kOmega), D,
                                                   Eigen::Vector2d(theta0, 0.0), output_grid());
  check.error = control::tracking_error(check.trajectory, ref, kWindowBegin, kWindowEnd);
  return check;
}

template <class Model>
FitResult design(const Model& model, const PeriodicReference& ref, const Eigen::VectorXd& start,
                 double gain_regularization) {
  TrackingObjective objective;
  objective.initial_state = Eigen::Vector2d::Zero();
  objective.window_begin_periods = kWindowBegin / kPeriod;
  objective.window_end_periods = kWindowEnd / kPeriod;
  FitOptions options;
  options.steps_per_period = kFitStepsPerPeriod;
  options.initial_coefficients = start;
  options.gain_regularization = gain_regularization;
  options.regularized_coefficients = PeriodicFeedbackLaw::paper_pendulum().gain_indices();
  return control::fit_tracking_law(model, ref, objective, options);
}

/// A law designed on the ROM alone. The gain c4 theta is larger than the spectral gap, so at low
/// eps order it is better kept exact in the linear part: pass 0 expands the whole law in eps
/// (the paper), every further pass rebuilds the SSM around A + b k0 H with k0 = the fitted c4
/// and refits (control::design_with_gain_in_linear_part; the ROM's D4 is then c4 - k0).
using RomDesign = control::LinearGainDesign<ssm::ControlledReducedModel>;

RomDesign design_on_rom(const PendulumPlant& plant, const JobOptions& options, int eps_order,
                        const PeriodicReference& ref, const Eigen::VectorXd& start, double start_gain) {
  return control::design_with_gain_in_linear_part(
      [&](double k0) { return build_rom(plant, options.ssm_order, eps_order, options.sin_order, k0); },
      [&](const ssm::ControlledReducedModel& rom, const Eigen::VectorXd& D) {
        return design(rom, ref, D, options.gain_regularization);
      },
      PeriodicFeedbackLaw::paper_pendulum(kOmega).index(1, 0, control::Harmonic::constant), start, start_gain,
      1 + options.linear_gain_passes);
}

std::vector<double> to_vector(const Eigen::VectorXd& v) { return {v.data(), v.data() + v.size()}; }

/// max |theta_rom - theta_fom| in deg over t in [t0, t1] on the common output grid.
double max_deviation_deg(const Eigen::VectorXd& t, const Eigen::VectorXd& a, const Eigen::VectorXd& b, double t0,
                         double t1) {
  return control::max_deviation(t, a, b, t0, t1) * kDeg;
}

void write_tracking_csv(std::ostream& out, const PeriodicReference& ref, const control::ClosedLoopTrajectory& fom,
                        const control::ModelTrajectory& rom) {
  out << "t,theta_ref,theta_fom,theta_rom,thetadot_fom,u,thetadot_ref,thetadot_rom\n";
  for (Eigen::Index k = 0; k < fom.times.size(); ++k) {
    const double t = fom.times[k];
    out << fmt::format("{:.4f},{:.9g},{:.9g},{:.9g},{:.9g},{:.9g},{:.9g},{:.9g}\n", t, ref.value(t) * kDeg,
                       fom.theta[k] * kDeg, rom.full(0, k) * kDeg, fom.thetadot[k], fom.torque[k], ref.derivative(t),
                       rom.full(1, k));
  }
}

/// The SSM in the phase plane: W(p, 0; 0) and W(p, phi; D) at four phases, p covering theta in
/// [-200, 150] deg (the graph parametrisation's p along the slow eigenvector).
void write_phase_plane_csv(std::ostream& out, const ssm::ControlledReducedModel& open_loop,
                           const ssm::ControlledReducedModel& rom, const Eigen::VectorXd& D) {
  const Eigen::VectorXd zero = Eigen::VectorXd::Zero(D.size());
  out << "p,theta_autonomous,thetadot_autonomous,theta_phi0,thetadot_phi0,theta_phi90,thetadot_phi90,theta_phi180,"
         "thetadot_phi180,theta_phi270,thetadot_phi270\n";
  const int n = 300;
  const auto p_range = [&](const ssm::ControlledReducedModel& model) {
    const double lo = model.reduce(Eigen::Vector2d(-200.0 / kDeg, 0.0), 0.0, zero)[0];
    const double hi = model.reduce(Eigen::Vector2d(150.0 / kDeg, 0.0), 0.0, zero)[0];
    return std::pair{std::min(lo, hi), std::abs(hi - lo)};
  };
  const auto [a0, w0] = p_range(open_loop);
  const auto [a1, w1] = p_range(rom);
  for (int k = 0; k <= n; ++k) {
    double p = a0 + w0 * k / n;
    double z[2];
    open_loop.full_state(&p, 0.0, zero.data(), z);
    out << fmt::format("{:.9g},{:.9g},{:.9g}", p, z[0] * kDeg, z[1]);
    p = a1 + w1 * k / n;
    for (double phi : {0.0, kPi / 2, kPi, 3 * kPi / 2}) {
      rom.full_state(&p, phi, D.data(), z);
      out << fmt::format(",{:.9g},{:.9g}", z[0] * kDeg, z[1]);
    }
    out << '\n';
  }
}

fs::path plot_script() { return fs::path(SSMKIT_SOURCE_DIR) / "scripts" / "plot_pendulum.py"; }

/// The plot script started at the beginning of the job, so python's start and matplotlib's
/// import overlap the computation; it plots once finish() creates DIR/.csv_ready. If the job
/// throws first, the destructor ends the child it started (by its pid).
class EarlyPlotter {
 public:
  explicit EarlyPlotter(const fs::path& out) : out_(out) {
    fs::remove(out / ".csv_ready");
    if (!fs::exists(plot_script())) return;
    const char* env = std::getenv("SSMKIT_PYTHON");
    std::string python = env && *env ? env : (fs::exists("/usr/bin/python3") ? "/usr/bin/python3" : "python3");
    std::string script = plot_script().string(), wait = "--wait", dir = out.string();
    char* argv[] = {python.data(), script.data(), wait.data(), dir.data(), nullptr};
    if (posix_spawnp(&pid_, python.c_str(), nullptr, nullptr, argv, environ) != 0) pid_ = -1;
  }
  EarlyPlotter(const EarlyPlotter&) = delete;
  EarlyPlotter& operator=(const EarlyPlotter&) = delete;
  ~EarlyPlotter() {
    if (pid_ > 0) {
      kill(pid_, SIGTERM);
      waitpid(pid_, nullptr, 0);
    }
  }
  /// The CSV files are written: plot, wait, and fall back to the synchronous path (trying the
  /// other interpreters) when this one had no matplotlib (exit 3) or could not start.
  bool finish(std::ostream& log) {
    if (pid_ <= 0) return run_plot_script({out_.string()}, log);
    std::ofstream(out_ / ".csv_ready") << "ready\n";
    int status = 0;
    waitpid(pid_, &status, 0);
    pid_ = -1;
    const int code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
    if (code == 0) return true;
    fs::remove(out_ / ".csv_ready");
    if (code == 3 || code == 127) return run_plot_script({out_.string()}, log);
    log << "warning: the plot script failed (exit " << code << "); JSON and CSV are written\n";
    return false;
  }

 private:
  fs::path out_;
  pid_t pid_ = -1;
};

}  // namespace

void JobOptions::validate() const {
  Violations v;
  v.require(!out.empty(), "pendulum.out", out, "an output folder");
  v.require(ssm_order >= 2 && ssm_order <= 25, "pendulum.ssm_order", ssm_order, "an SSM Taylor order between 2 and 25");
  v.require(max_eps_order >= 1 && max_eps_order <= 4, "pendulum.max_eps_order", max_eps_order,
            "an eps order between 1 and 4 (supported orders of the controlled ROM here)");
  v.require(eps_order >= 1 && eps_order <= std::min(4, max_eps_order), "pendulum.eps_order", eps_order,
            "a supported eps order between 1 and min(4, max_eps_order = " + std::to_string(max_eps_order) + ")");
  v.require(sin_order >= 3 && sin_order <= 25 && sin_order % 2 == 1, "pendulum.sin_order", sin_order,
            "an odd Taylor order of sin between 3 and 25");
  v.require(std::isfinite(damping) && damping > 0, "pendulum.damping", damping, "b > 0 N m s/rad");
  v.require(linear_gain_passes >= 0 && linear_gain_passes <= 10, "pendulum.linear_gain_passes", linear_gain_passes,
            "between 0 (the whole law expanded in eps) and 10");
  v.require(std::isfinite(gain_regularization) && gain_regularization >= 0, "pendulum.gain_regularization",
            gain_regularization, ">= 0");
  v.throw_if_any("pendulum");
}

nlohmann::json run_pendulum(const JobOptions& options, std::ostream& log) {
  const auto start = Clock::now();
  options.validate();
  const fs::path out(options.out);
  check_output_folder(out);
  OutputRecord record(out);
  std::optional<EarlyPlotter> plotter;
  if (options.plots) plotter.emplace(out);

  PendulumPlant plant;
  plant.damping = options.damping;
  plant.validate();
  const PeriodicReference ref = PeriodicReference::paper_pendulum();
  const auto law = PeriodicFeedbackLaw::paper_pendulum(kOmega);

  nlohmann::json result;
  nlohmann::json timings;
  // results.json is rewritten (atomically) after every stage, marked incomplete until the end:
  // an interrupted or crashed run keeps what its finished stages computed.
  const auto finish_stage = [&](const std::string& done, const std::string& next) {
    result["complete"] = false;
    result["stages_done"].push_back(done);
    result["timings"] = timings;
    record.write("results.json", result.dump(2) + "\n");
    record.checkpoint(next);
  };
  const Spectral spectral = pendulum_spectrum(plant, options.sin_order);
  result["eigenvalues"] = complex_list(spectral.eigenvalues);
  result["spectral_quotient"] = spectral.spectral_quotient;
  result["ssm_order"] = options.ssm_order;
  result["sin_taylor_order"] = options.sin_order;
  result["eps_order"] = options.eps_order;
  result["damping"] = options.damping;
  result["reference"] = "theta*(t) = 30 deg + 60 deg sin(pi t); window t in [2T, 5T], T = 2 s";
  finish_stage("spectrum", "the full-model fit");

  // The floor of the law family: the same fit on the full pendulum (real sin).
  const auto t_floor = Clock::now();
  const FullPendulumModel fom_model(plant, law);
  const Eigen::VectorXd guess = feedforward_guess(plant, ref);
  const FitResult floor_fit = design(fom_model, ref, guess, 0.0);
  const FomCheck floor0 = check_on_fom(plant, floor_fit.coefficients, 0.0, ref);
  const FomCheck floor180 = check_on_fom(plant, floor_fit.coefficients, -kPi, ref);
  result["full_model_design"] = {{"control_coefficients", to_vector(floor_fit.coefficients)},
                                 {"rmse_theta_deg", floor0.error.rmse_theta_deg},
                                 {"rmse_thetadot_rad_s", floor0.error.rmse_thetadot_rad_s},
                                 {"rmse_theta_deg_from_minus180", floor180.error.rmse_theta_deg},
                                 {"fit_converged", floor_fit.summary.converged}};
  timings["full_model_fit_s"] = seconds_since(t_floor);
  finish_stage("full-model fit", "the ROM design at eps order 1");

  // One ROM per eps order, each designed on the ROM alone: order 1 from the feedforward guess,
  // higher orders warm-started from the previous order's design.
  nlohmann::json by_order = nlohmann::json::object(), coefficients_by_order = nlohmann::json::object();
  std::optional<RomDesign> chosen_design;
  Eigen::VectorXd start_coefficients = guess;
  double start_gain = 0.0;
  for (int m = 1; m <= options.max_eps_order; ++m) {
    RomDesign d = design_on_rom(plant, options, m, ref, start_coefficients, start_gain);
    start_coefficients = d.coefficients;
    start_gain = d.linear_gain;
    double rmse = std::numeric_limits<double>::quiet_NaN();
    std::string status = "ok";
    try {
      rmse = check_on_fom(plant, d.coefficients, 0.0, ref).error.rmse_theta_deg;
    } catch (const Error& e) {
      status = e.what();  // an unstable full-model closed loop for this order is a result, not a crash
    }
    by_order[std::to_string(m)] = rmse;
    coefficients_by_order[std::to_string(m)] = {{"control_coefficients", to_vector(d.coefficients)},
                                                {"linear_gain_in_A", d.linear_gain},
                                                {"passes", d.passes},
                                                {"rom_rmse_theta_deg", d.fit.summary.model_rmse * kDeg},
                                                {"fit_converged", d.fit.summary.converged},
                                                {"fit_iterations", d.fit.summary.iterations},
                                                {"rom_build_s", d.build_s},
                                                {"fit_s", d.fit_s},
                                                {"status", status}};
    if (m == options.eps_order) chosen_design.emplace(std::move(d));
    result["rmse_theta_deg_by_eps_order"] = by_order;
    result["designs_by_eps_order"] = coefficients_by_order;
    finish_stage("ROM design at eps order " + std::to_string(m),
                 m < options.max_eps_order ? "the ROM design at eps order " + std::to_string(m + 1)
                                           : "the full-model checks");
  }
  result["rmse_theta_deg_by_eps_order"] = by_order;
  result["designs_by_eps_order"] = coefficients_by_order;
  timings["rom_designs_s"] = seconds_since(start) - timings["full_model_fit_s"].get<double>();
  const RomDesign& chosen_d = *chosen_design;
  const Eigen::VectorXd& chosen = chosen_d.coefficients;        // c1..c6 (the law)
  const Eigen::VectorXd& rom_D = chosen_d.model_parameters;       // the ROM's parameters
  const FitResult& chosen_fit = chosen_d.fit;
  {
    const ssm::FirstOrderSystem closed = pendulum_with_gain(plant, options.sin_order, chosen_d.linear_gain);
    const ssm::Spectrum spectrum = ssm::dense_spectrum(closed);
    result["design_linear_part"] = {{"linear_gain_in_A", chosen_d.linear_gain},
                                    {"eigenvalues", complex_list(spectrum.eigenvalues)},
                                    {"spectral_quotient", ssm::select_master(spectrum).spectral_quotient},
                                    {"passes", chosen_d.passes}};
  }

  // The chosen design on the full model, from both starts, and the ROM alongside.
  const ssm::ControlledReducedModel& rom = *chosen_d.model;
  control::PeriodicOrbitOptions orbit_options;
  const control::PeriodicOrbit orbit = control::periodic_orbit(rom, rom_D, orbit_options);
  if (!orbit.stable)
    throw Error("control_coefficients", "the ROM-designed law",
                "a stable closed loop: the ROM's periodic orbit has Floquet multiplier " +
                    to_display(orbit.max_floquet_modulus) + " (" + orbit.message + ")");
  const FomCheck fom0 = check_on_fom(plant, chosen, 0.0, ref);
  const FomCheck fom180 = check_on_fom(plant, chosen, -kPi, ref);
  const auto rom0 = control::simulate_model(rom, rom_D, Eigen::Vector2d(0.0, 0.0), kWindowEnd,
                                            static_cast<int>(std::lround(kPeriod / kOutputStep)));
  const auto rom180 = control::simulate_model(rom, rom_D, Eigen::Vector2d(-kPi, 0.0), kWindowEnd,
                                              static_cast<int>(std::lround(kPeriod / kOutputStep)));
  const Eigen::VectorXd rom0_theta = rom0.full.row(0).transpose(), rom180_theta = rom180.full.row(0).transpose();

  result["control_coefficients"] = to_vector(chosen);
  nlohmann::json names = nlohmann::json::array();
  for (int k = 0; k < 6; ++k) names.push_back(law.coefficient_name(k));
  result["control_coefficient_names"] = names;
  result["control_law"] = "u = c1 + c2 cos(phi) + c3 sin(phi) + theta (c4 + c5 cos(phi) + c6 sin(phi)), theta in rad, u in N m, phi = pi t";
  result["rmse_theta_deg"] = fom0.error.rmse_theta_deg;
  result["rmse_thetadot_rad_s"] = fom0.error.rmse_thetadot_rad_s;
  result["rmse_theta_deg_from_minus180"] = fom180.error.rmse_theta_deg;
  result["rmse_thetadot_rad_s_from_minus180"] = fom180.error.rmse_thetadot_rad_s;
  result["rom_fom_max_deviation_deg"] = max_deviation_deg(fom0.trajectory.times, rom0_theta, fom0.trajectory.theta, kWindowBegin, kWindowEnd);
  result["rom_fom_max_deviation_deg_from_minus180"] =
      max_deviation_deg(fom180.trajectory.times, rom180_theta, fom180.trajectory.theta, kWindowBegin, kWindowEnd);
  result["rom_fom_max_deviation_deg_whole_run"] =
      max_deviation_deg(fom0.trajectory.times, rom0_theta, fom0.trajectory.theta, 0.0, kWindowEnd);
  result["rom_rmse_theta_deg"] = chosen_fit.summary.model_rmse * kDeg;
  result["fit"] = {{"converged", chosen_fit.summary.converged},
                   {"iterations", chosen_fit.summary.iterations},
                   {"termination", chosen_fit.summary.termination},
                   {"gain_regularization", options.gain_regularization},
                   {"mean_divergence_per_s", chosen_fit.summary.mean_divergence},
                   {"seconds", chosen_fit.summary.seconds}};
  result["rom_periodic_orbit"] = {{"converged", orbit.converged},
                                  {"residual", orbit.residual},
                                  {"stable", orbit.stable},
                                  {"iterations", orbit.iterations},
                                  {"floquet_multipliers", complex_list(orbit.floquet_multipliers)},
                                  {"p0", to_vector(orbit.initial_point)}};
  result["integrator"] = fom0.trajectory.summary.integrator;

  record.write("tracking_from_0.csv",
               [&](std::ostream& o) { write_tracking_csv(o, ref, fom0.trajectory, rom0); });
  record.write("tracking_from_minus180.csv",
               [&](std::ostream& o) { write_tracking_csv(o, ref, fom180.trajectory, rom180); });
  const ssm::ControlledReducedModel open_loop = build_rom(plant, options.ssm_order, 1, options.sin_order, 0.0);
  record.write("ssm_phase_plane.csv", [&](std::ostream& o) { write_phase_plane_csv(o, open_loop, rom, rom_D); });
  result["csv"] = {"tracking_from_0.csv", "tracking_from_minus180.csv", "ssm_phase_plane.csv"};
  timings["compute_s"] = seconds_since(start);
  finish_stage("full-model checks and CSV files", "the plots");
  bool plotted = false;
  if (options.plots) {
    const auto t_plot = Clock::now();
    plotted = plotter->finish(log);
    timings["plots_s"] = seconds_since(t_plot);
  }
  const std::vector<std::string> plots{"tracking.png", "start_minus180.png", "ssm_phase_plane.png"};
  if (plotted)
    for (const auto& png : plots) record.add(png);
  result["plots"] = plotted ? nlohmann::json(plots) : nlohmann::json::array();
  result["timings"] = timings;
  result["wall_time_s"] = seconds_since(start);
  result["complete"] = true;
  record.write("results.json", result.dump(2) + "\n");

  log << fmt::format("pendulum: b = {} N m s/rad, eigenvalues {:.4f}, {:.4f}, spectral quotient {}\n", options.damping,
                     spectral.eigenvalues[0].real(), spectral.eigenvalues[1].real(), spectral.spectral_quotient);
  log << fmt::format("  law fitted on the SSM-ROM (order {}, eps order {}, gain {:.4g} in A): c = [{:.4g}]\n",
                     options.ssm_order, options.eps_order, chosen_d.linear_gain, fmt::join(to_vector(chosen), ", "));
  log << fmt::format("  full model (CVODE), t in [2T, 5T]: RMSE(theta) = {:.4f} deg, RMSE(thetadot) = {:.4f} rad/s; "
                     "from -180 deg: {:.4f} deg\n",
                     fom0.error.rmse_theta_deg, fom0.error.rmse_thetadot_rad_s, fom180.error.rmse_theta_deg);
  for (int m = 1; m <= options.max_eps_order; ++m)
    log << fmt::format("  eps order {}: RMSE(theta) = {:.4f} deg\n", m, by_order[std::to_string(m)].get<double>());
  log << fmt::format("  floor (same law fitted on the full model): {:.4f} deg; ROM vs FOM max deviation {:.4f} deg\n",
                     floor0.error.rmse_theta_deg, result["rom_fom_max_deviation_deg"].get<double>());
  log << fmt::format("  ROM periodic orbit: Floquet multiplier {:.4g} ({}); wall time {:.2f} s\n",
                     orbit.max_floquet_modulus, orbit.stable ? "stable" : "UNSTABLE", result["wall_time_s"].get<double>());
  log << "  wrote " << (out / "results.json").string() << (plotted ? " and plots" : "") << '\n';
  return result;
}

void RobustnessOptions::validate() const {
  Violations v;
  v.require(!out.empty(), "pendulum-robustness.out", out, "an output folder");
  v.require(!dampings.empty(), "pendulum-robustness.dampings", "empty", "at least one damping");
  for (double b : dampings) v.require(std::isfinite(b) && b > 0, "pendulum-robustness.dampings", b, "b > 0");
  v.require(!amplitudes.empty(), "pendulum-robustness.amplitudes", "empty", "at least one amplitude");
  for (double a : amplitudes) v.require(std::isfinite(a) && a > 0, "pendulum-robustness.amplitudes", a, "> 0 N m");
  for (int m : eps_orders) v.require(m >= 1 && m <= 4, "pendulum-robustness.eps_orders", m, "eps orders between 1 and 4");
  v.require(ssm_order >= 2 && ssm_order <= 25, "pendulum-robustness.ssm_order", ssm_order, "between 2 and 25");
  v.throw_if_any("pendulum-robustness");
}

nlohmann::json run_robustness(const RobustnessOptions& options, std::ostream& log) {
  const auto start = Clock::now();
  options.validate();
  const fs::path out(options.out);
  check_output_folder(out);
  OutputRecord record(out);
  // robustness.csv is rewritten (atomically) after every damping, so an interrupted run keeps
  // the rows of the dampings it finished.
  std::ostringstream csv;
  csv << "damping,spectral_quotient,eps_order,amplitude,max_error_deg,response_amplitude_deg,rom_orbit_converged\n";
  nlohmann::json rows = nlohmann::json::array();
  const auto law = PeriodicFeedbackLaw::paper_pendulum(kOmega);
  for (double b : options.dampings) {
    PendulumPlant plant;
    plant.damping = b;
    const Spectral spectral = pendulum_spectrum(plant, options.sin_order);
    for (int m : options.eps_orders) {
      const ssm::ControlledReducedModel rom = build_rom(plant, options.ssm_order, m, options.sin_order);
      control::PeriodicOrbitOptions orbit_options;
      for (double a : options.amplitudes) {
        Eigen::VectorXd D = Eigen::VectorXd::Zero(6);
        D[2] = a;  // open-loop forcing u = A sin(phi)
        const control::PeriodicOrbit orbit = control::periodic_orbit(rom, D, orbit_options);
        orbit_options.initial_guess = orbit.converged ? orbit.initial_point : Eigen::VectorXd();
        double error = std::numeric_limits<double>::quiet_NaN(), response = 0;
        if (orbit.converged) {
          // The full model's periodic response: CVODE over 12 periods from the ROM orbit's start,
          // the last period compared (transients decay at least like exp(lambda_1 t)).
          const int per = static_cast<int>(orbit.times.size()) - 1;
          Eigen::VectorXd times(12 * per + 1);
          for (int k = 0; k <= 12 * per; ++k) times[k] = k * kPeriod / per;
          const auto fom = control::simulate_closed_loop(plant, law, D,
                                                         Eigen::Vector2d(orbit.full(0, 0), orbit.full(1, 0)), times);
          if (fom.summary.success) {
            error = 0;
            for (int k = 0; k <= per; ++k) {
              error = std::max(error, std::abs(fom.theta[11 * per + k] - orbit.full(0, k)) * kDeg);
              response = std::max(response, std::abs(fom.theta[11 * per + k]) * kDeg);
            }
          }
        }
        csv << fmt::format("{},{},{},{},{:.9g},{:.9g},{}\n", b, spectral.spectral_quotient, m, a, error, response,
                           orbit.converged ? 1 : 0);
        rows.push_back({{"damping", b}, {"spectral_quotient", spectral.spectral_quotient}, {"eps_order", m},
                        {"amplitude", a}, {"max_error_deg", error}, {"response_amplitude_deg", response}});
      }
    }
    record.write("robustness.csv", csv.view());
    log << fmt::format("pendulum-robustness: b = {} (spectral quotient {}) done, rows in {}\n", b,
                       spectral.spectral_quotient, (out / "robustness.csv").string())
        << std::flush;
    record.checkpoint(&b == &options.dampings.back() ? "the plot" : "the next damping");
  }
  bool plotted = options.plots && run_plot_script({"--robustness", out.string()}, log);
  if (plotted) record.add("robustness.png");
  nlohmann::json result = {{"rows", rows}, {"csv", "robustness.csv"}, {"plot", plotted ? "robustness.png" : ""},
                           {"wall_time_s", seconds_since(start)}};
  record.write("robustness.json", result.dump(2) + "\n");
  log << "  wrote " << (out / "robustness.csv").string() << (plotted ? " and robustness.png" : "") << '\n';
  return result;
}

namespace {
/// Runs argv[0] (looked up on PATH) with the given arguments, no shell in between, and returns
/// its exit code; 127 when it cannot be started, -1 when it did not exit normally.
int run_process(std::vector<std::string> argv) {
  std::vector<char*> pointers;
  for (auto& a : argv) pointers.push_back(a.data());
  pointers.push_back(nullptr);
  pid_t pid = -1;
  if (posix_spawnp(&pid, pointers[0], nullptr, nullptr, pointers.data(), environ) != 0) return 127;
  int status = 0;
  if (waitpid(pid, &status, 0) < 0) return -1;
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}
}  // namespace

bool run_plot_script(const std::vector<std::string>& args, std::ostream& log, const std::string& script_name) {
  const fs::path script = fs::path(SSMKIT_SOURCE_DIR) / "scripts" / script_name;
  if (!fs::exists(script)) {
    log << "warning: " << script.string() << " not found; no plots (JSON and CSV are written)\n";
    return false;
  }
  // Debian's python3 first (python3-matplotlib), then whatever python3 is on PATH.
  const char* env = std::getenv("SSMKIT_PYTHON");
  std::vector<std::string> interpreters;
  if (env && *env) interpreters.emplace_back(env);
  interpreters.emplace_back("/usr/bin/python3");
  interpreters.emplace_back("python3");
  for (const auto& python : interpreters) {
    // exit 3: no matplotlib for this interpreter; 127: no such interpreter. Try the next one.
    std::vector<std::string> command{python, script.string()};
    command.insert(command.end(), args.begin(), args.end());
    const int code = run_process(command);
    if (code == 0) return true;
    if (code == 3 || code == 127) continue;
    log << "warning: the plot script failed (" << python << ' ' << script.string() << ", exit " << code
        << "); JSON and CSV are written\n";
    return false;
  }
  log << "warning: python3 with matplotlib not found; no plots (JSON and CSV are written)\n";
  return false;
}

}  // namespace ssmkit::cli::pendulum
