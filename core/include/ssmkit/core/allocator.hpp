// The heap policy for programs that factorise many sparse matrices one after the other.
//
// Every numeric factorisation allocates its workspace and factor anew (UMFPACK: one block of
// tens to hundreds of MB). glibc serves blocks above its mmap threshold with fresh mmap pages,
// which the kernel zeroes and faults in page by page, and returns them with munmap at free;
// with two threads factorising at once the page faults also contend for the process's memory
// map. At 10^4-10^5 DOF a factorisation on fresh blocks took about three times as long as on
// reused ones (docs/BENCHMARKS.md, Large-scale SSM: the allocator).
//
// tune_allocator() raises glibc's mmap threshold to its largest value (32 MB), switches mmap off
// for larger blocks too (a 10^5-DOF factor's blocks are 50-400 MB), and stops the heap from being
// trimmed back to the system, so the memory of one factorisation serves the next, at a few
// percent more peak RSS. It changes process-wide settings, so the library never calls it on its
// own: the ssmkit tool and benchmarks call it at start, and a program that uses the library for
// many shifted solves may call it once, early.
#pragma once

namespace ssmkit {

/// Returns false when the C library does not take the settings (not glibc); harmless to repeat.
bool tune_allocator();

/// Gives the heap's free blocks back to the system (glibc's malloc_trim, every arena), so that the
/// resident memory is what is in use: for a measurement of what something adds, which freed
/// blocks kept resident would hide. The next allocations fault their pages in again. Returns
/// false when the C library has no such call.
bool trim_heap();

}  // namespace ssmkit
