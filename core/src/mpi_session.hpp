// MPI for the MUMPS backend (core/src only). MUMPS is an MPI library even on one process: the
// first MUMPS object initialises MPI (MPI_Init_thread, MPI_THREAD_SERIALIZED) unless the program
// did already, and MPI_Finalize runs at exit when ssmkit initialised it. Every MUMPS call holds
// mumps_call_mutex(): MPI is SERIALIZED and MUMPS's instances share Fortran module state, so
// siblings on several threads take turns (no two MUMPS calls at once in the process).
#pragma once

#include <mutex>

namespace ssmkit::detail {

struct MpiWorld {
  int fortran_comm = 0;  ///< MPI_Comm_c2f(MPI_COMM_WORLD), for MUMPS's comm_fortran
  int rank = 0, size = 1;
};

/// MPI_COMM_WORLD, initialising MPI on first use. Throws ssmkit::Error when MPI cannot be
/// initialised, was finalised already, or gives fewer thread guarantees than SERIALIZED, and
/// when the world has more than one rank (ranks serving factorisations are not implemented yet).
const MpiWorld& mpi_world();

/// True once MPI_Finalize ran: MUMPS objects destroyed after it skip their JOB = -2 (the process
/// is ending; MUMPS cannot be called any more).
bool mpi_finalized();

/// Held by every MUMPS call.
std::mutex& mumps_call_mutex();

}  // namespace ssmkit::detail
