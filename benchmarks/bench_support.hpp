// Helpers shared by the benchmarks (benchmarks/*.cpp): peak memory, test matrices (timers:
// ssmkit/core/timing.hpp).
#pragma once

#include <Eigen/SparseCore>

#include <sys/resource.h>

#include <vector>

namespace ssmkit::bench {

/// Peak resident set size of this process (MB; Linux reports kilobytes).
inline double peak_rss_mb() {
  rusage usage{};
  getrusage(RUSAGE_SELF, &usage);
  return usage.ru_maxrss / 1024.0;
}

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
