# Gmsh's SDK (Debian libgmsh-dev) behind fem::read_gmsh_mesh (mesh: {file: part.msh}): optional.
# SSMKIT_WITH_GMSH defaults to ON when gmsh.h and libgmsh are found; OFF builds fem without it,
# and a mesh file in a config is then an error that says so.
include_guard(GLOBAL)
include(SsmkitOptional)
find_path(SSMKIT_GMSH_INCLUDE_DIR NAMES gmsh.h)
find_library(SSMKIT_GMSH_LIBRARY NAMES gmsh)
set(ssmkit_gmsh_found OFF)
if(SSMKIT_GMSH_INCLUDE_DIR AND SSMKIT_GMSH_LIBRARY)
  set(ssmkit_gmsh_found ON)
endif()
ssmkit_optional_dependency(SSMKIT_WITH_GMSH ${ssmkit_gmsh_found}
  DOC "Read Gmsh meshes (mesh.file) through the Gmsh SDK"
  MISSING "the Gmsh SDK was not found (Debian: apt-get install libgmsh-dev)"
  TARGET ssmkit_dep::gmsh INCLUDE_DIRS ${SSMKIT_GMSH_INCLUDE_DIR} LIBRARIES ${SSMKIT_GMSH_LIBRARY}
  ON "Gmsh meshes ON (${SSMKIT_GMSH_LIBRARY})" OFF "Gmsh meshes OFF")
