// Helpers shared by the benchmarks (benchmarks/*.cpp): timers, peak memory, test matrices.
#pragma once

#include <Eigen/SparseCore>

#include <sys/resource.h>

#include <chrono>
#include <vector>

namespace ssmkit::bench {

using Clock = std::chrono::steady_clock;

inline double seconds_since(Clock::time_point t0) { return std::chrono::duration<double>(Clock::now() - t0).count(); }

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
