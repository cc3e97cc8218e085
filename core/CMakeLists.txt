ssmkit_add_library(core)
target_link_libraries(ssmkit_core
  PUBLIC Eigen3::Eigen
  PRIVATE ssmkit_dep::cholmod ssmkit_dep::umfpack ssmkit_dep::spqr Spectra::Spectra
          SUNDIALS::cvode_shared SUNDIALS::nvecserial_shared
          SUNDIALS::sunmatrixdense_shared SUNDIALS::sunlinsoldense_shared SUNDIALS::generic_shared
          fmt::fmt ${CMAKE_DL_LIBS})
target_compile_definitions(ssmkit_core PRIVATE SSMKIT_VERSION_STRING="${PROJECT_VERSION}")
if(SSMKIT_WITH_MUMPS)
  target_link_libraries(ssmkit_core PRIVATE ssmkit_dep::mumps)
  # The C API of MPI only (OpenMPI's mpi.h pulls in its deprecated C++ bindings from C++ otherwise).
  target_compile_definitions(ssmkit_core PRIVATE SSMKIT_HAVE_MUMPS=1 OMPI_SKIP_MPICXX=1 MPICH_SKIP_MPICXX=1)
endif()
