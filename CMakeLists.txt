cmake_minimum_required(VERSION 3.25)
project(ssmkit VERSION 0.1.0 DESCRIPTION "Spectral submanifolds of large FE models and periodic control" LANGUAGES C CXX)

# Build options; every project-wide setting lives on targets, never in global flags.
option(SSMKIT_BUILD_TESTS "Build the GoogleTest suite (registered with CTest)" ON)
option(SSMKIT_BUILD_BENCHMARKS "Build the benchmarks in benchmarks/" ON)
option(SSMKIT_BUILD_APPS "Build the ssmkit command-line tool" ON)
option(SSMKIT_BUILD_EXAMPLES "Build the example programs in examples/" ON)
option(SSMKIT_BUILD_PYTHON "Build the Python package ssmkit (python/; needs the command-line tool's jobs)" ON)
option(BUILD_SHARED_LIBS "Build shared libraries" ON)
option(SSMKIT_FUZZ "Build the libFuzzer targets of tests/fuzz (clang; ASan + UBSan); never a default" OFF)
# AddressSanitizer + UndefinedBehaviorSanitizer on every ssmkit target (libraries, tool, tests,
# benchmarks), halting on the first report; use a separate build folder
# (`./ssmkit test --sanitize` configures build-sanitize/ with RelWithDebInfo).
option(SSMKIT_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)

if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

list(APPEND CMAKE_MODULE_PATH "${PROJECT_SOURCE_DIR}/cmake")
include(GNUInstallDirs)
include(CMakePackageConfigHelpers)

# Installed binaries find the installed libraries.
set(CMAKE_INSTALL_RPATH "$ORIGIN/../${CMAKE_INSTALL_LIBDIR}")
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)

# ---- dependencies (all from Debian packages) -------------------------------------------------
find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(Spectra 1.0 REQUIRED)
find_package(SUNDIALS 6.4 REQUIRED)
# Debian's Ceres links its builder's BLAS, ATLAS's libf77blas and libatlas (in its config, and
# through the BLAS its FindSuiteSparse finds, which prefers ATLAS when it is installed). Ceres
# itself calls only LAPACK, but a library that needs libf77blas.so.3 loads it before
# libblas.so.3, and then its symbols serve every BLAS call of the process (UMFPACK's, CHOLMOD's
# and MUMPS's frontal matrices: half the CPU of a 3-D solid's factorisation) with ATLAS's generic
# kernels instead of the BLAS Debian's alternatives select for libblas.so.3 (OpenBLAS here). So
# FindBLAS takes the generic libblas, and ATLAS's libraries are left out of Ceres's link.
set(BLA_VENDOR Generic)
find_package(Ceres 2.1 REQUIRED)
get_target_property(ssmkit_ceres_libraries Ceres::ceres INTERFACE_LINK_LIBRARIES)
if(ssmkit_ceres_libraries)
  list(FILTER ssmkit_ceres_libraries EXCLUDE REGEX "/lib(f77blas|atlas)\\.so$")
  set_target_properties(Ceres::ceres PROPERTIES INTERFACE_LINK_LIBRARIES "${ssmkit_ceres_libraries}")
endif()
find_package(yaml-cpp 0.7 REQUIRED)
find_package(nlohmann_json 3.11 REQUIRED)
find_package(fmt 9 REQUIRED)
find_package(Threads REQUIRED)
include(SsmkitSuiteSparse)   # imported targets ssmkit_dep::cholmod, ssmkit_dep::umfpack
include(SsmkitMumps)         # option SSMKIT_WITH_MUMPS, imported target ssmkit_dep::mumps
include(SsmkitGmsh)          # option SSMKIT_WITH_GMSH, imported target ssmkit_dep::gmsh

include(SsmkitTarget)        # ssmkit_add_library()

add_subdirectory(core)
add_subdirectory(fem)
add_subdirectory(ssm)
add_subdirectory(control)

if(SSMKIT_BUILD_APPS)
  find_package(CLI11 2.1 REQUIRED)
  add_subdirectory(apps)
  if(SSMKIT_BUILD_PYTHON)
    add_subdirectory(python)
  endif()
endif()

if(SSMKIT_BUILD_BENCHMARKS)
  add_subdirectory(benchmarks)
endif()

if(SSMKIT_BUILD_EXAMPLES)
  add_subdirectory(examples)
endif()

if(SSMKIT_BUILD_TESTS)
  enable_testing()
  find_package(GTest REQUIRED)
  add_subdirectory(tests)
endif()

# ---- installation: find_package(ssmkit) gives ssmkit::core, ::fem, ::ssm, ::control ----------
install(EXPORT ssmkitTargets
  NAMESPACE ssmkit::
  FILE ssmkitTargets.cmake
  DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/ssmkit)
configure_package_config_file(cmake/ssmkitConfig.cmake.in
  ${PROJECT_BINARY_DIR}/ssmkitConfig.cmake
  INSTALL_DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/ssmkit)
write_basic_package_version_file(${PROJECT_BINARY_DIR}/ssmkitConfigVersion.cmake
  COMPATIBILITY SameMinorVersion)
install(FILES ${PROJECT_BINARY_DIR}/ssmkitConfig.cmake ${PROJECT_BINARY_DIR}/ssmkitConfigVersion.cmake
  DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/ssmkit)
