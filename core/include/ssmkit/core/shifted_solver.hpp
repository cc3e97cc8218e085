// Solves (K + s C + s^2 M) X = Y for many shifts s and many right-hand sides (docs/ARCHITECTURE.md,
// Shifted solves):
//  - the union pattern of K, C, M is analysed once per arithmetic (real / complex);
//  - one numeric factorisation per distinct s, kept in an LRU cache bounded by a memory budget;
//  - conj(s) reuses the factor of s: x(conj s, b) = conj(x(s, conj b)) (K, C, M are real);
//  - real s uses a real factorisation (CHOLMOD when K, C, M are symmetric (is_symmetric) and the shifted
//    matrix is positive definite, real UMFPACK otherwise), complex s complex UMFPACK; with the
//    mumps backend every s goes to MUMPS, LDL^T (SYM = 2) when K, C, M are symmetric, LU otherwise;
//    the automatic backend on a large matrix (auto_probe_min_size) times UMFPACK against MUMPS at
//    the first such shift and keeps the faster for the solver and its siblings (auto_choice());
//    at any size it takes MUMPS instead of UMFPACK when UMFPACK's estimate does not fit
//    factorization_memory_mb (before factorising) or a UMFPACK factorisation runs out of memory;
//  - every solve checks itself (sparse_factorization.hpp): the backward error of each column
//    after refinement and the factor's rcond estimate are kept per shift (accuracy(s)) and in
//    the stats; a shift whose factor has rcond < min_rcond (numerically singular) or whose
//    solve leaves a backward error > max_backward_error throws ssmkit::Error naming s. A merely
//    ill-conditioned shift (near resonance, rcond ~ 1e-3..1e-6 of normal) does not throw: its
//    solve is backward stable, and its rcond is reported for the caller to judge;
//  - a failed symbolic analysis leaves the solver as it was: the next shift analyses again.
#pragma once

#include <ssmkit/core/sparse_factorization.hpp>

#include <Eigen/Core>
#include <Eigen/SparseCore>

#include <complex>
#include <limits>
#include <memory>
#include <optional>
#include <string>
#include <vector>

