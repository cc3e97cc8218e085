// Spectral submanifolds of large second-order systems M x'' + C x' + K x + f(x) = eps g(Omega t)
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
#include <ssmkit/core/multi_index_set.hpp>
#include <ssmkit/core/shifted_solver.hpp>
#include <ssmkit/ssm/mechanical_spectrum.hpp>
#include <ssmkit/ssm/spectrum.hpp>
#include <ssmkit/ssm/ssm_expansion.hpp>

#include <Eigen/Core>

#include <complex>
#include <functional>
#include <memory>
#include <string>
#include <vector>

namespace ssmkit::ssm {

/// K = B^T B and C = alpha M + beta K through the strain operator B (core's StrainForm): the
/// shifted solves go through the augmented system [[-g I, B], [B^T, (mu/g) M]] (cond ~ cond(B) =
/// sqrt(cond K)) and every product with K or C through B, so that the slow (bending) components
/// keep ~ eps sqrt(cond K) instead of eps cond(K) (a cantilever beam of 10^5 DOF: cond K ~ 1e18,
/// nothing left of them with the assembled K). The builder checks both identities against the
/// system's K and C (check_strain_form). Empty B (0 x 0, the default): the assembled K, C.
using ssmkit::StrainForm;

struct MechanicalSsmOptions {
  int order = 5;                                               ///< Taylor order in p, 1..25
  ParametrizationStyle style = ParametrizationStyle::normal_form;
  double normal_form_tolerance = 0.1;                          ///< keep (m, j) in R when |L - lambda_j| <= tol |lambda_j|, [0, 1)
  ResonanceOptions resonance;                                  ///< outer (near-)resonance reporting; a violation throws
  double memory_budget_mb = 16384;                             ///< coefficients + composer + cached factors, checked before each order
  double solve_tolerance = 1e-10;                              ///< backward error of every bordered solve after refinement, (0, 1)
  int refinement_steps = 3;                                    ///< iterative refinement steps at most, 0..10
  ShiftedSolverOptions solver;                                 ///< backend and factor cache (its budget is capped by the one above)
  StrainForm strain;                                           ///< K, C through the strain operator (default: assembled)
  /// Threads factorising and solving the distinct shifts of one order concurrently (each with a
  /// sibling ShiftedSolver sharing the symbolic analysis; 0: the hardware's threads). Each holds
  /// one factor at a time, and fewer are used when the memory budget does not hold them all.
  /// The coefficients are the same for any count: every shift's solve is the same computation.
  int threads = 0;
  /// Solve only one of each conjugate pair of multi-indices (m, conj m) and conjugate the other
  /// (half the solves for complex pairs). false: solve both (the ablation of bench; same result
  /// to rounding).
  bool conjugate_symmetry = true;
  /// All right-hand sides of a shift (and the border columns) in one block solve. false: one
  /// column at a time (the ablation of bench; same result).
  bool block_solves = true;
  std::function<void(const std::string&)> progress;            ///< called with one line per stage and order (may be empty)
  void validate() const;
};

/// The cost and accuracy of one order of the expansion.
struct OrderStatistics {
  int order = 0;
  long coefficients = 0;          ///< multi-indices of this order
  long solved = 0;                ///< of them solved (the others are conjugates)
  long shifts = 0;                ///< distinct shifts L (up to conjugation)
  long factorizations = 0, solves = 0, rhs_columns = 0;
  double factor_seconds = 0, solve_seconds = 0, nonlinearity_seconds = 0, seconds = 0;
  double max_backward_error = 0;  ///< worst bordered-solve backward error after refinement
  int refinement_steps = 0;       ///< most refinement steps one solve needed
  double memory_mb = 0;           ///< coefficients + composer data held after the order
  int threads = 1;                ///< lanes that factorised and solved this order's shifts concurrently
  /// seconds / (factor_seconds + solve_seconds): how close the order is to its (serial) physical
  /// limit. factor_seconds and solve_seconds add up the work of every thread, so with several
  /// threads the ratio can fall below 1 (to about 1 / threads).
  [[nodiscard]] double overhead_ratio() const;
};

/// One bordered solve's worst outcome, kept for the report.
struct ShiftReport {
  std::complex<double> shift;
  std::vector<int> multi_index;
  std::vector<int> kept;          ///< master directions in R
  double backward_error = 0;
  double schur_rcond = 1;         ///< reciprocal condition of the border's Schur complement (1 without border)
};

/// What compute() will hold at its peak, known before it starts (MechanicalSsmBuilder::
/// memory_estimate): the coefficients and composer data to options.order, and one shifted
/// factor per lane, its size measured by one numeric factorisation at a representative shift.
struct SsmMemoryEstimate {
  double coefficients_mb = 0;  ///< MechanicalSsmBuilder::estimated_memory_mb()
  double workspace_mb = 0;     ///< right-hand sides and solves of the widest order: twice its coefficients' w_m, u_m
  double factor_mb = 0;        ///< one factor (L + U values and indices, and the matrix kept for the solve checks)
  /// What one factorisation holds while it runs (factor + the backend's working memory,
  /// SparseFactorization::peak_megabytes, + the shifted matrix it is given;
  /// ShiftedSolverStats::largest_factorization_peak_mb): >= factor_mb.
  double factorization_peak_mb = 0;
  int lanes = 1;               ///< factors held at once: the threads compute() plans (threads, shifts per order, backend, BLAS)
  [[nodiscard]] double total_mb() const {
    return coefficients_mb + workspace_mb + lanes * std::max(factor_mb, factorization_peak_mb);
  }
};

class MechanicalSsmBuilder;

class MechanicalSsm {
 public:
  [[nodiscard]] Eigen::Index dof() const { return n_; }
  [[nodiscard]] int dimension() const { return d_; }
  [[nodiscard]] int order() const { return order_; }
  [[nodiscard]] ParametrizationStyle style() const { return style_; }
  [[nodiscard]] const MultiIndexSet& index_set() const { return set_; }
  [[nodiscard]] const Eigen::VectorXcd& master_eigenvalues() const { return lambda_; }
  [[nodiscard]] const Eigen::MatrixXcd& master_vectors() const { return phi_; }  ///< N x d, phi_j
  [[nodiscard]] const std::vector<int>& master_indices() const { return master_; }  ///< into the spectrum
  /// conj_[j]: the master coordinate conjugate to j (j itself for a real eigenvalue).
  [[nodiscard]] const std::vector<int>& conjugate_coordinate() const { return conj_; }
  [[nodiscard]] const Eigen::MatrixXcd& displacement() const { return w_; }  ///< N x |set|, w_m
  [[nodiscard]] const Eigen::MatrixXcd& velocity() const { return u_; }      ///< N x |set|, u_m
  [[nodiscard]] const Eigen::MatrixXcd& reduced() const { return R_; }       ///< d x |set|, R_m
  [[nodiscard]] const std::vector<OrderStatistics>& statistics() const { return stats_; }
  [[nodiscard]] const ResonanceReport& resonance() const { return resonance_; }
  [[nodiscard]] const std::vector<ShiftReport>& worst_solves() const { return worst_; }
  [[nodiscard]] int spectral_quotient() const { return spectral_quotient_; }
  [[nodiscard]] double quotient_ratio() const { return quotient_ratio_; }

