// The process's MPI for MUMPS: initialised lazily, finalised at exit (mpi_session.hpp).
#ifdef SSMKIT_HAVE_MUMPS
#include "mpi_session.hpp"

#include <ssmkit/core/error.hpp>

#include <mpi.h>

#include <cstdlib>
#include <string>

namespace ssmkit::detail {
namespace {

bool initialised_here = false;

void finalize_at_exit() {
  int finalized = 0;
  MPI_Finalized(&finalized);
  if (!finalized && initialised_here) MPI_Finalize();
}

MpiWorld initialise() {
  int initialized = 0, finalized = 0;
  MPI_Initialized(&initialized);
  MPI_Finalized(&finalized);
  if (finalized) throw Error("MUMPS backend: MPI was finalised already; MUMPS cannot run after MPI_Finalize");
  if (!initialized) {
    int provided = MPI_THREAD_SINGLE;
    if (MPI_Init_thread(nullptr, nullptr, MPI_THREAD_SERIALIZED, &provided) != MPI_SUCCESS)
      throw Error("MUMPS backend: MPI_Init_thread failed (is the MPI runtime, e.g. Debian's openmpi-bin, installed?)");
    initialised_here = true;
    std::atexit(finalize_at_exit);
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

}  // namespace

const MpiWorld& mpi_world() {
  static std::mutex m;
  static bool done = false;
  static MpiWorld world;
  std::lock_guard<std::mutex> lock(m);
  if (!done) {
    world = initialise();  // a throw leaves done false: the next call tries again and says why again
    done = true;
  }
  if (world.size != 1)
    throw Error("MUMPS backend: MPI_COMM_WORLD size", std::to_string(world.size),
                "1 rank (run without mpirun; ranks that serve factorisations are not implemented yet)");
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

}  // namespace ssmkit::detail
#endif
