// The large-scale SSM path (mechanical_spectrum, MechanicalSsmBuilder) against independent
// references: the dense first-order path on the same small FE model (same gauge, so the
// coefficients agree after rescaling the master vectors), order-of-accuracy of the invariance
// residual on the full model's own force, and the exact linear frequency response.
#include "truncation_order.hpp"

#include <ssmkit/ssm/mechanical_ssm.hpp>
#include <ssmkit/ssm/mechanical_spectrum.hpp>
#include <ssmkit/ssm/spectrum.hpp>
#include <ssmkit/ssm/ssm_expansion.hpp>

#include <ssmkit/core/error.hpp>
#include <ssmkit/core/tensor_force.hpp>
#include <ssmkit/fem/model.hpp>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <Eigen/Dense>

#include <cmath>
#include <limits>
#include <memory>
#include <random>

namespace ssmkit::ssm {
namespace {

using ::testing::HasSubstr;
using cd = std::complex<double>;

fem::FemModel beam(int elements, double beta = 1.4285714285714286e-4) {
  return fem::build_model(fem::parse_model_config(
      "element: von_karman_beam\n"
      "geometry: {length: 1.0, width: 1.0, thickness: 1.0e-3}\n"
      "material: {youngs_modulus: 70.0e9, poisson_ratio: 0.3, density: 2700.0}\n"
      "boundary: cantilever\n"
      "damping: {type: rayleigh, alpha: 0.0, beta: " + to_display(beta) + "}\n"
      "actuators:\n  - {name: load, type: uniform, magnitude: 1.0}\n"
      "outputs:\n  - {name: tip_w, x: 1.0, direction: w}\n",
      "test", {"mesh.elements=" + std::to_string(elements)}));
}

// A small, well-conditioned mechanical system with a polynomial force: a chain of 5 masses with
// Rayleigh damping and random symmetric quadratic and cubic tensors (the dense path's 2N LU
// must not lose the digits an FE model's condition number costs).
MechanicalSystem chain(std::shared_ptr<const TensorForce>* tensor_out = nullptr) {
  const int n = 5;
  MechanicalSystem s;
  std::vector<Eigen::Triplet<double>> k, m;
  for (int i = 0; i < n; ++i) {
    m.emplace_back(i, i, 1.0 + 0.1 * i);
    k.emplace_back(i, i, i + 1 < n ? 2.0 : 1.0);
    if (i + 1 < n) k.emplace_back(i, i + 1, -1.0), k.emplace_back(i + 1, i, -1.0);
  }
  s.M.resize(n, n);
  s.K.resize(n, n);
  s.M.setFromTriplets(m.begin(), m.end());
  s.K.setFromTriplets(k.begin(), k.end());
  s.K *= 100.0;
  s.C = 0.02 * s.M + 1e-4 * s.K;
  std::vector<QuadraticEntry> q;
  std::vector<CubicEntry> c;
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> u(-1, 1);
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j)
      for (int l = j; l < n; ++l) {
        q.push_back({i, j, l, 30 * u(rng)});
        for (int r = l; r < n; ++r) c.push_back({i, j, l, r, 50 * u(rng)});
      }
  auto t = std::make_shared<TensorForce>(n, q, c);
  s.force = t;
  if (tensor_out) *tensor_out = t;
  s.actuators = Eigen::MatrixXd::Ones(n, 1);
  s.outputs.resize(1, n);
  s.outputs.insert(0, n - 1) = 1.0;
  return s;
}

// The same model as a dense first-order system B z' = A z + F(z), z = (x, v), F = (-f(x), 0),
// with f written out as a polynomial from its coefficient tensors (checked against f itself).
FirstOrderSystem dense_first_order(const MechanicalSystem& s, const TensorForce& t) {
  const Eigen::Index n = s.dof();
  const Eigen::MatrixXd M(s.M), C(s.C), K(s.K);
  FirstOrderSystem f;
  f.B = Eigen::MatrixXd::Zero(2 * n, 2 * n);
  f.B << C, M, M, Eigen::MatrixXd::Zero(n, n);
  f.A = Eigen::MatrixXd::Zero(2 * n, 2 * n);
  f.A << -K, Eigen::MatrixXd::Zero(n, n), Eigen::MatrixXd::Zero(n, n), M;
  f.F = PolynomialField(static_cast<int>(2 * n), static_cast<int>(2 * n));
  for (const auto& e : t.quadratic_entries()) {
    const double mult = e.j == e.k ? 1.0 : 2.0;
    f.F.add(e.i, {{e.j, 1}, {e.k, 1}}, -mult * e.value);
  }
  for (const auto& e : t.cubic_entries()) {
    const bool ab = e.j == e.k, bc = e.k == e.l;
    const double mult = (ab && bc) ? 1.0 : (ab || bc) ? 3.0 : 6.0;
    f.F.add(e.i, {{e.j, 1}, {e.k, 1}, {e.l, 1}}, -mult * e.value);
  }
  const Eigen::VectorXd x = Eigen::VectorXd::LinSpaced(n, -0.3, 0.4);
  Eigen::VectorXd z = Eigen::VectorXd::Zero(2 * n);
  z.head(n) = x;
  EXPECT_LT((f.F(z).head(n) + t(x)).norm(), 1e-12 * t(x).norm()) << "the polynomial is not the tensor force";
  f.H = Eigen::MatrixXd::Zero(1, 2 * n);
  return f;
}

// The slowest `count` modes of a beam model whose damping is C = beta K, given exactly.
MechanicalSpectrum rayleigh_spectrum(const fem::FemModel& model, int count, double beta = 1.4285714285714286e-4) {
  MechanicalSpectrumOptions so;
  so.count = count;
  so.rayleigh = RayleighDamping{0.0, beta};
  return mechanical_spectrum(model.system, so, model.system.strain.B);
}

struct BeamCase {
  fem::FemModel model = beam(4);
  MechanicalSpectrum spectrum = [this] {
    MechanicalSpectrumOptions o;
    o.count = 6;
    return mechanical_spectrum(model.system, o, model.system.strain.B);
  }();
};

TEST(MechanicalSpectrum, DampedEigenvaluesMatchTheDenseFirstOrderPencil) {
  std::shared_ptr<const TensorForce> t;
  const MechanicalSystem sys = chain(&t);
  MechanicalSpectrumOptions so;
  so.count = 4;
  struct {
    MechanicalSpectrum spectrum;
  } b{mechanical_spectrum(sys, so)};
  const FirstOrderSystem f = dense_first_order(sys, *t);
  const Spectrum dense = dense_spectrum(f);
  const Eigen::Index n = sys.dof();
  for (Eigen::Index j = 0; j < b.spectrum.eigenvalues.size(); ++j) {
    const cd lam = b.spectrum.eigenvalues(j);
    double best = 1e300;
    for (Eigen::Index i = 0; i < dense.eigenvalues.size(); ++i) best = std::min(best, std::abs(dense.eigenvalues(i) - lam));
    // Lanczos to 1e-10 and a dense QR of the 2N pencil: agreement to ~1e-9 relative.
    EXPECT_LT(best, 1e-8 * std::abs(lam)) << j;
    // The first-order vector v = (phi, lambda phi) is its own left vector: v^T B v = 1, v^T A v = lambda.
    Eigen::VectorXcd v(2 * n);
    v << b.spectrum.vectors.col(j), lam * b.spectrum.vectors.col(j);
    const Eigen::MatrixXcd B = f.B.cast<cd>();
    EXPECT_NEAR(std::abs((v.transpose() * B * v)(0) - 1.0), 0.0, 1e-9);
  }
  // Rayleigh damping is proportional, and the decay bound is below every computed Re lambda.
  EXPECT_LT(b.spectrum.proportional_defect, 1e-9);
  for (Eigen::Index i = 0; i < dense.eigenvalues.size(); ++i) EXPECT_GE(dense.eigenvalues(i).real(), b.spectrum.fastest_decay_bound * (1 + 1e-9));
  // ... and tight: twice the fastest Re lambda (a complex pair: Re lambda = -c/2) is near -lambda_max(C, M).
  double fastest = 0;
  for (Eigen::Index i = 0; i < dense.eigenvalues.size(); ++i) fastest = std::min(fastest, dense.eigenvalues(i).real());
  EXPECT_NEAR(2 * fastest, b.spectrum.fastest_decay_bound, 1e-6 * std::abs(b.spectrum.fastest_decay_bound));
}

// The dense path and the sparse N x N path solve the same cohomological equations with the same
// gauge; with master vectors v_dense = c v_ours the coefficients map as
//   w_dense_m = c^m w_ours_m,   R_dense_{m,j} = c^m / c_j R_ours_{m,j}.
void expect_same_expansion(ParametrizationStyle style) {
  std::shared_ptr<const TensorForce> t;
  const MechanicalSystem sys = chain(&t);
  MechanicalSpectrumOptions spo;
  spo.count = 4;
  const MechanicalSpectrum spectrum = mechanical_spectrum(sys, spo);
  const FirstOrderSystem f = dense_first_order(sys, *t);
  const Spectrum dense = dense_spectrum(f);
  const MasterSubspace ms = select_master(dense, {.count = 2});
  MechanicalSsmOptions o;
  o.order = 5;
  o.style = style;
  MechanicalSsmBuilder builder(sys, spectrum, {0, 1}, o);
  const MechanicalSsm ours = builder.compute();
  SsmOptions so;
  so.order = 5;
  so.style = style;
  so.normal_form_tolerance = o.normal_form_tolerance;
  const SsmExpansion theirs = autonomous_ssm(f, dense, ms, so);
  const Eigen::Index n = sys.dof();
  // Match master coordinates by eigenvalue and find the scale c_j.
  Eigen::VectorXcd c(2);
  std::vector<int> to_dense(2);
  for (int j = 0; j < 2; ++j) {
    const int k = std::abs(ms.eigenvalues(0) - ours.master_eigenvalues()(j)) < std::abs(ms.eigenvalues(1) - ours.master_eigenvalues()(j)) ? 0 : 1;
    to_dense[static_cast<std::size_t>(j)] = k;
    Eigen::Index row = 0;
    ours.master_vectors().col(j).cwiseAbs().maxCoeff(&row);
    c(j) = ms.right(row, k) / ours.master_vectors()(row, j);
    EXPECT_LT((ms.right.col(k).head(n) - c(j) * ours.master_vectors().col(j)).norm(), 1e-9);
  }
  const auto& set = ours.index_set();
  double worst_w = 0, worst_r = 0;
  for (Eigen::Index i = 1; i < set.size(); ++i) {
    const auto m = set.exponents(i);
    std::vector<int> md(2);
    cd scale = 1;
    for (int j = 0; j < 2; ++j) {
      md[static_cast<std::size_t>(to_dense[static_cast<std::size_t>(j)])] = m[static_cast<std::size_t>(j)];
      scale *= std::pow(c(j), m[static_cast<std::size_t>(j)]);
    }
    Eigen::Index id = 0;
    for (; id < theirs.monomial_count(); ++id) {
      const auto ex = theirs.exponents(id);
      if (ex[0] == md[0] && ex[1] == md[1]) break;
    }
    ASSERT_LT(id, theirs.monomial_count());
    const Eigen::VectorXcd wd = theirs.W(0).col(id).head(n), ud = theirs.W(0).col(id).tail(n);
    const double norm = std::max(wd.norm(), 1e-300);
    worst_w = std::max(worst_w, (wd - scale * ours.displacement().col(i)).norm() / norm);
    worst_w = std::max(worst_w, (ud - scale * ours.velocity().col(i)).norm() / std::max(ud.norm(), 1e-300));
    for (int j = 0; j < 2; ++j) {
      const cd rd = theirs.R(0)(to_dense[static_cast<std::size_t>(j)], id);
      const cd ro = scale / c(j) * ours.reduced()(j, i);
      if (std::abs(rd) + std::abs(ro) > 0) worst_r = std::max(worst_r, std::abs(rd - ro) / std::max(std::abs(rd), std::abs(ro)));
    }
  }
  // Both are backward-stable direct solves of the same equations (condition ~1e3 here): they
  // agree to ~1e-12 per coefficient, growing with the order through the recursion.
  EXPECT_LT(worst_w, 1e-9);
  EXPECT_LT(worst_r, 1e-9);
}

TEST(MechanicalSsm, NormalFormMatchesTheDensePath) { expect_same_expansion(ParametrizationStyle::normal_form); }
TEST(MechanicalSsm, GraphStyleMatchesTheDensePath) { expect_same_expansion(ParametrizationStyle::graph); }

TEST(MechanicalSsm, NormalFormKeepsOnlyTheResonantTerms) {
  const BeamCase b;
  MechanicalSsmOptions o;
  o.order = 7;
  MechanicalSsmBuilder builder(b.model.system, b.spectrum, {0, 1}, o);
  const MechanicalSsm ssm = builder.compute();
  const auto& set = ssm.index_set();
  for (Eigen::Index i = set.of_order(2).front(); i < set.size(); ++i) {
    const auto m = set.exponents(i);
    const bool resonant_q = m[0] == m[1] + 1, resonant_qbar = m[1] == m[0] + 1;
    EXPECT_EQ(ssm.reduced()(0, i) != 0.0, resonant_q) << m[0] << "," << m[1];
    EXPECT_EQ(ssm.reduced()(1, i) != 0.0, resonant_qbar) << m[0] << "," << m[1];
    // Conjugate symmetry: R_{(m2, m1), conj j} = conj R_{(m1, m2), j}.
    const Eigen::Index ci = set.find({m[1], m[0]});
    EXPECT_EQ(ssm.reduced()(1, ci), std::conj(ssm.reduced()(0, i)));
  }
  for (const auto& s : ssm.statistics()) EXPECT_LE(s.max_backward_error, o.solve_tolerance);
  // Half the solves: order k has k + 1 multi-indices, floor(k / 2) + 1 of them solved.
  for (const auto& s : ssm.statistics())
    if (s.order >= 2) EXPECT_EQ(s.solved, s.order / 2 + 1) << s.order;
}

// A truncation at order k leaves an invariance residual O(|p|^{k+1}): relative to the
// displacement O(|p|^k), so halving the amplitude divides it by 2^k or more (on the full model's
// own von Kármán force). The cantilever's SSM converges for tip amplitudes below ~5 mm (gamma_{k+1} /
// gamma_k ~ 1e4 in rho^2), so the check runs at 0.1-0.2 mm, where orders 3, 5, 7 are all above rounding.
TEST(MechanicalSsm, InvarianceResidualHasTheOrderOfTheTruncation) {
  const fem::FemModel model = beam(10);
  const MechanicalSpectrum spectrum = rayleigh_spectrum(model, 8);
  MechanicalSsmOptions o;
  o.order = 7;
  MechanicalSsmBuilder builder(model.system, spectrum, {0, 1}, o);
  const MechanicalSsm ssm = builder.compute();
  const auto at = [&](double amplitude, int k) {
    return fixtures::residual_at_amplitude(ssm, model.system, builder.solver(), amplitude, k);
  };
  // The residual, as the static displacement it causes relative to the displacement, is
  // O(|p|^k) at least; the beam's parity (transverse terms odd, membrane terms even in p) makes the
  // order-(k + 1) part of an odd truncation's residual balance statically, so k + 1 is seen for odd k.
  fixtures::expect_odd_truncation_orders(at);
  EXPECT_LT(at(1e-4, 7), at(1e-4, 5) / 100);
}

// Concurrency changes who computes a shift, not what is computed: every shift's bordered solve is
// the same sequence of operations on the same data whichever thread (sibling ShiftedSolver) runs
// it, and the results are written back in shift order. So the coefficients are bit-identical
// for 1 and 3 threads (a 4-D SSM: 5 to 10 shifts per order, more than the threads).
TEST(MechanicalSsm, ThreadsGiveTheSameCoefficients) {
  const fem::FemModel model = beam(10);
  const MechanicalSpectrum spectrum = rayleigh_spectrum(model, 8);
  auto expansion = [&](int threads) {
    MechanicalSsmOptions o;
    o.order = 4;
    o.threads = threads;
    MechanicalSsmBuilder builder(model.system, spectrum, {0, 1, 2, 3}, o);
    MechanicalSsm ssm = builder.compute();
    return std::make_pair(std::move(ssm), builder.solver_stats());
  };
  const auto [serial, serial_stats] = expansion(1);
  const auto [parallel, parallel_stats] = expansion(3);
  ASSERT_EQ(serial.displacement().cols(), parallel.displacement().cols());
  EXPECT_EQ((serial.displacement() - parallel.displacement()).cwiseAbs().maxCoeff(), 0.0);
  EXPECT_EQ((serial.velocity() - parallel.velocity()).cwiseAbs().maxCoeff(), 0.0);
  EXPECT_EQ((serial.reduced() - parallel.reduced()).cwiseAbs().maxCoeff(), 0.0);
  // The same work, counted over the lanes: one factorisation per shift either way.
  EXPECT_EQ(serial_stats.factorizations, parallel_stats.factorizations);
  EXPECT_EQ(serial_stats.rhs_columns, parallel_stats.rhs_columns);
  long shifts = 0;
  for (const OrderStatistics& st : parallel.statistics()) {
    shifts += st.shifts;
    if (st.order >= 2) EXPECT_EQ(st.threads, std::min<long>(3, st.shifts)) << "order " << st.order;
  }
  EXPECT_EQ(parallel_stats.factorizations, shifts);
}

// The estimate `ssmkit bench` checks a case's memory budget against, made before compute():
// its coefficients are estimated_memory_mb(), its lanes are those compute() then uses, and its
// one probe factor (at 2 lambda_1) has the size of the factors the shifts make: one symbolic
// analysis fixes the pattern and ordering of all of them, and UMFPACK's threshold pivoting on
// these well-conditioned shifted matrices keeps (almost) every diagonal pivot, so the factors'
// nonzeros differ by a few percent at most; 10 % bounds that.
TEST(MechanicalSsm, MemoryEstimateMeasuresTheFactorsTheExpansionHolds) {
  const fem::FemModel model = beam(200);
  const MechanicalSpectrum spectrum = rayleigh_spectrum(model, 8);
  MechanicalSsmOptions o;
  o.order = 5;
  o.threads = 2;
  MechanicalSsmBuilder builder(model.system, spectrum, {0, 1}, o);
  const SsmMemoryEstimate e = builder.memory_estimate(2.0 * spectrum.eigenvalues(0));
  EXPECT_EQ(e.coefficients_mb, builder.estimated_memory_mb());
  EXPECT_GT(e.workspace_mb, 0.0);
  EXPECT_LT(e.workspace_mb, 2 * e.coefficients_mb);
  // A factorisation holds its working memory on top of the factor while it runs.
  EXPECT_GE(e.factorization_peak_mb, e.factor_mb);
  EXPECT_DOUBLE_EQ(e.total_mb(), e.coefficients_mb + e.workspace_mb + e.lanes * e.factorization_peak_mb);
  const MechanicalSsm ssm = builder.compute();
  int lanes = 1;
  for (const OrderStatistics& st : ssm.statistics()) lanes = std::max(lanes, st.threads);
  EXPECT_EQ(e.lanes, lanes);
  const double largest = builder.solver_stats().largest_factor_mb;
  ASSERT_GT(largest, 0.0);
  EXPECT_NEAR(e.factor_mb / largest, 1.0, 0.1) << e.factor_mb << " MB probe, " << largest << " MB largest";
  const double largest_peak = builder.solver_stats().largest_factorization_peak_mb;
  EXPECT_NEAR(e.factorization_peak_mb / largest_peak, 1.0, 0.1) << e.factorization_peak_mb << " MB probe, " << largest_peak << " MB largest";
}

// The ablations of `ssmkit bench` compute the same SSM another way: solving both members of each
// conjugate pair, solving one column at a time, re-analysing every factorisation and factorising
// conj(s) itself. Each bordered solve meets solve_tolerance (1e-10 backward error), and the
// beam's shifted matrices at these shifts have condition ~1e2..1e4 after the border, so the
// coefficients agree to ~1e-12 relative per order; 1e-8 leaves room for the growth through the
// orders (each order's right-hand side is built from the lower ones).
TEST(MechanicalSsm, AblationsGiveTheSameCoefficients) {
  const fem::FemModel model = beam(10);
  const MechanicalSpectrum spectrum = rayleigh_spectrum(model, 8);
  auto expansion = [&](bool conjugate, bool block, bool reuse) {
    MechanicalSsmOptions o;
    o.order = 5;
    o.threads = 1;
    o.conjugate_symmetry = conjugate;
    o.block_solves = block;
    o.solver.reuse_analysis = reuse;
    o.solver.conjugate_reuse = reuse;
    MechanicalSsmBuilder builder(model.system, spectrum, {0, 1}, o);
    MechanicalSsm ssm = builder.compute();
    return std::make_pair(std::move(ssm), builder.solver_stats());
  };
  const auto [base, base_stats] = expansion(true, true, true);
  const auto [ablated, ablated_stats] = expansion(false, false, false);
  const double scale = base.displacement().cwiseAbs().maxCoeff();
  for (Eigen::Index i = 0; i < base.displacement().cols(); ++i)
    EXPECT_LT((base.displacement().col(i) - ablated.displacement().col(i)).norm(), 1e-8 * base.displacement().col(i).norm() + 1e-14 * scale)
        << "multi-index " << i;
  EXPECT_LT((base.reduced() - ablated.reduced()).norm(), 1e-8 * base.reduced().norm());
  // Without conjugate symmetry every multi-index of order >= 2 is solved: 2 + 3 + 4 + 5 columns
  // (plus border columns) instead of 1 + 2 + 2 + 3 coefficient solves, each in its own factorisation.
  EXPECT_GT(ablated_stats.factorizations, base_stats.factorizations);
  EXPECT_GT(ablated_stats.solves, base_stats.solves);
}

// Linear theory: the forced response of the linear part, w1 + phi r / (i Omega - lambda) (kept
// direction integrated exactly), is L(i Omega)^{-1} c whatever the kept set.
TEST(MechanicalSsm, ForcedPartReconstructsTheLinearFrequencyResponse) {
  const BeamCase b;
  MechanicalSsmBuilder builder(b.model.system, b.spectrum, {0, 1});
  const Eigen::VectorXd shape = b.model.system.actuators.col(0);
  const PeriodicLoad load = PeriodicLoad::cosine(shape, 1.0);
  const Eigen::MatrixXcd Kd = Eigen::MatrixXd(b.model.system.K).cast<cd>(), Cd = Eigen::MatrixXd(b.model.system.C).cast<cd>(),
                         Md = Eigen::MatrixXd(b.model.system.M).cast<cd>();
  const double w1 = b.spectrum.frequencies(0);
  for (double ratio : {0.5, 0.98, 1.0, 1.03, 2.5}) {
    const double omega = ratio * w1;
    const ForcedPart part = builder.forced(load, omega, w1);
    const cd s(0, omega);
    const Eigen::VectorXcd exact = (Kd + s * Cd + s * s * Md).lu().solve(load.coefficients.col(0));
    Eigen::VectorXcd total = part.w.col(0);
    for (int j = 0; j < 2; ++j) total += b.spectrum.vectors.col(j) * part.R(j, 0) / (s - b.spectrum.eigenvalues(j));
    EXPECT_LT((total - exact).norm(), 1e-8 * exact.norm()) << ratio;
    // Near resonance only the q direction is kept (i Omega ~ lambda, far from conj lambda).
    EXPECT_NE(part.R(0, 0), 0.0);
    EXPECT_EQ(part.R(1, 0), 0.0);
  }
}

TEST(MechanicalSsm, BadInputIsAClearError) {
  const BeamCase b;
  try {
    MechanicalSsmBuilder builder(b.model.system, b.spectrum, {0});
    ADD_FAILURE() << "a split pair was accepted";
  } catch (const Error& e) {
    EXPECT_THAT(e.what(), HasSubstr("pair is split"));
  }
  EXPECT_THROW(MechanicalSsmBuilder(b.model.system, b.spectrum, {0, 99}), Error);
  EXPECT_THROW(eigenvalues_of_modes(b.spectrum, {7}), Error);
  MechanicalSsmOptions o;
  o.order = 7;
  o.memory_budget_mb = 1e-3;
  MechanicalSsmBuilder builder(b.model.system, b.spectrum, {0, 1}, o);
  try {
    (void)builder.compute();
    ADD_FAILURE() << "a memory budget far too small was accepted";
  } catch (const Error& e) {
    EXPECT_THAT(e.what(), HasSubstr("lower the order or raise memory_budget_mb"));
  }
}


// The strain form (K = B^T B, C = beta K through B; solves by the augmented system
// [[-g I, B], [B^T, (mu/g) M]]) and the assembled K, C solve the same equations: on a beam small
// enough that both are accurate (40 elements), the coefficients, the forced part and the invariance
// residual agree to the assembled path's own error, eps cond_Skeel(K) (measured here: 2e7 at 40
// elements; the differences seen are ~ 1e-10, 3% of the allowance at order 5).
TEST(MechanicalSsm, StrainFormMatchesTheAssembledPath) {
  const double beta = 1.4285714285714286e-4;
  const fem::FemModel model = beam(40, beta);
  const MechanicalSpectrum spectrum = rayleigh_spectrum(model, 8, beta);
  // Skeel's condition || |K^{-1}| |K| ||_inf: the error bound of a componentwise backward-stable
  // solve (the bordered solver refines to componentwise backward error ~ eps), here ~ 1e-5 of
  // the normwise cond(K) (membrane and bending DOF scale differently).
  const Eigen::MatrixXd Kd(model.system.K);
  const double cond = (Kd.inverse().cwiseAbs() * Kd.cwiseAbs()).rowwise().sum().maxCoeff();
  MechanicalSsmOptions o;
  o.order = 5;
  MechanicalSsmBuilder assembled(model.system, spectrum, {0, 1}, o);
  o.strain.B = model.system.strain.B;
  o.strain.beta = beta;
  MechanicalSsmBuilder strain(model.system, spectrum, {0, 1}, o);
  EXPECT_FALSE(assembled.strain_form());
  ASSERT_TRUE(strain.strain_form());
  const MechanicalSsm a = assembled.compute(), s = strain.compute();
  const double eps = std::numeric_limits<double>::epsilon();
  for (Eigen::Index i = 0; i < a.index_set().size(); ++i) {
    const int k = a.index_set().order(i);
    const double tol = 10.0 * k * eps * cond;  // each order adds its solve's error to the lower orders'
    if (k == 0) continue;
    EXPECT_LE((s.displacement().col(i) - a.displacement().col(i)).norm(), tol * a.displacement().col(i).norm()) << i;
    EXPECT_LE((s.reduced().col(i) - a.reduced().col(i)).norm(), tol * a.reduced().col(i).norm()) << i;
  }
  // The normal form's gamma_k (R_0 at m = (k + 1, k)) are what the backbone is made of.
  for (int k = 1; k <= 2; ++k) {
    const Eigen::Index m = a.index_set().find({k + 1, k});
    ASSERT_GE(m, 0);
    EXPECT_NE(a.reduced()(0, m), 0.0);
    EXPECT_LE(std::abs(s.reduced()(0, m) - a.reduced()(0, m)), 10.0 * (2 * k + 1) * eps * cond * std::abs(a.reduced()(0, m)));
  }
  // The forced part near resonance.
  const PeriodicLoad load = PeriodicLoad::cosine(model.system.actuators.col(0), 1.0);
  const double w1 = spectrum.frequencies(0);
  const ForcedPart fa = assembled.forced(load, 1.01 * w1, w1), fs = strain.forced(load, 1.01 * w1, w1);
  EXPECT_LE((fs.w - fa.w).norm(), 10 * eps * cond * fa.w.norm());
  EXPECT_LE((fs.R - fa.R).norm(), 10 * eps * cond * fa.R.norm());
  // The invariance residual through either builder's operator, and the assembled one's two
  // overloads (they sum M a + C v + K x + f in another order): its floor is the rounding of
  // that sum relative to ||x||, ~ eps cond(K) again.
  const double phi_max = a.master_vectors().col(0).cwiseAbs().maxCoeff();
  Eigen::VectorXcd p(2);
  p << std::polar(1e-4 / phi_max, 0.3), std::polar(1e-4 / phi_max, -0.3);
  const double ra = a.invariance_residual(model.system, assembled.solver(), p, 3);
  EXPECT_GT(ra, 100 * eps * cond);  // the truncation's residual, well above that floor
  EXPECT_NEAR(a.invariance_residual(assembled, p, 3), ra, 10 * eps * cond);
  EXPECT_NEAR(s.invariance_residual(strain, p, 3), ra, 10 * eps * cond);
}

TEST(MechanicalSsm, StrainFormOfAnotherSystemIsAClearError) {
  const double beta = 1.4285714285714286e-4;
  const fem::FemModel model = beam(10, beta);
  const MechanicalSpectrum spectrum = rayleigh_spectrum(model, 4, beta);
  MechanicalSsmOptions o;
  o.strain.B = 1.01 * model.system.strain.B;
  o.strain.beta = beta;
  try {
    MechanicalSsmBuilder builder(model.system, spectrum, {0, 1}, o);
    ADD_FAILURE() << "a strain operator with B^T B != K was accepted";
  } catch (const Error& e) {
    EXPECT_THAT(e.what(), HasSubstr("strain.B"));
  }
  o.strain.B = model.system.strain.B;
  o.strain.beta = 2 * beta;
  try {
    MechanicalSsmBuilder builder(model.system, spectrum, {0, 1}, o);
    ADD_FAILURE() << "Rayleigh coefficients that do not give C were accepted";
  } catch (const Error& e) {
    EXPECT_THAT(e.what(), HasSubstr("alpha, beta"));
  }
}

}  // namespace
}  // namespace ssmkit::ssm
