# ssmkit_add_library(<folder>): the library of one top-level folder, built from
# <folder>/src/*.cpp with public headers in <folder>/include/ssmkit/<folder>/.
# The target is ssmkit_<folder>, aliased and exported as ssmkit::<folder>.
include_guard(GLOBAL)

# ssmkit_sanitize(<target>): with SSMKIT_SANITIZE, compile and link <target> with ASan + UBSan.
# The flags are the target's own (PRIVATE), so nothing leaks into the installed package's
# interface; -fno-sanitize-recover makes every UBSan report fatal, so a finding fails its test.
function(ssmkit_sanitize target)
  if(NOT SSMKIT_SANITIZE)
    return()
  endif()
  if(NOT CMAKE_CXX_COMPILER_ID MATCHES "GNU|Clang")
    message(FATAL_ERROR "SSMKIT_SANITIZE needs GCC or Clang (compiler: ${CMAKE_CXX_COMPILER_ID})")
  endif()
  set(flags -fsanitize=address,undefined -fno-sanitize-recover=all -fno-omit-frame-pointer)
  target_compile_options(${target} PRIVATE ${flags})
  # Eigen stops trusting glibc's 16-byte malloc alignment under AddressSanitizer
  # (Eigen/src/Core/util/Memory.h: EIGEN_GLIBC_MALLOC_ALREADY_ALIGNED needs !__SANITIZE_ADDRESS__)
  # and allocates with its own offset scheme. Libraries built without the sanitizer (libgmsh
  # instantiates Eigen too) keep malloc/free, and the dynamic linker binds both to one copy of
  # each inline Eigen function: a block allocated by one scheme is freed by the other ("attempting
  # free on address which was not malloc()-ed" in Gmsh's setOrder). The sanitizer's malloc is
  # 16-byte aligned on x86-64 as glibc's is (and no -march is set, so Eigen aligns to 16 bytes):
  # the sanitized build keeps Eigen's usual scheme.
  target_compile_definitions(${target} PRIVATE EIGEN_MALLOC_ALREADY_ALIGNED=1)
  target_link_options(${target} PRIVATE -fsanitize=address,undefined)
endfunction()
function(ssmkit_add_library folder)
  file(GLOB sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
  if(NOT sources)
    message(STATUS "ssmkit: ${folder}/ has no sources yet; ssmkit::${folder} is not built")
    return()
  endif()
  set(target ssmkit_${folder})
  add_library(${target} ${sources})
  add_library(ssmkit::${folder} ALIAS ${target})
  set_property(GLOBAL APPEND PROPERTY SSMKIT_LIBRARIES ssmkit::${folder})
  set_target_properties(${target} PROPERTIES EXPORT_NAME ${folder} OUTPUT_NAME ssmkit_${folder}
    VERSION ${PROJECT_VERSION} SOVERSION ${PROJECT_VERSION_MAJOR}
    CXX_VISIBILITY_PRESET default POSITION_INDEPENDENT_CODE ON)
  target_compile_features(${target} PUBLIC cxx_std_20)
  target_compile_options(${target} PRIVATE $<$<CXX_COMPILER_ID:GNU,Clang>:-Wall -Wextra -Wpedantic>)
  ssmkit_sanitize(${target})
  target_include_directories(${target} PUBLIC
    $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
    $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
  install(TARGETS ${target} EXPORT ssmkitTargets
    LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}
    ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
    RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
  install(DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR}/include/ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
endfunction()

# ssmkit_built_libraries(<var>): the ssmkit::<folder> targets defined so far.
function(ssmkit_built_libraries var)
  get_property(libraries GLOBAL PROPERTY SSMKIT_LIBRARIES)
  set(${var} ${libraries} PARENT_SCOPE)
endfunction()
