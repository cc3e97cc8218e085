// The slow part of the spectrum of a large second-order system M x'' + C x' + K x + f(x) = ...
// (docs/ARCHITECTURE.md, Spectrum and Systems), without anything of size N^2 or a 2N x 2N matrix:
//  - the slowest undamped modes K phi = w^2 M phi by shift-invert Lanczos about 0 (strain form
//    K = B^T B when the model provides its strain operator B), grown until they cover a
//    requested frequency (the frequencies an SSM of order k can reach: k times the fastest master);
//  - proportional damping (C phi_k = c_k M phi_k for every computed mode, checked): each mode
//    gives lambda = -c/2 ± i sqrt(w^2 - c^2/4) (two real values when overdamped);
//  - non-proportional damping (the check fails, or asked for): the eigenpairs of the quadratic
//    pencil (lambda^2 M + lambda C + K) phi = 0 nearest a shift s (0: the smallest |lambda|) by
//    complex Krylov-Schur (krylov_schur.hpp) on the shift-invert operator of the first-order
//    linearisation, each application one N x N solve with K + s C + s^2 M (ShiftedSolver; the
//    algebra is in the .cpp); Krylov vectors of length 2N, no 2N matrix. Every returned pair meets
//    ||(lambda^2 M + lambda C + K) phi|| / ((|lambda|^2 ||M|| + |lambda| ||C|| + ||K||) ||phi||) <= tolerance
//    (1-norms). K is the assembled one there (the strain operator serves the proportional path only);
//  - the first-order right eigenvector v = (phi, lambda phi) is also the left one (A, B are
//    symmetric for symmetric M, C, K; transpose, not conjugate transpose), scaled so
//    v^T B v = phi^T (C + 2 lambda M) phi = 1;
//  - a bound for the fastest decay rate of the WHOLE spectrum (the spectral quotient's numerator):
//    every eigenpair of the quadratic pencil has Re lambda >= -lambda_max(C, M) (for a complex
//    lambda, Re lambda = -phi^* C phi / (2 phi^* M phi); for a real one, lambda >= -phi^T C phi / phi^T M phi),
//    whatever the damping, and lambda_max(C, M) is bounded above by a Lanczos Ritz value plus its residual norm.
#pragma once

#include <ssmkit/core/sparse_factorization.hpp>

#include <ssmkit/core/eigen_solver.hpp>
#include <ssmkit/core/mechanical_system.hpp>

#include <Eigen/Core>
#include <Eigen/SparseCore>

#include <complex>
#include <optional>
#include <string>
#include <vector>

