#include <ssmkit/core/symmetry.hpp>

#include <limits>

namespace ssmkit {

double relative_asymmetry(const Eigen::SparseMatrix<double>& a) {
  if (a.rows() != a.cols()) return std::numeric_limits<double>::infinity();
  const double scale = a.norm();
  if (!(scale > 0)) return 0;
  const Eigen::SparseMatrix<double> at = a.transpose();
  return (a - at).norm() / scale;
}

bool is_symmetric(const Eigen::SparseMatrix<double>& a) { return relative_asymmetry(a) <= symmetry_tolerance; }

}  // namespace ssmkit
