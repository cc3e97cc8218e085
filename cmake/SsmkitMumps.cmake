# MUMPS (Debian libmumps-dev, the MPI build) behind FactorizationBackend::mumps: optional.
# SSMKIT_WITH_MUMPS defaults to ON when MPI (FindMPI, C) and the MUMPS libraries are found; OFF
# builds the library without it (FactorizationBackend::mumps then throws, naming the option).
# Defines the imported target ssmkit_dep::mumps (zmumps, dmumps, mumps_common, pord, MPI::MPI_C).
include_guard(GLOBAL)
find_package(MPI QUIET COMPONENTS C)
find_path(SSMKIT_MUMPS_INCLUDE_DIR NAMES zmumps_c.h dmumps_c.h)
foreach(component IN ITEMS zmumps dmumps mumps_common pord)
  find_library(SSMKIT_${component}_LIBRARY NAMES ${component})
endforeach()
set(ssmkit_mumps_found OFF)
if(MPI_C_FOUND AND SSMKIT_MUMPS_INCLUDE_DIR AND SSMKIT_zmumps_LIBRARY AND SSMKIT_dmumps_LIBRARY
   AND SSMKIT_mumps_common_LIBRARY AND SSMKIT_pord_LIBRARY)
  set(ssmkit_mumps_found ON)
endif()
option(SSMKIT_WITH_MUMPS "Build the MUMPS backend of SparseFactorization / ShiftedSolver (needs MPI)" ${ssmkit_mumps_found})
if(SSMKIT_WITH_MUMPS)
  if(NOT ssmkit_mumps_found)
    message(FATAL_ERROR "SSMKIT_WITH_MUMPS=ON but MUMPS or MPI was not found (Debian: apt-get install libmumps-dev "
                        "libopenmpi-dev openmpi-bin), or configure with -DSSMKIT_WITH_MUMPS=OFF")
  endif()
  if(NOT TARGET ssmkit_dep::mumps)
    add_library(ssmkit_dep::mumps INTERFACE IMPORTED)
    set_target_properties(ssmkit_dep::mumps PROPERTIES
      INTERFACE_INCLUDE_DIRECTORIES "${SSMKIT_MUMPS_INCLUDE_DIR}"
      INTERFACE_LINK_LIBRARIES "${SSMKIT_zmumps_LIBRARY};${SSMKIT_dmumps_LIBRARY};${SSMKIT_mumps_common_LIBRARY};${SSMKIT_pord_LIBRARY};MPI::MPI_C")
  endif()
  message(STATUS "ssmkit: MUMPS backend ON (${SSMKIT_zmumps_LIBRARY}, MPI ${MPI_C_VERSION})")
else()
  message(STATUS "ssmkit: MUMPS backend OFF")
endif()
