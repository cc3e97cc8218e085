// read_gmsh_mesh (gmsh_mesh.hpp). Gmsh's node order differs from VTK's for the quadratic kinds
// (e.g. the 27-node hexahedron's edges and faces): the permutation is found by matching Gmsh's
// local node coordinates (getElementProperties) against solid_reference_nodes, both on the same
// reference elements ([-1, 1]^3 and the unit tetrahedron), so no ordering table is copied.
#include <ssmkit/fem/gmsh_mesh.hpp>

#include <ssmkit/core/error.hpp>

#include <filesystem>
#include <string>

#ifdef SSMKIT_HAVE_GMSH
#include <gmsh.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <iterator>
#include <mutex>
#include <unordered_map>
#endif

namespace ssmkit::fem {

#ifndef SSMKIT_HAVE_GMSH

bool gmsh_available() { return false; }

SolidMesh read_gmsh_mesh(const std::string& path, const std::string& key, int, const GeometryParameters&) {
  throw Error(key, path, "ssmkit was built without the Gmsh SDK (Debian: apt-get install libgmsh-dev, then reconfigure)");
}

void write_gmsh_mesh(const std::string& geometry, const std::string&, int, const GeometryParameters&) {
  throw Error("geometry", geometry, "ssmkit was built without the Gmsh SDK (Debian: apt-get install libgmsh-dev, then reconfigure)");
}

#else

namespace {

std::mutex gmsh_mutex;

// Initialises Gmsh quietly for one read and finalises it, whatever happens.
class GmshSession {
 public:
  GmshSession() {
    gmsh::initialize(0, nullptr, false);
    gmsh::option::setNumber("General.Terminal", 0);
    gmsh::option::setNumber("General.Verbosity", 0);
    gmsh::onelab::clear();  // no parameter of an earlier read (finalize keeps them in some Gmsh versions)
  }
  ~GmshSession() { gmsh::finalize(); }
  GmshSession(const GmshSession&) = delete;
  GmshSession& operator=(const GmshSession&) = delete;
};

std::string last_gmsh_error() {
  std::string message;
  try {
    gmsh::logger::getLastError(message);
  } catch (...) {
  }
  return message.empty() ? "Gmsh could not read it" : message;
}

bool kind_of_gmsh_type(int type, SolidKind& kind) {
  switch (type) {  // Gmsh's element type numbers
    case 4: kind = SolidKind::tet4; return true;
    case 11: kind = SolidKind::tet10; return true;
    case 5: kind = SolidKind::hex8; return true;
    case 17: kind = SolidKind::hex20; return true;
    case 12: kind = SolidKind::hex27; return true;
    default: return false;
  }
}

std::string gmsh_type_name(int type) {
  std::string name;
  int dim = 0, order = 0, nodes = 0, primary = 0;
  std::vector<double> local;
  gmsh::model::mesh::getElementProperties(type, name, dim, order, nodes, local, primary);
  return name + " (Gmsh type " + std::to_string(type) + ", " + std::to_string(nodes) + " nodes)";
}

// permutation[a] = Gmsh's local index of our node a.
std::vector<int> node_permutation(int type, SolidKind kind, const std::string& where) {
  std::string name;
  int dim = 0, order = 0, count = 0, primary = 0;
  std::vector<double> local;
  gmsh::model::mesh::getElementProperties(type, name, dim, order, count, local, primary);
  const Eigen::MatrixXd ours = solid_reference_nodes(kind);
  require(count == ours.rows() && dim == 3 && local.size() == static_cast<std::size_t>(3 * count), where, name,
          "a Gmsh element with the nodes of " + solid_kind_name(kind));
  std::vector<int> permutation(static_cast<std::size_t>(count), -1);
  for (int a = 0; a < count; ++a)
    for (int g = 0; g < count; ++g)
      if ((ours.row(a) - Eigen::RowVector3d(local[3 * g], local[3 * g + 1], local[3 * g + 2])).norm() < 1e-9) permutation[static_cast<std::size_t>(a)] = g;
  for (int p : permutation)
    require(p >= 0, where, name, "Gmsh reference nodes that match " + solid_kind_name(kind) + "'s (solid_element.hpp)");
  return permutation;
}


bool has_3d_elements() {
  std::vector<int> types;
  std::vector<std::vector<std::size_t>> tags, nodes;
  gmsh::model::mesh::getElements(types, tags, nodes, 3, -1);
  for (const auto& t : tags)
    if (!t.empty()) return true;
  return false;
}

// Opens `path` into Gmsh's current model; meshes it when it holds volumes but no 3-D elements.
void open_and_mesh(const std::string& path, const std::string& key, int order, const GeometryParameters& parameters) {
  require(order == 1 || order == 2, key + " order", order, "need 1 or 2");
  std::error_code ec;
  if (!std::filesystem::is_regular_file(path, ec)) throw Error(key, path, "no such mesh file");
  if (!parameters.empty()) {
    if (std::filesystem::path(path).extension() != ".geo")
      throw Error(key + " parameters", path, "a .geo script (parameters are its DefineConstant[] numbers)");
    std::ifstream in(path, std::ios::binary);
    const std::string script((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    for (const auto& [name, value] : parameters) {
      if (script.find("\"Parameters/" + name + "\"") == std::string::npos)
        throw Error(key + " parameter " + name, path,
                    "a DefineConstant[] of the script named \"Parameters/" + name + "\" (it defines no such parameter)");
      if (!std::isfinite(value)) throw Error(key + " parameter " + name, std::to_string(value), "a finite number");
      gmsh::onelab::setNumber("Parameters/" + name, {value});
    }
  }
  // Gmsh reads an unrecognised file as a .geo script, and its script parser does not recover from
  // a syntax error within the process: check a .msh file's header before Gmsh sees it.
  if (std::filesystem::path(path).extension() == ".msh") {
    std::ifstream in(path, std::ios::binary);
    std::string first;
    std::getline(in, first);
    if (first.rfind("$MeshFormat", 0) != 0) throw Error(key, path, "a Gmsh .msh file (it starts with $MeshFormat); this one does not");
  }
  try {
    gmsh::open(path);
  } catch (...) {
    throw Error(key, path, "need a mesh or geometry file Gmsh can read: " + last_gmsh_error());
  }
  // Each parameter as the script read it: a ReadOnly DefineConstant (or a name only in a comment) keeps its own.
  for (const auto& [name, value] : parameters) {
    std::vector<double> read;
    gmsh::onelab::getNumber("Parameters/" + name, read);
    if (read.size() != 1 || read.front() != value)
      throw Error(key + " parameter " + name, path,
                  "a parameter the script takes (it kept " + (read.empty() ? std::string("none") : std::to_string(read.front())) +
                      " instead of " + std::to_string(value) + ": ReadOnly, or not a DefineConstant[] number)");
  }
  if (has_3d_elements()) return;
  gmsh::vectorpair volumes;
  gmsh::model::getEntities(volumes, 3);
  if (volumes.empty()) return;  // reported by the caller: no 3-D elements
  try {
    gmsh::option::setNumber("Mesh.SecondOrderIncomplete", 0);
    gmsh::model::mesh::generate(3);
    if (order == 2) gmsh::model::mesh::setOrder(2);
  } catch (...) {
    throw Error(key, path, "a geometry Gmsh can mesh in 3-D: " + last_gmsh_error());
  }
}

SolidMesh extract(const std::string& path, const std::string& key);

}  // namespace

bool gmsh_available() { return true; }

SolidMesh read_gmsh_mesh(const std::string& path, const std::string& key, int order, const GeometryParameters& parameters) {
  const std::lock_guard<std::mutex> lock(gmsh_mutex);
  GmshSession session;
  open_and_mesh(path, key, order, parameters);
  return extract(path, key);
}

void write_gmsh_mesh(const std::string& geometry, const std::string& msh, int order, const GeometryParameters& parameters) {
  const std::lock_guard<std::mutex> lock(gmsh_mutex);
  GmshSession session;
  open_and_mesh(geometry, "geometry", order, parameters);
  if (!has_3d_elements()) throw Error("geometry", geometry, "a geometry with volumes to mesh");
  try {
    gmsh::option::setNumber("Mesh.MshFileVersion", 4.1);
    gmsh::write(msh);
  } catch (...) {
    throw Error("mesh file", msh, "a writable path: " + last_gmsh_error());
  }
}

namespace {

SolidMesh extract(const std::string& path, const std::string& key) {
  SolidMesh out;
  out.source = path;
  std::vector<int> types;
  std::vector<std::vector<std::size_t>> element_tags, element_nodes;
  gmsh::model::mesh::getElements(types, element_tags, element_nodes, 3, -1);
  std::size_t count = 0;
  int type = -1;
  for (std::size_t t = 0; t < types.size(); ++t) {
    if (element_tags[t].empty()) continue;
    if (type >= 0)
      throw Error(key, path, "one kind of 3-D element; the file mixes " + gmsh_type_name(type) + " and " + gmsh_type_name(types[t]));
    type = types[t];
    count = t;
  }
  if (type < 0) throw Error(key, path, "a mesh with 3-D elements (tetrahedra or hexahedra); the file has none");
  if (!kind_of_gmsh_type(type, out.kind))
    throw Error(key, path, "a supported 3-D element (4- or 10-node tetrahedra, 8-, 20- or 27-node hexahedra); the file has " +
                               gmsh_type_name(type));
  const std::vector<int> permutation = node_permutation(type, out.kind, key + " " + path);
  const int per = solid_node_count(out.kind);
  const std::vector<std::size_t>& tags = element_tags[count];
  const std::vector<std::size_t>& nodes = element_nodes[count];
  // the nodes the 3-D elements use, numbered in order of first use
  std::unordered_map<std::size_t, int> index;
  std::vector<std::size_t> used;
  for (std::size_t tag : nodes)
    if (index.emplace(tag, static_cast<int>(used.size())).second) used.push_back(tag);
  std::vector<std::size_t> all_tags;
  std::vector<double> coord, parametric;
  gmsh::model::mesh::getNodes(all_tags, coord, parametric, -1, -1, false, false);
  out.mesh.nodes.resize(static_cast<Eigen::Index>(used.size()), 3);
  std::vector<bool> seen(used.size(), false);
  for (std::size_t k = 0; k < all_tags.size(); ++k)
    if (const auto it = index.find(all_tags[k]); it != index.end()) {
      out.mesh.nodes.row(it->second) << coord[3 * k], coord[3 * k + 1], coord[3 * k + 2];
      seen[static_cast<std::size_t>(it->second)] = true;
    }
  for (std::size_t k = 0; k < seen.size(); ++k)
    if (!seen[k]) throw Error(key, path, "node " + std::to_string(used[k]) + " of a 3-D element is not among the file's nodes");
  out.mesh.connectivity.resize(static_cast<Eigen::Index>(tags.size()), per);
  for (std::size_t e = 0; e < tags.size(); ++e)
    for (int a = 0; a < per; ++a)
      out.mesh.connectivity(static_cast<Eigen::Index>(e), a) = index.at(nodes[e * per + static_cast<std::size_t>(permutation[static_cast<std::size_t>(a)])]);
  out.element_ids.assign(tags.begin(), tags.end());
  gmsh::vectorpair groups;
  gmsh::model::getPhysicalGroups(groups, -1);
  for (const auto& [dim, tag] : groups) {
    NodeGroup g;
    g.dimension = dim;
    g.tag = tag;
    gmsh::model::getPhysicalName(dim, tag, g.name);
    std::vector<std::size_t> group_nodes;
    std::vector<double> group_coord;
    gmsh::model::mesh::getNodesForPhysicalGroup(dim, tag, group_nodes, group_coord);
    for (std::size_t t : group_nodes)
      if (const auto it = index.find(t); it != index.end()) g.nodes.push_back(it->second);
    std::sort(g.nodes.begin(), g.nodes.end());
    g.nodes.erase(std::unique(g.nodes.begin(), g.nodes.end()), g.nodes.end());
    out.groups.push_back(std::move(g));
  }
  out.validate();
  return out;
}

}  // namespace

#endif

}  // namespace ssmkit::fem
