// ShiftedSolver: one union pattern, one symbolic analysis per arithmetic, an LRU cache of
// numeric factors keyed by the shift.
#include <ssmkit/core/shifted_solver.hpp>

#include "factorization_impl.hpp"

#include <ssmkit/core/mpi_ranks.hpp>
#include <ssmkit/core/symmetry.hpp>
#include <ssmkit/core/process_usage.hpp>
#include <ssmkit/core/timing.hpp>

#include <time.h>

#include <algorithm>
#include <array>
#include <condition_variable>
#include <fstream>
#include <list>
#include <mutex>
#include <optional>
#include <type_traits>

namespace ssmkit {
namespace {


/// 80 % of /proc/meminfo's MemAvailable (MB); +inf when it cannot be read.
double default_factorization_memory_mb() {
  std::ifstream in("/proc/meminfo");
  std::string key, unit;
  double kb = 0;
  while (in >> key >> kb >> unit)
    if (key == "MemAvailable:") return 0.8 * kb / 1024.0;
  return std::numeric_limits<double>::infinity();
}

/// a fits limit: not above it (NaN, no estimate, fits).
bool fits(double estimate_mb, double limit_mb) { return !(estimate_mb > limit_mb); }

std::string shift_text(std::complex<double> s) {
  if (s.imag() == 0) return to_display(s.real());
  return to_display(s.real()) + (s.imag() < 0 ? " - " : " + ") + to_display(std::abs(s.imag())) + "i";
}

/// The work fields of the records: the counts and seconds that add up over siblings and subtract
/// between snapshots (cached_mb and the extremes are not work).
constexpr std::array kWorkCounts = {
    &ShiftedSolverStats::factorizations, &ShiftedSolverStats::cache_hits, &ShiftedSolverStats::conjugate_hits,
    &ShiftedSolverStats::evictions, &ShiftedSolverStats::solves, &ShiftedSolverStats::rhs_columns,
    &ShiftedSolverStats::cholmod_factors, &ShiftedSolverStats::cholmod_fallbacks, &ShiftedSolverStats::refined_columns,
    &ShiftedSolverStats::refinement_steps, &ShiftedSolverStats::auto_probes};
constexpr std::array kWorkSeconds = {&ShiftedSolverStats::factor_seconds, &ShiftedSolverStats::solve_seconds};

/// Applies op(a.field, b.field) to every work field.
template <class Op>
void for_each_work_field(ShiftedSolverStats& a, const ShiftedSolverStats& b, Op op) {
  for (const auto field : kWorkCounts) op(a.*field, b.*field);
  for (const auto field : kWorkSeconds) op(a.*field, b.*field);
}

}  // namespace

std::string to_string(AutoReason reason) {
  switch (reason) {
    case AutoReason::probe: return "probe";
    case AutoReason::memory_estimate: return "memory_estimate";
    case AutoReason::out_of_memory: return "out_of_memory";
  }
  return "unknown";
}

void ShiftedSolverOptions::validate() const {
  Violations v;
  v.require(memory_budget_mb > 0 && std::isfinite(memory_budget_mb), "memory_budget_mb", memory_budget_mb,
            "a finite positive number of megabytes");
  v.require(shift_tolerance >= 0 && shift_tolerance <= 1e-8, "shift_tolerance", shift_tolerance, "in [0, 1e-8]");
  v.require(max_backward_error > 0 && max_backward_error <= 1e-2, "max_backward_error", max_backward_error, "in (0, 1e-2]");
  v.require(min_rcond >= 0 && min_rcond <= 1e-6, "min_rcond", min_rcond, "in [0, 1e-6]");
  v.require(refinement_steps >= 0 && refinement_steps <= 10, "refinement_steps", refinement_steps, "in [0, 10]");
  v.require(backend != FactorizationBackend::mumps || mumps_available(), "backend", to_string(backend),
            "a backend of this build (configured without MUMPS: SSMKIT_WITH_MUMPS=OFF)");
  v.require(auto_probe_min_size >= 1, "auto_probe_min_size", auto_probe_min_size, ">= 1 unknowns");
  v.require(auto_concurrency >= 1, "auto_concurrency", auto_concurrency, ">= 1 factorisations at once");
  v.require(factorization_memory_mb >= 0 && std::isfinite(factorization_memory_mb), "factorization_memory_mb",
            factorization_memory_mb, "0 (80 % of the available memory) or a finite positive number of MB");
  v.throw_if_any("ShiftedSolverOptions");
}

// What siblings share: the matrices on the union pattern (immutable after construction) and
// the UMFPACK analyses (made once under the mutex; UMFPACK's numeric factorisation only reads
// its Symbolic object, so factors of one analysis may be computed concurrently).
struct ShiftedSolver::Shared {
  Eigen::Index n = 0;
  Eigen::SparseMatrix<double> pattern;  // K on the union pattern of K, C, M (its values are K's)
  Eigen::VectorXd c, m;                 // values of C, M on the union pattern
  bool symmetric = false;
  bool symmetrised = false;  // k, c, m hold the symmetric parts of symmetric K, C, M (for MUMPS's LDL^T)
  std::mutex mutex;
  std::optional<SparseFactorization<double>> real_lu_proto;
  std::optional<SparseFactorization<std::complex<double>>> complex_proto;
  // MUMPS: the pattern and its ordering (each MUMPS instance runs its own symbolic phase on them).
  std::optional<SparseFactorization<double>> mumps_real_proto;
  std::optional<SparseFactorization<std::complex<double>>> mumps_complex_proto;
  // backend = automatic's decision, one per arithmetic for the whole family: `probing` while one
  // sibling estimates or measures (the others wait on `auto_decided`), then `choice` for good
  // (until a UMFPACK factorisation runs out of memory: then MUMPS). auto_choice() reports it when
  // `reported`: a probe's or memory's decision, not UMFPACK simply fitting.
  struct AutoState {
    std::optional<AutoBackendChoice> choice;
    bool reported = false;
    bool probing = false;
  };
  AutoState auto_real, auto_complex;
  std::condition_variable auto_decided;
};

struct ShiftedSolver::Impl {
  struct Entry {
    std::complex<double> s;
    std::optional<SparseFactorization<double>> real;
    std::optional<SparseFactorization<std::complex<double>>> complex;
    double mb = 0;
    std::size_t record = 0;  // index into accuracies
    double peak_mb = 0;      // what the factorisation held while it ran (peak_megabytes)
  };

