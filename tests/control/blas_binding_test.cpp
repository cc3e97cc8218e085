// The BLAS that every library of the process calls (UMFPACK's, CHOLMOD's and MUMPS's frontal
// matrices) is the one behind libblas.so.3, which Debian's alternatives select (core/blas.hpp):
// Ceres, which ssmkit::control links, must not bring in a second BLAS whose symbols come first in
// the dependency order (Debian's Ceres config lists ATLAS's libf77blas and libatlas; the top-level
// CMakeLists.txt leaves them out). The function the process's global lookup finds and
// libblas.so.3's own are then the same.
#include <gtest/gtest.h>

#include <dlfcn.h>

namespace {

TEST(BlasBinding, EveryBlasCallGoesToLibblas) {
  void* blas = dlopen("libblas.so.3", RTLD_NOW | RTLD_NOLOAD);
  ASSERT_NE(blas, nullptr) << "libblas.so.3 is not loaded (SuiteSparse needs it)";
  for (const char* name : {"dgemm_", "zgemm_", "dtrsm_", "ztrsm_", "dsyrk_"}) {
    void* global = dlsym(RTLD_DEFAULT, name);
    void* own = dlsym(blas, name);
    ASSERT_NE(own, nullptr) << name;
    Dl_info info{};
    const bool found = global && dladdr(global, &info) != 0 && info.dli_fname;
    EXPECT_EQ(global, own) << name << " resolves to " << (found ? info.dli_fname : "nothing");
  }
  dlclose(blas);
}

}  // namespace
