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

#if defined(__GLIBC__) && !defined(__SANITIZE_ADDRESS__)
#include <ssmkit/core/process_usage.hpp>

// After tuning, freed blocks stay resident (the heap is not trimmed); trim_heap() gives them back.
// 64 MB touched page by page: the resident set falls by most of it (the heap keeps its own few
// pages around the block; half of it is a bound far from both that and no trim at all).
TEST(Allocator, TrimHeapReturnsFreedBlocks) {
  ASSERT_TRUE(ssmkit::tune_allocator());
  constexpr std::size_t bytes = 64u << 20;
  char* block = static_cast<char*>(std::malloc(bytes));
  ASSERT_NE(block, nullptr);
  std::memset(block, 1, bytes);
  char* guard = static_cast<char*>(std::malloc(4096));  // above the block: the heap's top cannot simply shrink past it
  ASSERT_NE(guard, nullptr);
  std::free(block);
  const double kept = ssmkit::current_rss_mb();
  EXPECT_TRUE(ssmkit::trim_heap());
  const double trimmed = ssmkit::current_rss_mb();
  EXPECT_GT(kept - trimmed, 32.0) << kept << " MB before the trim, " << trimmed << " MB after";
  std::free(guard);
}
#endif