namespace ssmkit::ssm {

using ssmkit::RayleighDamping;  ///< core/mechanical_system.hpp

/// Which eigen problem gives the damped eigenvalues.
enum class DampingModel {
  automatic,        ///< proportional when C phi_k = c_k M phi_k holds for the computed modes, the quadratic pencil otherwise
  proportional,     ///< the undamped modes; non-proportional damping is an error
  non_proportional  ///< the quadratic pencil always (no undamped modes are computed)
};

struct MechanicalSpectrumOptions {
  int count = 6;                        ///< modes computed first (undamped modes; quadratic path: conjugate pairs or real eigenvalues), 1..N-1
  double cover_frequency = 0;           ///< rad/s, >= 0: add modes until the largest computed w exceeds it (0: just count)
  int max_count = 200;                  ///< upper limit when growing towards cover_frequency, >= count
  double tolerance = 1e-10;             ///< Lanczos tolerance (SymmetricEigenOptions.tolerance)
  double proportional_tolerance = 1e-8; ///< ||C phi - c M phi|| <= tol ||C phi|| for every mode: proportional damping
  bool bound_fastest_decay = true;      ///< run the lambda_max(C, M) Lanczos (about 60 solves with M)
  std::optional<RayleighDamping> rayleigh;  ///< the system's C is alpha M + beta K (then C is not probed mode by mode)
  DampingModel damping = DampingModel::automatic;
  /// Quadratic path only (damping = non_proportional when != 0): the eigenvalues nearest it are
  /// computed; 0 gives the slowest. K + s C + s^2 M must be regular: a free structure (singular K)
  /// needs s != 0, and its eigenvalue 0 is then returned if damping holds it (a dashpot to ground),
  /// refused if undamped (C phi = 0: defective). A complex s near i w targets the modes near w
  /// (one complex factorisation).
  std::complex<double> shift = 0.0;
  int max_iterations = 1000;            ///< Krylov-Schur restarts of the quadratic path, >= 1
  /// The factorisations of the shift-invert operator (K - sigma M, or K + s C + s^2 M on the
  /// quadratic path): SymmetricEigenOptions.backend / ShiftedSolverOptions.backend, the SSM's
  /// solver.backend (mumps: on every MPI rank of a served mpirun). The strain form's path
  /// factorises B^T B by its own QR and ignores it.
  FactorizationBackend backend = FactorizationBackend::automatic;
  /// In [0, 1e-6]: the min_rcond of those factorisations (SymmetricEigenOptions.min_rcond,
  /// ShiftedSolverOptions.min_rcond), as the SSM's solver.min_rcond is of its shifts.
  double min_rcond = 1e-14;
  void validate(Eigen::Index n) const;
};

struct MechanicalSpectrum {
  // Damped eigenvalues, mode by mode in ascending frequency; the two values of one mode are
  // adjacent, the one with positive imaginary part (or the slower real one) first. Proportional
  // path: two values per undamped mode. Quadratic path: a mode is a conjugate pair (two values,
  // vectors phi and conj(phi)) or one real eigenvalue (one value).
  Eigen::VectorXcd eigenvalues;
  Eigen::MatrixXcd vectors;         ///< N x eigenvalues: phi_j, scaled so phi_j^T (C + 2 lambda_j M) phi_j = 1
  std::vector<int> mode_of;         ///< the mode of each eigenvalue
  /// rad/s, ascending. Proportional: the undamped w_k (= |lambda| of an underdamped mode).
  /// Quadratic: |lambda| of the mode.
  Eigen::VectorXd frequencies;
  /// Proportional: zeta_k = phi_k^T C phi_k / (2 w_k) (> 1 overdamped). Quadratic: -Re lambda / |lambda| (1 for a real lambda).
  Eigen::VectorXd damping_ratios;
  /// N x modes. Proportional: the M-orthonormal undamped shapes. Quadratic: the real shape of each
  /// mode (phi turned to the phase of largest real part, M-normalised; modes are not M-orthogonal).
  Eigen::MatrixXd modes;
  bool proportional = true;         ///< which path gave the eigenvalues
  double proportional_defect = 0;   ///< max_k ||C phi_k - c_k M phi_k|| / ||C phi_k|| over the undamped modes (NaN: not checked)
  /// Every eigenvalue with |lambda| <= covered_frequency is in `eigenvalues` (as far as the Krylov
  /// iteration finds them): the largest frequency computed at shift 0, |s| less for a shift s.
  double covered_frequency = 0;
  double fastest_decay_bound = 0;   ///< every eigenvalue of the full model has Re lambda >= this (< 0); -inf if not bounded
  double lambda_max_cm = 0;         ///< the bound used: lambda_max(C, M) <= this
  std::string fastest_decay_method; ///< how the bound was obtained, in words
  std::string method;               ///< how the eigenvalues were obtained, in words
  /// Of the last Lanczos run of K, M (proportional) or Krylov-Schur run (quadratic: max_backward_error
  /// is the largest quadratic residual above over the returned pairs).
  EigenSummary summary;
  double seconds = 0;

  [[nodiscard]] int mode_count() const { return static_cast<int>(frequencies.size()); }
  [[nodiscard]] Eigen::Index dof() const { return vectors.rows(); }
};

/// Throws ssmkit::Error for an invalid system or options, non-proportional damping with
/// damping = proportional, a singular K + s C + s^2 M, a defective (unnormalisable) eigenvalue, or an
/// eigen solve that does not converge. strain_operator: B with K = B^T B (0 x 0: factor K).
MechanicalSpectrum mechanical_spectrum(const MechanicalSystem& system, const MechanicalSpectrumOptions& options = {},
                                       const Eigen::SparseMatrix<double>& strain_operator = {});

/// The eigenvalue indices (into spectrum.eigenvalues) of the given modes (0-based), every value
/// of each mode (mode_of). Throws ssmkit::Error for a mode outside 0..mode_count-1 or repeated.
std::vector<int> eigenvalues_of_modes(const MechanicalSpectrum& spectrum, const std::vector<int>& modes);

/// The modes with frequencies in [low, high] rad/s. Throws ssmkit::Error when none is.
std::vector<int> modes_in_range(const MechanicalSpectrum& spectrum, double low, double high);

}  // namespace ssmkit::ssm
