// Gather and scatter at one force-rule point of a SolidForce (solid_force.hpp), shared by the
// force and its composer (private header): H = (u^T dN/dxi) J^-1 and out += w P J^-T dN/dxi.
#pragma once

#include <ssmkit/fem/solid_force.hpp>

#include <Eigen/Core>

namespace ssmkit::fem::detail {

template <class T>
using Mat3 = Eigen::Matrix<T, 3, 3>;

template <class T>
Mat3<T> solid_gradient(const SolidForce& force, Eigen::Index e, int g, const T* x) {
  const int n = force.nodes_per_element();
  const int* dofs = force.data().element_dofs.data() + e * 3 * n;
  const double* dN = force.reference_gradients(g);
  Mat3<T> grad = Mat3<T>::Zero();  // (u^T dN/dxi)_iK
  for (int a = 0; a < n; ++a)
    for (int i = 0; i < 3; ++i) {
      const int k = dofs[3 * a + i];
      if (k < 0) continue;
      const T u = x[k];
      for (int K = 0; K < 3; ++K) grad(i, K) += u * dN[3 * a + K];
    }
  const std::size_t point = static_cast<std::size_t>(e * force.points_per_element() + g);
  const Eigen::Map<const Eigen::Matrix<double, 3, 3, Eigen::RowMajor>> Jinv(force.data().inverse_jacobians.data() + point * 9);
  return grad * Jinv;
}

// out += w P J^-T dN/dxi; P must already hold every factor but the weight.
template <class T>
void solid_scatter(const SolidForce& force, Eigen::Index e, int g, const Mat3<T>& P, T* out) {
  const int n = force.nodes_per_element();
  const int* dofs = force.data().element_dofs.data() + e * 3 * n;
  const double* dN = force.reference_gradients(g);
  const std::size_t point = static_cast<std::size_t>(e * force.points_per_element() + g);
  const Eigen::Map<const Eigen::Matrix<double, 3, 3, Eigen::RowMajor>> Jinv(force.data().inverse_jacobians.data() + point * 9);
  const Mat3<T> pt = force.data().weights[point] * (P * Jinv.transpose());  // (w P J^-T)_iK
  for (int a = 0; a < n; ++a)
    for (int i = 0; i < 3; ++i) {
      const int k = dofs[3 * a + i];
      if (k < 0) continue;
      out[k] += pt(i, 0) * dN[3 * a] + pt(i, 1) * dN[3 * a + 1] + pt(i, 2) * dN[3 * a + 2];
    }
}

}  // namespace ssmkit::fem::detail