  ShiftedSolverOptions options;
  std::shared_ptr<Shared> shared;
  Eigen::Index n = 0;
  bool symmetric = false;
  std::optional<SparseFactorization<double>> cholmod_proto;  // per solver: CHOLMOD's workspace is its own
  std::list<Entry> cache;  // most recently used first
  std::vector<ShiftAccuracy> accuracies;
  double last_real_mb = 0, last_complex_mb = 0;  // size of the latest factor of each arithmetic
  ShiftedSolverStats stats;

  /// The shifted matrix a factorisation is given (values, row indices, column starts on the
  /// union pattern), in MB: held beside the backend's memory while it factorises.
  template <class Scalar>
  double matrix_megabytes() const {
    using StorageIndex = typename Eigen::SparseMatrix<Scalar>::StorageIndex;
    const double nnz = static_cast<double>(shared->pattern.nonZeros());
    return (nnz * (sizeof(Scalar) + sizeof(StorageIndex)) + static_cast<double>(n + 1) * sizeof(StorageIndex)) / (1024.0 * 1024.0);
  }

  Eigen::SparseMatrix<double> real_matrix(double s) const {
    Eigen::SparseMatrix<double> a = shared->pattern;  // K's values: (K + s C) + s^2 M, entry by entry
    Eigen::Map<Eigen::VectorXd> v(a.valuePtr(), a.nonZeros());
    v = v + s * shared->c + (s * s) * shared->m;
    return a;
  }
  Eigen::SparseMatrix<std::complex<double>> complex_matrix(std::complex<double> s) const {
    const Shared& sh = *shared;
    // The pattern's arrays copied into storage of the exact size: Eigen's pattern.cast<>()
    // inserts entry by entry into a growing buffer, which held up to twice the matrix while it
    // grew (on a 3-D solid the matrix is a third of the factor's size).
    const Eigen::Index nnz = sh.pattern.nonZeros();
    Eigen::SparseMatrix<std::complex<double>> a(sh.n, sh.n);
    a.resizeNonZeros(nnz);
    std::copy_n(sh.pattern.outerIndexPtr(), sh.n + 1, a.outerIndexPtr());
    std::copy_n(sh.pattern.innerIndexPtr(), nnz, a.innerIndexPtr());
    const std::complex<double> s2 = s * s;
    std::complex<double>* v = a.valuePtr();
    const double* k = sh.pattern.valuePtr();
    for (Eigen::Index i = 0; i < a.nonZeros(); ++i) v[i] = k[i] + s * sh.c[i] + s2 * sh.m[i];
    return a;
  }

  /// A factorisation of a's pattern without numeric factor, from the analysis in proto (made
  /// now when there is none). Engaged only once the analysis succeeded: a failed one (out of
  /// memory) leaves no half-made prototype behind, and the next shift simply analyses again.
  template <class Scalar>
  SparseFactorization<Scalar> fresh(std::optional<SparseFactorization<Scalar>>& proto, FactorizationBackend backend,
                                    bool spd, const Eigen::SparseMatrix<Scalar>& a) const {
    if (!proto || !options.reuse_analysis) {
      proto.reset();
      SparseFactorization<Scalar> f(backend, spd);
      f.set_unsymmetric_strategy(options.umfpack_unsymmetric_strategy);
      f.set_ordering(options.ordering);
      f.set_symmetric(symmetric);  // MUMPS: LDL^T (SYM = 2) of symmetric K, C, M
      f.analyze(a);
      proto.emplace(std::move(f));
    }
    return proto->share_analysis();
  }
  /// The same from an analysis shared with the siblings.
  template <class Scalar>
  SparseFactorization<Scalar> fresh_shared(std::optional<SparseFactorization<Scalar>>& proto, const Eigen::SparseMatrix<Scalar>& a,
                                           FactorizationBackend backend = FactorizationBackend::umfpack) const {
    std::lock_guard<std::mutex> lock(shared->mutex);
    return fresh(proto, backend, false, a);
  }

