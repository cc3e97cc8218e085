# MUMPS (Debian libmumps-dev, the MPI build) behind FactorizationBackend::mumps: optional.
# SSMKIT_WITH_MUMPS defaults to ON when MPI (FindMPI, C) and the MUMPS libraries are found; OFF
# builds the library without it (FactorizationBackend::mumps then throws, naming the option).
# Defines the imported target ssmkit_dep::mumps (zmumps, dmumps, mumps_common, pord, MPI::MPI_C).
include_guard(GLOBAL)
include(SsmkitOptional)
find_package(MPI QUIET COMPONENTS C)
find_path(SSMKIT_MUMPS_INCLUDE_DIR NAMES zmumps_c.h dmumps_c.h)
set(ssmkit_mumps_found ON)
set(ssmkit_mumps_libraries)
foreach(component IN ITEMS zmumps dmumps mumps_common pord)
  find_library(SSMKIT_${component}_LIBRARY NAMES ${component})
  if(NOT SSMKIT_${component}_LIBRARY)
    set(ssmkit_mumps_found OFF)
  endif()
  list(APPEND ssmkit_mumps_libraries "${SSMKIT_${component}_LIBRARY}")
endforeach()
if(NOT MPI_C_FOUND OR NOT SSMKIT_MUMPS_INCLUDE_DIR)
  set(ssmkit_mumps_found OFF)
endif()
ssmkit_optional_dependency(SSMKIT_WITH_MUMPS ${ssmkit_mumps_found}
  DOC "Build the MUMPS backend of SparseFactorization / ShiftedSolver (needs MPI)"
  MISSING "MUMPS or MPI was not found (Debian: apt-get install libmumps-dev libopenmpi-dev openmpi-bin)"
  TARGET ssmkit_dep::mumps INCLUDE_DIRS "${SSMKIT_MUMPS_INCLUDE_DIR}" LIBRARIES ${ssmkit_mumps_libraries} MPI::MPI_C
  ON "MUMPS backend ON (${SSMKIT_zmumps_LIBRARY}, MPI ${MPI_C_VERSION})" OFF "MUMPS backend OFF")
