// The process's MPI for MUMPS: initialised lazily (one rank) or by serve_worker_ranks() (P ranks),
// finalised at exit after the workers were told to quit (mpi_session.hpp).
#ifdef SSMKIT_HAVE_MUMPS
#include "mpi_session.hpp"

#include <ssmkit/core/error.hpp>
#include <ssmkit/core/process_usage.hpp>

#include <mpi.h>

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <ctime>
#include <exception>
#include <string>

#if defined(__SANITIZE_ADDRESS__)
#include <sanitizer/lsan_interface.h>
#endif

namespace ssmkit::detail {
namespace {

/// Open MPI 4.1 does not free what MPI_Init_thread and MPI_Finalize allocate (component tables,
/// argv copies, hwloc bitmaps, its PMIx client's strings). Under the sanitizers (`./ssmkit test
/// --sanitize`) LeakSanitizer ignores what this thread allocates for as long as one of these
/// lives, which is what a suppression of those two functions would ignore. A suppression would
/// need the whole allocation stack (most of it is allocated in components that MPI_Finalize
/// dlcloses, whose frames are "<unknown module>"), and recording whole stacks
/// (fast_unwind_on_malloc=0) made every sanitized test 13x slower. What MUMPS and ssmkit
/// allocate between the two calls is still checked.
struct OpenMpiOwnAllocations {
#if defined(__SANITIZE_ADDRESS__)
  OpenMpiOwnAllocations() { __lsan_disable(); }
  ~OpenMpiOwnAllocations() { __lsan_enable(); }
#else
  OpenMpiOwnAllocations() = default;
#endif
  OpenMpiOwnAllocations(const OpenMpiOwnAllocations&) = delete;
  OpenMpiOwnAllocations& operator=(const OpenMpiOwnAllocations&) = delete;
};

int finalize_mpi() {
  [[maybe_unused]] const OpenMpiOwnAllocations unfreed;
  return MPI_Finalize();
}

bool initialised_here = false;
bool served = false;                 // ranks 1..P-1 run the worker loop
MPI_Comm commands = MPI_COMM_NULL;   // a duplicate of MPI_COMM_WORLD: commands never meet MUMPS's messages
constexpr int command_tag = 7011, usage_tag = 7012;

bool exit_handler_registered = false;

/// At exit: the driver tells the workers to quit (also when the program initialised MPI itself:
/// they would wait forever) and frees the command communicator as they do (MPI_Comm_free is
/// collective), then MPI_Finalize if ssmkit initialised MPI.
void finalize_at_exit() {
  int finalized = 0;
  MPI_Finalized(&finalized);
  if (finalized) return;
  {
    std::lock_guard<std::mutex> lock(mumps_call_mutex());
    int rank = 0;
    MPI_Comm_rank(MPI_COMM_WORLD, &rank);
    if (served && rank == 0) tell_workers(WorkerMessage{});  // quit
    if (commands != MPI_COMM_NULL) MPI_Comm_free(&commands);
  }
  if (initialised_here) finalize_mpi();
}

void register_exit_handler() {
  if (exit_handler_registered) return;
  mumps_call_mutex();  // constructed before the handler is registered: destroyed after it ran
  std::atexit(finalize_at_exit);
  exit_handler_registered = true;
}

MpiWorld initialise() {
  int initialized = 0, finalized = 0;
  MPI_Initialized(&initialized);
  MPI_Finalized(&finalized);
  if (finalized) throw Error("MUMPS backend: MPI was finalised already; MUMPS cannot run after MPI_Finalize");
  if (!initialized) {
    int provided = MPI_THREAD_SINGLE;
    int status = MPI_SUCCESS;
    {
      [[maybe_unused]] const OpenMpiOwnAllocations unfreed;
      status = MPI_Init_thread(nullptr, nullptr, MPI_THREAD_SERIALIZED, &provided);
    }
    if (status != MPI_SUCCESS)
      throw Error("MUMPS backend: MPI_Init_thread failed (is the MPI runtime, e.g. Debian's openmpi-bin, installed?)");
    initialised_here = true;
    register_exit_handler();
  }
  int provided = MPI_THREAD_SINGLE;
  MPI_Query_thread(&provided);
  if (provided < MPI_THREAD_SERIALIZED)
    throw Error("MUMPS backend: MPI thread support", std::to_string(provided),
                "MPI_THREAD_SERIALIZED (" + std::to_string(MPI_THREAD_SERIALIZED) +
                    ") or more: ssmkit calls MUMPS from whichever thread factorises (one call at a time)");
  MpiWorld w;
  w.fortran_comm = static_cast<int>(MPI_Comm_c2f(MPI_COMM_WORLD));
  MPI_Comm_rank(MPI_COMM_WORLD, &w.rank);
  MPI_Comm_size(MPI_COMM_WORLD, &w.size);
  return w;
}

std::mutex& world_mutex() {
  static std::mutex m;
  return m;
}
bool world_done = false;
MpiWorld world;

}  // namespace

const MpiWorld& start_served_world() {
  std::lock_guard<std::mutex> lock(world_mutex());
  if (!world_done) {
    world = initialise();
    world_done = true;
  }
  if (commands == MPI_COMM_NULL) MPI_Comm_dup(MPI_COMM_WORLD, &commands);  // collective: every rank is here
  served = true;
  register_exit_handler();
  if (world.rank == 0)
    // An exception nobody caught on the driver ends every rank (the workers would wait forever).
    std::set_terminate([] {
      std::fputs("ssmkit: terminate on MPI rank 0: aborting every rank\n", stderr);
      MPI_Abort(MPI_COMM_WORLD, 134);
      std::abort();
    });
  return world;
}

const MpiWorld& mpi_world() {
  std::lock_guard<std::mutex> lock(world_mutex());
  if (!world_done) {
    world = initialise();  // a throw leaves world_done false: the next call tries again and says why again
    world_done = true;
  }
  if (world.size != 1 && !served)
    throw Error("MUMPS backend: MPI_COMM_WORLD size", std::to_string(world.size),
                "1 rank, or ranks 1.." + std::to_string(world.size - 1) +
                    " serving the factorisations: a program run under mpirun must call ssmkit::serve_worker_ranks() "
                    "first in main() (mpi_ranks.hpp)");
  if (world.size != 1 && world.rank != 0)
    throw Error("MUMPS backend: MPI rank", std::to_string(world.rank), "0: ranks 1.." + std::to_string(world.size - 1) +
                                                                            " serve the factorisations and drive none");
  return world;
}

bool mpi_finalized() {
  int finalized = 0;
  MPI_Finalized(&finalized);
  return finalized != 0;
}

std::mutex& mumps_call_mutex() {
  static std::mutex m;
  return m;
}

void tell_workers(const WorkerMessage& message) {
  if (!served || world.size == 1) return;
  for (int r = 1; r < world.size; ++r)
    MPI_Send(&message, static_cast<int>(sizeof message), MPI_BYTE, r, command_tag, commands);
}

int next_instance_handle() {
  static int next = 0;
  return ++next;  // under mumps_call_mutex (MumpsInstance's constructor)
}

std::vector<double> usage_of_ranks() {
  std::vector<double> out{peak_rss_mb(), process_cpu_seconds()};
  int initialized = 0;
  MPI_Initialized(&initialized);
  if (!initialized || mpi_finalized() || !served || world.size == 1 || world.rank != 0) return out;
  std::lock_guard<std::mutex> lock(mumps_call_mutex());
  WorkerMessage m;
  m.command = WorkerCommand::usage;
  tell_workers(m);
  for (int r = 1; r < world.size; ++r) {
    double usage[2] = {0, 0};
    MPI_Recv(usage, 2, MPI_DOUBLE, r, usage_tag, commands, MPI_STATUS_IGNORE);
    out.insert(out.end(), usage, usage + 2);
  }
  return out;
}

namespace {

/// Waits for the next command without spinning a core: a worker idles for as long as the driver
/// works alone (spectrum, compositions), and on a shared machine a spinning rank would halve it.
WorkerMessage receive_command() {
  WorkerMessage m;
  MPI_Request request = MPI_REQUEST_NULL;
  MPI_Irecv(&m, static_cast<int>(sizeof m), MPI_BYTE, 0, command_tag, commands, &request);
  int done = 0;
  long pause_us = 20;
  for (;;) {
    MPI_Test(&request, &done, MPI_STATUS_IGNORE);
    if (done) return m;
    timespec t{0, pause_us * 1000};
    nanosleep(&t, nullptr);
    pause_us = std::min<long>(2 * pause_us, 2000);
  }
}

}  // namespace

int run_worker_loop() {
  for (;;) {
    const WorkerMessage m = receive_command();
    switch (m.command) {
      case WorkerCommand::create:
      case WorkerCommand::call:
      case WorkerCommand::destroy:
        execute_on_worker(m);
        break;
      case WorkerCommand::usage: {
        const double usage[2] = {peak_rss_mb(), process_cpu_seconds()};
        MPI_Send(usage, 2, MPI_DOUBLE, 0, usage_tag, commands);
        break;
      }
      case WorkerCommand::quit:
        release_worker_instances();  // without JOB = -2: collective, and the driver has gone
        MPI_Comm_free(&commands);
        finalize_mpi();
        return 0;
    }
  }
}

}  // namespace ssmkit::detail
#endif
