// Five masses with a 1:1 pair that the forced-response tests share (tests/ssm/forced_dynamics_test.cpp,
// study_amplitude_test.cpp): M = I, K = Q diag(w^2) Q^T with a random orthogonal Q (seeded),
// w = (10, 10.1, 36, 55, 71) rad/s: modes 1 and 2 in 1:1, mode 3 at 3.6 w_1 (no ratio), C = 0.02 M + 1e-4 K,
// random quadratic and cubic tensors; the load linear over the masses, outputs the masses 1 and 4.
#pragma once

#include <ssmkit/core/mechanical_system.hpp>
#include <ssmkit/core/tensor_force.hpp>

#include <Eigen/Dense>
#include <Eigen/QR>

#include <memory>
#include <random>
#include <vector>

namespace ssmkit::fixtures {

inline MechanicalSystem one_to_one_masses() {
  const int n = 5;
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> u(-1, 1);
  Eigen::MatrixXd A(n, n);
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j) A(i, j) = u(rng);
  const Eigen::MatrixXd Q = Eigen::HouseholderQR<Eigen::MatrixXd>(A).householderQ();
  Eigen::VectorXd w(n);
  w << 10, 10.1, 36, 55, 71;
  const Eigen::MatrixXd K = Q * w.cwiseAbs2().asDiagonal() * Q.transpose();
  MechanicalSystem s;
  s.M = Eigen::MatrixXd::Identity(n, n).sparseView();
  s.K = (0.5 * (K + K.transpose())).sparseView();
  s.C = 0.02 * s.M + 1e-4 * s.K;
  s.rayleigh = RayleighDamping{0.02, 1e-4};
  std::vector<QuadraticEntry> q;
  std::vector<CubicEntry> c;
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j)
      for (int l = j; l < n; ++l) {
        q.push_back({i, j, l, 20 * u(rng)});
        for (int r = l; r < n; ++r) c.push_back({i, j, l, r, 40 * u(rng)});
      }
  s.force = std::make_shared<TensorForce>(n, q, c);
  s.actuators = Eigen::VectorXd::LinSpaced(n, 1.0, 2.0);
  s.outputs.resize(2, n);
  s.outputs.insert(0, 0) = 1.0;
  s.outputs.insert(1, 3) = 1.0;
  return s;
}

}  // namespace ssmkit::fixtures
