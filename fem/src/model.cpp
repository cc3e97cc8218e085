#include <ssmkit/fem/model.hpp>

#include <ssmkit/core/error.hpp>
#include <ssmkit/core/timing.hpp>
#include "damping.hpp"
#include "shortest_number.hpp"
#include <ssmkit/fem/beam_element.hpp>
#include <ssmkit/fem/beam_mesh.hpp>
#include <ssmkit/fem/plate_model.hpp>
#include "solid_model.hpp"

#include <algorithm>
#include <cmath>

namespace ssmkit::fem {

namespace {

struct Discretisation {
  Mesh mesh;
  int dofs_per_node = 0;
  std::vector<std::string> components;
  ElementFactory factory;
  std::vector<Eigen::Index> fixed;
};

Discretisation beam(const ModelConfig& c) {
  Discretisation d;
  d.mesh = beam_mesh(c.geometry.length, c.mesh.elements);
  d.dofs_per_node = 3;
  d.components = dof_component_names(VonKarmanKind::beam);
  const BeamSection section{c.geometry.thickness, c.geometry.width};
  const Material material = c.material;
  d.factory = [section, material](Eigen::Index, const Eigen::MatrixXd& xyz) {
    return std::make_unique<VonKarmanBeamElement>(xyz(0, 0), xyz(1, 0), material, section);
  };
  const Eigen::Index last = d.mesh.node_count() - 1;
  const auto fix = [&](Eigen::Index node, std::initializer_list<int> comps) {
    for (int comp : comps) d.fixed.push_back(node * 3 + comp);
  };
  if (c.boundary == "cantilever") fix(0, {0, 1, 2});
  else if (c.boundary == "clamped-clamped") fix(0, {0, 1, 2}), fix(last, {0, 1, 2});
  else if (c.boundary == "clamped-pinned") fix(0, {0, 1, 2}), fix(last, {0, 1});  // the hinge at x = L is axially immovable
  else if (c.boundary == "pinned-pinned") fix(0, {0, 1}), fix(last, {0, 1});  // axially immovable hinges
  return d;
}

Discretisation plate(const ModelConfig& c) {
  Discretisation d;
  RectangleMeshOptions mesh;
  mesh.length_x = c.geometry.length_x;
  mesh.length_y = c.geometry.length_y;
  mesh.cells_x = c.mesh.nx;
  mesh.cells_y = c.mesh.ny;
  mesh.diagonal = c.mesh.diagonal;
  const RectangleMesh rectangle = rectangle_triangle_mesh(mesh);
  d.fixed = plate_fixed_dofs(rectangle, c.boundary, c.source + ": boundary");
  d.mesh = rectangle.mesh;
  d.dofs_per_node = 6;
  d.components = dof_component_names(VonKarmanKind::plate);
  if (c.element_variant == "yafec_trishell") {
    d.factory = yafec_shell_triangle_factory(c.material, c.geometry.thickness);
  } else {
    ShellTriangleOptions options;
    options.thickness = c.geometry.thickness;
    d.factory = shell_triangle_factory(c.material, options);
  }
  return d;
}

Discretisation discretise(const ModelConfig& c) {
  if (c.element == "von_karman_beam") return beam(c);
  if (c.element == "von_karman_plate") return plate(c);
  throw Error(c.source + ": element", c.element, "unknown element");
}

using detail::shortest;

int component_index(const std::vector<std::string>& components, const std::string& name, const std::string& key) {
  const auto it = std::find(components.begin(), components.end(), name);
  if (it == components.end()) throw Error(key, name, "unknown DOF direction");
  return static_cast<int>(it - components.begin());
}

}  // namespace

Eigen::Index node_at(const Mesh& mesh, double x, double y, const std::string& key) {
  const Eigen::RowVector3d target(x, y, 0.0);
  Eigen::Index best = 0;
  const double distance = (mesh.nodes.rowwise() - target).rowwise().norm().minCoeff(&best);
  const double size = (mesh.nodes.colwise().maxCoeff() - mesh.nodes.colwise().minCoeff()).norm();
  if (!(distance <= 1e-9 * std::max(size, 1e-300)))
    throw Error(key, "(" + shortest(x) + ", " + shortest(y) + ")",
                "need the coordinates of a mesh node (nearest node is " + to_display(distance) + " m away)");
  return best;
}

FemModel build_model(const ModelConfig& config, const BuildOptions& options) {
  config.validate();
  if (config.element == "solid") return detail::build_solid_model(config, options);
  const auto start = Clock::now();
  Discretisation d = discretise(config);
  DofMap dofs(d.mesh.node_count(), d.dofs_per_node, d.fixed);
  FemModel model{config, std::move(d.mesh), d.components, std::move(dofs), {}, nullptr, {}, 0.0, nullptr};
  Assembly a = assemble(model.mesh, d.factory, model.dofs);
  const std::string src = config.source + ": ";
  // Springs go into K (and B) before C = alpha M + beta K is formed, so every use of K sees them.
  std::vector<GroundSpring> springs;
  std::vector<Eigen::Index> sprung;  // full DOF, for the rigid-body check
  for (std::size_t i = 0; i < config.springs.size(); ++i) {
    const SpringConfig& sc = config.springs[i];
    const std::string key = src + "springs[" + std::to_string(i) + "]";
    const Eigen::Index node = node_at(model.mesh, sc.x, sc.y, key + ".x");
    const int comp = component_index(model.components, sc.direction, key + ".direction");
    const Eigen::Index full = model.dofs.full_index(node, comp);
    const Eigen::Index f = model.dofs.free_index(full);
    if (f < 0) throw Error(key + ".direction", sc.direction, "need a free DOF (this one is fixed by the boundary condition, so the spring would do nothing)");
    springs.push_back({f, sc.stiffness});
    sprung.push_back(full);
  }
  add_ground_springs(a, springs, src + "springs");
  MechanicalSystem& s = model.system;
  s.M = std::move(a.M);
  s.K = std::move(a.K);
  detail::apply_damping(s, config.damping.type, config.damping.alpha, config.damping.beta);
  model.force = a.force;
  s.force = a.force;
  model.transverse_load = a.transverse_load;
  // Built models are undamped or Rayleigh-damped, so C = alpha M + beta K holds through B too.
  s.strain.B = std::move(a.B);
  if (s.rayleigh) s.strain.alpha = s.rayleigh->alpha, s.strain.beta = s.rayleigh->beta;
  s.amplitude_scale = config.geometry.thickness;
  const Eigen::Index n = model.dofs.free_count();
  s.actuators = Eigen::MatrixXd::Zero(n, static_cast<Eigen::Index>(config.actuators.size()));
  for (std::size_t i = 0; i < config.actuators.size(); ++i) {
    const ActuatorConfig& ac = config.actuators[i];
    const std::string key = src + "actuators[" + std::to_string(i) + "]";
    if (ac.type == ActuatorType::uniform) {
      s.actuators.col(i) = ac.magnitude * model.transverse_load;
    } else {
      const Eigen::Index node = node_at(model.mesh, ac.x, ac.y, key + ".x");
      const int comp = component_index(model.components, ac.direction, key + ".direction");
      const Eigen::Index f = model.dofs.free_index(model.dofs.full_index(node, comp));
      if (f < 0) throw Error(key + ".direction", ac.direction, "need a free DOF (this one is fixed by the boundary condition)");
      s.actuators(f, i) = ac.magnitude;
    }
    s.actuator_names.push_back(ac.name);
  }
  std::vector<Eigen::Triplet<double>> h;
  for (std::size_t i = 0; i < config.outputs.size(); ++i) {
    const OutputConfig& oc = config.outputs[i];
    const std::string key = src + "outputs[" + std::to_string(i) + "]";
    const Eigen::Index node = node_at(model.mesh, oc.x, oc.y, key + ".x");
    const int comp = component_index(model.components, oc.direction, key + ".direction");
    const Eigen::Index f = model.dofs.free_index(model.dofs.full_index(node, comp));
    if (f < 0) throw Error(key + ".direction", oc.direction, "need a free DOF (this one is fixed by the boundary condition)");
    h.emplace_back(static_cast<int>(i), static_cast<int>(f), 1.0);
    s.output_names.push_back(oc.name);
  }
  s.outputs.resize(static_cast<Eigen::Index>(config.outputs.size()), n);
  s.outputs.setFromTriplets(h.begin(), h.end());
  s.validate();
  try {
    require_rigid_body_motion_suppressed(model.mesh, model.force->kind(), model.dofs, sprung);
    if (options.check_positive_definite) require_positive_definite_stiffness(s.K);
  } catch (const Error& e) {
    throw Error(src + "boundary = " + config.boundary + (sprung.empty() ? "" : " with springs") + ": " + e.what());
  }
  model.assembly_seconds = seconds_since(start);
  return model;
}

BaseTranslation base_translation(const FemModel& model, const std::string& direction, const std::string& key) {
  require(model.config.element != "solid", key, direction, "a base excitation of element von_karman_beam or von_karman_plate");
  const int comp = component_index(model.components, direction, key);
  require(direction == "u" || direction == "v" || direction == "w", key, direction,
          "a translation direction (u, v or w; a rotation such as " + direction + " is not a rigid translation)");
  // The mesh without supports: its full mass matrix, so that (M r) includes the coupling of the free DOF to the
  // supports' (a consistent mass matrix couples the first free nodes to them).
  Discretisation d = discretise(model.config);
  const DofMap all(d.mesh.node_count(), d.dofs_per_node, {});
  const Assembly full = assemble(d.mesh, d.factory, all);
  Eigen::VectorXd r = Eigen::VectorXd::Zero(all.full_count());
  for (Eigen::Index node = 0; node < d.mesh.node_count(); ++node) r(all.full_index(node, comp)) = 1;
  // A rigid translation: no elastic force (K r = 0 to rounding).
  const Eigen::VectorXd Kr = full.K * r;
  const double scale = Eigen::VectorXd(full.K.cwiseAbs() * r).maxCoeff();
  require(Kr.cwiseAbs().maxCoeff() <= 1e-10 * scale, key, direction, "a rigid translation of the structure (K r = 0)");
  BaseTranslation out;
  out.field = model.dofs.restrict(r);
  out.inertia = model.dofs.restrict(full.M * r);
  require(out.field.cwiseAbs().maxCoeff() > 0, key, direction,
          "a direction the structure moves in: every DOF along it is constrained (r = 0 on the free DOF)");
  const Eigen::VectorXd free_part = model.dofs.expand(out.field);
  require((r - free_part).cwiseAbs().maxCoeff() > 0, key, direction,
          "a direction the boundary constrains (the supports move the structure; here no support holds " + direction + ")");
  return out;
}

}  // namespace ssmkit::fem
