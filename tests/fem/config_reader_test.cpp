// The config reader every section of a config goes through (config_reader.hpp): a key given twice
// in one mapping is an error naming both lines, the overrides are applied once to the tree all
// section readers read, a key without a value keeps its default, and names from a fixed set are
// read with the alternatives named.
#include <ssmkit/core/error.hpp>
#include <ssmkit/fem/config_reader.hpp>
#include <ssmkit/fem/model_config.hpp>
#include <ssmkit/fem/user_model.hpp>

#include "../error_message.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <string>

namespace ssmkit::fem {
namespace {

using ::testing::AllOf;
using ::testing::HasSubstr;
using ssmkit::testing::error_of;

std::string config_error(const std::string& text, const std::vector<std::string>& overrides = {}) {
  return error_of([&] { parse_config(text, "c.yaml", overrides); });
}

TEST(ConfigReader, KeyGivenTwiceInOneMappingNamesTheKeyAndBothLines) {
  // at the root, a block mapping
  EXPECT_THAT(config_error("element: von_karman_beam\nmesh: {elements: 4}\nelement: von_karman_plate\n"),
              AllOf(HasSubstr("c.yaml:3: element = von_karman_plate"), HasSubstr("given twice"), HasSubstr("lines 1 and 3")));
  // nested, with the full key path
  EXPECT_THAT(config_error("mesh:\n  elements: 4\n  # a comment\n  elements: 6\n"),
              AllOf(HasSubstr("c.yaml:4: mesh.elements = 6"), HasSubstr("lines 2 and 4")));
  // inside a list item
  EXPECT_THAT(config_error("actuators:\n  - type: point\n    x: 0.5\n    x: 0.7\n"),
              AllOf(HasSubstr("c.yaml:4: actuators[0].x = 0.7"), HasSubstr("lines 3 and 4")));
  // two keys of one flow mapping on one line: the columns tell them apart
  EXPECT_THAT(config_error("damping: {alpha: 0, beta: 1, alpha: 2}\n"),
              AllOf(HasSubstr("c.yaml:1: damping.alpha = 2"), HasSubstr("lines 1:11 and 1:30")));
  // in a section fem does not read (a command's): the whole file is checked once it is parsed
  EXPECT_THAT(config_error("element: von_karman_beam\nssm:\n  orders: [3]\n  style: graph\n  orders: [5]\n"),
              AllOf(HasSubstr("c.yaml:5: ssm.orders = [5]"), HasSubstr("lines 3 and 5")));
  // the same name in two different mappings is no repetition
  EXPECT_NO_THROW(parse_config("mesh: {elements: 4}\nssm: {forcing: {points: 30}, backbone: {points: 20}}\n", "c.yaml"));
  // the check comes before the overrides: an override does not hide a repeated key
  EXPECT_THAT(config_error("mesh:\n  elements: 4\n  elements: 6\n", {"mesh.elements=8"}), HasSubstr("lines 2 and 3"));
  // and the model readers see it through parse_model_config as well
  EXPECT_THAT(error_of([] { parse_model_config("boundary: free\nboundary: cantilever\n", "b.yaml"); }),
              AllOf(HasSubstr("b.yaml:2: boundary = cantilever"), HasSubstr("lines 1 and 2")));
}

TEST(ConfigReader, AliasesAreWalkedOnceWhenCheckingForRepeatedKeys) {
  // An alias is its anchor's node: a self-reference and an 8^8 alias bomb are checked in a few
  // steps (the walk visits each collection once) and a repeated key behind an alias is still found.
  EXPECT_NO_THROW(parse_config("geometry: &g [*g]\n", "c.yaml"));
  std::string bomb = "geometry:\n  - &a [x, x, x, x, x, x, x, x]\n";
  for (char n = 'b'; n <= 'h'; ++n) {
    const std::string p(1, static_cast<char>(n - 1));
    bomb += std::string("  - &") + n + " [*" + p + ", *" + p + ", *" + p + ", *" + p + ", *" + p + ", *" + p + ", *" + p + ", *" + p + "]\n";
  }
  EXPECT_NO_THROW(parse_config(bomb, "c.yaml"));
  EXPECT_THAT(config_error("base: &b {x: 1, x: 2}\nmesh: *b\n"), AllOf(HasSubstr("c.yaml:1: base.x"), HasSubstr("lines 1:11 and 1:17")));
}

TEST(ConfigReader, OverridesAreAppliedOnceToTheTreeEverySectionReads) {
  const ConfigTree config = parse_config("element: von_karman_beam\nmesh: {elements: 4}\nssm:\n  orders: [3, 5]\n", "c.yaml",
                                         {"mesh.elements=12", "ssm.orders=[7]", "ssm.forcing.eps=0.5"});
  EXPECT_EQ(config.overridden, (std::vector<std::string>{"mesh.elements", "ssm.orders", "ssm.forcing.eps"}));
  // the model reader
  const ModelConfig model = read_model_config(config);
  EXPECT_EQ(model.mesh.elements, 12);
  EXPECT_EQ(model.origins.at("mesh.elements"), "c.yaml (--set)");
  // a command's section, read from the same tree (as `ssmkit ssm` reads ssm:)
  ConfigReader r(config);
  const YAML::Node ssm = config.root["ssm"];
  EXPECT_EQ(r.integers(ssm["orders"], "ssm.orders", {}, "orders"), std::vector<int>{7});
  EXPECT_EQ(r.real(ssm["forcing"]["eps"], "ssm.forcing.eps", 1.0), 0.5);
  EXPECT_EQ(r.origins().at("ssm.orders"), "c.yaml (--set)");
  // a key the file gave keeps its line
  EXPECT_EQ(model.origins.at("element"), "c.yaml:1");
  // the overrides were applied to the tree once: reading it again gives the same model
  EXPECT_EQ(read_model_config(config).mesh.elements, 12);
}

TEST(ConfigReader, AKeyWithoutAValueKeepsItsDefault) {
  const ModelConfig c = parse_model_config("mesh:\n  elements:\ndamping: ~\nmaterial: {density: ~}\n", "c.yaml");
  EXPECT_EQ(c.mesh.elements, MeshConfig{}.elements);
  EXPECT_EQ(c.damping.type, DampingConfig{}.type);
  EXPECT_EQ(c.material.density, Material{}.density);
  // --set key=null removes what the file gave
  EXPECT_EQ(parse_model_config("mesh: {elements: 4}\n", "c.yaml", {"mesh.elements=null"}).mesh.elements, MeshConfig{}.elements);
  EXPECT_FALSE(ConfigReader::given(parse_config("ssm: {forcing: ~}\n", "c.yaml").root["ssm"]["forcing"]));
}

TEST(ConfigReader, NamesFromAFixedSetAreReadWithTheAlternativesNamed) {
  EXPECT_EQ(parse_model_config("damping: {type: none}\n", "c.yaml").damping.type, DampingType::none);
  EXPECT_EQ(parse_model_config("element: von_karman_plate\nmesh: {diagonal: alternating}\n", "c.yaml").mesh.diagonal, Diagonal::alternating);
  EXPECT_EQ(parse_model_config("actuators: [{type: point, x: 1}]\n", "c.yaml").actuators.at(0).type, ActuatorType::point);
  EXPECT_EQ(parse_model_config("actuators: [{type: point, x: 1}]\n", "c.yaml").actuators.at(0).name, "point0");
  // a built model has no damping matrix: matrix is a user model's type only
  EXPECT_THAT(error_of([] { parse_model_config("damping: {type: matrix}\n", "c.yaml"); }),
              AllOf(HasSubstr("c.yaml:1: damping.type = matrix"), HasSubstr("need rayleigh or none")));
  EXPECT_THAT(error_of([] { parse_model_config("element: von_karman_plate\nmesh: {diagonal: [x]}\n", "c.yaml"); }),
              AllOf(HasSubstr("c.yaml:2: mesh.diagonal = [x]"), HasSubstr("string")));
  EXPECT_EQ(named("rising", {Diagonal::falling, Diagonal::rising}), Diagonal::rising);
  EXPECT_FALSE(named("alternating", {Diagonal::falling, Diagonal::rising}).has_value());
  // spelled-out names (a config's name that is not the value's to_string)
  const ConfigTree config = parse_config("solver: {backend: auto, other: fast}\n", "c.yaml");
  const ConfigReader r(config);
  const YAML::Node solver = config.root["solver"];
  const std::initializer_list<std::pair<std::string_view, int>> names{{"auto", 0}, {"slow", 1}, {"fast", 2}};
  EXPECT_EQ(r.choice(solver["backend"], "solver.backend", 1, names), 0);
  EXPECT_EQ(r.choice(solver["missing"], "solver.missing", 1, names), 1);
  EXPECT_THAT(error_of([&] { (void)r.choice(solver["other"], "solver.other", 1, {std::pair<std::string_view, int>{"auto", 0}, {"slow", 1}}); }),
              AllOf(HasSubstr("c.yaml:1: solver.other = fast"), HasSubstr("need auto or slow")));
}

TEST(ConfigReader, ListsNameTheElementThatIsNotAValue) {
  const ConfigTree config = parse_config("ssm:\n  orders: [3, five]\n  modes: [1]\n  flags: yes\n", "c.yaml");
  const ConfigReader r(config);
  const YAML::Node ssm = config.root["ssm"];
  EXPECT_THAT(error_of([&] { (void)r.integers(ssm["orders"], "ssm.orders", {}, "a list of orders"); }),
              AllOf(HasSubstr("c.yaml:2: ssm.orders[1] = five"), HasSubstr("a list of orders")));
  EXPECT_THAT(error_of([&] { (void)r.integer(ssm["modes"], "ssm.modes", 10, "a number of modes"); }), HasSubstr("c.yaml:3: ssm.modes = [1]"));
  EXPECT_TRUE(r.boolean(ssm["flags"], "ssm.flags", false));
  EXPECT_EQ(r.integers(ssm["none"], "ssm.none", {4}, "a list"), std::vector<int>{4});
}

TEST(ConfigReader, UserModelConfigsReadTheirTreeToo) {
  const ConfigTree config = parse_config("model: {mass: M.mtx, stiffness: K.mtx, damping: {type: matrix, file: C.mtx}}\n", "dir/u.yaml",
                                         {"model.stiffness=K2.mtx"});
  ASSERT_TRUE(config.is_user_model());
  const UserModelConfig c = read_user_model_config(config);
  EXPECT_EQ(c.stiffness, "K2.mtx");
  EXPECT_EQ(c.damping.type, DampingType::matrix);
  EXPECT_EQ(c.folder, "dir");
  EXPECT_FALSE(parse_config("element: von_karman_beam\n", "c.yaml").is_user_model());
}

}  // namespace
}  // namespace ssmkit::fem