  /// The record of s or conj(s), or accuracies.size() when there is none.
  std::size_t find_record(std::complex<double> s) const {
    const double radius = options.shift_tolerance * std::abs(s);
    for (std::size_t i = 0; i < accuracies.size(); ++i) {
      const std::complex<double> r = accuracies[i].shift;
      if ((r.imag() == 0) != (s.imag() == 0)) continue;
      if (std::abs(r - s) <= radius || (r.imag() != 0 && std::abs(r - std::conj(s)) <= radius)) return i;
    }
    return accuracies.size();
  }

  /// Records the factor's rcond; throws when it is below min_rcond (numerically singular).
  template <class Scalar>
  void check_factor(Entry& e, const SparseFactorization<Scalar>& f) {
    e.record = find_record(e.s);
    if (e.record == accuracies.size()) accuracies.push_back(ShiftAccuracy{e.s});
    ShiftAccuracy& r = accuracies[e.record];
    r.backend = f.backend();
    r.rcond = f.rcond();
    stats.smallest_rcond = std::min(stats.smallest_rcond, r.rcond);
    if (!(r.rcond >= options.min_rcond))
      throw Error("it is numerically singular: the " + to_string(r.backend) + " rcond estimate " + to_display(r.rcond) +
                  " is below ShiftedSolverOptions.min_rcond = " + to_display(options.min_rcond));
  }

  /// Accounts for a solve at entry e; throws when its backward error exceeds max_backward_error.
  template <class Scalar>
  void check_solve(const Entry& e, const SparseFactorization<Scalar>& f, std::complex<double> s, Eigen::Index columns) {
    ShiftAccuracy& r = accuracies[e.record];
    const double eta = f.last_backward_error();
    ++r.solves;
    r.rhs_columns += columns;
    r.refined_columns += f.last_refined_columns();
    stats.refined_columns += f.last_refined_columns();
    stats.refinement_steps += f.last_refinement_steps();
    if (!(eta <= r.worst_backward_error)) r.worst_backward_error = eta;  // NaN-safe max
    if (!(eta <= stats.worst_backward_error)) stats.worst_backward_error = eta;
    if (!(eta <= options.max_backward_error))
      throw Error("ShiftedSolver: the solve of K + s C + s^2 M at s = " + shift_text(s) +
                  " is inaccurate: backward error ||b - A x||_inf / (||A||_inf ||x||_inf + ||b||_inf) = " + to_display(eta) +
                  " after refinement exceeds ShiftedSolverOptions.max_backward_error = " +
                  to_display(options.max_backward_error) + " (" + to_string(r.backend) + " rcond estimate " +
                  to_display(r.rcond) + ")");
  }

  /// backend = automatic measures UMFPACK against MUMPS (ShiftedSolverOptions.auto_probe_min_size).
  bool probes() const {
    return options.backend == FactorizationBackend::automatic && mumps_available() && n >= options.auto_probe_min_size;
  }

  template <class Scalar>
  static constexpr bool is_real = std::is_same_v<Scalar, double>;
  template <class Scalar>
  std::optional<SparseFactorization<Scalar>>& lu_proto(FactorizationBackend backend) const {
    Shared& sh = *shared;
    if constexpr (is_real<Scalar>) return backend == FactorizationBackend::mumps ? sh.mumps_real_proto : sh.real_lu_proto;
    else return backend == FactorizationBackend::mumps ? sh.mumps_complex_proto : sh.complex_proto;
  }
  template <class Scalar>
  static std::optional<SparseFactorization<Scalar>>& slot(Entry& e) {
    if constexpr (is_real<Scalar>) return e.real;
    else return e.complex;
  }

  /// A numeric LU (or MUMPS LDL^T) of a on `backend`, from the analysis shared with the siblings.
  template <class Scalar>
  SparseFactorization<Scalar> factor_on(FactorizationBackend backend, const Eigen::SparseMatrix<Scalar>& a) {
    auto f = fresh_shared(lu_proto<Scalar>(backend), a, backend);
    f.set_refinement_steps(options.refinement_steps);
    ++stats.factorizations;
    if (backend == FactorizationBackend::mumps && symmetric && !shared->symmetrised) f.factorize(symmetric_part(a));
    else f.factorize(a);
    return f;
  }

