// Convergence of the simply supported von Kármán plate (SSMTool's vonKarmanPlate model:
// 1 m x 1 m x 10 mm aluminium, u, v, w fixed on the edges) under mesh refinement:
//  * first natural frequency vs 2 pi^2 sqrt(D / (rho h)) (Kirchhoff), observed order;
//  * centre deflection under q a^4 / (E h^4) = 100 by Newton, observed order and Richardson limit.
// Prints JSON. Run: build/benchmarks/bench_plate_convergence [max_cells (default 64)] [max_static_cells (default 64)]
#include <ssmkit/core/eigen_solver.hpp>
#include <ssmkit/core/sparse_factorization.hpp>
#include <ssmkit/core/timing.hpp>
#include <ssmkit/fem/assembly.hpp>
#include <ssmkit/fem/dof_map.hpp>
#include <ssmkit/fem/plate_model.hpp>

#include <nlohmann/json.hpp>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <iostream>
#include <numbers>

using namespace ssmkit::fem;
using ssmkit::Clock;
using ssmkit::seconds_since;

namespace {

constexpr double kE = 70e9, kNu = 0.33, kRho = 2700, kH = 0.01;

struct Plate {
  RectangleMesh mesh;
  DofMap dofs;
  Assembly assembly;
  double assembly_seconds;
};

Plate plate(int cells) {
  RectangleMeshOptions o;
  o.cells_x = o.cells_y = cells;
  RectangleMesh mesh = rectangle_triangle_mesh(o);
  DofMap dofs(mesh.mesh.node_count(), 6, plate_fixed_dofs(mesh, "simply-supported"));
  ShellTriangleOptions so;
  so.thickness = kH;
  const auto t0 = Clock::now();
  Assembly a = assemble(mesh.mesh, shell_triangle_factory({kE, kNu, kRho}, so), dofs);
  const double t = seconds_since(t0);
  return {std::move(mesh), std::move(dofs), std::move(a), t};
}

double lowest_frequency(const Assembly& a) {
  ssmkit::SymmetricEigenOptions o;
  o.count = 1;
  const ssmkit::SymmetricEigenResult r = ssmkit::symmetric_eigenpairs(a.K, a.M, o);
  if (!r.summary.converged) std::fprintf(stderr, "eigen solver: %s\n", r.summary.message.c_str());
  return std::sqrt(r.eigenvalues(0));
}

double centre_deflection(const Plate& p, double q, int cells) {
  const Assembly& a = p.assembly;
  Eigen::VectorXd x = Eigen::VectorXd::Zero(a.K.rows());
  for (int s = 1; s <= 4; ++s) {
    const Eigen::VectorXd load = q * s / 4 * a.transverse_load;
    for (int it = 0; it < 30; ++it) {
      const Eigen::VectorXd r = a.K * x + (*a.force)(x) - load;
      if (r.norm() < 1e-10 * load.norm()) break;
      // a fresh factorisation each step: the pattern of K + K_t(x) is the same, but this keeps
      // the benchmark independent of that
      ssmkit::SparseFactorization<double> solver(ssmkit::FactorizationBackend::automatic, true);
      solver.factorize(Eigen::SparseMatrix<double>(a.K + a.force->tangent(x)));
      x -= solver.solve(r).col(0);
    }
  }
  return x(p.dofs.free_index(6 * ((cells / 2) * (cells + 1) + cells / 2) + 2));
}

}  // namespace

int main(int argc, char** argv) {
  const int max_cells = argc > 1 ? std::atoi(argv[1]) : 64;
  const int max_static = argc > 2 ? std::atoi(argv[2]) : 64;
  const double d = kE * kH * kH * kH / (12 * (1 - kNu * kNu));
  const double exact = 2 * std::numbers::pi * std::numbers::pi * std::sqrt(d / (kRho * kH));
  const double q = 100 * kE * std::pow(kH, 4);
  nlohmann::json out;
  out["model"] = "simply supported immovable square plate, 1 m x 1 m x 10 mm, E = 70 GPa, nu = 0.33, rho = 2700";
  out["kirchhoff_omega_1_rad_s"] = exact;
  out["static_load_parameter_q_a4_over_E_h4"] = 100;
  double previous_error = 0, previous_w = 0, previous_dw = 0;
  for (int cells = 4; cells <= max_cells; cells *= 2) {
    const Plate p = plate(cells);
    nlohmann::json row;
    row["cells"] = cells;
    row["free_dof"] = p.dofs.free_count();
    row["assembly_seconds"] = p.assembly_seconds;
    const auto t0 = Clock::now();
    const double w1 = lowest_frequency(p.assembly);
    row["eigen_seconds"] = seconds_since(t0);
    const double error = std::abs(w1 - exact) / exact;
    row["omega_1_rad_s"] = w1;
    row["omega_1_relative_error"] = error;
    if (previous_error > 0) row["omega_1_observed_order"] = std::log2(previous_error / error);
    previous_error = error;
    if (cells >= 8 && cells <= max_static) {
      const auto t1 = Clock::now();
      const double w = centre_deflection(p, q, cells);
      row["static_seconds"] = seconds_since(t1);
      row["static_centre_w_over_h"] = w / kH;
      if (previous_w != 0) {
        const double dw = w - previous_w;
        if (previous_dw != 0) {
          const double order = std::log2(std::abs(previous_dw / dw));
          row["static_observed_order"] = order;
          row["static_richardson_w_over_h"] = (w + dw / (std::pow(2.0, order) - 1)) / kH;
        }
        previous_dw = dw;
      }
      previous_w = w;
    }
    out["meshes"].push_back(row);
    std::fprintf(stderr, "%d x %d done\n", cells, cells);
  }
  std::cout << out.dump(2) << std::endl;
}
