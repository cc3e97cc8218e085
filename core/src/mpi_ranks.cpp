// serve_worker_ranks() and the ranks' queries (mpi_ranks.hpp); the MPI side is mpi_session.cpp.
#include <ssmkit/core/mpi_ranks.hpp>

#include <ssmkit/core/blas.hpp>
#include <ssmkit/core/error.hpp>
#include <ssmkit/core/process_usage.hpp>

#include "mpi_session.hpp"

#include <algorithm>
#include <cstdlib>
#include <ctime>
#include <fstream>
#include <string>
#include <thread>

namespace ssmkit {

namespace {
int environment_int(const char* name) {
  const char* v = std::getenv(name);
  if (!v || !*v) return 0;
  char* end = nullptr;
  const long x = std::strtol(v, &end, 10);
  return (end && *end == '\0' && x > 0 && x < (1 << 24)) ? static_cast<int>(x) : 0;
}

bool driver_served = false;
int served_size = 1;

}  // namespace

int launcher_world_size() {
  for (const char* name : {"OMPI_COMM_WORLD_SIZE", "PMI_SIZE", "PMIX_SIZE", "MV2_COMM_WORLD_SIZE"})
    if (const int size = environment_int(name); size > 0) return size;
  return 1;
}

std::optional<int> serve_worker_ranks() {
  const int launched = launcher_world_size();
  if (launched <= 1) return std::nullopt;  // one process: MPI (if ever) starts with the first MUMPS object
  // OpenBLAS starts a thread per core in every rank: P ranks on one machine would run P times
  // the cores. Each rank gets its share of the machine's threads, unless the user set a count.
  if (!std::getenv("OPENBLAS_NUM_THREADS") && !std::getenv("OMP_NUM_THREADS")) {
    int local = 0;
    for (const char* name : {"OMPI_COMM_WORLD_LOCAL_SIZE", "MPI_LOCALNRANKS", "MV2_COMM_WORLD_LOCAL_SIZE"})
      if ((local = environment_int(name)) > 0) break;
    if (local <= 0) local = launched;
    const int cores = static_cast<int>(std::thread::hardware_concurrency());
    set_blas_threads(std::max(1, cores / local));
  }
#ifdef SSMKIT_HAVE_MUMPS
  const detail::MpiWorld& world = detail::start_served_world();
  if (world.rank != 0) return detail::run_worker_loop();
  driver_served = true;
  served_size = world.size;
  return std::nullopt;
#else
  throw Error("MPI ranks (launched by mpirun)", std::to_string(launched),
              "1: this build has no MUMPS (SSMKIT_WITH_MUMPS=OFF), so no rank can serve factorisations; run without mpirun");
#endif
}

int factorization_ranks() { return driver_served ? served_size : 1; }

std::vector<RankUsage> usage_per_rank() {
#ifdef SSMKIT_HAVE_MUMPS
  if (driver_served) {
    const std::vector<double> raw = detail::usage_of_ranks();
    std::vector<RankUsage> out;
    for (std::size_t k = 0; k + 1 < raw.size(); k += 2) out.push_back({raw[k], raw[k + 1]});
    return out;
  }
#endif
  return {{peak_rss_mb(), process_cpu_seconds()}};
}

}  // namespace ssmkit