  /// (a + a^T) / 2 on a's pattern when that pattern is symmetric, else a: what MUMPS's LDL^T gets
  /// when automatic took MUMPS for memory below the probe's threshold, where K, C, M were kept as
  /// given (symmetric within symmetry_tolerance: the difference is below it) so that UMFPACK's
  /// results stay those of UMFPACK by name.
  template <class Scalar>
  static Eigen::SparseMatrix<Scalar> symmetric_part(const Eigen::SparseMatrix<Scalar>& a) {
    Eigen::SparseMatrix<Scalar> t = a.transpose();
    t.makeCompressed();
    const bool same_pattern = t.nonZeros() == a.nonZeros() &&
                              std::equal(a.outerIndexPtr(), a.outerIndexPtr() + a.outerSize() + 1, t.outerIndexPtr()) &&
                              std::equal(a.innerIndexPtr(), a.innerIndexPtr() + a.nonZeros(), t.innerIndexPtr());
    if (!same_pattern) return a;  // MUMPS's own symmetry check decides
    const Eigen::Map<const Eigen::Matrix<Scalar, Eigen::Dynamic, 1>> av(a.valuePtr(), a.nonZeros());
    Eigen::Map<Eigen::Matrix<Scalar, Eigen::Dynamic, 1>> tv(t.valuePtr(), t.nonZeros());
    tv = Scalar(0.5) * (av + tv);
    return t;
  }

  /// backend = automatic with MUMPS in this build: memory and the probe choose each LU's backend.
  bool chooses_lu() const { return options.backend == FactorizationBackend::automatic && mumps_available(); }

  /// The LU of a shift CHOLMOD does not take: UMFPACK, or what automatic decided for this
  /// family (decided now, when it has not and no sibling is deciding: the estimates, then the
  /// probe on a large matrix), with MUMPS taking over from a UMFPACK that runs out of memory.
  template <class Scalar>
  void factor_lu(Entry& e, const Eigen::SparseMatrix<Scalar>& a) {
    if (!chooses_lu()) {
      slot<Scalar>(e).emplace(factor_on(FactorizationBackend::umfpack, a));
      return;
    }
    Shared& sh = *shared;
    Shared::AutoState& state = is_real<Scalar> ? sh.auto_real : sh.auto_complex;
    std::optional<FactorizationBackend> decided;
    {
      std::unique_lock<std::mutex> lock(sh.mutex);
      sh.auto_decided.wait(lock, [&] { return !state.probing; });
      if (state.choice) decided = state.choice->backend;
      else state.probing = true;  // ours to decide
    }
    if (decided) {
      factor_decided(e, a, *decided);
      return;
    }
    // Releases the claim however the decision ends (now, or by a throw: the family then stays
    // undecided and the next shift decides again), publishing the backend and what to report.
    struct Claim {
      Shared& sh;
      Shared::AutoState& state;
      std::optional<AutoBackendChoice> decided;
      bool report = false;
      bool held = true;
      void release() {
        if (!held) return;
        held = false;
        {
          std::lock_guard<std::mutex> lock(sh.mutex);
          if (decided) {
            state.choice = decided;
            state.reported = report;
          }
          state.probing = false;
        }
        sh.auto_decided.notify_all();
      }
      ~Claim() { release(); }
    } claim{sh, state, std::nullopt};
    AutoBackendChoice c = estimate(a);
    c.shift = e.s;
    if (c.reason == AutoReason::memory_estimate) {
      claim.report = true;
    } else if (probes()) {  // UMFPACK fits: the probe measures (and keeps its factor in e)
      claim.decided = probe(e, a, c);
      claim.report = true;
      return;
    }
    claim.decided = c;
    claim.release();  // the siblings go on while this one factorises
    factor_decided(e, a, c.backend);
  }

  /// What memory says before the first LU of an arithmetic (ShiftedSolverOptions.backend,
  /// automatic): UMFPACK (reason probe: nothing decided by memory) when its analysis' estimate
  /// fits factorization_memory_mb and its workspace cannot overflow, else MUMPS when its own
  /// estimate fits or is the smaller (reason memory_estimate). The analyses stay for the
  /// factorisations that follow.
  template <class Scalar>
  AutoBackendChoice estimate(const Eigen::SparseMatrix<Scalar>& a) {
    AutoBackendChoice c;
    c.complex_shifts = !is_real<Scalar>;
    c.backend = FactorizationBackend::umfpack;
    c.memory_limit_mb = options.factorization_memory_mb > 0 ? options.factorization_memory_mb : default_factorization_memory_mb();
    const auto estimate_of = [&](FactorizationBackend backend, double& mb, bool& overflow, std::string& error) {
      try {
        const auto f = fresh_shared(lu_proto<Scalar>(backend), a, backend);
        mb = f.estimated_peak_megabytes();
        overflow = f.index_overflow_possible();
        return true;
      } catch (const detail::OutOfMemoryError& x) {
        error = to_string(backend) + " analysis: " + x.what();
        return false;
      }
    };
    bool unused = false;
    std::string lu_error, mumps_error;
    const bool lu_analysed = estimate_of(FactorizationBackend::umfpack, c.umfpack_estimate_mb, c.umfpack_index_overflow, lu_error);
    if (lu_analysed && !c.umfpack_index_overflow && fits(c.umfpack_estimate_mb, c.memory_limit_mb)) return c;
    if (!estimate_of(FactorizationBackend::mumps, c.mumps_estimate_mb, unused, mumps_error)) {
      if (!lu_analysed) throw Error(lu_error + "; " + mumps_error);
      c.failure = mumps_error;
      return c;  // UMFPACK it is, the fallback after it being gone too
    }
    const bool take_mumps = !lu_analysed || c.umfpack_index_overflow || fits(c.mumps_estimate_mb, c.memory_limit_mb) ||
                            c.mumps_estimate_mb < c.umfpack_estimate_mb;
    if (!take_mumps) return c;  // neither fits and UMFPACK's is the smaller: try it (MUMPS after it if it fails)
    c.backend = FactorizationBackend::mumps;
    c.reason = AutoReason::memory_estimate;
    c.failure = lu_error;
    return c;
  }

