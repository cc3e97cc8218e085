#include <ssmkit/core/lanes.hpp>

#include <ssmkit/core/blas.hpp>

#include <algorithm>
#include <atomic>
#include <exception>
#include <optional>
#include <thread>

namespace ssmkit {

LanePlan plan_lanes(int tasks, const LaneLimits& limits) {
  LanePlan plan;
  int want = limits.threads > 0 ? limits.threads : static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  want = std::max(1, std::min(want, tasks));
  plan.wanted = want;
  if (want > 1 && limits.serialised_backend) {
    plan.limit = LanePlan::Limit::backend;
    want = 1;
  }
  if (want > 1 && !limits.concurrent_blas) {
    plan.limit = LanePlan::Limit::blas;
    want = 1;
  }
  if (want > 1 && limits.lane_mb > 0) {
    const int fit = std::max(1, static_cast<int>(limits.memory_mb / limits.lane_mb));
    if (fit < want) {
      plan.limit = LanePlan::Limit::memory;
      want = fit;
    }
  }
  plan.lanes = want;
  return plan;
}

void run_on_lanes(int lanes, std::size_t count, const std::vector<bool>& serial_first,
                  const std::function<void(std::size_t, int)>& work) {
  if (lanes <= 1 || count <= 1) {
    for (std::size_t i = 0; i < count; ++i) work(i, 0);
    return;
  }
  const auto first = [&](std::size_t i) { return !serial_first.empty() && serial_first[i]; };
  const SingleThreadedBlas one_blas_thread;
  for (std::size_t i = 0; i < count; ++i)
    if (first(i)) work(i, 0);
  std::atomic<std::size_t> next{0};
  std::atomic<bool> failed{false};
  std::vector<std::exception_ptr> errors(count);
  const auto lane_loop = [&](int lane) {
    for (std::size_t i; !failed && (i = next++) < count;) {
      if (first(i)) continue;
      try {
        work(i, lane);
      } catch (...) {
        errors[i] = std::current_exception();
        failed = true;
      }
    }
  };
  std::vector<std::thread> threads;
  for (int lane = 1; lane < lanes; ++lane) threads.emplace_back(lane_loop, lane);
  lane_loop(0);
  for (std::thread& t : threads) t.join();
  for (const std::exception_ptr& e : errors)
    if (e) std::rethrow_exception(e);
}

}  // namespace ssmkit
