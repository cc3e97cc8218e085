// The `control:` section of a model config, read by `ssmkit control` and `ssmkit run`
// (data/configs/vonkarman-beam-control.yaml is the embedded default):
//
//   control:
//     actuator: tip_force           # an actuator of the model (its load vector b): the law's one input u
//     feedback_displacements: [tip_w]   # outputs of the model whose displacements the law reads (y, first)
//     feedback_velocities: [tip_w]      # outputs whose velocities it reads (y, after the displacements)
//     tracked: tip_w                # the output whose displacement tracks z*(t) = A cos(Omega t)
//     master_modes: [1]             # undamped modes (1-based) of the SSM and of the linear modal ROM
//     ssm_order: 5                  # Taylor order of the autonomous SSM (1..25)
//     parametric_order: 3           # Taylor order in p of the SSM's O(eps) part (0..ssm_order-1)
//     modes: 10                     # modes computed first (grown to cover ssm_order x the master frequency)
//     threads: 0                    # SSM shifts factorised concurrently (0: the machine's threads)
//     damping_ratio: 0.05           # closed-loop damping ratio of the first master by the velocity gain
//                                   # (modal formula, design_steps.hpp modal_damping_gain; fixed, not fitted);
//                                   # needs a velocity output; 0: the gain is fitted like the others
//     law:
//       frequency: 0                # Omega of the law in multiples of the first master's w (0: the reference's)
//       taylor_order: 1             # Upsilon: monomials of y up to this degree (0..8)
//       harmonics: [0, 1]           # the law's harmonic set (0 = constant)
//       fit_gains: false            # false: only the feedforward (y^0) terms and p0 are fitted, other gains stay 0
//       gain_regularization: 0.01   # with fit_gains: Tikhonov weight on the fitted gains (>= 0)
//     reference:
//       frequency: 1.0              # Omega in multiples of the first master's w (> 0)
//       amplitudes: [1e-3, 1e-2]    # A, output units (m), each > 0: the sweep, small to large
//     fit:
//       steps_per_period: 200       # RK4 steps over the period: tracking samples (>= 8)
//       periodicity_weight: 10      # weight of p(T) - p0 (> 0)
//       effort_bound: 0             # soft bound on max |u| (force units; 0: none)
//       effort_weight: 10           # weight of its hinge (>= 0)
//       max_iterations: 100         # Levenberg-Marquardt iterations (>= 1)
//     check:                        # the full-model closed loop from rest (CVODE, N x N Newton solves)
//       periods: 20                 # periods simulated (>= 2)
//       measure_periods: 3          # tracking measured over the last ones (1..periods-1)
//       samples_per_period: 64      # stored outputs per period (>= 8)
//       relative_tolerance: 1e-7    # CVODE (0 < rtol < 1)
//       divergence_bound: 1.0       # |y| beyond this (output units) is a diverged loop (> 0)
// Every key is checked (fem/config_reader.hpp): unknown keys, keys given twice and bad values are
// errors naming the file, the line and the key.
// Output names are those of the model's outputs:/actuators: lists (fem/model_config.hpp): a DOF
// that does not exist or is constrained is an error of the model build, naming that entry.
#pragma once

#include <ssmkit/fem/config_reader.hpp>

#include <string>
#include <vector>

namespace ssmkit::cli {

struct ControlJobConfig {
  std::string source;
  std::string actuator;
  std::vector<std::string> feedback_displacements;
  std::vector<std::string> feedback_velocities;
  std::string tracked;
  std::vector<int> master_modes{1};
  int ssm_order = 5;
  int parametric_order = 3;
  int modes = 10;
  int threads = 0;
  double damping_ratio = 0.05;
  struct Law {
    double frequency = 0;
    int taylor_order = 1;
    std::vector<int> harmonics{0, 1};
    bool fit_gains = false;
    double gain_regularization = 0.01;
  } law;
  struct Reference {
    double frequency = 1.0;
    std::vector<double> amplitudes{1e-3};
  } reference;
  struct Fit {
    int steps_per_period = 200;
    double periodicity_weight = 10;
    double effort_bound = 0;
    double effort_weight = 10;
    int max_iterations = 100;
  } fit;
  struct Check {
    int periods = 20;
    int measure_periods = 3;
    int samples_per_period = 64;
    double relative_tolerance = 1e-7;
    double divergence_bound = 1.0;
  } check;
  /// The law's Omega in multiples of w_1 (law.frequency, or the reference's when 0).
  [[nodiscard]] double law_frequency() const { return law.frequency > 0 ? law.frequency : reference.frequency; }
};

/// Reads the `control` section of a config (fem/config_reader.hpp: read once, overrides applied).
/// Throws ssmkit::Error naming the file, line and key for a missing section, unknown keys and bad
/// values (a law frequency other than the reference's: the law cannot track a reference of
/// another period).
ControlJobConfig parse_control_config(const fem::ConfigTree& config);

}  // namespace ssmkit::cli