  /// p^m for every multi-index of order <= max_order (0: all), others 0.
  [[nodiscard]] Eigen::VectorXcd monomials(const Eigen::VectorXcd& p, int max_order = 0) const;
  /// W(p), V(p) and R(p) truncated at max_order (0: the whole expansion). Real for conjugate p.
  [[nodiscard]] Eigen::VectorXcd displacement_at(const Eigen::VectorXcd& p, int max_order = 0) const;
  [[nodiscard]] Eigen::VectorXcd velocity_at(const Eigen::VectorXcd& p, int max_order = 0) const;
  [[nodiscard]] Eigen::VectorXcd reduced_at(const Eigen::VectorXcd& p, int max_order = 0) const;
  /// Relative invariance residual of the truncation at max_order at p, on the full model:
  ///   max(||K^{-1} (M DV R + C V + K W + f(W))|| / ||W||,  ||DW R - V|| / ||V||),
  /// the force residual as the static displacement it would cause, relative to the displacement
  /// (force norms are no scale: slaved membrane DOF sit in a static balance K W + f ~ 0 thousands
  /// of times above the dynamic forces), with f the system's own force (not a Taylor expansion).
  /// `solver` is a ShiftedSolver of this system (MechanicalSsmBuilder::solver()); K is its s = 0.
  [[nodiscard]] double invariance_residual(const MechanicalSystem& system, ShiftedSolver& solver, const Eigen::VectorXcd& p,
                                           int max_order = 0) const;
  /// The same through the builder's operator: in strain form K x = B^T (B x), C v = alpha M v +
  /// beta K v and K^{-1} by the augmented solve, so its floor is ~ eps sqrt(cond K), not eps cond(K).
  [[nodiscard]] double invariance_residual(MechanicalSsmBuilder& builder, const Eigen::VectorXcd& p, int max_order = 0) const;

