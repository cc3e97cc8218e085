// A finite-element model definition, read from YAML (data/configs/*.yaml). Every key is
// checked: unknown keys, wrong types and out-of-range values throw ssmkit::Error naming the
// file, the line, the key, the value and what was expected ("beam.yaml:7: mesh.elements = 0:
// need at least 1 element"); config_reader.hpp states the rules every section of the file is read
// by (a key given twice, a key without a value, overrides "a.b=value" such as the CLI's
// --set mesh.elements=35000, applied to the tree before validation).
// A config whose root holds `model:` describes a user's model given by files (Matrix Market M,
// K, C, a COO tensor force, loads and outputs by DOF) instead of one fem builds: user_model.hpp
// reads it (is_user_model_config tells them apart); parse_model_config rejects it by name.
#pragma once

#include <ssmkit/fem/material.hpp>
#include <ssmkit/fem/plate_mesh.hpp>

#include <array>
#include <map>
#include <utility>
#include <string>
#include <vector>

namespace ssmkit::fem {

struct ConfigTree;  // config_reader.hpp

struct GeometryConfig {
  double length = 1.0;      ///< beam length L (m), > 0
  double width = 1.0;       ///< beam width b (m), > 0
  /// beam/plate thickness h (m), > 0; solid: a typical output amplitude (`ssmkit ssm` bounds its
  /// amplitude search with it), 0 = the mesh's smallest bounding-box side
  double thickness = 1e-3;
  double length_x = 1.0;    ///< plate side along x (m), > 0
  double length_y = 1.0;    ///< plate side along y (m), > 0
};

struct MeshConfig {
  int elements = 10;  ///< beam: number of elements, >= 1
  int nx = 10;        ///< plate: cells along x (each split into 2 triangles), >= 1
  int ny = 10;        ///< plate: cells along y, >= 1
  Diagonal diagonal = Diagonal::falling;  ///< plate: falling | rising | alternating (plate_mesh.hpp)
  /// solid, built-in box (mesh: {box: [Lx, Ly, Lz], cells: [nx, ny, nz], element: h27}):
  /// [0, Lx] x [0, Ly] x [0, Lz] in the model's length unit, each > 0 (solid_mesh.hpp, box_mesh)
  std::array<double, 3> box{1.0, 1.0, 1.0};
  std::array<int, 3> cells{1, 1, 1};  ///< solid box: cells along x, y, z, >= 1
  std::string solid_element = "hex27"; ///< solid box: hex8 | hex20 | hex27 | tet4 | tet10 (or h8, h20, h27, t4, t10)
  /// solid from a file (mesh: {file: part.msh}) instead of the box: a mesh Gmsh reads (gmsh_mesh.hpp),
  /// relative paths from the config's folder; its physical groups (by name or tag) are the groups
  std::string file;
  int order = 1;  ///< solid file that is a geometry (.geo, .step): the order Gmsh meshes it with, 1 or 2
  /// solid .geo script: its DefineConstant[] numbers "Parameters/name" (mesh: {file: part.geo, parameters: {name:
  /// value}}), e.g. its cell counts (gmsh_mesh.hpp)
  std::vector<std::pair<std::string, double>> parameters;
  /// solid: Gauss points a direction of the force rule, 0 = exact for affine elements (solid_assembly.hpp)
  int force_quadrature = 0;
};

/// solid: the nodes of mesh group `group` (box faces x_min, x_max, y_min, y_max, z_min, z_max)
/// held at zero in the named displacement components.
struct DirichletConfig {
  std::string group;
  std::vector<std::string> components{"u", "v", "w"};  ///< non-empty subset of {u, v, w}
};

/// How C is given: none (C = 0), rayleigh (C = alpha M + beta K), matrix (a user's model's file).
enum class DampingType { none, rayleigh, matrix };
/// "none" | "rayleigh" | "matrix", the names configs use.
std::string to_string(DampingType type);

struct DampingConfig {
  DampingType type = DampingType::rayleigh;  ///< rayleigh or none (a built model has no C matrix)
  double alpha = 0.0;             ///< 1/s, >= 0
  double beta = 0.0;              ///< s, >= 0
};

/// A uniform transverse load (beam, plate), a point force at a node, a uniform body force, or a
/// uniform traction or pressure on a surface group (solid).
enum class ActuatorType { uniform, point, body, traction, pressure };
/// "uniform" | "point" | "body" | "traction" | "pressure", the names configs use.
std::string to_string(ActuatorType type);

/// A load or actuator: a `uniform` transverse load (per unit length/area) or a `point` force at
/// the node at (x, y) in DOF `direction`. Solid: `point` at the node nearest (x, y, z), `body`, a
/// uniform force per unit volume along `direction`, `traction`, a uniform force per unit area
/// along `direction` on the boundary faces of mesh group `group`, or `pressure`, a force per unit
/// area against the faces' outward normal (consistent nodal loads, solid_surface.hpp).
struct ActuatorConfig {
  std::string name;
  ActuatorType type = ActuatorType::uniform;  ///< uniform | point; solid: point | body | traction | pressure
  double magnitude = 1.0;        ///< N/m (beam) or N/m^2 (plate) for uniform, N or N m for point, force per volume for body, per area for traction and pressure
  double x = 0, y = 0;           ///< point: node coordinates (m)
  std::string direction = "w";   ///< point: DOF component (beam u, w, theta; plate u, v, w, thx, thy, thz; solid u, v, w)
  double z = 0;                  ///< solid point: z coordinate
  std::string group;             ///< solid traction, pressure: a box face (x_min .. z_max) or a physical surface group of the file
};

/// An output: the displacement of the node at (x, y) in DOF `direction` (solid: of the node
/// nearest (x, y, z)).
struct OutputConfig {
  std::string name;
  double x = 0, y = 0;
  std::string direction = "w";
  double z = 0;  ///< solid only
};

/// A linear spring to ground on DOF `direction` of the node at x (beam) or (x, y) (plate): k e e^T
/// added to K and, for the beam, the row sqrt(k) e^T to the strain operator, so K = B^T B, the
/// Rayleigh C = alpha M + beta K and everything computed from them include it. The position must
/// be a mesh node's (within 1e-9 of the model size); a spring is not spread over an element.
struct SpringConfig {
  double x = 0, y = 0;          ///< node coordinates (m); beam: 0 <= x <= L (y is not a beam key); plate: inside the plate
  std::string direction = "w";  ///< DOF component: beam u | w | theta; plate u | v | w | thx | thy | thz
  double stiffness = 0;         ///< N/m on a displacement, N m/rad on a rotation; finite, > 0
};

struct ModelConfig {
  std::string source = "<built-in>";          ///< file the config came from (for messages)
  std::string element = "von_karman_beam";    ///< von_karman_beam | von_karman_plate | solid (St. Venant-Kirchhoff, solid_element.hpp)
  /// plate only: "consistent" (ShellTriangle: Allman + DKT, consistent mass and load) or
  /// "yafec_trishell" (YafecShellTriangle: SSMTool's TriShellElement, lumped mass, A/3 load).
  std::string element_variant = "consistent";
  GeometryConfig geometry;
  Material material;
  MeshConfig mesh;
  /// beam: cantilever | clamped-clamped | clamped-pinned (clamped at x = 0, hinged: u = w = 0,
  /// rotation free, at x = L) | pinned-pinned | free; plate: simply-supported | clamped | free
  std::string boundary = "cantilever";
  std::vector<DirichletConfig> dirichlet;     ///< solid only (instead of boundary)
  DampingConfig damping;
  std::vector<ActuatorConfig> actuators;
  std::vector<OutputConfig> outputs;
  std::vector<SpringConfig> springs;          ///< beam and plate (not solid): linear springs to ground
  /// Where each key was read, "file:12" or "file (--set)", so messages name the line; keys not
  /// listed (defaults, built-in configs) are named by `source`.
  std::map<std::string, std::string> origins;
  /// Every violation at once, each naming source, key, value and expectation.
  void validate() const;
};

/// Reads and validates the model keys of a config (its other sections, `ssm:`, `solver:`,
/// `control:`, are left to their readers). A root holding `model:` (a user's model) is an error.
ModelConfig read_model_config(const ConfigTree& config);
/// read_model_config(load_config(path, overrides)); `overrides` are "key.path=value" strings.
ModelConfig load_model_config(const std::string& path, const std::vector<std::string>& overrides = {});
/// The same from YAML text (source names it in messages).
ModelConfig parse_model_config(const std::string& yaml_text, const std::string& source,
                               const std::vector<std::string>& overrides = {});

/// The whole text of a config file; throws ssmkit::Error naming the path when it cannot be read.
std::string read_config_text(const std::string& path);

/// Known element and boundary names (for messages and --help).
std::vector<std::string> element_names();
std::vector<std::string> element_variant_names();  ///< plate element variants, the default first
std::vector<std::string> boundary_names(const std::string& element);

}  // namespace ssmkit::fem
