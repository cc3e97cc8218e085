// The study's multi-harmonic loads and base excitation (study.hpp, StudyForcing): the response's harmonics on the
// ROM's orbit and on the full model's converged orbit, and the base's displacement that turns relative outputs into
// absolute ones (docs/ARCHITECTURE.md, "Multi-harmonic loads and base excitation").
#pragma once

#include <ssmkit/ssm/study.hpp>

#include <Eigen/Core>

namespace ssmkit::ssm::detail {

/// y(t) = Re sum_h C(:, h) e^{i h Omega t} of the model's system output rows on the orbit of the fixed point x, h = 0..count
/// (C(:, 0) real, the mean; count at most samples_per_period() / 2 - 1): the DFT of samples_per_period() samples, exact
/// to rounding for the orbit's trigonometric polynomial (its degree is below half the samples).
Eigen::MatrixXcd rom_harmonics(const ForcedDynamics& model, const Eigen::VectorXd& x, double omega, int count);

/// The same for the full model's periodic orbit from (x0, v0) under `load`: one period integrated (CVODE, relative
/// tolerance 1e-10) at `samples` uniform samples, harmonics 0..count (count < samples / 2; aliasing from harmonics
/// >= samples - count, which a smooth orbit does not carry beyond rounding).
Eigen::MatrixXcd full_model_harmonics(const MechanicalSystem& system, const PeriodicLoad& load, double omega, const Eigen::VectorXd& x0,
                                      const Eigen::VectorXd& v0, int count, int samples = 256);

/// Adds the base's displacement (H r) d(t), d(t) = -eps sum_h (cos_h cos + sin_h sin)(k_h Omega t) / (k_h Omega)^2, to the
/// harmonics C (rows: the system's outputs, columns 0..): the absolute outputs from the relative ones.
void add_base_displacement(Eigen::MatrixXcd& C, const StudyForcing& forcing, const MechanicalSystem& system, double omega);

/// max over a period of |Re sum_h c(h) e^{i h theta}|: 64 (H + 1) samples, the largest local maxima refined by golden
/// section (the sampled maximum is within H^2 (pi / n)^2 / 2 of the true one, Bernstein; refined to rounding).
double trigonometric_maximum(const Eigen::VectorXcd& c);

/// Throws ssmkit::Error naming `where`.harmonics, the harmonic k, the Omega in [lo, hi], the multi-index m and the
/// eigenvalue when a shift Lambda_m + i k Omega (|m| <= K) of the O(eps) part equals, to rounding, an eigenvalue of a
/// mode that is not a master (an undamped structure's exact resonance: a singular shifted system).
void require_regular_shifts(const StudySpectrum& spectrum, const MechanicalSsm& ssm, const PeriodicLoad& load, int K, double lo, double hi,
                            const std::string& where);

/// Whether the study reports absolute outputs (a base excitation with absolute = true).
bool absolute_outputs(const StudyForcing& forcing);

}  // namespace ssmkit::ssm::detail