namespace ssmkit {

struct ShiftedSolverOptions {
  /// automatic: CHOLMOD for real shifts of symmetric K, C, M when positive definite (falls back
  /// to an LU when CHOLMOD finds the matrix indefinite); every other shift an LU, UMFPACK unless
  /// the probe below chose MUMPS. The probe, when this build has MUMPS and n >=
  /// auto_probe_min_size: the first shift of each arithmetic (complex; real and not taken by
  /// CHOLMOD) that needs an LU is factorised by UMFPACK and by MUMPS (LDL^T, SYM = 2, for
  /// symmetric K, C, M), each numeric factorisation timed (MUMPS's per-instance symbolic phase
  /// included, the one-time shared analyses not), and the faster factor kept, by the process's
  /// CPU time on one rank (other processes' load does not inflate it; other threads of this
  /// process working meanwhile do), by wall time on several MPI ranks (mpi_ranks.hpp), unless
  /// it alone exceeds memory_budget_mb and the other's does not: then the other. The
  /// decision is shared by the solver and all its siblings (one per arithmetic and family, made
  /// by whichever sibling gets there first while the others wait for it), so later shifts and
  /// results do not depend on the thread count; auto_choice() reports it. A backend whose probe
  /// factorisation throws loses; when both throw, the shift fails and the next one probes again.
  /// MUMPS calls are serialised (below): siblings on T threads factorise MUMPS shifts one at a
  /// time, UMFPACK ones side by side, so MUMPS's time is charged auto_concurrency times.
  /// Caveats: the probe holds both factors at once, and one measurement each is noisy (a near
  /// tie can go either way).
  /// With the probe on, symmetric K, C, M are replaced by their symmetric parts (within
  /// symmetry_tolerance of them), as for mumps, whichever backend wins.
  /// Below auto_probe_min_size, or without MUMPS, automatic is UMFPACK for every LU, except (with
  /// MUMPS) what memory decides, at any size, before the probe and after it:
  ///  - before the first LU of each arithmetic, UMFPACK's symbolic analysis estimates the peak of
  ///    one factorisation (SparseFactorization::estimated_peak_megabytes); when it exceeds
  ///    factorization_memory_mb, or the workspace could pass the 2^31 units UMFPACK's int version
  ///    indexes (index_overflow_possible), MUMPS is analysed too and takes every LU of that
  ///    arithmetic when its estimate fits or is the smaller (no UMFPACK factorisation is made);
  ///  - a UMFPACK factorisation that throws out of memory (which is also how UMFPACK reports its
  ///    32-bit workspace overflowing) is redone on MUMPS, and MUMPS takes every later LU of that
  ///    arithmetic (the failed attempt counts in factorizations).
  /// auto_choice() reports either decision (AutoBackendChoice.reason) with both estimates.
  /// cholmod: real shifts must give SPD matrices (error otherwise); complex shifts use UMFPACK.
  /// umfpack: UMFPACK for every shift.
  /// mumps: MUMPS for every shift (complex symmetric LDL^T for symmetric K, C, M: about half the
  /// factor memory of complex UMFPACK, and it spans MPI ranks; docs/BENCHMARKS.md). Needs a build
  /// with SSMKIT_WITH_MUMPS (validate() says so otherwise). MUMPS calls are serialised
  /// process-wide (MPI is initialised MPI_THREAD_SERIALIZED): siblings on several threads take
  /// turns. Its rcond is a condition estimate (SparseFactorization::rcond), orders of magnitude
  /// smaller than UMFPACK's pivot ratio of the same matrix, and min_rcond applies to it as it is.
  FactorizationBackend backend = FactorizationBackend::automatic;
  /// > 0. Cached factors beyond it are evicted, least recently used first, before a new factor
  /// is computed (its size estimated by the last factor of its arithmetic) and after; the
  /// newest factor is always kept, so a budget below one factor caches just the last shift.
  double memory_budget_mb = 4096;
  /// A cached factor at s' serves s when |s - s'| <= shift_tolerance |s| (in [0, 1e-8]). The
  /// default, a few rounding units, lets shifts that differ only by summation order (Lambda_m =
  /// sum m_j lambda_j) share a factor: the matrix then differs by less than the factorisation's
  /// own backward error. 0: exact match only.
  double shift_tolerance = 1e-14;
  /// In (0, 1e-2]. A solve whose backward error ||b - A x||_inf / (||A||_inf ||x||_inf + ||b||_inf)
  /// exceeds it after refinement throws. LU and Cholesky give ~1e-16 at any conditioning that
  /// refinement can handle (cond < ~1e14), so the default 1e-10 flags only an unstable factor
  /// or a matrix singular to working precision, never a near-resonant but regular shift.
  double max_backward_error = 1e-10;
  /// In [0, 1e-6]. A factor whose rcond estimate (SparseFactorization::rcond) falls below it is
  /// numerically singular: the shift is rejected. 1e-14 ~ 45 eps; 0 disables the test.
  double min_rcond = 1e-14;
  /// In [0, 10]. Refinement steps a solve column may take when its backward error exceeds
  /// 64 eps (SparseFactorization::set_refinement_steps). Each step costs one more backend solve
  /// of that column; 0 keeps the check (and the throw) but never refines.
  int refinement_steps = 2;
  /// UMFPACK's unsymmetric strategy for every LU (SparseFactorization::set_unsymmetric_strategy):
  /// for symmetric indefinite matrices with a small diagonal (augmented strain-form systems).
  bool umfpack_unsymmetric_strategy = false;
  /// The fill-reducing ordering of every symbolic analysis (SparseFactorization::set_ordering).
  /// METIS: on the von Karman plate's complex shifts at 6e4 / 1e5 DOF it leaves fewer factor
  /// nonzeros and takes less time than AMD (bench_shifted_factor prints both, as a ratio).
  FactorizationOrdering ordering = FactorizationOrdering::metis;
  /// A factor at s also serves conj(s) (x(conj s, b) = conj(x(s, conj b))). false: conj(s) is
  /// factorised itself (an ablation of bench).
  bool conjugate_reuse = true;
  /// One symbolic analysis per arithmetic, shared by every shift. false: every factorisation
  /// analyses the pattern anew (an ablation of bench).
  bool reuse_analysis = true;
  /// >= 1. backend = automatic probes UMFPACK against MUMPS (above) for n >= this many unknowns.
  /// The probe costs, once, MUMPS's analysis and one more factorisation; it pays when MUMPS's
  /// saving per later factorisation, times the shifts an SSM factorises (10-30), exceeds that.
  /// Measured on the von Karman plate (docs/BENCHMARKS.md, the automatic backend's probe): below
  /// ~5e4 the difference is within the noise and the probe never pays back; from there MUMPS's
  /// lead grows, and where it is still a near tie either pick costs little. Small problems
  /// (every test) stay deterministic; tests lower it to exercise the probe on small matrices.
  Eigen::Index auto_probe_min_size = 50000;
  /// >= 0, MB. What one numeric LU may hold at once (factor and working memory) for automatic's
  /// choice by memory (above); 0: 80 % of the memory available (/proc/meminfo MemAvailable) when
  /// the first LU of an arithmetic is made. Independent of memory_budget_mb, which bounds the
  /// factors cached after their factorisation.
  double factorization_memory_mb = 0;
  /// >= 1. How many factorisations the caller runs at once (sibling solvers on their own
  /// threads; MechanicalSsmBuilder sets its threads). The automatic probe charges MUMPS, whose
  /// calls take turns, this many times its measured time: on L threads MUMPS must be L times
  /// faster than UMFPACK to shorten the caller's wall time.
  int auto_concurrency = 1;
  void validate() const;
};

/// cache_hits counts solves served by the factor of s itself, conjugate_hits those served by
/// the factor of conj(s); factorizations counts numeric factorisations (a CHOLMOD attempt that
/// found the matrix indefinite and the UMFPACK factorisation after it count once each);
/// cholmod_fallbacks counts those real shifts; cholmod_factors the real shifts CHOLMOD factorised.
/// worst_backward_error is the largest backward error of any solve column (after refinement),
/// smallest_rcond the smallest rcond estimate of any factor (+inf before the first);
/// refined_columns counts solve columns that needed refinement, refinement_steps the steps.
struct ShiftedSolverStats {
  long factorizations = 0, cache_hits = 0, conjugate_hits = 0, evictions = 0, solves = 0, rhs_columns = 0;
  double factor_seconds = 0, solve_seconds = 0, cached_mb = 0;
  long cholmod_factors = 0, cholmod_fallbacks = 0;
  double worst_backward_error = 0, smallest_rcond = std::numeric_limits<double>::infinity();
  long refined_columns = 0, refinement_steps = 0;
  double largest_factor_mb = 0;  ///< the largest factor made so far (SparseFactorization::factor_megabytes)
  /// The largest memory any factorisation so far held while it ran: the backend's
  /// (SparseFactorization::peak_megabytes) and the shifted matrix it was given.
  double largest_factorization_peak_mb = 0;
  /// Probes of backend = automatic this solver ran (ShiftedSolverOptions.auto_probe_min_size):
  /// each made two factorisations, both counted in factorizations and factor_seconds.
  long auto_probes = 0;

