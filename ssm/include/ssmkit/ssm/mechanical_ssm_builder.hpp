// The builder of spectral submanifolds of large second-order systems M x'' + C x' + K x + f(x) = eps g(Omega t)
// (docs/ARCHITECTURE.md, Autonomous SSM). The SSM is
//     x = W(p) = sum_m w_m p^m,   x' = V(p) = sum_m u_m p^m,   p' = R(p) = sum_m R_m p^m,
// over the d master coordinates p (a complex-conjugate pair gives (q, conj q)). At each
// multi-index m, with L = Lambda_m = sum_j m_j lambda_j and the kept set J of master directions,
//     (K + L C + L^2 M) w_m + sum_{j in J} (C + (lambda_j + L) M) phi_j R_mj = -[f∘W]_m - C mu_x - (M mu_v + L M mu_x)
//     phi_j^T (C + (lambda_j + L) M) w_m + sum_{i in J} (phi_j^T M phi_i) R_mi = -phi_j^T M mu_x       (j in J)
//     u_m = L w_m + sum_j phi_j R_mj + mu_x
// where mu = [DW R]_m without the terms L W_m and V_E R_m (lower orders only). The second line is
// the gauge v_j^T B W_m = 0 (v_j = (phi_j, lambda_j phi_j) is its own left eigenvector): the
// bordered system stays regular at an exact inner resonance. Every shift L is factorised once
// (ShiftedSolver: one symbolic analysis, conj(L) reuses the factor of L) and all right-hand sides
// of a shift are solved in one block; every bordered solve is refined and its backward error checked.
// With MechanicalSsmOptions::strain (K = B^T B, C = alpha M + beta K) every solve goes through
// the augmented strain system and every product with K or C through B (core's MechanicalOperator):
// the slow components then keep ~ eps sqrt(cond K) instead of eps cond(K).
// Coefficients come in conjugate pairs: w_{conj m} = conj(w_m), so only one of each is solved.
//
// Storage: w_m and u_m (2 N complex each) for every multi-index, plus the force composer's data:
// N x C(d + k, k) x 32 B up to order k; nothing of size N^2 or 2N x 2N.
#pragma once

#include <ssmkit/core/mechanical_operator.hpp>
#include <ssmkit/core/mechanical_system.hpp>
#include <ssmkit/core/shifted_solver.hpp>
#include <ssmkit/ssm/mechanical_forcing.hpp>
#include <ssmkit/ssm/mechanical_resonance.hpp>
#include <ssmkit/ssm/mechanical_spectrum.hpp>
#include <ssmkit/ssm/mechanical_ssm_options.hpp>
#include <ssmkit/ssm/mechanical_ssm_result.hpp>

#include <Eigen/Core>
#include <Eigen/SparseCore>

#include <complex>
#include <memory>
#include <span>
#include <vector>

namespace ssmkit::ssm {

/// The builder keeps the system, spectrum, master set and the ShiftedSolver (its symbolic analysis
/// and factor cache) so that the autonomous expansion and any number of forced parts share them.
class MechanicalSsmBuilder {
 public:
  /// master: eigenvalue indices into spectrum (closed under conjugation). Throws ssmkit::Error on
  /// bad input (unknown index, a pair split, unstable master, a force of the wrong size).
  MechanicalSsmBuilder(const MechanicalSystem& system, const MechanicalSpectrum& spectrum, std::vector<int> master,
                       MechanicalSsmOptions options = {});
  ~MechanicalSsmBuilder();
  MechanicalSsmBuilder(MechanicalSsmBuilder&&) noexcept;
  MechanicalSsmBuilder& operator=(MechanicalSsmBuilder&&) noexcept;

