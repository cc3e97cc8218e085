// plan_lanes and run_on_lanes: the lane count follows the documented rule, every task runs
// exactly once whatever the count, the serial-first tasks run alone first and in order, and a
// failing stage throws the lowest failing task's error on any number of lanes.
#include <ssmkit/core/lanes.hpp>

#include <ssmkit/core/blas.hpp>

#include <gtest/gtest.h>

#include <atomic>
#include <mutex>
#include <stdexcept>
#include <string>
#include <vector>

using ssmkit::LaneLimits;
using ssmkit::LanePlan;

TEST(Lanes, PlanCapsTheThreadsByTasksBackendBlasAndMemory) {
  EXPECT_EQ(ssmkit::plan_lanes(3, {.threads = 8}).lanes, 3);
  EXPECT_EQ(ssmkit::plan_lanes(3, {.threads = 8}).limit, LanePlan::Limit::none);
  EXPECT_EQ(ssmkit::plan_lanes(0, {.threads = 8}).lanes, 1);
  EXPECT_GE(ssmkit::plan_lanes(1000, {.threads = 0}).lanes, 1);

  const LanePlan backend = ssmkit::plan_lanes(10, {.threads = 4, .serialised_backend = true});
  EXPECT_EQ(backend.lanes, 1);
  EXPECT_EQ(backend.wanted, 4);
  EXPECT_EQ(backend.limit, LanePlan::Limit::backend);
  EXPECT_EQ(ssmkit::plan_lanes(10, {.threads = 4, .concurrent_blas = false}).limit, LanePlan::Limit::blas);

  // 250 MB left, 100 MB a lane: two lanes fit; never fewer than one, even without room.
  const LanePlan memory = ssmkit::plan_lanes(10, {.threads = 4, .memory_mb = 250, .lane_mb = 100});
  EXPECT_EQ(memory.lanes, 2);
  EXPECT_EQ(memory.limit, LanePlan::Limit::memory);
  EXPECT_EQ(ssmkit::plan_lanes(10, {.threads = 4, .memory_mb = -5, .lane_mb = 100}).lanes, 1);
  EXPECT_EQ(ssmkit::plan_lanes(10, {.threads = 4, .memory_mb = 1000, .lane_mb = 100}).limit, LanePlan::Limit::none);
  EXPECT_EQ(ssmkit::plan_lanes(10, {.threads = 4, .memory_mb = 0, .lane_mb = 0}).lanes, 4);  // size unknown: no bound
}

TEST(Lanes, EveryTaskRunsOnceAndTheSerialOnesFirst) {
  const std::size_t count = 40;
  std::vector<bool> serial(count, false);
  serial[5] = serial[17] = true;
  for (int lanes = 1; lanes <= 4; ++lanes) {
    std::vector<std::atomic<int>> runs(count);
    std::mutex m;
    std::vector<std::size_t> started;
    std::vector<int> lane_of(count, -1);
    ssmkit::run_on_lanes(lanes, count, serial, [&](std::size_t i, int lane) {
      ++runs[i];
      const std::lock_guard<std::mutex> lock(m);
      started.push_back(i);
      lane_of[i] = lane;
    });
    for (std::size_t i = 0; i < count; ++i) EXPECT_EQ(runs[i].load(), 1) << "task " << i << " on " << lanes << " lanes";
    for (const std::size_t i : started) EXPECT_TRUE(lane_of[i] >= 0 && lane_of[i] < lanes);
    if (lanes > 1) {  // on one lane everything runs in order; on several the serial ones run first
      ASSERT_GE(started.size(), 2U);
      EXPECT_EQ(started[0], 5U);
      EXPECT_EQ(started[1], 17U);
      EXPECT_EQ(lane_of[5], 0);
      EXPECT_EQ(lane_of[17], 0);
    }
  }
}

TEST(Lanes, TheLowestFailingTaskIsRethrown) {
  for (int lanes = 1; lanes <= 3; ++lanes)
    for (int repeat = 0; repeat < 5; ++repeat) {
      try {
        ssmkit::run_on_lanes(lanes, 30, {}, [&](std::size_t i, int) {
          if (i == 7 || i == 8 || i == 29) throw std::runtime_error("task " + std::to_string(i));
        });
        ADD_FAILURE() << "no exception on " << lanes << " lanes";
      } catch (const std::runtime_error& e) {
        EXPECT_STREQ(e.what(), "task 7") << lanes << " lanes";
      }
    }
}

TEST(Lanes, BlasRunsSingleThreadedWhileSeveralLanesRun) {
  if (!ssmkit::blas_info().openblas) GTEST_SKIP() << "not OpenBLAS: SingleThreadedBlas is a no-op";
  const int before = ssmkit::blas_info().threads;
  std::atomic<int> most{0};
  ssmkit::run_on_lanes(2, 4, {}, [&](std::size_t, int) { most = std::max(most.load(), ssmkit::blas_info().threads); });
  EXPECT_EQ(most.load(), 1);
  EXPECT_EQ(ssmkit::blas_info().threads, before);
}
