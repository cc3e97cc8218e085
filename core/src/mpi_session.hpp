// MPI for the MUMPS backend (core/src only). MUMPS is an MPI library even on one process.
//  - In a process of its own the first MUMPS object initialises MPI (MPI_Init_thread,
//    MPI_THREAD_SERIALIZED) unless the program did already: a world of one rank.
//  - Under mpirun -np P (P > 1) the program calls serve_worker_ranks() (mpi_ranks.hpp) first:
//    MPI is initialised there on every rank, rank 0 returns to drive, ranks 1..P-1 run the
//    worker loop (mumps_ranks.cpp). Every MUMPS call of the driver is preceded by a command to
//    the workers (WorkerMessage: create, call with the host's ICNTL/CNTL, destroy), so that all
//    ranks enter each collective MUMPS call of the same instance in the same order. The matrix,
//    right-hand sides and solutions stay centralised on rank 0 (ICNTL(5) = ICNTL(18) = 0,
//    ICNTL(20) = ICNTL(21) = 0): the workers hold only their part of the factors.
//  - MPI_Finalize runs at exit when ssmkit initialised MPI, after the driver told the workers to
//    quit. Every MUMPS call (and its command) holds mumps_call_mutex(): MPI is SERIALIZED and
//    MUMPS's instances share Fortran module state, so siblings on several threads take turns.
#pragma once

#include <mutex>
#include <vector>

namespace ssmkit::detail {

struct MpiWorld {
  int fortran_comm = 0;  ///< MPI_Comm_c2f(MPI_COMM_WORLD), for MUMPS's comm_fortran
  int rank = 0, size = 1;
};

/// MPI_COMM_WORLD, initialising MPI on first use. Throws ssmkit::Error when MPI cannot be
/// initialised, was finalised already, or gives fewer thread guarantees than SERIALIZED, and
/// when the world has more than one rank but its ranks 1..P-1 do not serve (the program did not
/// call serve_worker_ranks() first).
const MpiWorld& mpi_world();

/// True once MPI_Finalize ran: MUMPS objects destroyed after it skip their JOB = -2 (the process
/// is ending; MUMPS cannot be called any more).
bool mpi_finalized();

/// Held by every MUMPS call and its command to the workers.
std::mutex& mumps_call_mutex();

/// What the driver tells the workers before each MUMPS call (a fixed-size message).
enum class WorkerCommand : int { create = 1, call = 2, destroy = 3, usage = 4, quit = 5 };
struct WorkerMessage {
  WorkerCommand command = WorkerCommand::quit;
  int handle = 0;     ///< the instance (driver-chosen, unique in the process)
  int is_complex = 0; ///< zmumps (1) or dmumps (0)
  int sym = 0;        ///< SYM of create
  int job = 0;        ///< JOB of call
  int icntl[60] = {};
  double cntl[15] = {};
};

/// Driver: sends `message` to ranks 1..P-1 (nothing on one rank). The caller holds
/// mumps_call_mutex() and makes the matching MUMPS call right after.
void tell_workers(const WorkerMessage& message);

/// A new handle for a MUMPS instance of the driver.
int next_instance_handle();

/// (peak RSS MB, process CPU s) of every rank, flattened, rank 0 first (one pair on one rank).
std::vector<double> usage_of_ranks();


/// Ranks 1..P-1: serve the driver's commands until it says quit (then MPI_Finalize); returns
/// the exit status.
int run_worker_loop();

/// A worker's side of create / call / destroy (mumps_factorization.cpp: its MUMPS instances).
void execute_on_worker(const WorkerMessage& message);
/// Drops a worker's remaining instances without calling MUMPS (at quit).
void release_worker_instances();

/// Called by serve_worker_ranks(): MPI initialised now, on every rank; marks the world as served.
const MpiWorld& start_served_world();

}  // namespace ssmkit::detail
