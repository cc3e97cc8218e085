// Periodic orbits of the full model M x'' + C x' + K x + f(x) = eps g(Omega t) by shooting
// (docs/ARCHITECTURE.md, Time integration): Newton on z(T) - z(0) = 0, z = (x, v), T = 2 pi / Omega,
// with the monodromy d z(T) / d z(0) from the variational equations M d'' + C d' + (K + Df(x)) d = 0
// integrated alongside a copy of the orbit at a looser tolerance, the orbit itself in its own run at the
// options' tolerance. Newton's linear solve (Phi - I) dz = z - z(T) is either dense (the whole monodromy: one
// run of N (1 + 2N) DOF per Newton step, small models) or matrix-free (GMRES, each iteration one run of the
// orbit with one variational direction, 2N DOF: its cost is the number of Floquet multipliers away from 0,
// the slow modes of a lightly damped structure, whatever N).
// The flow is MechanicalOde::of(system) (its strain form included; the variational copies share it).
// The periodicity defect max(|x(T) - x(0)| / |x|, |v(T) - v(0)| / |v|) says how periodic the orbit is;
// the Floquet multipliers (the monodromy's eigenvalues) say whether it is stable (all inside the unit
// circle) and where a fold is (a real multiplier crossing +1). frequency_problem() gives the shooting
// equations as a continuation problem in Omega (continuation.hpp), so continue_branch follows the
// full model's orbits through its folds and locates them.
// Bad input throws ssmkit::Error; a Newton iteration that does not converge comes back with
// converged = false and its defect; an integration that fails with its message.
#pragma once

#include <ssmkit/core/mechanical_system.hpp>
#include <ssmkit/ssm/continuation.hpp>
#include <ssmkit/ssm/mechanical_ssm.hpp>

#include <Eigen/Core>

#include <memory>
#include <string>

namespace ssmkit::ssm {

/// Newton's linear solve of the shooting equations.
enum class ShootingSolver {
  automatic,  ///< dense when N (1 + 2N) <= max_dof, else krylov
  dense,      ///< the whole monodromy (exact Floquet multipliers); needs N (1 + 2N) <= max_dof
  krylov,     ///< GMRES with monodromy-vector products from one variational direction each (the multipliers: Ritz estimates)
};

struct ShootingOptions {
  double relative_tolerance = 1e-11;  ///< CVODE's relative tolerance of every run, (0, 1e-3]
  /// CVODE's relative tolerance of the variational run, [relative_tolerance, 1e-2]: Newton needs the monodromy
  /// to a few digits (its error e slows the convergence to a rate ~ e / |1 - mu| per step, mu the multiplier
  /// nearest 1), and the run's many copies are what the shooting costs.
  double monodromy_tolerance = 1e-6;
  double defect_tolerance = 1e-9;     ///< Newton stops when the defect is below it (or below 100x it and not halving: the runs' accuracy), (0, 1)
  int max_iterations = 12;            ///< Newton steps at most, >= 1
  int samples = 4096;                 ///< output samples over the converged period for its amplitude, >= 16
  long max_dof = 200000;              ///< N (1 + 2N) at most: the dense variational system's size, >= 1
  ShootingSolver solver = ShootingSolver::automatic;
  /// krylov: GMRES iterations per Newton step, >= 1 (each a 2N-DOF run over the period); it stops earlier when the
  /// residual falls by krylov_tolerance
  int krylov_max_iterations = 200;
  double krylov_tolerance = 1e-6;     ///< krylov: relative residual of each Newton step's GMRES, (0, 1)
  void validate() const;
};

/// A periodic orbit of the full model at Omega (or the best Newton iterate).
struct FullModelOrbit {
  double omega = 0;
  Eigen::VectorXd x0, v0;               ///< the state at t = 0 (the load's phase)
  double defect = 0;                    ///< the periodicity defect of (x0, v0) (after the last Newton step: its own run)
  double amplitude = 0;                 ///< max over one period of |output row| (samples points)
  int iterations = 0;                   ///< Newton steps taken
  bool converged = false;               ///< defect <= defect_tolerance
  /// dense: the monodromy's eigenvalues at the last Newton iterate; krylov: the Ritz values of the last Newton step's
  /// Arnoldi basis (estimates of the multipliers of the slowest directions; empty when the start was already periodic)
  Eigen::VectorXcd floquet_multipliers;
  bool stable = false;                  ///< every multiplier (dense) or Ritz estimate (krylov) inside the unit circle
  bool krylov = false;                  ///< Newton's steps were solved by GMRES
  int krylov_iterations = 0;            ///< GMRES iterations (monodromy-vector products) over all Newton steps
  long integrations = 0;                ///< CVODE runs
  double seconds = 0;
  std::string message;                  ///< what stopped Newton (or an integration's failure)
};

class FullModelShooting {
 public:
  /// `system` must outlive this object. Throws ssmkit::Error for a load of the wrong size, invalid options or
  /// a variational system larger than options.max_dof.
  FullModelShooting(const MechanicalSystem& system, PeriodicLoad load, ShootingOptions options = {});
  /// With a periodic stiffness too: M x'' + C x' + K x + f(x) + eps cos(k Omega t) K_p x = load, Omega the frequency of
  /// every call below (its period 2 pi / Omega: principal parametric resonance is k = 2, the response's frequency).
  /// Throws ssmkit::Error as above and for an invalid stiffness (PeriodicStiffness::validate).
  FullModelShooting(const MechanicalSystem& system, PeriodicLoad load, PeriodicStiffness stiffness, ShootingOptions options = {});
  ~FullModelShooting();
  FullModelShooting(FullModelShooting&&) noexcept;
  FullModelShooting& operator=(FullModelShooting&&) noexcept;

  /// z(T) from z = (x, v) at Omega; with `monodromy` also d z(T) / d z (2N x 2N). Throws ssmkit::Error when the
  /// integration fails (naming Omega and the time reached).
  [[nodiscard]] Eigen::VectorXd flow(const Eigen::VectorXd& z, double omega, Eigen::MatrixXd* monodromy = nullptr) const;
  /// Newton from (x0, v0) at Omega; the amplitude of output row `output_row` over the converged period.
  [[nodiscard]] FullModelOrbit orbit(const Eigen::VectorXd& x0, const Eigen::VectorXd& v0, double omega, int output_row) const;
  /// max over one period from z of |output row| (options.samples samples).
  [[nodiscard]] double amplitude(const Eigen::VectorXd& z, double omega, int output_row) const;
  /// |y_h| of output row `output_row` over one period from z: twice the modulus of the h-th Fourier coefficient
  /// (h >= 1) from options.samples uniform samples (exact for the harmonics below samples / 2, aliasing above).
  [[nodiscard]] double harmonic_amplitude(const Eigen::VectorXd& z, double omega, int output_row, int h) const;
  /// F(u, Omega) = S^{-1} (z(T) - z), z = S u, S = diag(x_scale, v_scale) (m, m/s): the shooting equations for
  /// continue_branch (mu = Omega, rad/s), with the Jacobian [S^{-1} (Phi - I) S | S^{-1} dz(T)/dOmega]
  /// (dOmega by a central difference of two runs at Omega (1 +- 1e-6)).
  [[nodiscard]] ContinuationProblem frequency_problem(double x_scale, double v_scale) const;
  /// CVODE runs so far.
  [[nodiscard]] long integrations() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace ssmkit::ssm
