// tune_allocator() must take effect on glibc: a version compiled without seeing __GLIBC__
// (its macro comes from a C library header) silently did nothing and cost 1.6x on 10^4-DOF SSMs.
#include <ssmkit/core/allocator.hpp>

#include <gtest/gtest.h>

#include <cstdlib>

TEST(Allocator, TuningTakesEffectOnGlibc) {
#if defined(__SANITIZE_ADDRESS__)
  // AddressSanitizer's allocator replaces glibc's and its mallopt() accepts nothing: the tuning
  // must say it did not take effect.
  EXPECT_FALSE(ssmkit::tune_allocator());
#elif defined(__GLIBC__)
  EXPECT_TRUE(ssmkit::tune_allocator());
  EXPECT_TRUE(ssmkit::tune_allocator());  // harmless to repeat
#else
  EXPECT_FALSE(ssmkit::tune_allocator());
#endif
}

#if defined(__GLIBC__) && !defined(__SANITIZE_ADDRESS__)
#include <malloc.h>

#include <cstring>
#include <memory>

// A factor's blocks at 10^5 DOF are 50-400 MB, above the 32 MB ceiling of the mmap threshold:
// after tuning they must still come from the heap (mallinfo2's hblkhd counts mmapped bytes).
TEST(Allocator, LargeBlocksComeFromTheHeap) {
  ASSERT_TRUE(ssmkit::tune_allocator());
  const std::size_t mapped_before = mallinfo2().hblkhd;
  constexpr std::size_t bytes = 96u << 20;  // 96 MB, three times the threshold's ceiling
  std::unique_ptr<char, decltype(&std::free)> block(static_cast<char*>(std::malloc(bytes)), &std::free);
  ASSERT_NE(block, nullptr);
  std::memset(block.get(), 1, 4096);
  EXPECT_EQ(mallinfo2().hblkhd, mapped_before);
}
#endif
