// Helpers shared by the benchmarks (benchmarks/*.cpp): test matrices (timers and memory:
// ssmkit/core/timing.hpp, ssmkit/core/process_usage.hpp).
#pragma once

#include <Eigen/SparseCore>

#include <ssmkit/core/process_usage.hpp>

#include <vector>

namespace ssmkit::bench {

using ssmkit::peak_rss_mb;

/// The n x n tridiagonal matrix with constant diagonal and off-diagonal.
inline Eigen::SparseMatrix<double> tridiagonal(int n, double diagonal, double off) {
  std::vector<Eigen::Triplet<double>> t;
  for (int i = 0; i < n; ++i) {
    t.emplace_back(i, i, diagonal);
    if (i + 1 < n) {
      t.emplace_back(i, i + 1, off);
      t.emplace_back(i + 1, i, off);
    }
  }
  Eigen::SparseMatrix<double> a(n, n);
  a.setFromTriplets(t.begin(), t.end());
  return a;
}

}  // namespace ssmkit::bench