  /// e's LU on the family's backend; a UMFPACK factorisation that runs out of memory hands the
  /// family to MUMPS (reported as reason out_of_memory) and is redone there.
  template <class Scalar>
  void factor_decided(Entry& e, const Eigen::SparseMatrix<Scalar>& a, FactorizationBackend backend) {
    if (backend == FactorizationBackend::mumps) {
      slot<Scalar>(e).emplace(factor_on(FactorizationBackend::mumps, a));
      return;
    }
    try {
      slot<Scalar>(e).emplace(factor_on(FactorizationBackend::umfpack, a));
      return;
    } catch (const detail::OutOfMemoryError& x) {
      Shared& sh = *shared;
      Shared::AutoState& state = is_real<Scalar> ? sh.auto_real : sh.auto_complex;
      std::lock_guard<std::mutex> lock(sh.mutex);
      if (!state.choice || state.choice->backend != FactorizationBackend::mumps) {
        AutoBackendChoice c = state.choice.value_or(AutoBackendChoice{});  // keeps the estimates
        c.complex_shifts = !is_real<Scalar>;
        c.shift = e.s;
        c.reason = AutoReason::out_of_memory;
        c.backend = FactorizationBackend::mumps;
        c.failure = std::string("umfpack: ") + x.what();
        state.choice = c;
        state.reported = true;
      }
    }
    slot<Scalar>(e).emplace(factor_on(FactorizationBackend::mumps, a));
  }

  /// Factorises a with UMFPACK and with MUMPS, keeps the chosen factor in e (the other is
  /// dropped) and returns the decision (ShiftedSolverOptions.backend, automatic).
  template <class Scalar>
  AutoBackendChoice probe(Entry& e, const Eigen::SparseMatrix<Scalar>& a, AutoBackendChoice c) {
    constexpr double nan = std::numeric_limits<double>::quiet_NaN();
    c.reason = AutoReason::probe;
    c.complex_shifts = !is_real<Scalar>;
    c.shift = e.s;
    ++stats.auto_probes;
    std::optional<SparseFactorization<Scalar>> lu, mumps;
    std::string lu_error, mumps_error;
    const auto measure = [&](FactorizationBackend backend, std::optional<SparseFactorization<Scalar>>& f, double& seconds,
                             double& cpu, double& mb, std::string& error) {
      try {
        auto g = fresh_shared(lu_proto<Scalar>(backend), a, backend);  // the one-time analysis is not timed
        if (backend == FactorizationBackend::mumps) c.mumps_estimate_mb = g.estimated_peak_megabytes();
        g.set_refinement_steps(options.refinement_steps);
        ++stats.factorizations;
        const auto t0 = Clock::now();
        const double c0 = process_cpu_seconds();
        g.factorize(a);
        cpu = process_cpu_seconds() - c0;
        seconds = seconds_since(t0);
        mb = g.factor_megabytes();
        stats.largest_factor_mb = std::max(stats.largest_factor_mb, mb);
        f.emplace(std::move(g));
      } catch (const Error& x) {
        seconds = cpu = nan;
        error = to_string(backend) + ": " + x.what();
      }
    };
    measure(FactorizationBackend::umfpack, lu, c.umfpack_seconds, c.umfpack_cpu_seconds, c.umfpack_mb, lu_error);
    measure(FactorizationBackend::mumps, mumps, c.mumps_seconds, c.mumps_cpu_seconds, c.mumps_mb, mumps_error);
    if (!lu && !mumps) throw Error(lu_error + "; " + mumps_error);
    if (lu && mumps) {
      // One rank: CPU time, which other processes on the machine inflate far less than wall
      // time (at a load of 3.5 on 2 cores one run's wall times of the 101,406-DOF plate came out
      // equal, 2.30 / 2.31 s, where quieter runs gave 2.0 / 1.5). Several ranks: wall time (the
      // other ranks' CPU is not seen here).
      c.by_cpu_time = factorization_ranks() == 1;
      // MUMPS's factorisations take turns: auto_concurrency of them cost that many times one.
      const double turns = options.auto_concurrency;
      const bool mumps_faster = c.by_cpu_time ? turns * c.mumps_cpu_seconds < c.umfpack_cpu_seconds
                                              : turns * c.mumps_seconds < c.umfpack_seconds;
      const double faster_mb = mumps_faster ? c.mumps_mb : c.umfpack_mb, other_mb = mumps_faster ? c.umfpack_mb : c.mumps_mb;
      // The budget caches none of the faster's factors but one of the other's: the faster would
      // be factorised again at every return to a shift.
      c.by_memory = faster_mb > options.memory_budget_mb && other_mb <= options.memory_budget_mb;
      const bool take_mumps = c.by_memory ? !mumps_faster : mumps_faster;
      c.backend = take_mumps ? FactorizationBackend::mumps : FactorizationBackend::umfpack;
    } else {
      c.backend = mumps ? FactorizationBackend::mumps : FactorizationBackend::umfpack;
      c.failure = mumps ? lu_error : mumps_error;
    }
    slot<Scalar>(e) = std::move(c.backend == FactorizationBackend::mumps ? mumps : lu);
    return c;
  }

