// The slow part of the spectrum of a large second-order system M x'' + C x' + K x + f(x) = ...
// (DESIGN.md "Spectrum", "Left eigenvectors"), without anything of size 2N or N^2:
//  - the slowest undamped modes K phi = w^2 M phi by shift-invert Lanczos about 0 (strain form
//    K = B^T B when the model provides its strain operator B), grown until they cover a
//    requested frequency (the frequencies an SSM of order k can reach: k times the fastest master);
//  - proportional damping (C phi_k = c_k M phi_k for every computed mode, checked): each mode
//    gives lambda = -c/2 ± i sqrt(w^2 - c^2/4) (two real values when overdamped);
//  - the first-order right eigenvector v = (phi, lambda phi) is also the left one (A, B are
//    symmetric; transpose, not conjugate transpose), scaled so v^T B v = phi^T (C + 2 lambda M) phi = 1;
//  - a bound for the fastest decay rate of the WHOLE spectrum (the spectral quotient's numerator):
//    every eigenpair of the quadratic pencil has Re lambda >= -lambda_max(C, M) (for a complex
//    lambda, Re lambda = -phi^* C phi / (2 phi^* M phi); for a real one, lambda >= -phi^T C phi / phi^T M phi),
//    and lambda_max(C, M) is bounded above by a Lanczos Ritz value plus its residual norm.
// Non-proportional damping is rejected with a clear error (the quadratic-pencil path is not built yet).
#pragma once

#include <ssmkit/core/eigen_solver.hpp>
#include <ssmkit/core/mechanical_system.hpp>

#include <Eigen/Core>
#include <Eigen/SparseCore>

#include <optional>
#include <string>
#include <vector>

namespace ssmkit::ssm {

/// C = alpha M + beta K, known exactly: c_k = phi_k^T C phi_k = alpha + beta w_k^2 (phi_k^T K phi_k
/// from the assembled K loses eps lambda_max(K, M) ||phi||^2 to rounding: at 10^5 beam DOF more
/// than w_1^2 itself), and proportionality holds by construction.
struct RayleighDamping {
  double alpha = 0;  ///< 1/s
  double beta = 0;   ///< s
};

struct MechanicalSpectrumOptions {
  int count = 6;                        ///< undamped modes computed first, 1..N-1
  double cover_frequency = 0;           ///< rad/s, >= 0: add modes until the largest computed w exceeds it (0: just count)
  int max_count = 200;                  ///< upper limit when growing towards cover_frequency, >= count
  double tolerance = 1e-10;             ///< Lanczos tolerance (SymmetricEigenOptions.tolerance)
  double proportional_tolerance = 1e-8; ///< ||C phi - c M phi|| <= tol ||C phi|| for every mode: proportional damping
  bool bound_fastest_decay = true;      ///< run the lambda_max(C, M) Lanczos (about 60 solves with M)
  std::optional<RayleighDamping> rayleigh;  ///< the system's C is alpha M + beta K (then C is not probed mode by mode)
  void validate(Eigen::Index n) const;
};

struct MechanicalSpectrum {
  // Damped eigenvalues in the order of the undamped modes (ascending w); the two values of one
  // mode are adjacent, the one with positive imaginary part (or the slower real one) first.
  Eigen::VectorXcd eigenvalues;
  Eigen::MatrixXcd vectors;         ///< N x 2 modes: phi_j, scaled so phi_j^T (C + 2 lambda_j M) phi_j = 1
  std::vector<int> mode_of;         ///< undamped mode of each eigenvalue
  Eigen::VectorXd frequencies;      ///< undamped w_k (rad/s), ascending
  Eigen::VectorXd damping_ratios;   ///< zeta_k = phi_k^T C phi_k / (2 w_k)
  Eigen::MatrixXd modes;            ///< N x modes, M-orthonormal undamped shapes
  double proportional_defect = 0;   ///< max_k ||C phi_k - c_k M phi_k|| / ||C phi_k||
  double fastest_decay_bound = 0;   ///< every eigenvalue of the full model has Re lambda >= this (< 0); -inf if not bounded
  double lambda_max_cm = 0;         ///< the bound used: lambda_max(C, M) <= this
  std::string fastest_decay_method; ///< how the bound was obtained, in words
  EigenSummary summary;             ///< of the last Lanczos run of K, M
  double seconds = 0;

  [[nodiscard]] int mode_count() const { return static_cast<int>(frequencies.size()); }
  [[nodiscard]] Eigen::Index dof() const { return vectors.rows(); }
};

/// Throws ssmkit::Error for an invalid system or options, non-proportional damping, or an
/// eigen solve that does not converge. strain_operator: B with K = B^T B (0 x 0: factor K).
MechanicalSpectrum mechanical_spectrum(const MechanicalSystem& system, const MechanicalSpectrumOptions& options = {},
                                       const Eigen::SparseMatrix<double>& strain_operator = {});

/// The eigenvalue indices (into spectrum.eigenvalues) of the given undamped modes (0-based),
/// both values of each mode. Throws ssmkit::Error for a mode outside 0..mode_count-1 or repeated.
std::vector<int> eigenvalues_of_modes(const MechanicalSpectrum& spectrum, const std::vector<int>& modes);

/// The undamped modes with w in [low, high] rad/s. Throws ssmkit::Error when none is.
std::vector<int> modes_in_range(const MechanicalSpectrum& spectrum, double low, double high);

}  // namespace ssmkit::ssm
