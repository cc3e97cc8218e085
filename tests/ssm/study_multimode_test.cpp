// The study's multimode path (study_reduced_dynamics on a 4-D normal-form SSM of a 1:1 pair): the 10 x 10 von
// Karman plate of SSMTool's example, modes 2 and 3, O(3). What it must satisfy: every forced-response point a
// fixed point of the rotated ROM; stability changing only at located folds; the response's peak on the backbone of
// the mode it excites (within the damping bandwidth); results.json carrying every output and bifurcation.
#include <ssmkit/ssm/study.hpp>

#include <ssmkit/fem/model.hpp>

#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include <algorithm>
#include <cmath>
#include <map>
#include <limits>

namespace ssmkit::ssm {
namespace {

fem::FemModel plate() {
  return fem::build_model(fem::parse_model_config(
      "element: von_karman_plate\nelement_variant: yafec_trishell\n"
      "geometry: {length_x: 1.0, length_y: 1.0, thickness: 0.01}\n"
      "material: {youngs_modulus: 70.0e9, poisson_ratio: 0.33, density: 2700.0}\n"
      "mesh: {nx: 10, ny: 10, diagonal: falling}\nboundary: simply-supported\n"
      "damping: {type: rayleigh, alpha: 1.0, beta: 4.0e-6}\n"
      "actuators:\n  - {name: point_load, type: point, x: 0.2, y: 0.3, direction: w, magnitude: 100.0}\n"
      "outputs:\n  - {name: a, x: 0.2, y: 0.3, direction: w}\n  - {name: b, x: 0.7, y: 0.3, direction: w}\n",
      "test"));
}

struct PlateStudy {
  fem::FemModel model = plate();
  StudySpectrum spectrum = [this] {
    SpectrumForOrderOptions so;
    so.order = 3;
    so.master_modes = {1, 2};
    return spectrum_for_order(model.system, so);
  }();
  SsmStudy study = [this] {
    MechanicalSsmOptions mo;
    mo.order = 3;
    return study_ssm(model.system, spectrum, mo);
  }();
};

TEST(MultimodeStudy, ForcedResponseOfTheOneToOnePlate) {
  PlateStudy p;
  ReducedDynamicsOptions ro;
  ro.orders = {3};
  ro.forcing = StudyForcing{p.model.system.actuators.col(0), "point_load", 0.5, 1, 0.95, 1.1};
  const ReducedDynamicsStudy rd = study_reduced_dynamics(p.model.system, p.spectrum, p.study, ro);
  ASSERT_TRUE(rd.multimode);
  EXPECT_FALSE(rd.polar);
  EXPECT_EQ(rd.pair_modes, (std::vector<int>{2, 3}));
  ASSERT_FALSE(rd.multi_frc.empty());
  ASSERT_TRUE(rd.forced_model);
  const ForcedDynamics& model = *rd.forced_model;
  // The O(eps) part to order 2 (the default, order - 1): R1's kept terms beyond the load's projection, each resonant
  // at the ratios (RotatingDynamics validates it), and its cost, C(K + 4, 4) = 15 shifts Lambda_m + i Omega per node.
  EXPECT_EQ(model.nonautonomous_order(), 2);
  ASSERT_TRUE(rd.forced_cost);
  EXPECT_EQ(rd.forced_cost->nonautonomous_orders, std::vector<int>{2});
  EXPECT_EQ(rd.forced_cost->factorizations, 7 * 15);
  int higher = 0;
  for (const ForcingMonomial& f : model.form().forcing) {
    int degree = 0;
    for (int e : f.exponents) degree += e;
    EXPECT_LE(degree, 2);
    higher += degree > 0;
  }
  EXPECT_GT(higher, 0);
  const double lo = 0.95 * rd.master_frequency, hi = 1.1 * rd.master_frequency;
  double first = hi, last = lo;
  for (const auto& q : rd.multi_frc) {
    first = std::min(first, q.omega);
    last = std::max(last, q.omega);
    // A fixed point of the rotated ROM (the continuation's 1e-10 relative residual).
    EXPECT_LT(model.dynamics().vector_field(q.state, q.omega, model.eps()).norm(), 1e-8 * q.omega * q.state.norm());
    EXPECT_EQ(q.outputs.size(), 2);
    EXPECT_EQ(q.masters.size(), 2);
    EXPECT_EQ(q.modal.size(), 2);
  }
  EXPECT_DOUBLE_EQ(first, lo);  // both ends of the range reached
  EXPECT_DOUBLE_EQ(last, hi);
  // Stability changes only across a located fold, Hopf or branch point of the same branch, in that segment.
  for (std::size_t k = 0, in_branch = 0; k + 1 < rd.multi_frc.size(); ++k, ++in_branch) {
    const auto &a = rd.multi_frc[k], &b = rd.multi_frc[k + 1];
    if (a.branch != b.branch) {
      in_branch = static_cast<std::size_t>(-1);
      continue;
    }
    if (a.stable == b.stable) continue;
    bool located = false;
    for (const auto& e : rd.bifurcations) located |= e.branch == a.branch && e.segment == static_cast<int>(in_branch);
    EXPECT_TRUE(located) << "stability changes between Omega = " << a.omega << " and " << b.omega << " without a bifurcation";
  }
  // The peak of the mode the load drives hardest lies on that mode's backbone: at the peak the forcing balances the
  // damping in quadrature, where the damping-balanced family passes; the 1:1 coupling moves it by less than the
  // half-power bandwidth |Re lambda| (exact for one pair).
  const auto peak = std::max_element(rd.multi_frc.begin(), rd.multi_frc.end(),
                                     [](const auto& a, const auto& b) { return a.masters.maxCoeff() < b.masters.maxCoeff(); });
  Eigen::Index pair = 0;
  const double w_peak = peak->masters.maxCoeff(&pair);
  const std::string family = "mode " + std::to_string(rd.pair_modes[static_cast<std::size_t>(pair)]);
  double best = std::numeric_limits<double>::infinity(), omega_bb = 0;
  for (const auto& b : rd.multi_backbone)
    if (b.family == family && std::abs(b.masters(pair) - w_peak) < best) best = std::abs(b.masters(pair) - w_peak), omega_bb = b.frequency;
  ASSERT_TRUE(std::isfinite(best)) << "no backbone of " << family;
  const double bandwidth = std::abs(p.study.ssm.master_eigenvalues()(model.pair_coordinates()[static_cast<std::size_t>(pair)]).real());
  EXPECT_LT(std::abs(peak->omega - omega_bb), 2 * bandwidth) << "peak at " << peak->omega << ", backbone at " << omega_bb;
  // results.json: every output per point, the bifurcations by name.
  const nlohmann::json j = nlohmann::json::parse(rd.to_json());
  ASSERT_EQ(j["frc"].size(), rd.multi_frc.size());
  EXPECT_EQ(j["frc"][0]["amplitudes"].size(), 2u);
  EXPECT_EQ(j["frc_outputs"], (std::vector<std::string>{"a", "b"}));
  ASSERT_EQ(j["bifurcations"].size(), rd.bifurcations.size());
  for (const auto& b : j["bifurcations"]) EXPECT_TRUE(b["type"] == "fold" || b["type"] == "hopf" || b["type"] == "branch_point");
}

TEST(MultimodeStudy, BackbonesWithoutForcing) {
  PlateStudy p;
  ReducedDynamicsOptions ro;
  ro.orders = {3};
  const ReducedDynamicsStudy rd = study_reduced_dynamics(p.model.system, p.spectrum, p.study, ro);
  ASSERT_TRUE(rd.multimode);
  EXPECT_TRUE(rd.multi_frc.empty());
  // A branch starts at each pair's linear frequency with that pair alone (a -> 0 of the family in its gauge; away
  // from 0 the asymmetric mesh's coupling terms may draw the other pair in, so only the start is checked): the
  // smallest-amplitude point of the branch, at |w| = 2e-3 of the range, within 1e-3 of omega_j (the O(a^2) shift).
  std::map<int, const ReducedDynamicsStudy::MultiBackbonePoint*> start;
  for (const auto& b : rd.multi_backbone)
    if (!start.count(b.branch) || b.masters.maxCoeff() < start[b.branch]->masters.maxCoeff()) start[b.branch] = &b;
  for (int j = 0; j < 2; ++j) {
    const double w = p.spectrum.spectrum.frequencies(rd.pair_modes[static_cast<std::size_t>(j)] - 1);
    bool found = false;
    for (const auto& [branch, q] : start) {
      Eigen::Index dominant = 0;
      q->masters.maxCoeff(&dominant);
      found |= dominant == j && std::abs(q->frequency - w) < 1e-3 * w;
    }
    EXPECT_TRUE(found) << "no backbone starts at mode " << rd.pair_modes[static_cast<std::size_t>(j)] << "'s frequency " << w;
  }
}

}  // namespace
}  // namespace ssmkit::ssm
