// The strain operator (fem::Element::strain_operator, Assembly::B, FemModel::strain_operator):
// B^T B reproduces the stiffness exactly, and the strain-form eigen solver recovers the
// Euler-Bernoulli cantilever frequencies at a mesh where a Cholesky of the assembled K cannot.
#include "beam_fixture.hpp"
#include "plate_fixture.hpp"

#include <ssmkit/core/eigen_solver.hpp>
#include <ssmkit/fem/beam_element.hpp>

#include <gtest/gtest.h>

#include <Eigen/Dense>

#include <cmath>

namespace ssmkit::fem {
namespace {

TEST(StrainOperator, BeamElementRowsReproduceTheStiffness) {
  const Material aluminium{70e9, 0.3, 2700};
  for (const double length : {0.37, 1.0 / 35000}) {  // rounding is relative: both far ends of the mesh range
    const VonKarmanBeamElement element(0.1, 0.1 + length, aluminium, BeamSection{1e-3, 1.0});
    const Eigen::MatrixXd b = element.strain_operator(), k = element.stiffness();
    ASSERT_EQ(b.cols(), 6);
    // Exact quadrature (w'' linear, u' constant): the difference is rounding of entries of size
    // ||K||, a few eps ||K||.
    EXPECT_LT((b.transpose() * b - k).norm(), 1e-14 * k.norm()) << "length " << length;
  }
}

TEST(StrainOperator, AssembledBeamOperatorReproducesTheFreeDofStiffness) {
  for (const std::string boundary : {"cantilever", "clamped-clamped", "pinned-pinned"}) {
    const FemModel model = build_model(testing::beam_config(12, boundary));
    const Eigen::SparseMatrix<double>& B = model.system.strain.B;
    ASSERT_EQ(B.cols(), model.system.dof()) << boundary;
    EXPECT_EQ(B.rows(), 3 * 12) << boundary;  // two bending rows (exact 2-point Gauss) and one membrane row per element
    const Eigen::SparseMatrix<double> btb = B.transpose() * B;
    EXPECT_LT((btb - model.system.K).norm(), 1e-14 * model.system.K.norm()) << boundary;
  }
}

TEST(StrainOperator, PlateProvidesNoneAndItsAssemblyReportsAnEmptyOperator) {
  const plate_test::SimplySupportedPlate plate = plate_test::simply_supported_plate(2);
  EXPECT_EQ(plate.assembly.B.rows(), 0);
  EXPECT_EQ(plate.assembly.B.cols(), 0);
}

// Roots of cos(b) cosh(b) = -1 by Newton (as in beam_modes_test.cpp).
double cantilever_root(double guess) {
  double b = guess;
  for (int i = 0; i < 50; ++i)
    b -= (std::cos(b) * std::cosh(b) + 1) / (-std::sin(b) * std::cosh(b) + std::cos(b) * std::sinh(b));
  return b;
}

TEST(StrainOperator, StrainFormRecoversEulerBernoulliAtTenThousandElements) {
  // 30,000 DOF. A Cholesky of K is wrong here by ~1e-4 in omega_1 (cond K ~ 1e17: eps cond K).
  // The QR of B is exact for B + dB, ||dB|| ~ eps ||B||, which moves omega_k by at most
  // ~ eps omega_max / omega_k. omega_max / omega_1 ~ sqrt(720 EI / (rho A l^4)) / (3.516 sqrt(EI /
  // (rho A))) ~ 7.6 / l^2 = 7.6e8, so eps cond(B) ~ 1.7e-7 bounds the rounding of omega_1; the
  // Hermite discretisation error (order 4: ~1e-6 at 10 elements) is ~1e-18 here.
  const int elements = 10000;
  const FemModel model = build_model(testing::beam_config(elements), BuildOptions{false});
  SymmetricEigenOptions options;
  options.count = 3;
  const SymmetricEigenResult r = symmetric_eigenpairs_strain_form(model.system.strain.B, model.system.M, options);
  ASSERT_TRUE(r.summary.converged) << r.summary.message;
  ASSERT_EQ(r.eigenvalues.size(), 3);
  const double ei = 70e9 * 1e-9 / 12, rho_a = 2700 * 1e-3;
  const double guesses[3] = {1.8751, 4.6941, 7.8548};
  const double l = 1.0 / elements, bound = 2.2e-16 * 7.6 / (l * l);
  for (int k = 0; k < 3; ++k) {
    const double beta = cantilever_root(guesses[k]);
    const double exact = beta * beta * std::sqrt(ei / rho_a);
    EXPECT_NEAR(std::sqrt(r.eigenvalues(k)), exact, bound * exact) << "mode " << k + 1;
  }
  EXPECT_LT(r.summary.max_relative_residual, 1e-8);
}

}  // namespace
}  // namespace ssmkit::fem
