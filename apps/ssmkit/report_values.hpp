// Small values the commands report in their results.json: peak memory, complex numbers (elapsed
// time: ssmkit/core/timing.hpp, included here for the commands).
#pragma once

#include <ssmkit/core/timing.hpp>

#include <Eigen/Core>
#include <nlohmann/json.hpp>

#include <sys/resource.h>

#include <complex>

namespace ssmkit::cli {

/// Peak resident set size of this process in MB (Linux reports kilobytes).
inline double peak_rss_mb() {
  rusage usage{};
  getrusage(RUSAGE_SELF, &usage);
  return usage.ru_maxrss / 1024.0;
}

/// {"re": ..., "im": ...}
inline nlohmann::json complex_json(std::complex<double> z) { return {{"re", z.real()}, {"im", z.imag()}}; }

/// A list of {"re", "im"} objects.
inline nlohmann::json complex_list(const Eigen::VectorXcd& v) {
  nlohmann::json list = nlohmann::json::array();
  for (const auto& z : v) list.push_back(complex_json(z));
  return list;
}

}  // namespace ssmkit::cli
