// Which BLAS the process runs on (the one behind libblas.so.3 that SuiteSparse calls), and
// whether it may be called from several threads at once.
//
// UMFPACK and CHOLMOD spend most of a factorisation in BLAS (dense frontal matrices), so the
// BLAS decides both speed and what concurrency is safe:
//  - the reference BLAS (Debian's libblas3) keeps no state: concurrent calls are safe;
//  - OpenBLAS built for threads (libopenblas0-pthread / -openmp) serialises concurrent callers
//    on its own thread pool unless it is set to one thread: SingleThreadedBlas does that for
//    callers that bring their own threads;
//  - OpenBLAS built without threads (libopenblas0-serial, 0.3.21 in Debian 12) is not safe
//    for concurrent calls: two concurrent UMFPACK factorisations of a 60,006-DOF plate gave a
//    backward error of 4e-4 (bench_shifted_factor; ShiftedSolver's own check caught it).
// OpenBLAS is recognised by its extension functions (openblas_get_parallel and friends) being
// present in the process; any other BLAS is taken as safe for concurrent calls.
#pragma once

#include <string>

namespace ssmkit {

struct BlasInfo {
  std::string name;                   ///< "OpenBLAS <its config string>" or "reference (or unrecognised) BLAS"
  bool openblas = false;
  int openblas_parallel = -1;         ///< OpenBLAS: 0 no threads, 1 pthreads, 2 OpenMP; -1 not OpenBLAS
  int threads = 1;                    ///< OpenBLAS's current thread count (1 otherwise)
  bool concurrent_calls_safe = true;  ///< BLAS may be called from several threads at once
};

/// Looked up once per call (cheap: three symbol look-ups).
BlasInfo blas_info();

/// Sets OpenBLAS's thread count (>= 1) for the rest of the process and returns the previous one;
/// a no-op returning 1 for any other BLAS. serve_worker_ranks() (mpi_ranks.hpp) calls it so that
/// P ranks on one machine share its cores instead of each starting a thread per core.
int set_blas_threads(int threads);

/// While alive: OpenBLAS's own thread count is 1 (restored on destruction), so that callers
/// running BLAS on their own threads neither oversubscribe the cores nor queue on OpenBLAS's
/// pool. A no-op for any other BLAS. Not reentrant across threads: create it on the thread that
/// starts the workers, around their lifetime.
class SingleThreadedBlas {
 public:
  SingleThreadedBlas();
  ~SingleThreadedBlas();
  SingleThreadedBlas(const SingleThreadedBlas&) = delete;
  SingleThreadedBlas& operator=(const SingleThreadedBlas&) = delete;

 private:
  int saved_ = 0;  // 0: nothing to restore
};

}  // namespace ssmkit
