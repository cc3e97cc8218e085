// Small values the commands report in their results.json: complex numbers, the merge of a
// stage's to_json() (elapsed time and peak memory: ssmkit/core/timing.hpp and process_usage.hpp,
// included here for the commands).
#pragma once

#include <ssmkit/core/process_usage.hpp>
#include <ssmkit/core/timing.hpp>

#include <Eigen/Core>
#include <nlohmann/json.hpp>

#include <complex>
#include <string>

namespace ssmkit::cli {

using ssmkit::peak_rss_mb;

/// Whether this program is built with AddressSanitizer (cmake -DSSMKIT_SANITIZE=ON): its shadow
/// memory and the quarantine of freed blocks are in every RSS the program measures, its checks in
/// every time, so such figures are not the library's.
#if defined(__SANITIZE_ADDRESS__)
inline constexpr bool address_sanitized = true;
#elif defined(__has_feature)
#if __has_feature(address_sanitizer)
inline constexpr bool address_sanitized = true;
#else
inline constexpr bool address_sanitized = false;
#endif
#else
inline constexpr bool address_sanitized = false;
#endif

/// {"re": ..., "im": ...}
inline nlohmann::json complex_json(std::complex<double> z) { return {{"re", z.real()}, {"im", z.imag()}}; }

/// A list of {"re", "im"} objects.
inline nlohmann::json complex_list(const Eigen::VectorXcd& v) {
  nlohmann::json list = nlohmann::json::array();
  for (const auto& z : v) list.push_back(complex_json(z));
  return list;
}

/// A stage's to_json() merged into results: objects key by key (timings), anything else replaced.
inline void merge(nlohmann::json& into, const nlohmann::json& part) {
  for (auto it = part.begin(); it != part.end(); ++it)
    if (it->is_object() && into.contains(it.key()) && into[it.key()].is_object())
      merge(into[it.key()], *it);
    else
      into[it.key()] = *it;
}
inline void merge(nlohmann::json& into, const std::string& part) { merge(into, nlohmann::json::parse(part)); }

}  // namespace ssmkit::cli
