// Wall-clock timing for the seconds a Summary or results.json reports: the steady clock (never
// adjusted, so a difference is an elapsed time) and the seconds elapsed since a time point.
#pragma once

#include <chrono>

namespace ssmkit {

using Clock = std::chrono::steady_clock;

/// Wall-clock seconds elapsed since t0.
inline double seconds_since(Clock::time_point t0) { return std::chrono::duration<double>(Clock::now() - t0).count(); }

}  // namespace ssmkit