  /// The new factor's size, working memory and nonzeros into e and its record; then check_factor.
  template <class Scalar>
  void record_factor(Entry& e, const SparseFactorization<Scalar>& f) {
    e.mb = f.factor_megabytes();
    e.peak_mb = f.peak_megabytes() + matrix_megabytes<Scalar>();
    check_factor(e, f);  // finds or makes the record first
    accuracies[e.record].factor_nonzeros = f.factor_nonzeros();
  }

  Entry make_entry(std::complex<double> s) {
    Entry e{s, std::nullopt, std::nullopt, 0, 0};
    const auto t0 = Clock::now();
    try {
      if (options.backend == FactorizationBackend::mumps) {
        // Every shift on MUMPS: LDL^T for symmetric K, C, M (fresh() sets it), LU otherwise.
        if (s.imag() == 0) {
          e.real.emplace(factor_on(FactorizationBackend::mumps, real_matrix(s.real())));
          record_factor(e, *e.real);
        } else {
          e.complex.emplace(factor_on(FactorizationBackend::mumps, complex_matrix(s)));
          record_factor(e, *e.complex);
        }
      } else if (s.imag() == 0) {
        const Eigen::SparseMatrix<double> a = real_matrix(s.real());
        const bool try_cholmod = options.backend == FactorizationBackend::cholmod ||
                                 (options.backend == FactorizationBackend::automatic && symmetric);
        if (try_cholmod) {
          if (options.backend == FactorizationBackend::cholmod && !symmetric)
            throw Error("ShiftedSolverOptions.backend", "cholmod", "symmetric K, C and M (CHOLMOD needs an SPD matrix)");
          try {
            auto f = fresh(cholmod_proto, FactorizationBackend::cholmod, true, a);
            f.set_refinement_steps(options.refinement_steps);
            ++stats.factorizations;
            f.factorize(a);
            e.real.emplace(std::move(f));
            ++stats.cholmod_factors;
          } catch (const detail::NotPositiveDefiniteError&) {
            if (options.backend == FactorizationBackend::cholmod) throw;
            ++stats.cholmod_fallbacks;
          }
        }
        if (!e.real) factor_lu(e, a);
        record_factor(e, *e.real);
      } else {
        factor_lu(e, complex_matrix(s));
        record_factor(e, *e.complex);
      }
    } catch (const Error& error) {
      stats.factor_seconds += seconds_since(t0);
      throw Error("ShiftedSolver: K + s C + s^2 M at s = " + shift_text(s) + " cannot be factorised: " + error.what());
    }
    const double seconds = seconds_since(t0);
    stats.factor_seconds += seconds;
    accuracies[e.record].factor_seconds = seconds;
    return e;
  }

  /// The cached entry that serves s (its own, or a complex factor at conj(s)), or cache.end();
  /// `conjugate` tells whether it holds conj(s).
  std::list<Entry>::iterator find(std::complex<double> s, bool& conjugate) {
    conjugate = false;
    const double radius = options.shift_tolerance * std::abs(s);
    for (auto it = cache.begin(); it != cache.end(); ++it) {
      if ((it->s.imag() == 0) != (s.imag() == 0)) continue;  // real factors serve real shifts only
      const bool same = std::abs(it->s - s) <= radius;
      // A complex factor also serves the conjugate shift.
      if (same || (options.conjugate_reuse && it->s.imag() != 0 && std::abs(it->s - std::conj(s)) <= radius)) {
        conjugate = !same;
        return it;
      }
    }
    return cache.end();
  }

  /// The cached entry for s or conj(s) (moved to the front), factorising when neither is cached.
  /// `conjugate` tells whether the entry holds conj(s).
  Entry& lookup(std::complex<double> s, bool& conjugate, bool count) {
    if (!std::isfinite(s.real()) || !std::isfinite(s.imag()))
      throw Error("ShiftedSolver: shift s", shift_text(s), "a finite number");
    if (const auto it = find(s, conjugate); it != cache.end()) {
      if (count) ++(conjugate ? stats.conjugate_hits : stats.cache_hits);
      cache.splice(cache.begin(), cache, it);
      return cache.front();
    }
    // Make room first, estimating the new factor by the last one of its arithmetic, so the
    // peak stays near the budget; then trim again with its actual size.
    double& last_mb = s.imag() == 0 ? last_real_mb : last_complex_mb;
    evict_until(options.memory_budget_mb - last_mb, 0);
    cache.push_front(make_entry(s));
    last_mb = cache.front().mb;
    stats.cached_mb += last_mb;
    stats.largest_factor_mb = std::max(stats.largest_factor_mb, last_mb);
    stats.largest_factorization_peak_mb = std::max(stats.largest_factorization_peak_mb, cache.front().peak_mb);
    evict_until(options.memory_budget_mb, 1);
    return cache.front();
  }

