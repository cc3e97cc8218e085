// A whole SSM on the MUMPS backend (ShiftedSolverOptions.backend = mumps: complex symmetric
// LDL^T for every shift) against the UMFPACK path (complex LU), on the von Karman plate of
// data/configs/ssmtool-vonkarman-plate.yaml at 40 x 40 cells (9,606 DOF), 2-D SSM to O(5).
//
// Tolerance: both paths solve the same bordered systems to a backward error of ~1e-16 (each
// solve is checked against solve_tolerance = 1e-10 and refined), and the plate's shifted
// matrices at these shifts have condition ~1e4..1e6, so each coefficient of order 2 differs by
// ~1e-12 relative or less; the recursion carries the differences to the higher orders. How much
// a coefficient moves under rounding alone is measured here by a third, independent run: UMFPACK
// with the AMD ordering instead of METIS (the same LU method, other rounding). The target is
// 1e-10 relative per multi-index; a multi-index whose two UMFPACK runs already differ by more
// (measured: 3.2e-10 at the near-resonant (3, 2) and (2, 3) of order 5) may differ by up to twice
// that spread.
#include <ssmkit/ssm/mechanical_spectrum.hpp>
#include <ssmkit/ssm/mechanical_ssm.hpp>

#include <ssmkit/core/sparse_factorization.hpp>
#include <ssmkit/fem/model.hpp>
#include <ssmkit/fem/model_config.hpp>

#include <gtest/gtest.h>

#include <algorithm>
#include <iostream>
#include <string>

namespace ssmkit::ssm {
namespace {

TEST(MumpsSsm, CoefficientsEqualTheUmfpackPathOnA10kDofPlate) {
  if (!mumps_available()) GTEST_SKIP() << "built without MUMPS (SSMKIT_WITH_MUMPS=OFF)";
  const std::string config = std::string(SSMKIT_SOURCE_DIR) + "/data/configs/ssmtool-vonkarman-plate.yaml";
  const fem::ModelConfig cfg = fem::load_model_config(config, {"mesh.nx=40", "mesh.ny=40"});
  const fem::FemModel model = fem::build_model(cfg);
  ASSERT_GT(model.system.dof(), 9000);
  MechanicalSpectrumOptions so;
  so.count = 6;
  so.rayleigh = RayleighDamping{cfg.damping.alpha, cfg.damping.beta};
  const MechanicalSpectrum spectrum = mechanical_spectrum(model.system, so);
  const auto expansion = [&](FactorizationBackend backend, FactorizationOrdering ordering = FactorizationOrdering::metis) {
    MechanicalSsmOptions o;
    o.solver.ordering = ordering;
    o.order = 5;
    o.threads = 1;
    o.solver.backend = backend;
    MechanicalSsmBuilder builder(model.system, spectrum, eigenvalues_of_modes(spectrum, {0}), o);
    MechanicalSsm ssm = builder.compute();
    return std::make_pair(std::move(ssm), builder.solver_stats());
  };
  const auto [umfpack, umfpack_stats] = expansion(FactorizationBackend::umfpack);
  const auto [mumps, mumps_stats] = expansion(FactorizationBackend::mumps);
  const auto [amd, amd_stats] = expansion(FactorizationBackend::umfpack, FactorizationOrdering::amd);
  EXPECT_EQ(mumps_stats.factorizations, umfpack_stats.factorizations);  // the same shifts
  ASSERT_EQ(mumps.displacement().cols(), umfpack.displacement().cols());
  double worst = 0, worst_spread = 0;
  int above_target = 0;
  for (Eigen::Index i = 0; i < umfpack.displacement().cols(); ++i) {
    const double norm = umfpack.displacement().col(i).norm();
    if (norm == 0) {  // the constant term
      EXPECT_EQ(mumps.displacement().col(i).norm(), 0.0);
      continue;
    }
    const double rel = (mumps.displacement().col(i) - umfpack.displacement().col(i)).norm() / norm;
    const double spread = (amd.displacement().col(i) - umfpack.displacement().col(i)).norm() / norm;
    worst = std::max(worst, rel);
    worst_spread = std::max(worst_spread, spread);
    if (rel >= 1e-10) ++above_target;
    EXPECT_LT(rel, std::max(1e-10, 2 * spread)) << "multi-index " << i << " (UMFPACK AMD vs METIS: " << spread << ")";
  }
  const double reduced = (mumps.reduced() - umfpack.reduced()).norm() / umfpack.reduced().norm();
  EXPECT_LT(reduced, 1e-10);
  std::cout << "  " << model.system.dof() << " DOF, O(5): worst relative difference of a coefficient " << worst << " ("
            << above_target << " above 1e-10; UMFPACK AMD vs METIS up to " << worst_spread << "), of the reduced dynamics " << reduced << "; factor seconds mumps " << mumps_stats.factor_seconds
            << ", umfpack " << umfpack_stats.factor_seconds << '\n';
}

}  // namespace
}  // namespace ssmkit::ssm
