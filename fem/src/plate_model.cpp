#include <ssmkit/fem/plate_model.hpp>

#include <ssmkit/core/error.hpp>

#include <cmath>
#include <memory>

namespace ssmkit::fem {

ElementFactory shell_triangle_factory(const Material& material, const ShellTriangleOptions& options) {
  material.validate();
  options.validate();
  return [material, options](Eigen::Index, const Eigen::MatrixXd& coordinates) -> std::unique_ptr<Element> {
    require(coordinates.rows() == 3 && coordinates.cols() == 3, "shell_triangle_factory: coordinates",
            std::to_string(coordinates.rows()) + " x " + std::to_string(coordinates.cols()), "need 3 nodes x 3 coordinates");
    return std::make_unique<ShellTriangle>(Eigen::Matrix3d(coordinates), material, options);
  };
}

ElementFactory yafec_shell_triangle_factory(const Material& material, double thickness) {
  material.validate();
  require(std::isfinite(thickness) && thickness > 0, "yafec_shell_triangle_factory: thickness", thickness,
          "need a finite thickness > 0 (m)");
  return [material, thickness](Eigen::Index, const Eigen::MatrixXd& coordinates) -> std::unique_ptr<Element> {
    require(coordinates.rows() == 3 && coordinates.cols() == 3, "yafec_shell_triangle_factory: coordinates",
            std::to_string(coordinates.rows()) + " x " + std::to_string(coordinates.cols()), "need 3 nodes x 3 coordinates");
    return std::make_unique<YafecShellTriangle>(Eigen::Matrix3d(coordinates), material, thickness);
  };
}

std::vector<std::string> plate_boundary_names() { return {"simply-supported", "clamped", "free"}; }

std::vector<Eigen::Index> plate_fixed_dofs(const RectangleMesh& mesh, const std::string& boundary, const std::string& key) {
  int components = 0;
  if (boundary == "simply-supported") components = 3;
  else if (boundary == "clamped") components = 6;
  else if (boundary != "free")
    throw Error(key, "\"" + boundary + "\"", "expected one of simply-supported, clamped, free");
  std::vector<Eigen::Index> fixed;
  fixed.reserve(mesh.boundary.size() * components);
  for (int node : mesh.boundary)
    for (int c = 0; c < components; ++c) fixed.push_back(6 * Eigen::Index(node) + c);
  return fixed;
}

}  // namespace ssmkit::fem
