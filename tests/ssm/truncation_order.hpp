// The order-of-truncation check the mechanical SSM tests share: the invariance residual of a 2-D
// SSM's order-k truncation at a point of given displacement amplitude, and how it falls when the
// amplitude is halved.
#pragma once

#include <ssmkit/ssm/mechanical_ssm.hpp>

#include <gtest/gtest.h>

#include <cmath>
#include <complex>

namespace ssmkit::fixtures {

/// The invariance residual of the order-k truncation at p = (q, conj q), q at phase 0.3 with |q|
/// such that the largest linear displacement |2 q phi| is `amplitude`.
inline double residual_at_amplitude(const ssm::MechanicalSsm& ssm, const MechanicalSystem& system, ShiftedSolver& solver,
                                    double amplitude, int k) {
  const double phi_max = ssm.master_vectors().col(0).cwiseAbs().maxCoeff();
  const double r = amplitude / (2 * phi_max);
  Eigen::VectorXcd p(2);
  p << std::polar(r, 0.3), std::polar(r, -0.3);
  return ssm.invariance_residual(system, solver, p, k);
}

/// at(amplitude, k): the residual of the order-k truncation. Halving the amplitude from 0.2 to
/// 0.1 mm divides it by 2^k at least for k = 1, 3, 5 (slope k - 1/4 .. k + 5/4: an odd
/// truncation may gain an order), and at 0.1 mm order 5 is 100 times below order 3.
template <class At>
void expect_odd_truncation_orders(const At& at) {
  for (int k : {1, 3, 5}) {
    const double slope = std::log2(at(2e-4, k) / at(1e-4, k));
    EXPECT_GE(slope, k - 0.25) << "order " << k;
    EXPECT_LE(slope, k + 1.25) << "order " << k;
  }
  EXPECT_LT(at(1e-4, 5), at(1e-4, 3) / 100);
}

}  // namespace ssmkit::fixtures
