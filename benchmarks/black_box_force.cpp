// The SSM with the nonlinear force as a black box (core/black_box_force.hpp: only evaluations of
// f) against the built force's quadrature-point composer, on the von Kármán beam of
// data/configs/ssmtool-vonkarman-beam.yaml at a given size (JSON on stdout):
//   build/benchmarks/bench_black_box_force [--elements 3334 ...] [--order 7]
// Per size: the whole SSM's seconds for both, their ratio, the nonlinearity's seconds per order
// (OrderStatistics::nonlinearity_seconds) for both, the black box's force calls (in all and per order,
// OrderStatistics::force_calls), and the largest
// relative difference of the coefficients (per order, against the order's largest) and of the
// normal form's gamma_k. The shifted factorisations are the same for both (the
// same spectrum and shifts), so the ratio is the nonlinearity's route alone plus shared work.
#include <ssmkit/core/black_box_force.hpp>
#include <ssmkit/core/timing.hpp>
#include <ssmkit/fem/config_reader.hpp>
#include <ssmkit/fem/model.hpp>
#include <ssmkit/fem/model_config.hpp>
#include <ssmkit/ssm/ssm_response.hpp>
#include <ssmkit/ssm/study.hpp>

#include "bench_support.hpp"

#include <nlohmann/json.hpp>

#include <cstring>
#include <iostream>
#include <string>
#include <vector>

namespace {

using namespace ssmkit;

nlohmann::json run(int elements, int order) {
  const fem::FemModel model = fem::build_model(fem::read_model_config(fem::load_config(
      std::string(SSMKIT_SOURCE_DIR) + "/data/configs/ssmtool-vonkarman-beam.yaml", {"mesh.elements=" + std::to_string(elements)})));
  const MechanicalSystem& built = model.system;
  MechanicalSystem blind = built;
  const std::shared_ptr<const NonlinearForce> force = built.force;
  auto box = std::make_shared<BlackBoxForce>(
      built.dof(), [force](const Eigen::Ref<const Eigen::VectorXd>& x, Eigen::Ref<Eigen::VectorXd> f) { force->evaluate(x, f); });
  blind.force = box;

  ssm::SpectrumForOrderOptions so;
  so.order = order;
  const ssm::StudySpectrum spectrum = ssm::spectrum_for_order(built, so);
  ssm::MechanicalSsmOptions mo;
  mo.order = order;
  const ssm::SsmStudy reference = ssm::study_ssm(built, spectrum, mo);
  const long calls_before = box->calls();
  const ssm::SsmStudy black = ssm::study_ssm(blind, spectrum, mo);
  const long calls = box->calls() - calls_before;

  double difference = 0;
  const MultiIndexSet& set = reference.ssm.index_set();
  for (int k = 2; k <= order; ++k) {
    double diff = 0, size = 0;
    for (const Eigen::Index i : set.of_order(k)) {
      diff = std::max(diff, (black.ssm.displacement().col(i) - reference.ssm.displacement().col(i)).cwiseAbs().maxCoeff());
      size = std::max(size, reference.ssm.displacement().col(i).cwiseAbs().maxCoeff());
    }
    if (size > 0) difference = std::max(difference, diff / size);
  }
  // The normal form's gamma_k: what the backbone and forced response are made of.
  const auto g_ref = ssm::normal_form_coefficients(reference.ssm, order).gamma, g_box = ssm::normal_form_coefficients(black.ssm, order).gamma;
  double gamma_difference = 0;
  for (std::size_t k = 0; k < g_ref.size(); ++k) gamma_difference = std::max(gamma_difference, std::abs(g_box[k] - g_ref[k]) / std::abs(g_ref[k]));
  nlohmann::json per_order = nlohmann::json::array();
  for (std::size_t k = 0; k < reference.ssm.statistics().size(); ++k) {
    const auto& r = reference.ssm.statistics()[k];
    const auto& b = black.ssm.statistics()[k];
    per_order.push_back({{"order", r.order},
                         {"built_nonlinearity_s", r.nonlinearity_seconds},
                         {"black_box_nonlinearity_s", b.nonlinearity_seconds},
                         {"built_s", r.seconds},
                         {"black_box_s", b.seconds},
                         {"black_box_force_calls", b.force_calls}});
  }
  return {{"elements", elements},
          {"dof", built.dof()},
          {"order", order},
          {"built_ssm_s", reference.seconds},
          {"black_box_ssm_s", black.seconds},
          {"ratio_black_box_over_built", black.seconds / reference.seconds},
          {"force_calls", calls},
          {"black_box_step", box->step()},
          {"degree_defect", box->degree_defect()},
          {"max_relative_coefficient_difference", difference},
          {"max_relative_gamma_difference", gamma_difference},
          {"per_order", per_order},
          {"peak_rss_mb", bench::peak_rss_mb()}};
}

}  // namespace

int main(int argc, char** argv) {
  std::vector<int> sizes;
  int order = 7;
  for (int i = 1; i < argc; ++i) {
    if (!std::strcmp(argv[i], "--elements") && i + 1 < argc) sizes.push_back(std::stoi(argv[++i]));
    else if (!std::strcmp(argv[i], "--order") && i + 1 < argc) order = std::stoi(argv[++i]);
    else {
      std::cerr << "usage: bench_black_box_force [--elements E ...] [--order P]\n";
      return 2;
    }
  }
  if (sizes.empty()) sizes = {3334};
  nlohmann::json out = {{"benchmark", "black_box_force"}, {"cases", nlohmann::json::array()}};
  for (int e : sizes) out["cases"].push_back(run(e, order));
  std::cout << out.dump(2) << std::endl;
}