  /// The resonance check that compute() runs first (throws there on a violation).
  [[nodiscard]] MechanicalResonanceReport resonance_report() const;
  /// Estimated peak memory (MB) of the expansion to options.order, without factors.
  [[nodiscard]] double estimated_memory_mb() const;
  /// The coefficients (estimated_memory_mb) and the factors compute() will hold at once: one
  /// numeric factorisation at `shift` (e.g. 2 lambda_1) on a fresh solver sharing the analysis
  /// measures one factor's size (fill varies little between the shifts of one pattern), times
  /// the lanes compute() would use. Costs one factorisation; makes the symbolic analysis if none.
  [[nodiscard]] SsmMemoryEstimate memory_estimate(std::complex<double> shift) const;
  /// The autonomous SSM to options.order. Throws ssmkit::Error for an outer resonance, a memory
  /// budget the order does not fit, a singular or inaccurate shifted solve (naming the shift).
  MechanicalSsm compute();
  /// The eps-part at p^0 for `load` at Omega (kept set from omega_reference, 0: = omega).
  ForcedPart forced(const PeriodicLoad& load, double omega, double omega_reference = 0);
  /// The eps-part of `load` at Omega to Taylor order `order` in p (0..autonomous.order() - 1) along
  /// `autonomous` (this builder's compute()): parametric() with one forcing of powers y^0 = 1 per
  /// real and imaginary part of each c_k, recombined (the recursion is linear in the load). The
  /// shifts are Lambda_m + i k Omega: (order + 1)(order + 2)/2 x harmonics new factorisations for a
  /// 2-D SSM at each Omega (the real part's k = 0 ones up to conjugation).
  ForcedExpansion forced(const MechanicalSsm& autonomous, const PeriodicLoad& load, double omega, int order,
                         double omega_reference = 0);
  /// The same at every Omega of `omegas` (> 0 each, at least one), with the kept sets of omega_reference
  /// (> 0). With nearby_shifts(), in one recursion: at each order the shifts of all frequencies are solved
  /// together, so a nearby shift's factor serves its neighbours at the other frequencies while it is held (one
  /// factor a lane, MechanicalSsmOptions.nearby_held_factors), and every frequency's coefficients are held at
  /// once; otherwise one recursion per Omega. The same coefficients as one call per Omega, to the solve tolerance.
  ForcedExpansions forced(const MechanicalSsm& autonomous, const PeriodicLoad& load, std::span<const double> omegas, int order,
                          double omega_reference);
  /// The O(eps) part of `autonomous` (this builder's compute()) to Taylor order `order` in p
  /// (0..autonomous.order() - 1) for each forcing at Omega: at multi-index m and harmonic k the
  /// shift is Lambda_m + i k Omega, the right-hand side the forcing's p^m coefficient minus
  /// D f(W0) X and the mixed terms of D X R0 + D W0 R1 (lower orders); (m, k) near-resonant at
  /// omega_reference (0: omega) go into R. Every shift is factorised once for all forcings.
  /// Hx, Hv: o x N (0 x 0 = zero), the outputs the forcings' powers refer to.
  ParametricPart parametric(const MechanicalSsm& autonomous, const std::vector<ParametricForcing>& forcings,
                            const Eigen::SparseMatrix<double>& Hx, const Eigen::SparseMatrix<double>& Hv, double omega,
                            int order, double omega_reference = 0);
  /// The SSM of `autonomous` (this builder's compute(), normal form) extended by the phase variables of `load`
  /// (a single harmonic k = 1) at Omega: PhaseExpansion, to degree eps_order (1..autonomous.order()) in them.
  /// One factorisation per distinct shift Lambda_m + i (a - b) Omega; kept sets at omega_reference (0: omega).
  PhaseExpansion phase_expansion(const MechanicalSsm& autonomous, const PeriodicLoad& load, double omega, int eps_order,
                                 double omega_reference = 0);
  /// Seconds of one numeric factorisation of K + s C + s^2 M (strain form: of its augmented
  /// matrix) on a fresh solver sharing the analysis: the unit of the physical-limit line.
  [[nodiscard]] double factorisation_seconds(std::complex<double> s) const;
  /// The shifted solves so far, every thread's solver added up (seconds: work summed over threads).
  [[nodiscard]] ShiftedSolverStats solver_stats() const;
  /// Every shift factorised so far on every thread's solver, with its factor's seconds,
  /// nonzeros and rcond (ShiftAccuracy). In strain form a record's shift is the augmented
  /// solver's t = (alpha s + s^2) / ((1 + beta s) g), not s.
  [[nodiscard]] std::vector<ShiftAccuracy> shift_records() const;
  /// Drops the factors the O(eps) parts keep for their nearby shifts
  /// (MechanicalSsmOptions.nearby_shift_iterations > 0): nearby_held_factors per thread (1 by default;
  /// no more than the memory budget leaves), held between calls. A later call makes them again.
  void release_factors();
  /// The shared solver of K + s C + s^2 M (for invariance residuals: its s = 0 is K). In strain
  /// form it is the solver of the augmented matrix (size rows(B) + N): solve through
  /// mechanical_operator() instead.
  ShiftedSolver& solver();
  [[nodiscard]] bool strain_form() const;
  /// The linear part K, C, M the builder computes with (strain form: K and C through B, its
  /// solves by the augmented system); with solver() it gives M a + C v + K x and K^{-1} b.
  [[nodiscard]] const MechanicalOperator& mechanical_operator() const;
  [[nodiscard]] const MechanicalSystem& system() const;
  /// Whether the O(eps) parts solve nearby shifts by GMRES (MechanicalSsmOptions.nearby_shift_iterations > 0
  /// and at least nearby_shift_min_size DOF); only then does forced() over several frequencies solve them in one
  /// recursion.
  [[nodiscard]] bool nearby_shifts() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace ssmkit::ssm