  /// Adds another solver's record (siblings working in parallel): counts, seconds (work, not
  /// wall time) and cached MB add up; the worst backward error, smallest rcond and largest
  /// factor are the extremes of both.
  ShiftedSolverStats& operator+=(const ShiftedSolverStats& o);
  /// The work done since `before` (an earlier snapshot of the same solver): the differences of
  /// every count and every seconds field; the extremes and cached_mb are this record's.
  [[nodiscard]] ShiftedSolverStats since(const ShiftedSolverStats& before) const;
};

/// The accuracy record of one shift (kept after its factor is evicted; a re-factorisation
/// updates it). A conjugate shift shares the record of s.
struct ShiftAccuracy {
  std::complex<double> shift;
  FactorizationBackend backend = FactorizationBackend::automatic;  ///< of the latest factor
  double rcond = 0;                 ///< of the latest factor
  double worst_backward_error = 0;  ///< over every column solved at this shift (or its conjugate)
  long solves = 0, rhs_columns = 0, refined_columns = 0;
  /// The latest factorisation at this shift: its seconds (forming the shifted matrix included)
  /// and its factor's nonzeros (SparseFactorization::factor_nonzeros): what one shift costs.
  double factor_seconds = 0;
  long factor_nonzeros = 0;
};

/// Why backend = automatic left plain UMFPACK (ShiftedSolverOptions.backend): probe, the timed
/// probe of a large matrix (auto_probe_min_size); memory_estimate, UMFPACK's analysis estimated
/// more than factorization_memory_mb (or a 32-bit workspace overflow) before any factorisation;
/// out_of_memory, a UMFPACK factorisation ran out of memory and MUMPS took over.
enum class AutoReason { probe, memory_estimate, out_of_memory };
/// "probe", "memory_estimate" or "out_of_memory".
std::string to_string(AutoReason reason);

/// What backend = automatic decided for the shifts of one arithmetic, by measurement or by
/// memory (ShiftedSolverOptions.backend), shared by a solver and its siblings.
struct AutoBackendChoice {
  AutoReason reason = AutoReason::probe;
  bool complex_shifts = true;      ///< complex shifts; false: real shifts that CHOLMOD did not take
  std::complex<double> shift;      ///< the probed shift
  FactorizationBackend backend = FactorizationBackend::umfpack;  ///< umfpack or mumps
  /// Wall time of each numeric factorisation of the probe (MUMPS: its instance's symbolic phase
  /// and rcond estimate included); NaN when that backend's factorisation threw.
  double umfpack_seconds = 0, mumps_seconds = 0;
  /// The CPU time of this process during each (all its threads, the BLAS's included); NaN likewise.
  double umfpack_cpu_seconds = 0, mumps_cpu_seconds = 0;
  bool by_cpu_time = true;  ///< CPU time decided (one rank); false: wall time (several MPI ranks)
  double umfpack_mb = 0, mumps_mb = 0;  ///< factor memory (SparseFactorization::factor_megabytes); 0 when it threw
  bool by_memory = false;  ///< the faster was refused: its factor exceeds memory_budget_mb, the other's does not
  std::string failure;     ///< the error of the backend that threw, if one did
  /// The analyses' estimates of one factorisation's peak (SparseFactorization::
  /// estimated_peak_megabytes), MB; NaN for a backend not analysed (MUMPS when UMFPACK fitted).
  double umfpack_estimate_mb = std::numeric_limits<double>::quiet_NaN();
  double mumps_estimate_mb = std::numeric_limits<double>::quiet_NaN();
  bool umfpack_index_overflow = false;  ///< UMFPACK's workspace bound passes its 32-bit index (index_overflow_possible)
  double memory_limit_mb = 0;           ///< factorization_memory_mb as applied (0 resolved to the available memory)
};

/// Solves (K + s C + s^2 M) X = Y for real or complex s. C or M may be empty (0x0 = zero).
/// Move-only. One object is not thread-safe; siblings (sibling()) may work concurrently.
class ShiftedSolver {
 public:
  ShiftedSolver(Eigen::SparseMatrix<double> K, Eigen::SparseMatrix<double> C, Eigen::SparseMatrix<double> M,
                ShiftedSolverOptions options = {});
  ~ShiftedSolver();
  ShiftedSolver(ShiftedSolver&&) noexcept;
  ShiftedSolver& operator=(ShiftedSolver&&) noexcept;

