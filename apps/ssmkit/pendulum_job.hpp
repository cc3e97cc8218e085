// The founding paper's pendulum end to end, shared by `ssmkit pendulum`, `ssmkit run` and
// `ssmkit pendulum-robustness`: spectrum and SSM of the pendulum (ssm/), the six-coefficient law
// fitted on the ROM alone for each eps order (control/, Ceres), checked on the full pendulum in
// closed loop (SUNDIALS CVODE) from theta0 = 0 and -180 deg.
#pragma once

#include <nlohmann/json.hpp>

#include <iosfwd>
#include <string>
#include <vector>

namespace ssmkit::cli::pendulum {

struct JobOptions {
  std::string out = "out";  // output folder (created)
  int ssm_order = 7;        // Taylor order of the SSM in p (>= 5: the eps^2 and eps^3 terms need it)
  int eps_order = 3;        // order in D of the ROM the reported law is designed on (1..max_eps_order)
  int max_eps_order = 3;    // every order 1..max is designed and measured (rmse_theta_deg_by_eps_order)
  int sin_order = 9;        // Taylor order of sin(theta) in the ROM's system (odd, >= 3)
  double damping = 35.0;    // b, N m s/rad
  int linear_gain_passes = 2;  // refits with the fitted c4 moved into A (0: the paper's all-O(eps) law)
  // Tikhonov weight on the ROM's gain parameters (c4 - k0, c5, c6): pins the ill-posed direction
  // (c4 against c1, c3 along theta* in span{1, sin phi}) at small deviations from the gain in A.
  double gain_regularization = 1e-4;
  bool plots = true;        // run scripts/plot_pendulum.py (needs python3 + matplotlib)
  void validate() const;
};

/// Runs the job, writes out/results.json, the CSV files and (if possible) the plots; prints a
/// short summary to `log`. Returns the results.json content.
nlohmann::json run_pendulum(const JobOptions& options, std::ostream& log);

struct RobustnessOptions {
  std::string out = "out";
  std::vector<double> dampings{7.0, 10.0, 15.0, 20.0, 35.0, 50.0};  // spectral quotients 2 .. 252
  std::vector<double> amplitudes{0.5, 1, 2, 5, 10, 20, 40, 80, 160};  // N m, open-loop u = A sin(phi)
  std::vector<int> eps_orders{1, 3};
  int ssm_order = 7;
  int sin_order = 9;
  bool plots = true;
  void validate() const;
};

/// ROM-vs-FOM error of the forced periodic response against forcing amplitude, per damping.
nlohmann::json run_robustness(const RobustnessOptions& options, std::ostream& log);

/// Runs scripts/<script_name> with `args` (no shell); false (and a warning on log) if python3 or
/// matplotlib is missing or the script fails. `ssmkit ssm` uses it for plot_ssm.py.
bool run_plot_script(const std::vector<std::string>& args, std::ostream& log,
                     const std::string& script_name = "plot_pendulum.py");

}  // namespace ssmkit::cli::pendulum
