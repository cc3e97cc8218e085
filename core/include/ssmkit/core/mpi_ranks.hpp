// MUMPS factorisations over several MPI ranks, for factors that outgrow one machine's memory
// (docs/ARCHITECTURE.md, Shifted solves).
// A program is the same in one process and under `mpirun -np P`: its main() calls
// serve_worker_ranks() first. In one process (no launcher) that does nothing and MUMPS runs on
// one rank. Under mpirun with P > 1 it initialises MPI on every rank; rank 0 returns and runs
// the program (SSM, eigen solver, CLI: the driver), ranks 1..P-1 stay inside and serve every
// MUMPS analysis, factorisation, solve and release of the driver until the driver's process
// ends, then return its exit status. The matrices, right-hand sides and solutions stay on
// rank 0 (MUMPS's centralised input); the factors are distributed, each rank holding its part.
// Whatever ends the driver ends the workers: a normal exit (an error the program caught
// included) tells them to quit, an uncaught exception calls MPI_Abort, a crash ends the job
// through mpirun.
#pragma once

#include <optional>
#include <vector>

namespace ssmkit {

/// First thing in main(): std::nullopt on the driver (rank 0, or a process of its own: go on),
/// the exit status on ranks 1..P-1 after the driver quit (return it from main). Throws
/// ssmkit::Error on every rank when launched with P > 1 ranks by a build without MUMPS. Under
/// P > 1 ranks it first gives each rank cores / (ranks on this machine) OpenBLAS threads
/// (set_blas_threads, blas.hpp) unless OPENBLAS_NUM_THREADS or OMP_NUM_THREADS is set.
std::optional<int> serve_worker_ranks();

/// Ranks each MUMPS factorisation spans: 1 in a process of its own, P on the driver of a
/// served mpirun -np P.
int factorization_ranks();

/// P when the process was started by an MPI launcher (mpirun / mpiexec of Open MPI, MPICH,
/// MVAPICH: from their environment variables), 1 otherwise. Needs no MPI.
int launcher_world_size();

/// What one rank's process has used so far.
struct RankUsage {
  double peak_rss_mb = 0;  ///< resident peak (VmHWM), MB
  double cpu_seconds = 0;  ///< CPU time of the whole process (MPI's busy waits inside MUMPS included)
};

/// Every rank's usage, rank 0 first (one entry in a process of its own); on a served world the
/// workers are asked (call it from the driver only).
std::vector<RankUsage> usage_per_rank();

}  // namespace ssmkit