  /// Drops least recently used factors until at most `mb` are cached or `keep` factors remain.
  void evict_until(double mb, std::size_t keep) {
    while (stats.cached_mb > mb && cache.size() > keep) {
      stats.cached_mb -= cache.back().mb;
      cache.pop_back();
      ++stats.evictions;
    }
    if (cache.empty()) stats.cached_mb = 0;  // no rounding residue
  }

  void check_rhs(Eigen::Index rows) const {
    if (rows != n)
      throw Error("ShiftedSolver::solve: rhs.rows()", std::to_string(rows), "the system size " + std::to_string(n));
  }
};

ShiftedSolver::ShiftedSolver(Eigen::SparseMatrix<double> K, Eigen::SparseMatrix<double> C,
                             Eigen::SparseMatrix<double> M, ShiftedSolverOptions options)
    : impl_(std::make_unique<Impl>()) {
  options.validate();
  const Eigen::Index n = K.rows();
  if (n == 0 || K.cols() != n)
    throw Error("ShiftedSolver: K size", std::to_string(K.rows()) + "x" + std::to_string(K.cols()),
                "a square matrix of size >= 1");
  const auto check = [n](const Eigen::SparseMatrix<double>& a, const char* name) {
    if (!(a.rows() == 0 && a.cols() == 0) && !(a.rows() == n && a.cols() == n))
      throw Error(std::string("ShiftedSolver: ") + name + " size", std::to_string(a.rows()) + "x" + std::to_string(a.cols()),
                  "0x0 (zero) or the size of K, " + std::to_string(n) + "x" + std::to_string(n));
  };
  check(C, "C");
  check(M, "M");
  require_finite(K, "ShiftedSolver: K");
  require_finite(C, "ShiftedSolver: C");
  require_finite(M, "ShiftedSolver: M");
  if (C.rows() == 0) C.resize(n, n);
  if (M.rows() == 0) M.resize(n, n);

  Impl& d = *impl_;
  d.options = options;
  d.n = n;
  d.shared = std::make_shared<Shared>();
  Shared& sh = *d.shared;
  sh.n = n;
  sh.symmetric = is_symmetric(K) && is_symmetric(C) && is_symmetric(M);
  d.symmetric = sh.symmetric;
  if (sh.symmetric && (options.backend == FactorizationBackend::mumps || d.probes())) {
    sh.symmetrised = true;
    // MUMPS's LDL^T reads one triangle and checks the other equals it: hand it the symmetric
    // parts (within symmetry_tolerance of K, C, M), exactly symmetric at every shift, where
    // the check on K + s C + s^2 M alone could fail near an eigenvalue (the sum cancels, the
    // asymmetry does not).
    const auto symmetric_part = [](Eigen::SparseMatrix<double>& a) {
      const Eigen::SparseMatrix<double> t = a.transpose();
      a = 0.5 * (a + t);
    };
    symmetric_part(K);
    symmetric_part(C);
    symmetric_part(M);
  }
  // The union pattern, with the diagonal always present (a shift may fill it).
  Eigen::SparseMatrix<double> ones(n, n);
  ones.setIdentity();
  // Stored zeros are left out: an assembled K often keeps whole element blocks, zeros
  // included (the linear von Karman plate stores its zero membrane-bending coupling: half of
  // its entries), and a factorisation would treat them as nonzeros — more fill, a coupled
  // graph for the ordering, and 1.5-2x the factorisation time (bench_shifted_factor).
  const auto structure = [](const Eigen::SparseMatrix<double>& stored) {
    Eigen::SparseMatrix<double> a = stored.pruned(0.0, 0.0);  // exact zeros only
    for (Eigen::Index j = 0; j < a.outerSize(); ++j)
      for (Eigen::SparseMatrix<double>::InnerIterator it(a, j); it; ++it) it.valueRef() = 1.0;
    return a;
  };
  const Eigen::SparseMatrix<double> u = structure(K) + structure(C) + structure(M) + ones;
  const auto on_union = [&u](const Eigen::SparseMatrix<double>& a) {
    Eigen::SparseMatrix<double> b = a.pruned(0.0, 0.0) + 0.0 * u;  // the sum keeps every structural entry of u (and no other)
    b.makeCompressed();
    return Eigen::VectorXd(Eigen::Map<const Eigen::VectorXd>(b.valuePtr(), b.nonZeros()));
  };
  sh.pattern = u;
  sh.pattern.makeCompressed();
  Eigen::Map<Eigen::VectorXd>(sh.pattern.valuePtr(), sh.pattern.nonZeros()) = on_union(K);
  sh.c = on_union(C);
  sh.m = on_union(M);
}

ShiftedSolver ShiftedSolver::sibling() const {
  ShiftedSolver out;
  out.impl_ = std::make_unique<Impl>();
  out.impl_->options = impl_->options;
  out.impl_->shared = impl_->shared;
  out.impl_->n = impl_->n;
  out.impl_->symmetric = impl_->symmetric;
  return out;
}

ShiftedSolver::~ShiftedSolver() = default;
ShiftedSolver::ShiftedSolver(ShiftedSolver&&) noexcept = default;
ShiftedSolver& ShiftedSolver::operator=(ShiftedSolver&&) noexcept = default;

Eigen::MatrixXcd ShiftedSolver::solve(std::complex<double> s, const Eigen::Ref<const Eigen::MatrixXcd>& rhs) {
  Impl& d = *impl_;
  d.check_rhs(rhs.rows());
  bool conjugate = false;
  Impl::Entry& e = d.lookup(s, conjugate, true);
  const auto t0 = Clock::now();
  Eigen::MatrixXcd x(d.n, rhs.cols());
  if (e.real) {
    // Real factor (s real): solve the real and imaginary parts together.
    Eigen::MatrixXd b(d.n, 2 * rhs.cols());
    b << rhs.real(), rhs.imag();
    const Eigen::MatrixXd y = e.real->solve(b);
    x.real() = y.leftCols(rhs.cols());
    x.imag() = y.rightCols(rhs.cols());
  } else if (conjugate) {
    x = e.complex->solve(rhs.conjugate()).conjugate();  // x(conj s, b) = conj(x(s, conj b))
  } else {
    x = e.complex->solve(rhs);
  }
  ++d.stats.solves;
  d.stats.rhs_columns += rhs.cols();
  d.stats.solve_seconds += seconds_since(t0);
  if (e.real) d.check_solve(e, *e.real, s, rhs.cols());
  else d.check_solve(e, *e.complex, s, rhs.cols());
  return x;
}

Eigen::MatrixXd ShiftedSolver::solve(double s, const Eigen::Ref<const Eigen::MatrixXd>& rhs) {
  Impl& d = *impl_;
  d.check_rhs(rhs.rows());
  bool conjugate = false;
  Impl::Entry& e = d.lookup(s, conjugate, true);
  const auto t0 = Clock::now();
  Eigen::MatrixXd x = e.real->solve(rhs);
  ++d.stats.solves;
  d.stats.rhs_columns += rhs.cols();
  d.stats.solve_seconds += seconds_since(t0);
  d.check_solve(e, *e.real, s, rhs.cols());
  return x;
}

void ShiftedSolver::factor(std::complex<double> s) {
  bool conjugate = false;
  impl_->lookup(s, conjugate, false);
}

void ShiftedSolver::clear() {
  impl_->cache.clear();
  impl_->stats.cached_mb = 0;
}

void ShiftedSolver::release(std::complex<double> s) {
  Impl& d = *impl_;
  bool conjugate = false;
  const auto it = d.find(s, conjugate);
  if (it == d.cache.end()) return;
  d.stats.cached_mb -= it->mb;
  d.cache.erase(it);
  if (d.cache.empty()) d.stats.cached_mb = 0;  // no rounding residue
}

Eigen::Index ShiftedSolver::size() const { return impl_->n; }
const ShiftedSolverStats& ShiftedSolver::stats() const { return impl_->stats; }

ShiftedSolverStats& ShiftedSolverStats::operator+=(const ShiftedSolverStats& o) {
  for_each_work_field(*this, o, [](auto& mine, const auto& theirs) { mine += theirs; });
  cached_mb += o.cached_mb;
  worst_backward_error = std::max(worst_backward_error, o.worst_backward_error);
  smallest_rcond = std::min(smallest_rcond, o.smallest_rcond);
  largest_factor_mb = std::max(largest_factor_mb, o.largest_factor_mb);
  largest_factorization_peak_mb = std::max(largest_factorization_peak_mb, o.largest_factorization_peak_mb);
  return *this;
}

ShiftedSolverStats ShiftedSolverStats::since(const ShiftedSolverStats& before) const {
  ShiftedSolverStats d = *this;
  for_each_work_field(d, before, [](auto& now, const auto& then) { now -= then; });
  return d;
}

const ShiftAccuracy* ShiftedSolver::accuracy(std::complex<double> s) const {
  const std::size_t i = impl_->find_record(s);
  return i < impl_->accuracies.size() ? &impl_->accuracies[i] : nullptr;
}

const std::vector<ShiftAccuracy>& ShiftedSolver::accuracies() const { return impl_->accuracies; }

std::optional<AutoBackendChoice> ShiftedSolver::auto_choice(bool complex_shifts) const {
  Shared& sh = *impl_->shared;
  std::lock_guard<std::mutex> lock(sh.mutex);
  const Shared::AutoState& state = complex_shifts ? sh.auto_complex : sh.auto_real;
  return state.reported ? state.choice : std::nullopt;
}

}  // namespace ssmkit
