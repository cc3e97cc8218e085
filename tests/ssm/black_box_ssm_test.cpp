// The SSM of a model whose nonlinear force is known only by evaluation (core/black_box_force.hpp):
// the von Karman cantilever and SSMTool's 10 x 10 plate with their own force wrapped as a black box
// give the SSM, its normal form's gamma_k and the backbone of the built force (same spectrum, same
// shifted solves: only the nonlinearity's route differs), and the force calls per order are counted.
#include <ssmkit/core/black_box_force.hpp>
#include <ssmkit/fem/config_reader.hpp>
#include <ssmkit/fem/model.hpp>
#include <ssmkit/fem/model_config.hpp>
#include <ssmkit/fem/model_io.hpp>
#include <ssmkit/fem/user_model.hpp>
#include <ssmkit/ssm/ssm_response.hpp>
#include <ssmkit/ssm/study.hpp>

#include "../cantilever.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "../error_message.hpp"

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <memory>

namespace ssmkit::ssm {
namespace {

struct Compared {
  double coefficients = 0;  ///< max_m |w_m(box) - w_m(built)| / max_m |w_m(built)| per order, worst
  double gamma = 0;         ///< max_k |gamma_k(box) - gamma_k| / |gamma_k|
  long calls = 0;
};

Compared compare(const MechanicalSystem& built, int order) {
  auto box_system = built;
  const std::shared_ptr<const NonlinearForce> force = built.force;
  BlackBoxForceOptions bo;
  bo.name = "the built force as a black box";
  auto box = std::make_shared<BlackBoxForce>(
      built.dof(), [force](const Eigen::Ref<const Eigen::VectorXd>& x, Eigen::Ref<Eigen::VectorXd> f) { force->evaluate(x, f); }, bo);
  box->check_linear_part(built.K);
  box_system.force = box;

  SpectrumForOrderOptions so;
  so.order = order;
  const StudySpectrum spectrum = spectrum_for_order(built, so);
  MechanicalSsmOptions mo;
  mo.order = order;
  mo.threads = 1;
  const SsmStudy reference = study_ssm(built, spectrum, mo);
  const long before = box->calls();
  SsmStudy blind = prepare_ssm(box_system, spectrum, mo);
  const long before_compute = box->calls();
  compute_ssm(blind);
  Compared c;
  c.calls = box->calls() - before;
  // Every evaluation of compute() is in exactly one order's count; the built force counts none.
  long per_order = 0;
  for (const OrderStatistics& st : blind.ssm.statistics()) {
    if (st.order >= 2) EXPECT_GT(st.force_calls, 0) << "order " << st.order;
    EXPECT_GE(st.force_calls, 0) << "order " << st.order;
    per_order += st.force_calls;
  }
  EXPECT_EQ(per_order, box->calls() - before_compute);
  for (const OrderStatistics& st : reference.ssm.statistics()) EXPECT_EQ(st.force_calls, -1) << "order " << st.order;
  const MultiIndexSet& set = reference.ssm.index_set();
  for (int k = 2; k <= order; ++k) {
    double diff = 0, size = 0;
    for (const Eigen::Index i : set.of_order(k)) {
      diff = std::max(diff, (blind.ssm.displacement().col(i) - reference.ssm.displacement().col(i)).cwiseAbs().maxCoeff());
      size = std::max(size, reference.ssm.displacement().col(i).cwiseAbs().maxCoeff());
    }
    if (size > 0) c.coefficients = std::max(c.coefficients, diff / size);
  }
  const auto g_ref = normal_form_coefficients(reference.ssm, order).gamma, g_box = normal_form_coefficients(blind.ssm, order).gamma;
  for (std::size_t k = 0; k < g_ref.size(); ++k) c.gamma = std::max(c.gamma, std::abs(g_box[k] - g_ref[k]) / std::abs(g_ref[k]));
  std::printf("order %d, %ld DOF: coefficients %.2e, gamma %.2e relative; %ld force calls (step %.3g, degree defect %.1e)\n", order,
              static_cast<long>(built.dof()), c.coefficients, c.gamma, c.calls, box->step(), box->degree_defect());
  return c;
}

// The von Karman force is a cubic polynomial: the polarisation is exact, so the black-box SSM differs
// from the built one by rounding amplified through the solves (the strain-form solves keep ~ eps
// sqrt(cond K) ~ 1e-10 on the slow components of this strip) - the 1e-8 the black-box path promises.
TEST(BlackBoxSsm, VonKarmanCantileverMatchesTheBuiltForce) {
  const fem::FemModel model = fixtures::cantilever(8);
  const Compared c = compare(model.system, 5);
  EXPECT_LT(c.coefficients, 1e-8);
  EXPECT_LT(c.gamma, 1e-8);
  EXPECT_GT(c.calls, 0);
}

TEST(BlackBoxSsm, SsmtoolPlateMatchesTheBuiltForce) {
  const fem::FemModel model =
      fem::build_model(fem::read_model_config(fem::load_config(std::string(SSMKIT_SOURCE_DIR) + "/data/configs/ssmtool-vonkarman-plate.yaml", {})));
  const Compared c = compare(model.system, 5);
  EXPECT_LT(c.coefficients, 1e-8);
  EXPECT_LT(c.gamma, 1e-8);
}

// The chain of tests/plugins/chain_force.c as files of a user's model: unit masses, unit springs
// (the first grounded), the springs' K2 d^2 + K3 d^3 as a tensor force, and two configs naming
// the force as that tensor file and as the plugin.
struct ChainFiles {
  std::string tensor_config, plugin_config, folder;
};

ChainFiles write_chain(int n) {
  namespace fs = std::filesystem;
  const fs::path folder = fs::path(SSMKIT_TEST_OUTPUT_DIR) / "black_box_chain";
  fs::create_directories(folder);
  std::vector<Eigen::Triplet<double>> k;
  std::vector<QuadraticEntry> q;
  std::vector<CubicEntry> c;
  const double k2 = 40.0, k3 = 900.0;
  for (int i = 0; i < n; ++i) {
    const int a = i - 1, b = i;  // the spring of stretch d = x_b - x_a (a = -1: ground)
    k.emplace_back(b, b, 1.0);
    if (a >= 0) {
      k.emplace_back(a, a, 1.0);
      k.emplace_back(a, b, -1.0);
      k.emplace_back(b, a, -1.0);
    }
    // g(d) on b, -g(d) on a: d^2 = x_b^2 - 2 x_a x_b + x_a^2, d^3 = x_b^3 - 3 x_a x_b^2 + 3 x_a^2 x_b - x_a^3
    // (a canonical entry (j < k) stands for both orders: value v gives 2 v x_j x_k; (a, a, b) gives 3 v x_a^2 x_b).
    for (const auto& [row, sign] : {std::pair{b, 1.0}, std::pair{a, -1.0}}) {
      if (row < 0) continue;
      q.push_back({row, b, b, sign * k2});
      c.push_back({row, b, b, b, sign * k3});
      if (a >= 0) {
        q.push_back({row, a, a, sign * k2});
        q.push_back({row, a, b, -sign * k2});
        c.push_back({row, a, b, b, -sign * k3});
        c.push_back({row, a, a, b, sign * k3});
        c.push_back({row, a, a, a, -sign * k3});
      }
    }
  }
  Eigen::SparseMatrix<double> K(n, n), M(n, n);
  K.setFromTriplets(k.begin(), k.end());
  M.setIdentity();
  fem::write_matrix_market((folder / "M.mtx").string(), M);
  fem::write_matrix_market((folder / "K.mtx").string(), K);
  fem::write_tensor_force((folder / "force.coo").string(), TensorForce(n, q, c));
  const std::string common = "  mass: M.mtx\n  stiffness: K.mtx\n  damping: {type: rayleigh, alpha: 0.0, beta: 0.02}\n"
                             "  loads:\n    - {name: tip, dof: " + std::to_string(n) + "}\n"
                             "  outputs:\n    - {name: tip_x, dof: " + std::to_string(n) + "}\n";
  ChainFiles f;
  f.folder = folder.string();
  f.tensor_config = (folder / "tensor.yaml").string();
  f.plugin_config = (folder / "plugin.yaml").string();
  std::ofstream(f.tensor_config) << "model:\n" << common << "  force: force.coo\n";
  std::ofstream(f.plugin_config) << "model:\n" << common << "  force: {plugin: " << SSMKIT_TEST_FORCE_PLUGIN << ", symbol: chain_force}\n";
  return f;
}

double gamma_difference(const MechanicalSystem& a, const MechanicalSystem& b, int order) {
  SpectrumForOrderOptions so;
  so.order = order;
  so.count = 4;
  const StudySpectrum spectrum = spectrum_for_order(a, so);
  MechanicalSsmOptions mo;
  mo.order = order;
  mo.threads = 1;
  const SsmStudy sa = study_ssm(a, spectrum, mo), sb = study_ssm(b, spectrum, mo);
  const auto ga = normal_form_coefficients(sa.ssm, order).gamma, gb = normal_form_coefficients(sb.ssm, order).gamma;
  double worst = 0;
  for (std::size_t k = 0; k < ga.size(); ++k) worst = std::max(worst, std::abs(ga[k] - gb[k]) / std::abs(ga[k]));
  return worst;
}

// A shared library's force in a user's model config: the same SSM as the same force given as
// tensors (exact polarisation of a cubic: rounding only), and a tangent for the full-model runs
// by differences over K's pattern equal to the tensor's.
TEST(ForcePlugin, UserModelWithAPluginForceMatchesTheTensorFile) {
  const ChainFiles files = write_chain(12);
  const fem::UserModel tensor = fem::load_user_model(fem::load_user_model_config(files.tensor_config));
  const fem::UserModel plugin = fem::load_user_model(fem::load_user_model_config(files.plugin_config));
  const double g = gamma_difference(tensor.system, plugin.system, 5);
  std::printf("chain of 12: gamma_k of the plugin force against the tensor file: %.2e relative\n", g);
  EXPECT_LT(g, 1e-10);
  const Eigen::VectorXd x = Eigen::VectorXd::LinSpaced(12, -0.1, 0.2);
  const Eigen::MatrixXd t_plugin = Eigen::MatrixXd(plugin.system.force->tangent(x));
  const Eigen::MatrixXd t_tensor = Eigen::MatrixXd(tensor.system.force->tangent(x));
  // Central differences of a cubic: h^2 f''' / 6 ~ 1e-10 relative.
  EXPECT_LT((t_plugin - t_tensor).cwiseAbs().maxCoeff(), 1e-8 * t_tensor.cwiseAbs().maxCoeff());
  EXPECT_THAT(fem::user_model_yaml(plugin.config), ::testing::HasSubstr("symbol: chain_force"));
}

TEST(ForcePlugin, BadPluginsAreErrorsNamingTheKeyAndTheCause) {
  const ChainFiles files = write_chain(6);
  const auto load_with = [&](const std::string& force) {
    const std::string path = files.folder + "/bad.yaml";
    std::ofstream(path) << "model:\n  mass: M.mtx\n  stiffness: K.mtx\n  force: " << force << "\n";
    return ssmkit::testing::error_of([&] {
      const fem::UserModel m = fem::load_user_model(fem::load_user_model_config(path));
      Eigen::VectorXd f(6);
      m.system.force->evaluate(Eigen::VectorXd::Constant(6, 2.0), f);
    });
  };
  using ::testing::HasSubstr;
  const std::string plugin = SSMKIT_TEST_FORCE_PLUGIN;
  EXPECT_THAT(load_with("{plugin: nowhere/libpart.so, symbol: part_force}"), HasSubstr("model.force: plugin = "));
  EXPECT_THAT(load_with("{plugin: nowhere/libpart.so, symbol: part_force}"), HasSubstr("a loadable shared library"));
  EXPECT_THAT(load_with("{plugin: " + plugin + ", symbol: no_such_force}"), HasSubstr("symbol = no_such_force: a function of"));
  EXPECT_THAT(load_with("{plugin: " + plugin + ", symbol: chain_force_with_linear_part}"), HasSubstr("linear part"));
  EXPECT_THAT(load_with("{plugin: " + plugin + ", symbol: chain_force_failing}"), HasSubstr("chain_force_failing returned 7"));
  EXPECT_THAT(load_with("{plugin: " + plugin + "}"), HasSubstr("model.force.symbol = (missing)"));
}

}  // namespace
}  // namespace ssmkit::ssm
