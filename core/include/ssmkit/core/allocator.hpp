// The heap policy for programs that factorise many sparse matrices one after the other.
//
// Every numeric factorisation allocates its workspace and factor anew (UMFPACK: one block of
// tens to hundreds of MB). glibc serves blocks above its mmap threshold with fresh mmap pages,
// which the kernel zeroes and faults in page by page, and returns them with munmap at free;
// with two threads factorising at once the page faults also contend for the process's memory
// map. On a 9,999-DOF beam one factorisation took 61 ms so and 18 ms with the blocks kept on
// the heap and reused (a 4-D SSM to O(5): 2.47 s against 1.21 s; a 9,606-DOF plate 6.0 s
// against 3.8 s; `ssmkit bench --cases beam-1e4-4d-o5,plate-1e4-4d-o5`), at the same peak RSS.
//
// tune_allocator() raises glibc's mmap threshold to its largest value (32 MB), switches mmap off
// for larger blocks too (a 10^5-DOF factor's blocks are 50-400 MB), and stops the heap from being
// trimmed back to the system, so the memory of one factorisation serves the next. On the
// 105,000-DOF beam (2-D SSM to O(7), 18 complex factorisations of 2.86 M nonzeros) each factor
// took 25,000 page faults and 0.5 s with its blocks mapped afresh, 0.18 s with them reused:
// the SSM 11.2 s -> 8.1 s, the 101,406-DOF plate's 2-D O(7) 46 / 37 s -> 37 / 30 s, peak RSS
// +4 % (`ssmkit bench --cases beam-1e5-2d-o7,plate-1e5-2d-o7`, runs alternated, a build beside
// them; the beam alone on the machine: 5.0-5.3 s). It changes process-wide settings, so
// the library never calls it on its own: the ssmkit tool and benchmarks call it at start, and a
// program that uses the library for many shifted solves may call it once, early.
#pragma once

namespace ssmkit {

/// Returns false when the C library does not take the settings (not glibc); harmless to repeat.
bool tune_allocator();

}  // namespace ssmkit
