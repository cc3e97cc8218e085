// The parametric-resonance stage of the SSM study (`ssmkit ssm` with ssm.forcing.type = parametric;
// docs/ARCHITECTURE.md, "Parametric excitation"): for a 2-D normal-form SSM of a complex pair and a stiffness
// eps cos(Omega t) K_p near Omega = 2 omega,
//   - the instability tongue of the trivial response in the (Omega, eps) plane (the ROM's, at the highest reported
//     order, and the leading-order closed form beside it);
//   - the branches over the Omega range at eps for every reported order >= 2 (frequency_sweep of the rotated model:
//     the trivial branch with its two branch points, the non-trivial branches from them, stability, folds);
//   - the full model: the trivial orbit's Floquet multipliers inside the tongue (growth) and outside (decay), and
//     converged periodic orbits (shooting) at a stable and an unstable non-trivial point, against every order.
#pragma once

#include <ssmkit/ssm/parametric_dynamics.hpp>
#include <ssmkit/ssm/study.hpp>

#include <string>
#include <vector>

namespace ssmkit::ssm {

struct ParametricStudyOptions {
  Eigen::SparseMatrix<double> stiffness;  ///< K_p, N x N symmetric (N/m): the excitation is eps cos(Omega t) K_p x
  std::string source = "matrix";          ///< how K_p was given, for the report (matrix | dof | axial_load)
  double eps = 1;                         ///< finite, != 0
  std::vector<int> orders;                ///< reported orders, each 2..the SSM's order (empty: the SSM's order)
  int output_row = 0;                     ///< the row of system.outputs whose amplitudes are reported
  /// The Omega range as multiples of 2 omega (omega the master's damped frequency), 0 < low < high, centred within 0.05
  /// of 1: the principal parametric resonance.
  double omega_low = 0.97, omega_high = 1.03;
  int nodes = 7;                          ///< Chebyshev nodes of the range where the O(eps) part is solved (>= 2)
  int nonautonomous_order = -1;           ///< K >= 1 in p (-1: order - 1 at each reported order), at most the top order - 1
  int tongue_points = 41;                 ///< >= 2 Omega values of the tongue's boundary
  /// |w| (normal-form amplitude) scale of the continuation's variables, > 0 (0: the system's amplitude_scale over the
  /// output's linear coefficient, else 1e-3 of that coefficient's inverse)
  double scale = 0;
  bool full_model = true;                 ///< the full-model checks (shooting; the trivial multipliers need N (1 + 2N) <= 2e5)
  std::string where = "ParametricStudyOptions";
  StudyProgress progress;
};

struct ParametricStudy {
  struct BranchPoint {
    int order = 0, branch = 0;
    double omega = 0;       ///< rad/s, the excitation's (2 nu)
    double amplitude = 0;   ///< max_t |output| of the response (at nu = Omega / 2)
    double rho = 0;         ///< |w|
    bool stable = false, trivial = false;
  };
  struct Event {
    BifurcationType type = BifurcationType::fold;
    int order = 0, branch = 0;
    double omega = 0, amplitude = 0;
  };
  struct TrivialCheck {
    double omega = 0;                 ///< rad/s (excitation)
    double exponent_rom = 0;          ///< the ROM's largest Re exponent (1/s)
    double exponent_full = 0;         ///< log |largest Floquet multiplier| / (2 pi / nu) of the linearised full model
    bool inside = false;              ///< inside the ROM's tongue
  };
  struct OrbitCheck {
    double omega = 0;
    bool stable_rom = false, stable_full = false, converged = false;
    double amplitude_full = 0, periodicity_defect = 0, seconds = 0;
    int newton_steps = 0;
    std::vector<double> amplitude_rom, relative_error;  ///< per reported order
  };
  std::string source;
  double eps = 0;
  double master_frequency = 0;    ///< omega_d = Im lambda (rad/s)
  double modal_stiffness = 0;     ///< phi^T K_p phi (phi real, M-normalised)
  double eps_min = 0;             ///< the tongue's tip at leading order, 4 omega_d |Re lambda| / |phi^T K_p phi|
  double tongue_half_width = 0;   ///< in Omega at eps, undamped leading order: eps |phi^T K_p phi| / (2 omega_d)
  std::vector<int> orders, nonautonomous_orders;
  std::vector<TonguePoint> tongue;             ///< the ROM's boundary (highest order)
  std::vector<double> tongue_leading_order;    ///< the closed form at the same Omega
  std::vector<BranchPoint> branches;           ///< every reported order
  std::vector<Event> bifurcations;
  std::vector<std::string> warnings;
  std::vector<TrivialCheck> trivial_checks;
  std::vector<OrbitCheck> orbit_checks;
  double seconds = 0, full_model_seconds = 0;
  /// parametric {source, eps, master_frequency_rad_s, modal_stiffness, eps_min_leading_order, tongue_half_width_rad_s,
  /// nonautonomous_order_by_order, tongue [{omega_rad_s, eps, eps_leading_order}], branches [{order, branch, omega_rad_s,
  /// amplitude, rho, stable, trivial}], bifurcations, warnings, validation {trivial [...], orbits [...]}, timings}.
  [[nodiscard]] std::string to_json() const;
};

/// Throws ssmkit::Error (naming options.where + the field) for a stiffness of the wrong size, not symmetric or zero, a
/// range not around 2 omega, orders outside 2..P, an SSM that is not 2-D, an output row out of range.
ParametricStudy study_parametric(const MechanicalSystem& system, const StudySpectrum& spectrum, const SsmStudy& ssm,
                                 const ParametricStudyOptions& options);

}  // namespace ssmkit::ssm
