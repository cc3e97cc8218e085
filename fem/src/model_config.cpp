#include <ssmkit/fem/model_config.hpp>
#include <ssmkit/fem/plate_model.hpp>
#include <ssmkit/fem/solid_element.hpp>

#include <ssmkit/core/error.hpp>
#include <ssmkit/fem/config_reader.hpp>

#include "shortest_number.hpp"

#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <map>
#include <set>
#include <sstream>
#include <type_traits>

namespace ssmkit::fem {

namespace {

using detail::join;
using detail::shortest;

bool contains(const std::vector<std::string>& names, const std::string& name) {
  return std::find(names.begin(), names.end(), name) != names.end();
}

// A flow list of three numbers ("mesh.box") into `out`.
template <class T>
void read_triple(const ConfigReader& r, const YAML::Node& node, const std::string& key, std::array<T, 3>& out) {
  if (!r.given(node)) return;
  if (!node.IsSequence() || node.size() != 3) r.fail(node, key, ConfigReader::show(node), "need a list of three numbers [x, y, z]");
  r.record(node, key);
  for (std::size_t i = 0; i < 3; ++i) {
    const std::string k = key + "[" + std::to_string(i) + "]";
    if constexpr (std::is_same_v<T, int>) out[i] = r.integer(node[i], k, out[i]);
    else out[i] = r.real(node[i], k, out[i]);
  }
}

// The keys of element: solid (model_config.hpp): geometry.thickness (an amplitude scale), the
// mesh (a box), dirichlet.
void read_solid(const YAML::Node& root, const ConfigReader& r, ModelConfig& c) {
  c.geometry.thickness = 0;  // the mesh's smallest side unless given
  if (r.given(root["geometry"])) {
    const YAML::Node g = root["geometry"];
    r.require_map(g, "geometry", {"thickness"});
    c.geometry.thickness = r.real(g["thickness"], "geometry.thickness", c.geometry.thickness);
  }
  if (!r.given(root["mesh"]))
    r.fail(root, "mesh", "(missing)", "need mesh: {box: [Lx, Ly, Lz], cells: [nx, ny, nz], element: hex27} or mesh: {file: part.msh}");
  const YAML::Node m = root["mesh"];
  r.require_map(m, "mesh", {"box", "cells", "element", "file", "order", "parameters", "force_quadrature"});
  c.mesh.order = r.integer(m["order"], "mesh.order", c.mesh.order);
  if (r.given(m["file"])) {
    for (const char* k : {"box", "cells", "element"})  // the file decides them
      if (r.given(m[k])) r.fail(m[k], std::string("mesh.") + k, ConfigReader::show(m[k]), "only for the built-in box (the file gives the mesh and its element)");
    c.mesh.file = r.text(m["file"], "mesh.file", c.mesh.file);
    if (c.mesh.file.empty()) r.fail(m["file"], "mesh.file", "(empty)", "need a mesh file name");
    if (const YAML::Node p = m["parameters"]; r.given(p)) {
      r.require(p.IsMap(), p, "mesh.parameters", "need a map {name: number} of the .geo script's DefineConstant[] parameters");
      for (auto it = p.begin(); it != p.end(); ++it) {
        const std::string name = it->first.as<std::string>();
        c.mesh.parameters.emplace_back(name, r.real(it->second, "mesh.parameters." + name, 0.0, "need a number"));
      }
    }
  } else if (!r.given(m["box"])) {
    r.fail(m, "mesh.box", "(missing)", "need the box's sides [Lx, Ly, Lz] (or mesh.file)");
  } else if (r.given(m["order"])) {
    r.fail(m["order"], "mesh.order", ConfigReader::show(m["order"]), "only for a geometry file (the box takes mesh.element)");
  } else if (r.given(m["parameters"])) {
    r.fail(m["parameters"], "mesh.parameters", ConfigReader::show(m["parameters"]), "only for a .geo geometry file (mesh.file)");
  }
  read_triple(r, m["box"], "mesh.box", c.mesh.box);
  read_triple(r, m["cells"], "mesh.cells", c.mesh.cells);
  c.mesh.solid_element = r.text(m["element"], "mesh.element", c.mesh.solid_element);
  c.mesh.force_quadrature = r.integer(m["force_quadrature"], "mesh.force_quadrature", c.mesh.force_quadrature);
  const YAML::Node d = r.given(root["dirichlet"]) ? root["dirichlet"] : YAML::Node(YAML::NodeType::Sequence);
  if (!d.IsSequence()) r.fail(d, "dirichlet", ConfigReader::show(d), "need a list of {group: name, components: [u, v, w]}");
  if (r.given(root["dirichlet"])) r.record(d, "dirichlet");
  for (std::size_t i = 0; i < d.size(); ++i) {
    const std::string key = "dirichlet[" + std::to_string(i) + "]";
    r.require_map(d[i], key, {"group", "components"});
    DirichletConfig dc;
    if (!r.given(d[i]["group"])) r.fail(d[i], key + ".group", "(missing)", "need the name (or tag) of a mesh group");
    dc.group = r.text(d[i]["group"], key + ".group", dc.group);
    const YAML::Node comps = d[i]["components"];
    if (r.given(comps)) {
      if (!comps.IsSequence() || comps.size() == 0) r.fail(comps, key + ".components", ConfigReader::show(comps), "need a non-empty list from {u, v, w}");
      r.record(comps, key + ".components");
      dc.components.clear();
      for (std::size_t k = 0; k < comps.size(); ++k) dc.components.push_back(r.text(comps[k], key + ".components[" + std::to_string(k) + "]", ""));
    }
    c.dirichlet.push_back(dc);
  }
}

ModelConfig read(const ConfigTree& config) {
  const YAML::Node& root = config.root;
  ModelConfig c;
  c.source = config.source;
  ConfigReader r(config, c.origins);
  // "ssm", "solver" and "control" are the sections of `ssmkit ssm` and `ssmkit control` (apps/ssmkit/ssm_config.cpp,
  // control_config.cpp), read there.
  if (root["model"])
    r.fail(root["model"], "model", ConfigReader::show(root["model"]),
           "a user's model given by files (user_model.hpp, load_user_model), not a model fem builds");
  r.require_map(root, "(root)", {"element", "element_variant", "geometry", "material", "mesh", "boundary", "dirichlet", "damping",
                                 "actuators", "outputs", "springs", "ssm", "solver", "control"});
  c.element = r.text(root["element"], "element", c.element);
  if (!contains(element_names(), c.element))
    r.fail(root["element"], "element", c.element, "unknown element; expected one of {" + join(element_names()) + "}");
  const bool beam = c.element == "von_karman_beam";
  const bool solid = c.element == "solid";
  if (r.given(root["dirichlet"]) && !solid) r.fail(root["dirichlet"], "dirichlet", ConfigReader::show(root["dirichlet"]), "only for element solid (beams and plates take boundary)");
  if (r.given(root["element_variant"])) {
    if (beam || solid) r.fail(root["element_variant"], "element_variant", ConfigReader::show(root["element_variant"]), "only for element von_karman_plate");
    c.element_variant = r.text(root["element_variant"], "element_variant", c.element_variant);
  }

  if (solid) read_solid(root, r, c);
  if (r.given(root["geometry"]) && !solid) {
    const YAML::Node g = root["geometry"];
    r.require_map(g, "geometry", beam ? std::set<std::string>{"length", "width", "thickness"}
                                      : std::set<std::string>{"length_x", "length_y", "thickness"});
    c.geometry.length = r.real(g["length"], "geometry.length", c.geometry.length);
    c.geometry.width = r.real(g["width"], "geometry.width", c.geometry.width);
    c.geometry.thickness = r.real(g["thickness"], "geometry.thickness", c.geometry.thickness);
    c.geometry.length_x = r.real(g["length_x"], "geometry.length_x", c.geometry.length_x);
    c.geometry.length_y = r.real(g["length_y"], "geometry.length_y", c.geometry.length_y);
  }
  if (r.given(root["material"])) {
    const YAML::Node m = root["material"];
    r.require_map(m, "material", {"youngs_modulus", "poisson_ratio", "density"});
    c.material.youngs_modulus = r.real(m["youngs_modulus"], "material.youngs_modulus", c.material.youngs_modulus);
    c.material.poisson_ratio = r.real(m["poisson_ratio"], "material.poisson_ratio", c.material.poisson_ratio);
    c.material.density = r.real(m["density"], "material.density", c.material.density);
  }
  if (r.given(root["mesh"]) && !solid) {
    const YAML::Node m = root["mesh"];
    r.require_map(m, "mesh", beam ? std::set<std::string>{"elements"} : std::set<std::string>{"nx", "ny", "diagonal"});
    c.mesh.elements = r.integer(m["elements"], "mesh.elements", c.mesh.elements);
    c.mesh.nx = r.integer(m["nx"], "mesh.nx", c.mesh.nx);
    c.mesh.ny = r.integer(m["ny"], "mesh.ny", c.mesh.ny);
    c.mesh.diagonal = r.choice(m["diagonal"], "mesh.diagonal", c.mesh.diagonal, {Diagonal::falling, Diagonal::rising, Diagonal::alternating});
  }
  if (!beam) c.boundary = solid ? "dirichlet" : "simply-supported";
  if (solid && r.given(root["boundary"]))
    r.fail(root["boundary"], "boundary", ConfigReader::show(root["boundary"]), "not for element solid: list dirichlet: [{group: x_min, components: [u, v, w]}]");
  c.boundary = r.text(root["boundary"], "boundary", c.boundary);
  if (r.given(root["damping"])) {
    const YAML::Node d = root["damping"];
    r.require_map(d, "damping", {"type", "alpha", "beta"});
    c.damping.type = r.choice(d["type"], "damping.type", c.damping.type, {DampingType::rayleigh, DampingType::none});
    c.damping.alpha = r.real(d["alpha"], "damping.alpha", c.damping.alpha);
    c.damping.beta = r.real(d["beta"], "damping.beta", c.damping.beta);
  }
  const auto list = [&](const char* name) {
    const YAML::Node n = root[name];
    if (!r.given(n)) return YAML::Node(YAML::NodeType::Sequence);
    if (!n.IsSequence()) r.fail(n, name, ConfigReader::show(n), "need a list of mappings");
    r.record(n, name);
    return n;
  };
  const YAML::Node actuators = list("actuators");
  for (std::size_t i = 0; i < actuators.size(); ++i) {
    const std::string key = "actuators[" + std::to_string(i) + "]";
    const YAML::Node a = actuators[i];
    r.require_map(a, key, solid ? std::set<std::string>{"name", "type", "magnitude", "x", "y", "z", "direction", "group"}
                                : std::set<std::string>{"name", "type", "magnitude", "x", "y", "direction"});
    ActuatorConfig ac;
    ac.type = solid ? r.choice(a["type"], key + ".type", ActuatorType::point,
                               {ActuatorType::point, ActuatorType::body, ActuatorType::traction, ActuatorType::pressure})
                    : r.choice(a["type"], key + ".type", ac.type, {ActuatorType::uniform, ActuatorType::point});
    ac.z = r.real(a["z"], key + ".z", ac.z);
    ac.name = r.text(a["name"], key + ".name", to_string(ac.type) + std::to_string(i));
    ac.magnitude = r.real(a["magnitude"], key + ".magnitude", ac.magnitude);
    ac.x = r.real(a["x"], key + ".x", ac.x);
    ac.y = r.real(a["y"], key + ".y", ac.y);
    ac.direction = r.text(a["direction"], key + ".direction", ac.direction);
    ac.group = r.text(a["group"], key + ".group", ac.group);
    c.actuators.push_back(ac);
  }
  const YAML::Node outputs = list("outputs");
  for (std::size_t i = 0; i < outputs.size(); ++i) {
    const std::string key = "outputs[" + std::to_string(i) + "]";
    const YAML::Node o = outputs[i];
    r.require_map(o, key, solid ? std::set<std::string>{"name", "x", "y", "z", "direction"} : std::set<std::string>{"name", "x", "y", "direction"});
    OutputConfig oc;
    oc.x = r.real(o["x"], key + ".x", oc.x);
    oc.z = r.real(o["z"], key + ".z", oc.z);
    oc.y = r.real(o["y"], key + ".y", oc.y);
    oc.direction = r.text(o["direction"], key + ".direction", oc.direction);
    oc.name = r.text(o["name"], key + ".name", oc.direction + std::to_string(i));
    c.outputs.push_back(oc);
  }
  if (solid && r.given(root["springs"]))
    r.fail(root["springs"], "springs", ConfigReader::show(root["springs"]), "only for element von_karman_beam or von_karman_plate");
  const YAML::Node springs = list("springs");
  for (std::size_t i = 0; i < springs.size(); ++i) {
    const std::string key = "springs[" + std::to_string(i) + "]";
    const YAML::Node sp = springs[i];
    r.require_map(sp, key, beam ? std::set<std::string>{"x", "direction", "stiffness"} : std::set<std::string>{"x", "y", "direction", "stiffness"});
    for (const char* k : {"x", "stiffness"})  // no useful default: a spring without them is a typo
      if (!r.given(sp[k])) r.fail(sp, key + "." + k, "(missing)", k == std::string("x") ? "need the spring's node coordinate (m)" : "need a stiffness > 0 (N/m or N m/rad)");
    if (!beam && !r.given(sp["y"])) r.fail(sp, key + ".y", "(missing)", "need the spring's node coordinate (m)");
    SpringConfig sc;
    sc.x = r.real(sp["x"], key + ".x", sc.x);
    sc.y = r.real(sp["y"], key + ".y", sc.y);
    sc.direction = r.text(sp["direction"], key + ".direction", sc.direction);
    sc.stiffness = r.real(sp["stiffness"], key + ".stiffness", sc.stiffness);
    c.springs.push_back(sc);
  }
  c.validate();
  return c;
}

}  // namespace

std::string to_string(DampingType type) {
  switch (type) {
    case DampingType::none: return "none";
    case DampingType::rayleigh: return "rayleigh";
    case DampingType::matrix: return "matrix";
  }
  return "unknown";
}

std::string to_string(ActuatorType type) {
  switch (type) {
    case ActuatorType::uniform: return "uniform";
    case ActuatorType::point: return "point";
    case ActuatorType::body: return "body";
    case ActuatorType::traction: return "traction";
    case ActuatorType::pressure: return "pressure";
  }
  return "unknown";
}

std::vector<std::string> element_names() { return {"von_karman_beam", "von_karman_plate", "solid"}; }
std::vector<std::string> element_variant_names() { return {"consistent", "yafec_trishell"}; }

std::vector<std::string> boundary_names(const std::string& element) {
  if (element == "von_karman_beam") return {"cantilever", "clamped-clamped", "clamped-pinned", "pinned-pinned", "free"};
  if (element == "solid") return {"dirichlet"};
  return plate_boundary_names();
}

void ModelConfig::validate() const {
  Violations v;
  // "file:12: key" for a key read from the file (or the nearest enclosing one), else "source: key".
  const auto at = [this](const std::string& key) {
    for (std::string k = key; !k.empty();) {
      if (const auto it = origins.find(k); it != origins.end()) return it->second + ": " + key;
      const auto cut = k.find_last_of(".[");
      k = cut == std::string::npos ? "" : k.substr(0, cut);
    }
    return source + ": " + key;
  };
  const auto check = [&v](bool ok, const std::string& key, double value, const std::string& expected) {
    if (!ok) v.add(key, shortest(value), expected);
  };
  const auto positive = [&](double value, const std::string& key, const char* what) {
    check(std::isfinite(value) && value > 0, at(key), value, std::string("need ") + what + " > 0");
  };
  v.require(contains(element_names(), element), at("element"), element, "unknown element; expected one of {" + join(element_names()) + "}");
  const bool beam = element == "von_karman_beam";
  v.require(contains(element_variant_names(), element_variant), at("element_variant"), element_variant,
            "unknown element variant; expected one of {" + join(element_variant_names()) + "}");
  v.require(!beam || element_variant == "consistent", at("element_variant"), element_variant,
            "only von_karman_plate has element variants");
  const bool solid = element == "solid";
  if (solid) {
    const char* axis[3] = {"x", "y", "z"};
    for (int d = 0; d < 3; ++d) {
      const std::string i = "[" + std::to_string(d) + "]";
      check(std::isfinite(mesh.box[d]) && mesh.box[d] > 0, at("mesh.box" + i), mesh.box[d], std::string("need a side length along ") + axis[d] + " > 0");
      v.require(mesh.cells[d] >= 1 && mesh.cells[d] <= 100000, at("mesh.cells" + i), mesh.cells[d], std::string("need 1..100000 cells along ") + axis[d]);
    }
    v.require(contains(solid_kind_names(), mesh.solid_element) ||
                  contains({"h8", "h20", "h27", "t4", "t10"}, mesh.solid_element),
              at("mesh.element"), mesh.solid_element, "unknown solid element; expected one of {hex8, hex20, hex27, tet4, tet10} (or h8, h20, h27, t4, t10)");
    v.require(mesh.order == 1 || mesh.order == 2, at("mesh.order"), mesh.order, "need 1 or 2 (the order of a mesh Gmsh generates from a geometry file)");
    v.require(mesh.force_quadrature >= 0 && mesh.force_quadrature <= 10, at("mesh.force_quadrature"), mesh.force_quadrature,
              "need 0 (exact for affine elements) or 1..10 Gauss points a direction");
    check(std::isfinite(geometry.thickness) && geometry.thickness >= 0, at("geometry.thickness"), geometry.thickness,
          "need an amplitude scale > 0 (0: the mesh's smallest side)");
    for (std::size_t i = 0; i < dirichlet.size(); ++i) {
      const std::string key = "dirichlet[" + std::to_string(i) + "]";
      v.require(!dirichlet[i].group.empty(), at(key + ".group"), dirichlet[i].group, "need the name (or tag) of a mesh group");
      v.require(!dirichlet[i].components.empty(), at(key + ".components"), "[]", "need a non-empty list from {u, v, w}");
      for (std::size_t k = 0; k < dirichlet[i].components.size(); ++k)
        v.require(contains({"u", "v", "w"}, dirichlet[i].components[k]), at(key + ".components[" + std::to_string(k) + "]"),
                  dirichlet[i].components[k], "need one of {u, v, w}");
    }
  } else if (beam) {
    positive(geometry.length, "geometry.length", "a length (m)");
    positive(geometry.width, "geometry.width", "a width (m)");
    v.require(mesh.elements >= 1, at("mesh.elements"), mesh.elements, "need at least 1 element");
  } else {
    positive(geometry.length_x, "geometry.length_x", "a side length (m)");
    positive(geometry.length_y, "geometry.length_y", "a side length (m)");
    v.require(mesh.nx >= 1, at("mesh.nx"), mesh.nx, "need at least 1 cell along x");
    v.require(mesh.ny >= 1, at("mesh.ny"), mesh.ny, "need at least 1 cell along y");
  }
  if (!solid) positive(geometry.thickness, "geometry.thickness", "a thickness (m)");
  positive(material.youngs_modulus, "material.youngs_modulus", "a Young's modulus (Pa)");
  positive(material.density, "material.density", "a density (kg/m^3)");
  check(std::isfinite(material.poisson_ratio) && material.poisson_ratio > -1 && material.poisson_ratio < 0.5,
            at("material.poisson_ratio"), material.poisson_ratio, "need a Poisson ratio in (-1, 0.5)");
  v.require(contains(boundary_names(element), boundary), at("boundary"), boundary,
            "unknown boundary condition for " + element + "; expected one of {" + join(boundary_names(element)) + "}");
  v.require(damping.type == DampingType::rayleigh || damping.type == DampingType::none, at("damping.type"), to_string(damping.type),
            "need rayleigh or none (a built model's C is Rayleigh or zero)");
  check(std::isfinite(damping.alpha) && damping.alpha >= 0, at("damping.alpha"), damping.alpha, "need a mass coefficient >= 0 (1/s)");
  check(std::isfinite(damping.beta) && damping.beta >= 0, at("damping.beta"), damping.beta, "need a stiffness coefficient >= 0 (s)");
  const auto components = beam    ? std::vector<std::string>{"u", "w", "theta"}
                          : solid ? std::vector<std::string>{"u", "v", "w"}
                                  : std::vector<std::string>{"u", "v", "w", "thx", "thy", "thz"};
  for (std::size_t i = 0; i < actuators.size(); ++i) {
    const auto& a = actuators[i];
    const std::string key = "actuators[" + std::to_string(i) + "]";
    const bool surface = a.type == ActuatorType::traction || a.type == ActuatorType::pressure;
    if (solid) v.require(a.type == ActuatorType::point || a.type == ActuatorType::body || surface, at(key + ".type"), to_string(a.type),
                         "need point, body, traction or pressure");
    else v.require(a.type == ActuatorType::uniform || a.type == ActuatorType::point, at(key + ".type"), to_string(a.type), "need uniform or point");
    check(std::isfinite(a.magnitude) && a.magnitude != 0, at(key + ".magnitude"), a.magnitude, "need a finite non-zero magnitude");
    check(std::isfinite(a.x) && std::isfinite(a.y), at(key + ".x"), a.x, "need finite coordinates");
    check(std::isfinite(a.z), at(key + ".z"), a.z, "need finite coordinates");
    if (a.type == ActuatorType::point || a.type == ActuatorType::body || a.type == ActuatorType::traction)
      v.require(contains(components, a.direction), at(key + ".direction"), a.direction, "need one of {" + join(components) + "}");
    if (surface) v.require(!a.group.empty(), at(key + ".group"), "(not given)", "need the mesh group of the loaded surface (a box face or a physical group)");
    else v.require(a.group.empty(), at(key + ".group"), a.group, "need no group: only traction and pressure load a surface group");
  }
  for (std::size_t i = 0; i < outputs.size(); ++i) {
    const auto& o = outputs[i];
    const std::string key = "outputs[" + std::to_string(i) + "]";
    v.require(contains(components, o.direction), at(key + ".direction"), o.direction, "need one of {" + join(components) + "}");
    check(std::isfinite(o.x) && std::isfinite(o.y) && std::isfinite(o.z), at(key + ".x"), o.x, "need finite coordinates");
  }
  v.require(!solid || springs.empty(), at("springs"), std::to_string(springs.size()) + " springs",
            "only for element von_karman_beam or von_karman_plate");
  // Inside the beam or the plate up to the node tolerance of build_model's node_at (1e-9 of the size).
  const double size = beam ? geometry.length : std::hypot(geometry.length_x, geometry.length_y);
  const auto within = [&](double value, double length) { return value >= -1e-9 * size && value <= length + 1e-9 * size; };
  for (std::size_t i = 0; i < springs.size(); ++i) {
    const SpringConfig& sp = springs[i];
    const std::string key = "springs[" + std::to_string(i) + "]";
    check(std::isfinite(sp.stiffness) && sp.stiffness > 0, at(key + ".stiffness"), sp.stiffness,
          "need a finite stiffness > 0 (N/m on a displacement, N m/rad on a rotation)");
    v.require(contains(components, sp.direction), at(key + ".direction"), sp.direction, "need one of {" + join(components) + "}");
    if (beam) {
      check(std::isfinite(sp.x) && within(sp.x, geometry.length), at(key + ".x"), sp.x,
            "need a position on the beam, 0 <= x <= geometry.length = " + shortest(geometry.length) + " m");
      check(sp.y == 0, at(key + ".y"), sp.y, "need y = 0 on the beam");
    } else if (!solid) {
      check(std::isfinite(sp.x) && within(sp.x, geometry.length_x), at(key + ".x"), sp.x,
            "need a position on the plate, 0 <= x <= geometry.length_x = " + shortest(geometry.length_x) + " m");
      check(std::isfinite(sp.y) && within(sp.y, geometry.length_y), at(key + ".y"), sp.y,
            "need a position on the plate, 0 <= y <= geometry.length_y = " + shortest(geometry.length_y) + " m");
    }
  }
  v.throw_if_any("model configuration");
}

ModelConfig read_model_config(const ConfigTree& config) {
  return read_config(config, [&] { return read(config); });
}

ModelConfig parse_model_config(const std::string& yaml_text, const std::string& source, const std::vector<std::string>& overrides) {
  return read_model_config(parse_config(yaml_text, source, overrides));
}

std::string read_config_text(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw Error("model file", path, "need a readable YAML file");
  std::stringstream buffer;
  buffer << in.rdbuf();
  return buffer.str();
}

ModelConfig load_model_config(const std::string& path, const std::vector<std::string>& overrides) {
  return read_model_config(load_config(path, overrides));
}

}  // namespace ssmkit::fem
