#include <ssmkit/fem/model_config.hpp>
#include <ssmkit/fem/plate_model.hpp>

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

namespace ssmkit::fem {

namespace {

using detail::join;
using detail::shortest;

bool contains(const std::vector<std::string>& names, const std::string& name) {
  return std::find(names.begin(), names.end(), name) != names.end();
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
  r.require_map(root, "(root)", {"element", "element_variant", "geometry", "material", "mesh", "boundary", "damping", "actuators",
                                 "outputs", "ssm", "solver", "control"});
  c.element = r.text(root["element"], "element", c.element);
  if (!contains(element_names(), c.element))
    r.fail(root["element"], "element", c.element, "unknown element; expected one of {" + join(element_names()) + "}");
  const bool beam = c.element == "von_karman_beam";
  if (r.given(root["element_variant"])) {
    if (beam) r.fail(root["element_variant"], "element_variant", ConfigReader::show(root["element_variant"]), "only for element von_karman_plate");
    c.element_variant = r.text(root["element_variant"], "element_variant", c.element_variant);
  }

  if (r.given(root["geometry"])) {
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
  if (r.given(root["mesh"])) {
    const YAML::Node m = root["mesh"];
    r.require_map(m, "mesh", beam ? std::set<std::string>{"elements"} : std::set<std::string>{"nx", "ny", "diagonal"});
    c.mesh.elements = r.integer(m["elements"], "mesh.elements", c.mesh.elements);
    c.mesh.nx = r.integer(m["nx"], "mesh.nx", c.mesh.nx);
    c.mesh.ny = r.integer(m["ny"], "mesh.ny", c.mesh.ny);
    c.mesh.diagonal = r.choice(m["diagonal"], "mesh.diagonal", c.mesh.diagonal, {Diagonal::falling, Diagonal::rising, Diagonal::alternating});
  }
  if (!beam) c.boundary = "simply-supported";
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
    r.require_map(a, key, {"name", "type", "magnitude", "x", "y", "direction"});
    ActuatorConfig ac;
    ac.type = r.choice(a["type"], key + ".type", ac.type, {ActuatorType::uniform, ActuatorType::point});
    ac.name = r.text(a["name"], key + ".name", to_string(ac.type) + std::to_string(i));
    ac.magnitude = r.real(a["magnitude"], key + ".magnitude", ac.magnitude);
    ac.x = r.real(a["x"], key + ".x", ac.x);
    ac.y = r.real(a["y"], key + ".y", ac.y);
    ac.direction = r.text(a["direction"], key + ".direction", ac.direction);
    c.actuators.push_back(ac);
  }
  const YAML::Node outputs = list("outputs");
  for (std::size_t i = 0; i < outputs.size(); ++i) {
    const std::string key = "outputs[" + std::to_string(i) + "]";
    const YAML::Node o = outputs[i];
    r.require_map(o, key, {"name", "x", "y", "direction"});
    OutputConfig oc;
    oc.x = r.real(o["x"], key + ".x", oc.x);
    oc.y = r.real(o["y"], key + ".y", oc.y);
    oc.direction = r.text(o["direction"], key + ".direction", oc.direction);
    oc.name = r.text(o["name"], key + ".name", oc.direction + std::to_string(i));
    c.outputs.push_back(oc);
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

std::string to_string(ActuatorType type) { return type == ActuatorType::point ? "point" : "uniform"; }

std::vector<std::string> element_names() { return {"von_karman_beam", "von_karman_plate"}; }
std::vector<std::string> element_variant_names() { return {"consistent", "yafec_trishell"}; }

std::vector<std::string> boundary_names(const std::string& element) {
  if (element == "von_karman_beam") return {"cantilever", "clamped-clamped", "pinned-pinned", "free"};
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
  if (beam) {
    positive(geometry.length, "geometry.length", "a length (m)");
    positive(geometry.width, "geometry.width", "a width (m)");
    v.require(mesh.elements >= 1, at("mesh.elements"), mesh.elements, "need at least 1 element");
  } else {
    positive(geometry.length_x, "geometry.length_x", "a side length (m)");
    positive(geometry.length_y, "geometry.length_y", "a side length (m)");
    v.require(mesh.nx >= 1, at("mesh.nx"), mesh.nx, "need at least 1 cell along x");
    v.require(mesh.ny >= 1, at("mesh.ny"), mesh.ny, "need at least 1 cell along y");
  }
  positive(geometry.thickness, "geometry.thickness", "a thickness (m)");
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
  const auto components = beam ? std::vector<std::string>{"u", "w", "theta"} : std::vector<std::string>{"u", "v", "w", "thx", "thy", "thz"};
  for (std::size_t i = 0; i < actuators.size(); ++i) {
    const auto& a = actuators[i];
    const std::string key = "actuators[" + std::to_string(i) + "]";
    check(std::isfinite(a.magnitude) && a.magnitude != 0, at(key + ".magnitude"), a.magnitude, "need a finite non-zero magnitude");
    check(std::isfinite(a.x) && std::isfinite(a.y), at(key + ".x"), a.x, "need finite coordinates");
    if (a.type == ActuatorType::point)
      v.require(contains(components, a.direction), at(key + ".direction"), a.direction, "need one of {" + join(components) + "}");
  }
  for (std::size_t i = 0; i < outputs.size(); ++i) {
    const auto& o = outputs[i];
    const std::string key = "outputs[" + std::to_string(i) + "]";
    v.require(contains(components, o.direction), at(key + ".direction"), o.direction, "need one of {" + join(components) + "}");
    check(std::isfinite(o.x) && std::isfinite(o.y), at(key + ".x"), o.x, "need finite coordinates");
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
