# Gmsh's SDK (Debian libgmsh-dev) behind fem::read_gmsh_mesh (mesh: {file: part.msh}): optional.
# SSMKIT_WITH_GMSH defaults to ON when gmsh.h and libgmsh are found; OFF builds fem without it,
# and a mesh file in a config is then an error that says so.
include_guard(GLOBAL)
find_path(SSMKIT_GMSH_INCLUDE_DIR NAMES gmsh.h)
find_library(SSMKIT_GMSH_LIBRARY NAMES gmsh)
if(SSMKIT_GMSH_INCLUDE_DIR AND SSMKIT_GMSH_LIBRARY)
  set(ssmkit_gmsh_found ON)
else()
  set(ssmkit_gmsh_found OFF)
endif()
option(SSMKIT_WITH_GMSH "Read Gmsh meshes (mesh.file) through the Gmsh SDK" ${ssmkit_gmsh_found})
if(SSMKIT_WITH_GMSH)
  if(NOT ssmkit_gmsh_found)
    message(FATAL_ERROR "SSMKIT_WITH_GMSH=ON but the Gmsh SDK was not found (Debian: apt-get install libgmsh-dev), "
                        "or configure with -DSSMKIT_WITH_GMSH=OFF")
  endif()
  if(NOT TARGET ssmkit_dep::gmsh)
    add_library(ssmkit_dep::gmsh INTERFACE IMPORTED)
    set_target_properties(ssmkit_dep::gmsh PROPERTIES INTERFACE_INCLUDE_DIRECTORIES "${SSMKIT_GMSH_INCLUDE_DIR}"
      INTERFACE_LINK_LIBRARIES "${SSMKIT_GMSH_LIBRARY}")
  endif()
  message(STATUS "ssmkit: Gmsh meshes ON (${SSMKIT_GMSH_LIBRARY})")
else()
  message(STATUS "ssmkit: Gmsh meshes OFF")
endif()