  Eigen::MatrixXcd solve(std::complex<double> s, const Eigen::Ref<const Eigen::MatrixXcd>& rhs);
  Eigen::MatrixXd solve(double s, const Eigen::Ref<const Eigen::MatrixXd>& rhs);

  /// Factorises at s now (no-op when s or conj(s) is cached); a real s (imag = 0) is factorised in real arithmetic.
  void factor(std::complex<double> s);
  /// Drops every cached factor (the symbolic analyses stay).
  void clear();
  /// Drops the cached factor that serves s (its own, or conj(s)'s with conjugate_reuse; within
  /// shift_tolerance), if there is one.
  void release(std::complex<double> s);
  /// A solver of the same K, C, M and options that shares the matrices' values and the UMFPACK
  /// symbolic analyses (analysed once, by whichever of the two needs one first) but has its own
  /// factor cache, statistics and accuracy records: this solver and its siblings may each be
  /// used from a different thread at the same time (two shifts factorised on two cores). A
  /// CHOLMOD analysis (its workspace is not shareable) is made by each sibling that needs one.
  /// Concurrent use needs a BLAS that allows concurrent calls (blas.hpp: not a serial OpenBLAS).
  [[nodiscard]] ShiftedSolver sibling() const;

  Eigen::Index size() const;
  const ShiftedSolverStats& stats() const;
  /// The record of s or conj(s) (within shift_tolerance), or nullptr when s was never factorised.
  const ShiftAccuracy* accuracy(std::complex<double> s) const;
  /// Every shift factorised so far, in order of first factorisation.
  const std::vector<ShiftAccuracy>& accuracies() const;
  /// The decision of backend = automatic's probe for complex shifts (complex_shifts = true) or
  /// for real shifts CHOLMOD did not take, made by this solver or a sibling; nullopt while no
  /// probe of that arithmetic has decided (none ran: another backend, no MUMPS, n below
  /// auto_probe_min_size, no such shift yet). Safe while siblings work.
  [[nodiscard]] std::optional<AutoBackendChoice> auto_choice(bool complex_shifts = true) const;

 private:
  struct Impl;
  struct Shared;
  ShiftedSolver() = default;
  std::unique_ptr<Impl> impl_;
};

}  // namespace ssmkit
