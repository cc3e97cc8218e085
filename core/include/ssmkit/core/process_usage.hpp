// What this process uses, for the memory and CPU figures a results.json or a benchmark reports:
// the resident-memory peak (the high-water mark since the process started), the resident memory
// now, and the CPU time of every thread (wall times on a shared machine include waiting; CPU
// times do not). Linux only, like the rest of ssmkit's reports.
#pragma once

#include <sys/resource.h>
#include <unistd.h>

#include <ctime>
#include <fstream>

namespace ssmkit {

/// Peak resident set size of this process, MB (getrusage's ru_maxrss, which Linux gives in kB).
inline double peak_rss_mb() {
  rusage usage{};
  getrusage(RUSAGE_SELF, &usage);
  return static_cast<double>(usage.ru_maxrss) / 1024.0;
}

/// Resident set size of this process now, MB (/proc/self/statm); 0 when it cannot be read.
inline double current_rss_mb() {
  std::ifstream in("/proc/self/statm");
  double pages_total = 0, pages_resident = 0;
  if (!(in >> pages_total >> pages_resident)) return 0;
  return pages_resident * static_cast<double>(sysconf(_SC_PAGESIZE)) / (1024.0 * 1024.0);
}

/// CPU time of this process (user + system, every thread), s.
inline double process_cpu_seconds() {
  timespec t{};
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &t);
  return static_cast<double>(t.tv_sec) + 1e-9 * static_cast<double>(t.tv_nsec);
}

/// CPU time of the calling thread, s: unlike wall time, barely changed by other processes.
inline double thread_cpu_seconds() {
  timespec t{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &t);
  return static_cast<double>(t.tv_sec) + 1e-9 * static_cast<double>(t.tv_nsec);
}

}  // namespace ssmkit