 private:
  friend class MechanicalSsmBuilder;
  [[nodiscard]] double residual_with(const MechanicalSystem& system, const Eigen::VectorXcd& p, int max_order,
                                     const MechanicalOperator& linear, ShiftedSolver& solver) const;
  Eigen::Index n_ = 0;
  int d_ = 0, order_ = 0;
  ParametrizationStyle style_ = ParametrizationStyle::normal_form;
  MultiIndexSet set_{1, 0};
  Eigen::VectorXcd lambda_;
  Eigen::MatrixXcd phi_;
  std::vector<int> master_, conj_;
  Eigen::MatrixXcd w_, u_, R_;
  std::vector<OrderStatistics> stats_;
  ResonanceReport resonance_;
  std::vector<ShiftReport> worst_;
  int spectral_quotient_ = 0;
  double quotient_ratio_ = 0;
};

/// The outer and inner (near-)resonances of the master set up to `order` against every eigenvalue
/// of `spectrum` (inner: other master eigenvalues, reported but kept in R in normal form; outer:
/// the others). The spectrum must cover |lambda| <= order * max |lambda_master| (>= |Lambda_m|) to make
/// the outer check complete (MechanicalSpectrum::covered_frequency); `complete` in the result says whether it does.
struct MechanicalResonanceReport {
  ResonanceReport outer;
  std::vector<ResonanceItem> inner;  ///< near-resonances Lambda_m ~ lambda_j with j a master (kept in R)
  bool complete = false;             ///< the computed spectrum covers the frequencies the order reaches
  double covered_frequency = 0, needed_frequency = 0;
  [[nodiscard]] std::string summary() const;
};
MechanicalResonanceReport check_mechanical_resonance(const MechanicalSpectrum& spectrum, const std::vector<int>& master,
                                                     int order, const ResonanceOptions& options = {});

/// A time-periodic load eps g(Omega t): g = sum_{k >= 1} (c_k e^{i k Omega t} + conj(c_k) e^{-i k Omega t}) + c_0
/// (c_0 real). f0 cos(k Omega t) is c_k = f0 / 2; f0 sin(k Omega t) is c_k = -i f0 / 2.
struct PeriodicLoad {
  std::vector<int> harmonics;       ///< k >= 0, distinct
  Eigen::MatrixXcd coefficients;    ///< N x harmonics, c_k
  double eps = 1;                   ///< the amplitude factor eps
  static PeriodicLoad cosine(const Eigen::VectorXd& shape, double eps, int harmonic = 1);
  void validate(Eigen::Index n) const;
};

/// The leading-order (p^0) eps-part of the SSM for a periodic load at forcing frequency Omega:
///   x = W(p) + eps sum_k (w1_k e^{i k Omega t} + c.c.),   R = R0(p) + eps sum_k (R1_k e^{i k Omega t} + c.c.),
/// with shifts i k Omega; the (k, j) with |i k Omega_ref - lambda_j| <= tol |lambda_j| kept in R1
/// (normal form: near-resonant forcing; graph: all). Omega_ref fixes the kept set for a whole
/// frequency sweep (the FRC stays continuous in Omega).
struct ForcedPart {
  double omega = 0, eps = 1;
  std::vector<int> harmonics;
  Eigen::MatrixXcd w, u;     ///< N x harmonics
  Eigen::MatrixXcd R;        ///< d x harmonics
  std::vector<ShiftReport> solves;
};

/// One forcing of the O(eps) part (mechanical_control.hpp builds them from a feedback law):
///   shape * [y(p)^powers] * e^{i harmonic phi},   y(p) = Hx W0(p) + Hv V0(p),
/// the law's outputs along the autonomous SSM (W0, V0).
struct ParametricForcing {
  Eigen::VectorXd shape;    ///< N: the input's force shape b_i
  std::vector<int> powers;  ///< alpha: one exponent >= 0 per output (empty: y^0 = 1)
  int harmonic = 0;         ///< k >= 0
};

/// The response to one forcing, over the multi-indices of MechanicalSsm::index_set() up to the
/// part's order (the first `columns` indices): x = sum_m w_m p^m e^{i k phi}, v = sum_m u_m p^m
/// e^{i k phi}, p' gains sum_m R_m p^m e^{i k phi}. The real forcing shape y^alpha cos(k phi)
/// responds with the real part on real points (conjugate p), sin(k phi) with the imaginary part.
struct ParametricResponse {
  Eigen::MatrixXcd w, u;  ///< N x columns
  Eigen::MatrixXcd R;     ///< d x columns
};

/// What the parametric part cost and how well it was solved.
struct ParametricPartStatistics {
  long responses = 0;  ///< forcings solved for
  long shifts = 0, factorizations = 0, solves = 0, rhs_columns = 0;
  double max_backward_error = 0;
  double seconds = 0, nonlinearity_seconds = 0, factor_seconds = 0, solve_seconds = 0;
};

struct ParametricPart {
  double omega = 0;
  int order = 0;           ///< Taylor order in p
  Eigen::Index columns = 0;  ///< multi-indices of order <= order
  std::vector<ParametricResponse> responses;  ///< one per forcing, in order
  ParametricPartStatistics statistics;
  std::vector<ShiftReport> worst_solves;
};

/// The eps-part of a periodic load to Taylor order `order` in p (MechanicalSsmBuilder::forced with
/// the autonomous SSM; docs/ARCHITECTURE.md, Non-autonomous part): for each load harmonic k the
/// response to c_k e^{i k Omega t},
///   x = W0(p) + eps sum_k (X_k(p) e^{i k Omega t} + c.c.),   p' = R0(p) + eps sum_k (S_k(p) e^{i k Omega t} + c.c.),
/// X_k = sum_m w_m p^m over the first `columns` multi-indices of MechanicalSsm::index_set(). On real
/// points (conjugate p) the c.c. term is conj(X_k(p)) e^{-i k Omega t}: its coefficient at the swapped
/// multi-index conj(m) is conj(w_m), and its row conj(j) is conj(S_k(j, m)) (for k = 0, c_0 real, the
/// response is already real on real points and is not doubled). The (m, k, j) with
/// |Lambda_m + i k Omega_ref - lambda_j| <= tol |lambda_j| are kept in S (the near-resonant terms of R1).
/// At order 0 it is forced(load, Omega, Omega_ref).
struct ForcedExpansion {
  double omega = 0, eps = 1;
  int order = 0;                              ///< Taylor order in p
  Eigen::Index columns = 0;                   ///< multi-indices of order <= order
  std::vector<int> harmonics;                 ///< the load's, in its order
  std::vector<ParametricResponse> responses;  ///< one per harmonic: X_k (w, u) and S_k (R)
  ParametricPartStatistics statistics;        ///< shifts, factorisations and seconds of this Omega
  std::vector<ShiftReport> worst_solves;
};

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
  /// The O(eps) part of `autonomous` (this builder's compute()) to Taylor order `order` in p
  /// (0..autonomous.order() - 1) for each forcing at Omega: at multi-index m and harmonic k the
  /// shift is Lambda_m + i k Omega, the right-hand side the forcing's p^m coefficient minus
  /// D f(W0) X and the mixed terms of D X R0 + D W0 R1 (lower orders); (m, k) near-resonant at
  /// omega_reference (0: omega) go into R. Every shift is factorised once for all forcings.
  /// Hx, Hv: o x N (0 x 0 = zero), the outputs the forcings' powers refer to.
  ParametricPart parametric(const MechanicalSsm& autonomous, const std::vector<ParametricForcing>& forcings,
                            const Eigen::SparseMatrix<double>& Hx, const Eigen::SparseMatrix<double>& Hv, double omega,
                            int order, double omega_reference = 0);
  /// Seconds of one numeric factorisation of K + s C + s^2 M (strain form: of its augmented
  /// matrix) on a fresh solver sharing the analysis: the unit of the physical-limit line.
  [[nodiscard]] double factorisation_seconds(std::complex<double> s) const;
  /// The shifted solves so far, every thread's solver added up (seconds: work summed over threads).
  [[nodiscard]] ShiftedSolverStats solver_stats() const;
  /// Every shift factorised so far on every thread's solver, with its factor's seconds,
  /// nonzeros and rcond (ShiftAccuracy). In strain form a record's shift is the augmented
  /// solver's t = (alpha s + s^2) / ((1 + beta s) g), not s.
  [[nodiscard]] std::vector<ShiftAccuracy> shift_records() const;
  /// The shared solver of K + s C + s^2 M (for invariance residuals: its s = 0 is K). In strain
  /// form it is the solver of the augmented matrix (size rows(B) + N): solve through
  /// mechanical_operator() instead.
  ShiftedSolver& solver();
  [[nodiscard]] bool strain_form() const;
  /// The linear part K, C, M the builder computes with (strain form: K and C through B, its
  /// solves by the augmented system); with solver() it gives M a + C v + K x and K^{-1} b.
  [[nodiscard]] const MechanicalOperator& mechanical_operator() const;
  [[nodiscard]] const MechanicalSystem& system() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace ssmkit::ssm
