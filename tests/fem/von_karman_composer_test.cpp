// The quadrature-point composer of VonKarmanForce against the generic composer (quadratic()
// and cubic() per unordered pair and triple) on the same force, and against evaluate() for a
// real one-variable field, on the beam and the plate.
#include "beam_fixture.hpp"
#include "composer_check.hpp"

#include <ssmkit/core/error.hpp>
#include <ssmkit/core/splittings.hpp>
#include <ssmkit/fem/model.hpp>

#include <gtest/gtest.h>

#include <complex>
#include <random>
#include <string>

namespace {

using namespace ssmkit;
using namespace ssmkit::fem;
using Complex = std::complex<double>;

// The point kernels (beam, plate); TriShellElement's strain (element_variant yafec_trishell) has
// none and composes through the generic composer, which tests/core/force_composer_test.cpp checks.
FemModel small_model(VonKarmanKind kind) {
  if (kind == VonKarmanKind::beam) return build_model(fem::testing::beam_config(6));
  return build_model(load_model_config(std::string(SSMKIT_SOURCE_DIR) + "/data/configs/ssmtool-vonkarman-plate.yaml",
                                       {"mesh.nx=4", "mesh.ny=4", "element_variant=consistent"}));
}

Eigen::VectorXcd random_complex(Eigen::Index n, std::mt19937& rng) {
  std::uniform_real_distribution<double> u(-1, 1);
  Eigen::VectorXcd v(n);
  for (Eigen::Index i = 0; i < n; ++i) v(i) = {u(rng), u(rng)};
  return v;
}

struct Case {
  VonKarmanKind kind;
  int variables;
};

class VonKarmanComposer : public ::testing::TestWithParam<Case> {};

// Both composers fed the same random complex coefficients order by order; they evaluate the
// same finite sums of products grouped differently (pointwise products vs multilinear forms,
// the cubic part from stored S_b vs triples), so they agree to rounding: 1e-12 relative.
TEST_P(VonKarmanComposer, AgreesWithTheGenericComposerToOrderFive) {
  const auto [kind, d] = GetParam();
  const FemModel model = small_model(kind);
  const VonKarmanForce& force = *model.force;
  const Eigen::Index n = force.dof();
  std::mt19937 rng(90 + d);
  // the SSM's x_m is a solve against [f∘x]_m; any coefficient tests the bookkeeping
  fem::testing::expect_composer_agrees_with_the_generic_one(force, MultiIndexSet(d, 5), [&] { return random_complex(n, rng); });
}

// Conjugate indices by add_conjugate (aliases of their sources' point values) against the
// generic composer given the conjugated coefficients: the same compositions, half the storage.
TEST(VonKarmanComposerChecks, ConjugateIndicesReadTheirSources) {
  for (const VonKarmanKind kind : {VonKarmanKind::beam, VonKarmanKind::plate}) {
    const FemModel model = small_model(kind);
    const VonKarmanForce& force = *model.force;
    std::mt19937 rng(190);
    fem::testing::expect_conjugates_agree_with_the_generic_one(force, 5, [&] { return random_complex(force.dof(), rng); });
  }
}

INSTANTIATE_TEST_SUITE_P(BeamAndPlate, VonKarmanComposer,
                         ::testing::Values(Case{VonKarmanKind::beam, 2}, Case{VonKarmanKind::beam, 4},
                                           Case{VonKarmanKind::plate, 2}, Case{VonKarmanKind::plate, 4}),
                         [](const auto& info) {
                           return std::string(info.param.kind == VonKarmanKind::beam ? "Beam" : "Plate") +
                                  std::to_string(info.param.variables);
                         });

// x(p) = x_1 p with real x_1: f(x(p)) = p^2 f2(x_1, x_1) + p^3 f3(x_1, x_1, x_1), and
// evaluate() gives f2 = (f(x_1) + f(-x_1))/2, f3 = (f(x_1) - f(-x_1))/2: S and J of the
// composer are those of evaluate(), each part checked to rounding.
TEST(VonKarmanComposerChecks, OneVariableFieldGivesTheEvaluatedQuadraticAndCubicParts) {
  for (const VonKarmanKind kind : {VonKarmanKind::beam, VonKarmanKind::plate}) {
    const FemModel model = small_model(kind);
    const VonKarmanForce& force = *model.force;
    std::mt19937 rng(17);
    const Eigen::VectorXd x1 = random_complex(force.dof(), rng).real();
    const MultiIndexSet set(1, 3);
    const auto composer = force.make_composer();
    Eigen::VectorXcd f2(force.dof()), f3(force.dof());
    composer->add(1, x1.cast<Complex>());
    composer->compose(2, splittings(set, 2).pairs, {}, f2);
    composer->add(2, Eigen::VectorXcd::Zero(force.dof()));
    composer->compose(3, splittings(set, 3).pairs, {}, f3);
    // at amplitude e = |f2| / |f3| both parts of f(e x_1) = e^2 f2 + e^3 f3 are of one size
    const double e = f2.norm() / f3.norm();
    const Eigen::VectorXd plus = force(e * x1), minus = force(-e * x1);
    const Eigen::VectorXd even = (plus + minus) / (2 * e * e), odd = (plus - minus) / (2 * e * e * e);
    // the halves lose |f2| eps resp. |f3| eps to the cancellation of the other part
    EXPECT_LT((f2 - even.cast<Complex>()).norm(), 1e-13 * f2.norm()) << "quadratic part";
    EXPECT_LT((f3 - odd.cast<Complex>()).norm(), 1e-13 * f3.norm()) << "cubic part";
    EXPECT_LT(f2.imag().norm() + f3.imag().norm(), 1e-15 * (f2.norm() + f3.norm()));
  }
}

TEST(VonKarmanComposerChecks, RejectsMisuse) {
  const FemModel model = small_model(VonKarmanKind::beam);
  const auto composer = model.force->make_composer();
  const Eigen::Index n = model.force->dof();
  composer->add(1, Eigen::VectorXcd::Ones(n));
  composer->add(2, Eigen::VectorXcd::Ones(n));
  Eigen::VectorXcd out(n);
  const std::array<Eigen::Index, 2> one_order[] = {{1, 2}};
  EXPECT_THROW(composer->compose(4, one_order, {}, out), Error);  // (2, 1) missing
  const std::array<Eigen::Index, 2> unknown[] = {{1, 3}, {3, 1}};
  EXPECT_THROW(composer->compose(4, unknown, {}, out), Error);    // 3 not added
  EXPECT_THROW(composer->add(1, Eigen::VectorXcd::Ones(n)), Error);
  EXPECT_THROW(composer->add(5, Eigen::VectorXcd::Ones(n + 1)), Error);
}

}  // namespace
