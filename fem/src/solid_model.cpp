#include "solid_model.hpp"
#include "damping.hpp"

#include <ssmkit/core/error.hpp>
#include <ssmkit/core/timing.hpp>
#include <ssmkit/fem/gmsh_mesh.hpp>
#include <ssmkit/fem/solid_assembly.hpp>
#include <ssmkit/fem/solid_mesh.hpp>
#include <ssmkit/fem/solid_surface.hpp>

#include <algorithm>
#include <filesystem>
#include <string>

namespace ssmkit::fem::detail {

namespace {

const std::vector<std::string> kComponents{"u", "v", "w"};

int component(const std::string& name) {
  return static_cast<int>(std::find(kComponents.begin(), kComponents.end(), name) - kComponents.begin());
}

// "file:12: key" for a key read from the file (or its nearest enclosing key), else "source: key".
std::string at(const ModelConfig& c, const std::string& key) {
  for (std::string k = key; !k.empty();) {
    if (const auto it = c.origins.find(k); it != c.origins.end()) return it->second + ": " + key;
    const auto cut = k.find_last_of(".[");
    k = cut == std::string::npos ? "" : k.substr(0, cut);
  }
  return c.source + ": " + key;
}

SolidMesh solid_mesh(const ModelConfig& c) {
  if (!c.mesh.file.empty()) {
    const std::filesystem::path file(c.mesh.file);
    const std::string path = file.is_absolute() ? file.string() : (std::filesystem::path(c.source).parent_path() / file).string();
    return read_gmsh_mesh(path, at(c, "mesh.file"), c.mesh.order, c.mesh.parameters);
  }
  BoxMeshOptions box;
  box.size = c.mesh.box;
  box.cells = c.mesh.cells;
  box.kind = solid_kind_from_string(c.mesh.solid_element, at(c, "mesh.element"));
  return box_mesh(box);
}

}  // namespace

FemModel build_solid_model(const ModelConfig& config, const BuildOptions& options) {
  const auto start = Clock::now();
  const SolidMesh mesh = solid_mesh(config);
  std::vector<Eigen::Index> fixed;
  for (std::size_t i = 0; i < config.dirichlet.size(); ++i) {
    const DirichletConfig& d = config.dirichlet[i];
    const NodeGroup& group = mesh.group(d.group, at(config, "dirichlet[" + std::to_string(i) + "].group"));
    for (Eigen::Index node : group.nodes)
      for (const std::string& name : d.components) fixed.push_back(3 * node + component(name));
  }
  FemModel model{config, mesh.mesh, kComponents, DofMap(mesh.mesh.node_count(), 3, fixed), {}, nullptr, {}, 0.0, nullptr};
  if (!(config.geometry.thickness > 0))
    model.config.geometry.thickness = (mesh.mesh.nodes.colwise().maxCoeff() - mesh.mesh.nodes.colwise().minCoeff()).minCoeff();
  SolidAssemblyOptions assembly_options;
  assembly_options.force_points_per_direction = config.mesh.force_quadrature;
  SolidAssembly a = assemble_solid(mesh, config.material, model.dofs, assembly_options);
  MechanicalSystem& s = model.system;
  s.M = std::move(a.M);
  s.K = std::move(a.K);
  detail::apply_damping(s, config.damping.type, config.damping.alpha, config.damping.beta);
  s.amplitude_scale = model.config.geometry.thickness;  // no strain form: the solid's K is assembled
  model.solid_force = a.force;
  s.force = a.force;
  const Eigen::Index n = model.dofs.free_count();
  // the free DOF of component `name` of the node nearest (x, y, z), or an Error naming `key`
  const auto free_dof = [&](double x, double y, double z, const std::string& name, const std::string& key) {
    const Eigen::Index node = nearest_node(model.mesh, Eigen::Vector3d(x, y, z));
    const Eigen::Index f = model.dofs.free_index(model.dofs.full_index(node, component(name)));
    if (f < 0)
      throw Error(at(config, key + ".direction"), name,
                  "need a free DOF (the node nearest the point, " + std::to_string(node) + " at (" + to_display(model.mesh.nodes(node, 0)) + ", " +
                      to_display(model.mesh.nodes(node, 1)) + ", " + to_display(model.mesh.nodes(node, 2)) + "), is fixed in " + name + ")");
    return f;
  };
  s.actuators = Eigen::MatrixXd::Zero(n, static_cast<Eigen::Index>(config.actuators.size()));
  for (std::size_t i = 0; i < config.actuators.size(); ++i) {
    const ActuatorConfig& ac = config.actuators[i];
    const std::string key = "actuators[" + std::to_string(i) + "]";
    if (ac.type == ActuatorType::body) {
      s.actuators.col(static_cast<Eigen::Index>(i)) = ac.magnitude * a.body_loads.col(component(ac.direction));
    } else if (ac.type == ActuatorType::traction || ac.type == ActuatorType::pressure) {
      const NodeGroup& group = mesh.group(ac.group, at(config, key + ".group"));
      const std::vector<SolidFace> faces = boundary_faces(mesh, group);
      if (faces.empty())
        throw Error(at(config, key + ".group"), ac.group,
                    "a surface group: none of its " + std::to_string(group.nodes.size()) + " nodes bound a whole element face of " + mesh.source);
      Eigen::Vector3d traction = Eigen::Vector3d::Zero();
      if (ac.type == ActuatorType::traction) traction(component(ac.direction)) = ac.magnitude;
      const SurfaceLoad load = surface_load(mesh, faces, traction, ac.type == ActuatorType::pressure ? ac.magnitude : 0.0);
      for (Eigen::Index node = 0; node < load.nodal.rows(); ++node)
        for (int c = 0; c < 3; ++c)
          if (const Eigen::Index f = model.dofs.free_index(model.dofs.full_index(node, c)); f >= 0)
            s.actuators(f, static_cast<Eigen::Index>(i)) = load.nodal(node, c);
    } else {
      s.actuators(free_dof(ac.x, ac.y, ac.z, ac.direction, key), static_cast<Eigen::Index>(i)) = ac.magnitude;
    }
    s.actuator_names.push_back(ac.name);
  }
  std::vector<Eigen::Triplet<double>> h;
  for (std::size_t i = 0; i < config.outputs.size(); ++i) {
    const OutputConfig& oc = config.outputs[i];
    h.emplace_back(static_cast<int>(i), static_cast<int>(free_dof(oc.x, oc.y, oc.z, oc.direction, "outputs[" + std::to_string(i) + "]")), 1.0);
    s.output_names.push_back(oc.name);
  }
  s.outputs.resize(static_cast<Eigen::Index>(config.outputs.size()), n);
  s.outputs.setFromTriplets(h.begin(), h.end());
  s.validate();
  try {
    require_solid_rigid_motion_suppressed(mesh, model.dofs);
    if (options.check_positive_definite) require_positive_definite_stiffness(s.K);
  } catch (const Error& e) {
    throw Error(at(config, "dirichlet") + ": " + e.what());
  }
  model.assembly_seconds = seconds_since(start);
  return model;
}

}  // namespace ssmkit::fem::detail
