// BLAS identification through OpenBLAS's extension functions, looked up in the running
// process (they are there only when libblas.so.3 is OpenBLAS).
#include <ssmkit/core/blas.hpp>

#include <dlfcn.h>

namespace ssmkit {
namespace {

using GetInt = int (*)();
using GetConfig = char* (*)();
using SetThreads = void (*)(int);

template <class F>
F lookup(const char* name) {
  return reinterpret_cast<F>(dlsym(RTLD_DEFAULT, name));
}

}  // namespace

BlasInfo blas_info() {
  BlasInfo info;
  const auto parallel = lookup<GetInt>("openblas_get_parallel");
  if (!parallel) {
    info.name = "reference (or unrecognised) BLAS";
    return info;
  }
  info.openblas = true;
  info.openblas_parallel = parallel();
  if (const auto threads = lookup<GetInt>("openblas_get_num_threads")) info.threads = threads();
  const auto config = lookup<GetConfig>("openblas_get_config");
  info.name = std::string("OpenBLAS ") + (config ? config() : "");
  info.concurrent_calls_safe = info.openblas_parallel != 0;
  return info;
}

int set_blas_threads(int threads) {
  const auto get = lookup<GetInt>("openblas_get_num_threads");
  const auto set = lookup<SetThreads>("openblas_set_num_threads");
  if (!get || !set) return 1;
  const int previous = get();
  set(threads < 1 ? 1 : threads);
  return previous;
}

SingleThreadedBlas::SingleThreadedBlas() {
  const int threads = set_blas_threads(1);  // 1 for any other BLAS: nothing to restore
  if (threads > 1) saved_ = threads;
}

SingleThreadedBlas::~SingleThreadedBlas() {
  if (saved_ != 0) set_blas_threads(saved_);
}

}  // namespace ssmkit
