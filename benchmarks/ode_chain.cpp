// Time integration of a damped, forced chain of N masses with cubic springs on CVODE's BDF,
// through the two sparse Newton paths of ssmkit::integrate:
//   mechanical: (M + gamma C + gamma^2 K_t) by CHOLMOD, N x N;
//   first_order: B z' = f with B = [I 0; 0 M], (B - gamma J) by UMFPACK, 2N x 2N.
// Prints one JSON object (timings, CVODE statistics, largest difference between the paths).
//
// Run: build/benchmarks/bench_ode_chain [N = 1000] [T = 1]   (a few seconds; cost grows ~ N T)
#include <ssmkit/core/ode.hpp>
#include <ssmkit/core/timing.hpp>

#include <nlohmann/json.hpp>

#include <cmath>
#include <cstdlib>
#include <iostream>
#include <vector>

namespace {

using Sparse = Eigen::SparseMatrix<double>;
using Eigen::VectorXd;
using ssmkit::Clock;
using ssmkit::seconds_since;

/// tridiag(off, diag, off) of size n.
Sparse tridiagonal(int n, double diag, double off) {
  std::vector<Eigen::Triplet<double>> t;
  t.reserve(3 * static_cast<std::size_t>(n));
  for (int i = 0; i < n; ++i) {
    t.emplace_back(i, i, diag);
    if (i + 1 < n) {
      t.emplace_back(i, i + 1, off);
      t.emplace_back(i + 1, i, off);
    }
  }
  Sparse a(n, n);
  a.setFromTriplets(t.begin(), t.end());
  return a;
}

/// Element elongations u_e = x_e - x_{e-1}, e = 0..n, fixed walls: D x with D (n+1) x n.
Sparse difference_operator(int n) {
  std::vector<Eigen::Triplet<double>> t;
  for (int e = 0; e <= n; ++e) {
    if (e < n) t.emplace_back(e, e, 1.0);
    if (e > 0) t.emplace_back(e, e - 1, -1.0);
  }
  Sparse d(n + 1, n);
  d.setFromTriplets(t.begin(), t.end());
  return d;
}

nlohmann::json describe(const ssmkit::Trajectory& tr, double seconds) {
  const auto& s = tr.summary;
  return {{"success", s.success},          {"message", s.message},
          {"seconds", seconds},            {"steps", s.steps},
          {"rhs_evaluations", s.rhs_evaluations}, {"jacobian_evaluations", s.jacobian_evaluations},
          {"linear_setups", s.linear_setups},     {"factorizations", s.factorizations},
          {"symbolic_analyses", s.symbolic_analyses}, {"nonlinear_iterations", s.nonlinear_iterations}};
}

}  // namespace

int main(int argc, char** argv) {
  const int n = argc > 1 ? std::atoi(argv[1]) : 1000;
  const double end_time = argc > 2 ? std::atof(argv[2]) : 1.0;
  const double h = 1.0 / (n + 1), mass = 1.0, stiffness = 1.0, kappa = 50.0;
  // FE-like scaling: element mass m h, element stiffness k / h; consistent mass matrix.
  const Sparse M = tridiagonal(n, 4.0 * mass * h / 6.0, mass * h / 6.0);
  const Sparse K = tridiagonal(n, 2.0 * stiffness / h, -stiffness / h);
  const Sparse C = 0.05 * M + 1e-4 * K;
  const Sparse D = difference_operator(n);
  const Sparse Dt = D.transpose();
  const double cubic = kappa / (h * h * h);  // elongation^3 stiffness per element

  ssmkit::MechanicalOde mech;
  mech.M = M;
  mech.C = C;
  mech.K = K;
  mech.force = [&](const Eigen::Ref<const VectorXd>& x, Eigen::Ref<VectorXd> f) {
    const VectorXd u = D * x;
    f = Dt * (cubic * u.array().cube()).matrix();
  };
  mech.force_tangent = [&](const Eigen::Ref<const VectorXd>& x) {
    const VectorXd u = D * x;
    const VectorXd w = 3 * cubic * u.array().square();
    return Sparse(Dt * w.asDiagonal() * D);
  };
  mech.external = [&](double t, const Eigen::Ref<const VectorXd>&, const Eigen::Ref<const VectorXd>&,
                      Eigen::Ref<VectorXd> g) {
    g.setZero();
    g(n / 3) = 0.05 * std::sin(3.0 * t);
  };

  // The same system as B z' = f(t, z).
  ssmkit::FirstOrderOde first;
  {
    std::vector<Eigen::Triplet<double>> t;
    for (int i = 0; i < n; ++i) t.emplace_back(i, i, 1.0);
    for (int k = 0; k < M.outerSize(); ++k)
      for (Sparse::InnerIterator it(M, k); it; ++it) t.emplace_back(n + it.row(), n + it.col(), it.value());
    first.mass.resize(2 * n, 2 * n);
    first.mass.setFromTriplets(t.begin(), t.end());
  }
  first.rhs = [&](double t, const Eigen::Ref<const VectorXd>& z, Eigen::Ref<VectorXd> f) {
    VectorXd force(n), g(n);
    mech.force(z.head(n), force);
    mech.external(t, z.head(n), z.tail(n), g);
    f.head(n) = z.tail(n);
    f.tail(n) = g - C * z.tail(n) - K * z.head(n) - force;
  };
  first.sparse_jacobian = [&](double, const Eigen::Ref<const VectorXd>& z) {
    const Sparse kt = K + mech.force_tangent(z.head(n));
    std::vector<Eigen::Triplet<double>> t;
    for (int i = 0; i < n; ++i) t.emplace_back(i, n + i, 1.0);
    for (const Sparse* block : {&kt, &C})
      for (int k = 0; k < block->outerSize(); ++k)
        for (Sparse::InnerIterator it(*block, k); it; ++it)
          t.emplace_back(n + it.row(), (block == &kt ? 0 : n) + it.col(), -it.value());
    Sparse j(2 * n, 2 * n);
    j.setFromTriplets(t.begin(), t.end());
    return j;
  };

  VectorXd x0(n), v0 = VectorXd::Zero(n);
  for (int i = 0; i < n; ++i) x0(i) = 0.05 * std::sin(std::acos(-1.0) * (i + 1) * h);
  VectorXd z0(2 * n);
  z0 << x0, v0;
  const VectorXd times = VectorXd::LinSpaced(11, 0.0, end_time);
  ssmkit::OdeOptions options;
  options.relative_tolerance = 1e-7;
  options.absolute_tolerance = 1e-8;

  auto start = Clock::now();
  const auto a = ssmkit::integrate(mech, x0, v0, times, options);
  const double mech_seconds = seconds_since(start);
  start = Clock::now();
  const auto b = ssmkit::integrate(first, z0, times, options);
  const double first_seconds = seconds_since(start);

  nlohmann::json out{{"benchmark", "ode_chain"}, {"dof", n}, {"end_time", end_time},
                     {"relative_tolerance", options.relative_tolerance},
                     {"mechanical", describe(a, mech_seconds)}, {"first_order", describe(b, first_seconds)}};
  if (a.summary.success && b.summary.success) {
    out["max_state_difference"] = (a.states - b.states).cwiseAbs().maxCoeff();
    out["max_state"] = a.states.cwiseAbs().maxCoeff();
  }
  std::cout << out.dump(2) << std::endl;
  return a.summary.success && b.summary.success ? 0 : 1;
}
