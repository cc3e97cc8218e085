// set_blas_threads(): what serve_worker_ranks() uses to share the cores between ranks.
#include <ssmkit/core/blas.hpp>

#include <gtest/gtest.h>

TEST(Blas, SetThreadsTakesEffectAndReturnsThePreviousCount) {
  const ssmkit::BlasInfo before = ssmkit::blas_info();
  const int previous = ssmkit::set_blas_threads(1);
  if (!before.openblas) {
    EXPECT_EQ(previous, 1);  // any other BLAS: a no-op
    return;
  }
  EXPECT_EQ(previous, before.threads);
  EXPECT_EQ(ssmkit::blas_info().threads, 1);
  EXPECT_EQ(ssmkit::set_blas_threads(0), 1);  // below 1 means 1
  EXPECT_EQ(ssmkit::blas_info().threads, 1);
  ssmkit::set_blas_threads(previous);
  EXPECT_EQ(ssmkit::blas_info().threads, previous);
}
