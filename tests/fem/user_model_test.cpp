// A user's model from files (user_model.hpp): the model: section's reader, the files' checks,
// and the export of a built model read back as the same system.
#include "beam_fixture.hpp"

#include <ssmkit/core/error.hpp>
#include <ssmkit/fem/model_io.hpp>
#include <ssmkit/fem/user_model.hpp>

#include "../error_message.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <random>

namespace ssmkit::fem {
namespace {

using ::testing::AllOf;
using ::testing::HasSubstr;
using ssmkit::testing::error_of;
namespace fs = std::filesystem;

std::string folder(const std::string& name) {
  const fs::path dir = fs::path(SSMKIT_TEST_OUTPUT_DIR) / name;
  fs::remove_all(dir);
  fs::create_directories(dir);
  return dir.string();
}

void write_text(const std::string& path, const std::string& text) { std::ofstream(path) << text; }

const char* kTwoDof =
    "model:\n"
    "  mass: M.mtx\n"
    "  stiffness: K.mtx\n"
    "  damping: {type: rayleigh, alpha: 0.5, beta: 0.25}\n"
    "  force: f.coo\n"
    "  loads:\n"
    "    - {name: push, dof: 2, magnitude: 3.0}\n"
    "    - {file: b.mtx}\n"
    "    - {name: dense, file: dense.mtx}\n"
    "  outputs:\n"
    "    - {name: y, dof: 1}\n"
    "    - {dof: 2}\n"
    "ssm: {orders: [3]}\n";

// A 2-DOF system: M = diag(1, 2), K = [[2, -1], [-1, 3]], f = (x1^2 + x1 x2 x2, 0) as tensors.
std::string two_dof_files(const std::string& name) {
  const std::string dir = folder(name);
  write_text(dir + "/M.mtx", "%%MatrixMarket matrix coordinate real symmetric\n2 2 2\n1 1 1\n2 2 2\n");
  write_text(dir + "/K.mtx", "%%MatrixMarket matrix coordinate real general\n2 2 4\n1 1 2\n1 2 -1\n2 1 -1\n2 2 3\n");
  write_text(dir + "/b.mtx", "%%MatrixMarket matrix coordinate real general\n2 1 1\n1 1 0.5\n");
  write_text(dir + "/dense.mtx", "%%MatrixMarket matrix array real general\n% a dense column\n2 1\n-1.5\n+4e-1\n");
  write_text(dir + "/f.coo", "%ssmkit-tensor-force 1\ndof 2\nquadratic 1\n1 1 1 1.0\ncubic 1\n1 1 2 2 0.5\n");
  write_text(dir + "/user.yaml", kTwoDof);
  return dir;
}

TEST(UserModelConfig, ReadsEveryKey) {
  const UserModelConfig c = parse_user_model_config(kTwoDof, "/data/user.yaml");
  EXPECT_EQ(c.folder, "/data");
  EXPECT_EQ(c.mass, "M.mtx");
  EXPECT_EQ(c.resolve(c.stiffness), "/data/K.mtx");
  EXPECT_EQ(c.resolve("/abs/K.mtx"), "/abs/K.mtx");
  EXPECT_EQ(c.damping.type, DampingType::rayleigh);
  EXPECT_EQ(c.damping.alpha, 0.5);
  EXPECT_EQ(c.damping.beta, 0.25);
  EXPECT_EQ(c.force, "f.coo");
  ASSERT_EQ(c.loads.size(), 3u);
  EXPECT_EQ(c.loads[0].name, "push");
  EXPECT_EQ(c.loads[0].dof, 2);
  EXPECT_EQ(c.loads[0].magnitude, 3.0);
  EXPECT_EQ(c.loads[1].name, "load2");  // default names
  EXPECT_EQ(c.loads[1].file, "b.mtx");
  ASSERT_EQ(c.outputs.size(), 2u);
  EXPECT_EQ(c.outputs[1].name, "dof2");
  EXPECT_EQ(c.amplitude_scale, 0.0);  // not given
  EXPECT_TRUE(is_user_model_config(kTwoDof));
  EXPECT_FALSE(is_user_model_config("element: von_karman_beam\n"));
  EXPECT_FALSE(is_user_model_config("{unparsable"));
}

TEST(UserModelConfig, ErrorsNameFileLineAndKey) {
  const auto error = [](const std::string& text, const std::vector<std::string>& overrides = {}) {
    return error_of([&] { parse_user_model_config(text, "u.yaml", overrides); });
  };
  EXPECT_THAT(error("model:\n  mass: M.mtx\n  stiffness: K.mtx\n  stifness: K.mtx\n"),
              AllOf(HasSubstr("u.yaml:4: model.stifness = K.mtx"), HasSubstr("unknown key"), HasSubstr("stiffness")));
  EXPECT_THAT(error("model:\n  stiffness: K.mtx\n"), AllOf(HasSubstr("u.yaml:2: model.mass = (missing)")));
  EXPECT_THAT(error("model: {mass: M.mtx, stiffness: K.mtx}\nelement: von_karman_beam\n"),
              AllOf(HasSubstr("u.yaml:2: element"), HasSubstr("unknown key; expected one of {control, model, solver, ssm}")));
  EXPECT_THAT(error("model: {mass: M.mtx, stiffness: K.mtx, damping: {type: none, beta: 1}}\n"),
              AllOf(HasSubstr("u.yaml:1: model.damping.beta = 1"), HasSubstr("only for damping type rayleigh")));
  EXPECT_THAT(error("model: {mass: M.mtx, stiffness: K.mtx, damping: {type: rayleigh, beta: -1}}\n"),
              AllOf(HasSubstr("model.damping.beta = -1"), HasSubstr(">= 0")));
  EXPECT_THAT(error("model: {mass: M.mtx, stiffness: K.mtx, damping: {type: matrix}}\n"), HasSubstr("model.damping.file"));
  EXPECT_THAT(error("model: {mass: M.mtx, stiffness: K.mtx, damping: {type: viscous}}\n"),
              AllOf(HasSubstr("model.damping.type = viscous"), HasSubstr("none, rayleigh or matrix")));
  EXPECT_THAT(error("model:\n  mass: M.mtx\n  stiffness: K.mtx\n  loads:\n    - {file: b.mtx, dof: 3}\n"),
              AllOf(HasSubstr("u.yaml:5: model.loads[0]"), HasSubstr("exactly one of file")));
  EXPECT_THAT(error("model:\n  mass: M.mtx\n  stiffness: K.mtx\n  loads:\n    - {file: b.mtx, magnitude: 3}\n"),
              AllOf(HasSubstr("model.loads[0].magnitude"), HasSubstr("only with dof")));
  EXPECT_THAT(error("model:\n  mass: M.mtx\n  stiffness: K.mtx\n  outputs:\n    - {dof: 0}\n"),
              AllOf(HasSubstr("model.outputs[0].dof = 0"), HasSubstr(">= 1")));
  EXPECT_THAT(error("model:\n  mass: M.mtx\n  stiffness: K.mtx\n  outputs:\n    - {name: a, dof: 1}\n    - {name: a, dof: 2}\n"),
              AllOf(HasSubstr("model.outputs[1].name = a"), HasSubstr("no other output")));
  EXPECT_THAT(error("model:\n  mass: M.mtx\n  stiffness: K.mtx\n  outputs:\n    - {dof: 1.5}\n"),
              AllOf(HasSubstr("model.outputs[0].dof = 1.5"), HasSubstr("integer")));
  EXPECT_THAT(error("model: {mass: M.mtx, stiffness: K.mtx, amplitude_scale: 0}\n"), HasSubstr("model.amplitude_scale = 0"));
  EXPECT_THAT(error(kTwoDof, {"model.dampnig.type=none"}), AllOf(HasSubstr("u.yaml: model.dampnig"), HasSubstr("unknown key")));
  // A built-model reader given a user's model says what it is.
  EXPECT_THAT(error_of([] { parse_model_config(kTwoDof, "u.yaml"); }), AllOf(HasSubstr("u.yaml:2: model"), HasSubstr("user's model")));
}

TEST(UserModel, ReadsTheFilesIntoTheSystem) {
  const std::string dir = two_dof_files("user_model_two_dof");
  const UserModel m = load_user_model(load_user_model_config(dir + "/user.yaml"));
  const MechanicalSystem& s = m.system;
  Eigen::MatrixXd M(2, 2), K(2, 2);
  M << 1, 0, 0, 2;
  K << 2, -1, -1, 3;
  EXPECT_EQ(Eigen::MatrixXd(s.M), M);  // the symmetric file's lower triangle mirrored
  EXPECT_EQ(Eigen::MatrixXd(s.K), K);
  EXPECT_EQ(Eigen::MatrixXd(s.C), 0.5 * M + 0.25 * K);
  Eigen::MatrixXd B(2, 3);
  B << 0, 0.5, -1.5, 3, 0, 0.4;
  EXPECT_EQ(s.actuators, B);
  EXPECT_EQ((std::vector<std::string>{"push", "load2", "dense"}), s.actuator_names);
  EXPECT_EQ(Eigen::MatrixXd(s.outputs), Eigen::MatrixXd::Identity(2, 2));
  // f_1 = T2(1,1,1) x1^2 + 3 T3(1,1,2,2) x1 x2^2 (three orderings of the cubic tuple), f_2 = 0.
  ASSERT_TRUE(s.force);
  const Eigen::Vector2d x(0.5, -2.0);
  const Eigen::VectorXd f = (*s.force)(x);
  EXPECT_DOUBLE_EQ(f(0), 0.25 + 3 * 0.5 * 0.5 * 4.0);
  EXPECT_EQ(f(1), 0.0);
}

TEST(UserModel, FileErrorsNameTheKeyAndTheFile) {
  const std::string dir = two_dof_files("user_model_errors");
  const std::string cfg = dir + "/user.yaml";
  const auto error = [&](const std::vector<std::string>& overrides) {
    return error_of([&] { load_user_model(load_user_model_config(cfg, overrides)); });
  };
  EXPECT_THAT(error({"model.mass=nowhere.mtx"}), AllOf(HasSubstr("model.mass = nowhere.mtx"), HasSubstr("does not exist")));
  write_text(dir + "/K3.mtx", "%%MatrixMarket matrix coordinate real general\n3 3 1\n1 1 1\n");
  EXPECT_THAT(error({"model.stiffness=K3.mtx"}),
              AllOf(HasSubstr("model.stiffness = K3.mtx"), HasSubstr("need a 2 x 2 matrix (the size of model.mass), got 3 x 3")));
  write_text(dir + "/Kasym.mtx", "%%MatrixMarket matrix coordinate real general\n2 2 2\n1 2 1\n2 2 1\n");
  EXPECT_THAT(error({"model.stiffness=Kasym.mtx"}), AllOf(HasSubstr("model.stiffness = Kasym.mtx"), HasSubstr("symmetric")));
  write_text(dir + "/f3.coo", "%ssmkit-tensor-force 1\ndof 3\nquadratic 0\ncubic 0\n");
  EXPECT_THAT(error({"model.force=f3.coo"}), AllOf(HasSubstr("model.force = f3.coo"), HasSubstr("dof 2"), HasSubstr("got dof 3")));
  write_text(dir + "/fbad.coo", "%ssmkit-tensor-force 1\ndof 2\nquadratic 1\n1 3 1 1.0\ncubic 0\n");
  EXPECT_THAT(error({"model.force=fbad.coo"}), AllOf(HasSubstr("model.force = fbad.coo"), HasSubstr("fbad.coo:4")));
  EXPECT_THAT(error({"model.outputs=[{dof: 3}]"}), AllOf(HasSubstr("model.outputs[0].dof = 3"), HasSubstr("1..2")));
  EXPECT_THAT(error({"model.loads=[{dof: 5}]"}), AllOf(HasSubstr("model.loads[0].dof = 5"), HasSubstr("1..2")));
  EXPECT_THAT(error({"model.loads=[{file: K.mtx}]"}), AllOf(HasSubstr("model.loads[0].file = K.mtx"), HasSubstr("need 1 column")));
  write_text(dir + "/b3.mtx", "%%MatrixMarket matrix array real general\n3 1\n1\n2\n3\n");
  EXPECT_THAT(error({"model.loads=[{file: b3.mtx}]"}), AllOf(HasSubstr("model.loads[0].file = b3.mtx"), HasSubstr("need a 2 x 1 load")));
}

TEST(UserModel, ExportedBeamReadsBackAsTheSameSystem) {
  const FemModel beam = build_model(testing::beam_config(6));
  const std::string dir = folder("user_model_export");
  UserModelExportOptions options;
  options.damping = DampingType::matrix;
  const UserModelConfig exported = export_user_model(beam, dir, options);
  write_text(dir + "/model.yaml", user_model_yaml(exported));
  const UserModel back = load_user_model(load_user_model_config(dir + "/model.yaml"));
  const MechanicalSystem &a = beam.system, &b = back.system;
  // 17 significant digits round-trip every double exactly.
  EXPECT_EQ(Eigen::MatrixXd(a.M), Eigen::MatrixXd(b.M));
  EXPECT_EQ(Eigen::MatrixXd(a.K), Eigen::MatrixXd(b.K));
  EXPECT_EQ(Eigen::MatrixXd(a.C), Eigen::MatrixXd(b.C));
  EXPECT_EQ(a.actuators, b.actuators);
  EXPECT_EQ(Eigen::MatrixXd(a.outputs), Eigen::MatrixXd(b.outputs));
  EXPECT_EQ(a.actuator_names, b.actuator_names);
  EXPECT_EQ(a.output_names, b.output_names);
  EXPECT_EQ(back.config.amplitude_scale, 1e-3);
  // The tensors hold the same quadratic + cubic force: the two evaluation orders differ by
  // rounding of sums of a few hundred products (cancellation bounded as in beam_element_test).
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> u(-1e-2, 1e-2);
  Eigen::VectorXd x(a.dof());
  for (auto& v : x) v = u(rng);
  const Eigen::VectorXd fa = (*a.force)(x), fb = (*b.force)(x);
  EXPECT_LT((fa - fb).norm(), 1e-12 * fa.norm());
  // The exported rayleigh form instead keeps alpha, beta exactly.
  const UserModelConfig rayleigh = export_user_model(beam, folder("user_model_export_rayleigh"));
  EXPECT_EQ(rayleigh.damping.type, DampingType::rayleigh);
  EXPECT_EQ(rayleigh.damping.beta, beam.config.damping.beta);
  const UserModelConfig again = parse_user_model_config(user_model_yaml(rayleigh), rayleigh.source);
  EXPECT_EQ(again.damping.beta, beam.config.damping.beta);
  EXPECT_EQ(again.loads.size(), rayleigh.loads.size());
}

TEST(UserModel, PointActuatorBecomesADofLoad) {
  ModelConfig c = testing::beam_config(4);
  c.actuators = {ActuatorConfig{"tip", ActuatorType::point, 2.5, 1.0, 0.0, "w"}};
  c.outputs = {OutputConfig{"tip_w", 1.0, 0.0, "w"}};
  const FemModel beam = build_model(c);
  const UserModelConfig exported = export_user_model(beam, folder("user_model_point"));
  ASSERT_EQ(exported.loads.size(), 1u);
  EXPECT_TRUE(exported.loads[0].file.empty());
  EXPECT_EQ(exported.loads[0].magnitude, 2.5);
  EXPECT_EQ(exported.loads[0].dof, exported.outputs[0].dof);  // both the tip's w
}

}  // namespace
}  // namespace ssmkit::fem
