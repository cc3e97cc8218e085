// Lanes: the threads one stage runs its independent tasks on (the distinct shifts of one SSM
// order, each factorised and solved by a sibling ShiftedSolver of its own). One rule decides how
// many (plan_lanes) and one loop runs them (run_on_lanes). The tasks must be independent (each
// writes only its own output): then what they compute does not depend on the lane count, and
// neither does the error a failing stage throws (the lowest task's, whatever the timing).
#pragma once

#include <cstddef>
#include <functional>
#include <vector>

namespace ssmkit {

/// What bounds the lanes of a stage besides its tasks.
struct LaneLimits {
  int threads = 0;                  ///< requested lanes, >= 0; 0: the hardware's threads
  bool serialised_backend = false;  ///< the solver's calls take turns process-wide (MUMPS): one lane
  bool concurrent_blas = true;      ///< the BLAS may be called from several threads at once (blas_info())
  double memory_mb = 0;             ///< MB left for what the lanes hold (used when lane_mb > 0)
  double lane_mb = 0;               ///< MB one lane holds (e.g. its largest factor so far); 0: unknown, no memory bound
};

struct LanePlan {
  enum class Limit { none, backend, blas, memory };
  int lanes = 1;                ///< >= 1
  int wanted = 1;               ///< the requested threads capped at the tasks, before the other limits
  Limit limit = Limit::none;    ///< what cut `wanted` down to `lanes` (none: lanes = wanted)
};

/// lanes = threads (0: std::thread::hardware_concurrency(), at least 1), at most `tasks`, then 1
/// for a serialised backend or a BLAS unsafe for concurrent calls, else at most
/// max(1, floor(memory_mb / lane_mb)) when lane_mb > 0.
LanePlan plan_lanes(int tasks, const LaneLimits& limits);

/// Calls work(i, lane) for i = 0..count-1 on `lanes` threads (this one included), each lane
/// taking the next i; the i marked in `serial_first` (count entries, or empty) run before, one
/// after the other on lane 0. While several lanes run, OpenBLAS's own threads are set to one
/// (SingleThreadedBlas: each lane one core). When calls throw, the others stop taking work and
/// the exception of the lowest i is rethrown.
void run_on_lanes(int lanes, std::size_t count, const std::vector<bool>& serial_first,
                  const std::function<void(std::size_t, int)>& work);

}  // namespace ssmkit
