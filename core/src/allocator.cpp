#include <ssmkit/core/allocator.hpp>

#include <cstdlib>  // defines __GLIBC__ (through <features.h>) on glibc

#if defined(__GLIBC__)
#include <malloc.h>
#endif

namespace ssmkit {

bool tune_allocator() {
#if defined(__GLIBC__)
  // 32 MB is glibc's ceiling for the threshold on 64-bit (DEFAULT_MMAP_THRESHOLD_MAX); a larger
  // value is refused. Setting it also switches off glibc's own adjustment of the threshold.
  const bool threshold = mallopt(M_MMAP_THRESHOLD, 32 * 1024 * 1024) == 1;
  const bool trim = mallopt(M_TRIM_THRESHOLD, 1 << 30) == 1;
  // Blocks above the threshold would still be mapped afresh each time: at 10^5 DOF a factor's
  // blocks are 50-400 MB. No mmap at all puts them on the heap too (thread arenas fall back to
  // the main one for blocks larger than their 64 MB heaps), where the next factorisation reuses them.
  const bool no_mmap = mallopt(M_MMAP_MAX, 0) == 1;
  return threshold && trim && no_mmap;
#else
  return false;
#endif
}

bool trim_heap() {
#if defined(__GLIBC__)
  malloc_trim(0);
  return true;
#else
  return false;
#endif
}

}  // namespace ssmkit
