// Solid meshes from Gmsh files through the Gmsh SDK (Debian libgmsh-dev; optional at build time,
// SSMKIT_WITH_GMSH): mesh: {file: part.msh} in a model config (model_config.hpp).
#pragma once

#include <ssmkit/fem/solid_mesh.hpp>

#include <string>
#include <utility>
#include <vector>

namespace ssmkit::fem {

/// True when fem was built with the Gmsh SDK.
bool gmsh_available();

/// Reads `path` (any mesh format Gmsh opens: .msh 2 and 4, ...; or a geometry Gmsh meshes: a
/// .geo script, .step, .brep, which is meshed in 3-D and, for order 2, raised to second order:
/// tetrahedra become tet10, recombined transfinite hexahedra hex27): its 3-D elements, which must be
/// of one supported kind (Gmsh's 4-node and 10-node tetrahedra, 8-, 20- and 27-node hexahedra;
/// nodes reordered to solid_element.hpp's order by their reference coordinates), the nodes they
/// use, and every physical group (any dimension) as a node group with its name and tag (nodes
/// not used by a 3-D element are left out). element_ids holds Gmsh's element tags. Throws
/// ssmkit::Error naming `key` and the file for a missing or unreadable file, a file without 3-D
/// elements, mixed or unsupported element types (naming Gmsh's type), or a build without Gmsh.
/// Gmsh's state is global: calls are serialised. A .msh file must start with $MeshFormat (checked
/// first: Gmsh would parse anything else as a script, and its script parser does not recover from
/// a syntax error within the process, so a .geo file with one spoils later .geo reads).
/// `order` (1 or 2) applies only to a file without 3-D elements that Gmsh meshes.
/// `parameters` (name, value): numbers of a .geo script's DefineConstant[] entries named "Parameters/name", set
/// before Gmsh reads it (its ONELAB values), e.g. a mesh density; a name the script does not define, or
/// parameters for a file that is not a .geo script, throw ssmkit::Error naming `key`.
using GeometryParameters = std::vector<std::pair<std::string, double>>;
SolidMesh read_gmsh_mesh(const std::string& path, const std::string& key = "mesh.file", int order = 1,
                         const GeometryParameters& parameters = {});

/// Meshes the geometry file `geometry` as read_gmsh_mesh does and writes the mesh to `msh` (Gmsh
/// format 4.1). Throws ssmkit::Error as read_gmsh_mesh, or naming `msh` when it cannot be written.
void write_gmsh_mesh(const std::string& geometry, const std::string& msh, int order = 1, const GeometryParameters& parameters = {});

}  // namespace ssmkit::fem
