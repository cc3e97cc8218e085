// The YAML model files: the shipped SSMTool beam, overrides, and every kind of bad input.
#include "beam_fixture.hpp"

#include <ssmkit/core/error.hpp>
#include <ssmkit/fem/beam_element.hpp>
#include <ssmkit/fem/dof_map.hpp>

#include "../error_message.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <string>

namespace ssmkit::fem {
namespace {

using ::testing::AllOf;
using ::testing::HasSubstr;

const std::string kBeamFile = std::string(SSMKIT_SOURCE_DIR) + "/data/configs/ssmtool-vonkarman-beam.yaml";

using ssmkit::testing::error_of;

TEST(ModelConfig, ShippedBeamIsTheSsmtoolExample) {
  const ModelConfig c = load_model_config(kBeamFile);
  EXPECT_EQ(c.element, "von_karman_beam");
  EXPECT_EQ(c.mesh.elements, 10);
  EXPECT_EQ(c.boundary, "cantilever");
  EXPECT_DOUBLE_EQ(c.material.youngs_modulus, 70e9);
  EXPECT_DOUBLE_EQ(c.damping.beta * c.material.youngs_modulus, 1e7);  // kappa = 1e7
  const FemModel model = build_model(c);
  EXPECT_EQ(model.system.dof(), 30);
  ASSERT_EQ(model.system.outputs.rows(), 1);
  // the output picks the tip w: free DOF 3 * 9 + 1
  EXPECT_DOUBLE_EQ(model.system.outputs.coeff(0, 28), 1.0);
  ASSERT_EQ(model.system.actuators.cols(), 1);
  EXPECT_NEAR(model.system.actuators.col(0).sum() - model.system.actuators.col(0)(Eigen::seq(2, 29, 3)).sum(), 0.95, 1e-14);
}

TEST(ModelConfig, PointAndDistributedActuators) {
  const FemModel model = build_model(load_model_config(
      kBeamFile, {"actuators=[{type: point, x: 0.5, direction: theta, magnitude: 2.5}, {type: uniform, magnitude: -3}]"}));
  const Eigen::MatrixXd& b = model.system.actuators;
  ASSERT_EQ(b.cols(), 2);
  // a moment of 2.5 N m on theta of the node at x = 0.5 (node 5: free DOF 3 * 4 + 2)
  EXPECT_EQ((b.col(0).array() != 0).count(), 1);
  EXPECT_DOUBLE_EQ(b(14, 0), 2.5);
  // the distributed load is the consistent load vector scaled by its magnitude
  EXPECT_LT((b.col(1) + 3 * model.transverse_load).norm(), 1e-15);
}

TEST(ModelConfig, OverridesReplaceKeys) {
  const ModelConfig c = load_model_config(kBeamFile, {"mesh.elements=35000", "boundary=clamped-clamped", "material.density=7850"});
  EXPECT_EQ(c.mesh.elements, 35000);
  EXPECT_EQ(c.boundary, "clamped-clamped");
  EXPECT_DOUBLE_EQ(c.material.density, 7850);
}

TEST(ModelConfig, BadInputNamesFileKeyValueAndExpectation) {
  EXPECT_THAT(error_of([] { load_model_config(kBeamFile, {"mesh.elements=0"}); }),
              AllOf(HasSubstr(kBeamFile), HasSubstr("mesh.elements = 0"), HasSubstr("at least 1 element")));
  EXPECT_THAT(error_of([] { load_model_config(kBeamFile, {"mesh.elements=-5"}); }), HasSubstr("mesh.elements = -5"));
  EXPECT_THAT(error_of([] { load_model_config(kBeamFile, {"mesh.elements=ten"}); }),
              AllOf(HasSubstr("mesh.elements = ten"), HasSubstr("need an integer")));
  EXPECT_THAT(error_of([] { load_model_config(kBeamFile, {"mesh.cells=3"}); }),
              AllOf(HasSubstr("mesh.cells = 3"), HasSubstr("unknown key"), HasSubstr("elements")));
  EXPECT_THAT(error_of([] { load_model_config(kBeamFile, {"colour=red"}); }), AllOf(HasSubstr("colour = red"), HasSubstr("unknown key")));
  EXPECT_THAT(error_of([] { load_model_config(kBeamFile, {"element=timoshenko"}); }),
              AllOf(HasSubstr("element = timoshenko"), HasSubstr("von_karman_beam")));
  EXPECT_THAT(error_of([] { load_model_config(kBeamFile, {"boundary=glued"}); }),
              AllOf(HasSubstr("boundary = glued"), HasSubstr("cantilever")));
  EXPECT_THAT(error_of([] { load_model_config(kBeamFile, {"material.youngs_modulus=-70e9"}); }),
              AllOf(HasSubstr("material.youngs_modulus = -7"), HasSubstr("> 0")));
  EXPECT_THAT(error_of([] { load_model_config(kBeamFile, {"material.density=0"}); }), HasSubstr("material.density = 0"));
  EXPECT_THAT(error_of([] { load_model_config(kBeamFile, {"material.poisson_ratio=0.7"}); }), HasSubstr("material.poisson_ratio = 0.7"));
  EXPECT_THAT(error_of([] { load_model_config(kBeamFile, {"geometry.thickness=0"}); }), HasSubstr("geometry.thickness = 0"));
  EXPECT_THAT(error_of([] { load_model_config(kBeamFile, {"geometry.length=-1"}); }), HasSubstr("geometry.length = -1"));
  EXPECT_THAT(error_of([] { load_model_config(kBeamFile, {"damping.beta=-1"}); }), HasSubstr("damping.beta = -1"));
  EXPECT_THAT(error_of([] { load_model_config(kBeamFile, {"geometry=[1, 2]"}); }), HasSubstr("geometry = [1, 2]"));
  EXPECT_THAT(error_of([] { load_model_config(kBeamFile, {"mesh.elements"}); }), HasSubstr("key.path=value"));
  EXPECT_THAT(error_of([] { load_model_config("/nonexistent/model.yaml"); }), HasSubstr("/nonexistent/model.yaml"));
  EXPECT_THAT(error_of([] { parse_model_config("mesh: {elements: 3\n", "broken.yaml"); }), HasSubstr("broken.yaml:2: YAML"));
}

TEST(ModelConfig, BadModelsAreRejectedWhenBuilt) {
  // a free beam is a mechanism (3 rigid-body motions)
  EXPECT_THAT(error_of([] { build_model(testing::beam_config(10, "free")); }), AllOf(HasSubstr("boundary = free"), HasSubstr("mechanism")));
  // an output at a coordinate with no node, and on a fixed DOF
  EXPECT_THAT(error_of([] { build_model(load_model_config(kBeamFile, {"outputs=[{x: 0.55, direction: w}]"})); }),
              AllOf(HasSubstr("outputs[0].x = (0.55, 0)"), HasSubstr("mesh node")));
  EXPECT_THAT(error_of([] { build_model(load_model_config(kBeamFile, {"outputs=[{x: 0.0, direction: theta}]"})); }),
              AllOf(HasSubstr("outputs[0].direction = theta"), HasSubstr("free DOF")));
  EXPECT_THAT(error_of([] { load_model_config(kBeamFile, {"outputs=[{x: 1.0, direction: v}]"}); }),
              AllOf(HasSubstr("outputs[0].direction = v"), HasSubstr("u, w, theta")));
  EXPECT_THAT(error_of([] { load_model_config(kBeamFile, {"actuators=[{type: laser}]"}); }), HasSubstr("actuators[0].type = laser"));
  // a singular K is rejected by the Cholesky check too, independently of the rigid-body test
  const FemModel clamped = build_model(testing::beam_config(4));
  DofMap none(clamped.mesh.node_count(), 3, {});
  const Assembly unconstrained = assemble(clamped.mesh, [](Eigen::Index, const Eigen::MatrixXd& xyz) {
    return std::make_unique<VonKarmanBeamElement>(xyz(0, 0), xyz(1, 0), Material{70e9, 0.3, 2700}, BeamSection{1e-3, 1.0});
  }, none);
  EXPECT_THAT(error_of([&] { require_positive_definite_stiffness(unconstrained.K); }),
              AllOf(HasSubstr("boundary"), HasSubstr("not positive definite"), HasSubstr("mechanism")));
  // every DOF fixed: no free DOF
  EXPECT_THAT(error_of([] { DofMap(2, 3, {0, 1, 2, 3, 4, 5}); }), AllOf(HasSubstr("free DOF = 0"), HasSubstr("at least one free DOF")));
}

}  // namespace
}  // namespace ssmkit::fem
