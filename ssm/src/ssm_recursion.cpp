// The dense SSM recursion (docs/ARCHITECTURE.md, Autonomous SSM and Non-autonomous part, beyond O(eps)):
// coefficients (m, h) of the graded index set; at each, with
// s = Lambda_m + i h Omega, Lambda_m = sum_j (m_p)_j lambda_j (the D variables have eigenvalue 0),
//   (A - s B) W_{m,h} = B V_E R_{m,h} - h_{m,h},
//   h_{m,h} = [F(W)]_{m,h} + [sum_i f_i(W) kappa_i(H W, phi; D)]_{m,h} - B [DW R]^{mixed}_{m,h}.
// Every term of h_{m,h} involves only coefficients of lower total order, or of the same total
// order and a lower D-degree: F is at least quadratic and W_0 = 0; the control term carries a
// factor D_q (lower total order); the mixed DW R terms either have lower total order or (through
// R_{e_{D_q}}) a raised p- and a lowered D-exponent. So the levels of the order recursion
// (order_recursion.hpp) are (total order, D-degree), D-degree ascending within an order, and the
// cohomological equations are the dense bordered solve (cohomological_solver.hpp).
#include <ssmkit/ssm/ssm_expansion.hpp>

#include <ssmkit/core/error.hpp>
#include <ssmkit/core/multi_index_set.hpp>
#include <ssmkit/core/timing.hpp>

#include "cohomological_solver.hpp"
#include "order_recursion.hpp"

#include <cmath>
#include <map>
#include <optional>
#include <span>

namespace ssmkit::ssm {

using cd = std::complex<double>;

void SsmOptions::validate() const {
  Violations v;
  v.require(order >= 1 && order <= 60, "SsmOptions.order", order, "a Taylor order in 1..60");
  v.require(eps_order >= 0 && eps_order <= 8, "SsmOptions.eps_order", eps_order, "an eps order in 0..8");
  v.require(std::isfinite(normal_form_tolerance) && normal_form_tolerance >= 0 && normal_form_tolerance < 1,
            "SsmOptions.normal_form_tolerance", normal_form_tolerance, "a relative distance in [0, 1)");
  v.throw_if_any("SsmOptions");
  resonance.validate();
}

/// The Taylor-Fourier SSM of a first-order system as levels of the order recursion: one table per
/// harmonic h (W_h, R_h), the right-hand sides from the scalar series of the polynomial terms
/// (products of the state and output series, built order by order) and the mixed DW R terms.
class SsmBuilder final : public detail::RecursionProblem {
 public:
  SsmBuilder(const FirstOrderSystem& system, const MasterSubspace& master, const PeriodicFeedbackLaw& law,
             const SsmOptions& options, int eps_order)
      : sys_(system), master_(master), law_(law), opt_(options), eps_order_(eps_order) {}

  SsmExpansion run(const Spectrum& spectrum) {
    const auto t0 = Clock::now();
    const int N = sys_.dimension(), d = master_.dimension(), np = law_.parameter_count();
    const int Hlaw = law_.max_harmonic(), P = opt_.order;
    H_ = eps_order_ * Hlaw;
    const int H = H_;
    require(d <= 63, "master dimension", d, "at most 63");
    const double estimate = std::tgamma(P + d + 1.0) / std::tgamma(P + 1.0) / std::tgamma(d + 1.0) *
                            std::tgamma(eps_order_ + np + 1.0) / std::tgamma(eps_order_ + 1.0) / std::tgamma(np + 1.0);
    require(estimate <= 5e4 && estimate * (2 * H + 1) * N <= 5e7, "SsmOptions order/eps_order",
            std::to_string(P) + "/" + std::to_string(eps_order_),
            "at most 5e4 monomials (here " + to_display(estimate) + ") and 5e7 coefficients (the dense path); lower the orders");

    // Outer resonances of every shift used (p-orders 2..P autonomous, 0..P with harmonics).
    ResonanceReport report = check_nonresonance(spectrum, master_, P, opt_.resonance, H, law_.omega);
    require_nonresonant(report);

    std::vector<DegreeCap> caps{{0, d, P}};
    if (np > 0) caps.push_back({d, np, eps_order_});
    set_.emplace(d + np, P + (np > 0 ? eps_order_ : 0), caps);
    const MultiIndexSet& set = *set_;
    const auto S = set.size();
    // p- and D-degree of each monomial; product pairs (a, b), a + b = m, both non-constant.
    p_ord_.resize(static_cast<std::size_t>(S));
    d_ord_.resize(static_cast<std::size_t>(S));
    for (Eigen::Index i = 0; i < S; ++i) {
      p_ord_[static_cast<std::size_t>(i)] = set.order_in(i, 0, d);
      d_ord_[static_cast<std::size_t>(i)] = set.order(i) - p_ord_[static_cast<std::size_t>(i)];
    }
    pairs_.assign(static_cast<std::size_t>(S), {});
    for (int k = 2; k <= set.max_order(); ++k)
      for (const auto& t : set.product_terms(k))
        if (t.left > 0 && t.right > 0) pairs_[static_cast<std::size_t>(t.product)].emplace_back(t.left, t.right);
    // The levels: (total order, D-degree), D-degree ascending.
    for (int k = 1; k <= set.max_order(); ++k)
      for (int dd = 0; dd <= k; ++dd) {
        std::vector<Eigen::Index> level;
        for (const Eigen::Index i : set.of_order(k))
          if (d_ord_[static_cast<std::size_t>(i)] == dd) level.push_back(i);
        if (!level.empty()) levels_.push_back(std::move(level));
      }
    SsmExpansion& e = e_;
    e.n_ = N;
    e.d_ = d;
    e.np_ = np;
    e.p_order_ = P;
    e.eps_order_ = eps_order_;
    e.max_harmonic_ = H;
    e.law_harmonic_ = Hlaw;
    e.style_ = opt_.style;
    e.master_ = master_;
    e.law_ = law_;
    for (Eigen::Index i = 0; i < S; ++i) {
      for (int v : set.exponents(i)) e.exponents_.push_back(v);
      e.orders_.push_back(set.order(i));
      e.p_orders_.push_back(p_ord_[static_cast<std::size_t>(i)]);
      e.parents_.push_back(i == 0 ? std::pair<Eigen::Index, int>{-1, -1} : set.parent(i));
      for (int j = 0; j < d; ++j) e.lowered_p_.push_back(set.lowered(i, j));
    }
    const int nh = 2 * H + 1;
    e.W_.assign(static_cast<std::size_t>(nh), Eigen::MatrixXcd::Zero(N, S));
    e.R_.assign(static_cast<std::size_t>(nh), Eigen::MatrixXcd::Zero(d, S));
    // Real system, real masters and real D: coefficient (m, -h) = conj (m, h), so only h >= 0
    // is computed (products, mixed terms and solves) and h < 0 filled by conjugation.
    symmetric_ = master_.real;

    // Scalar series nodes: products of leaves z_0..z_{N-1}, y_0..y_{o-1} (leaf variable v >= N: y_{v-N}).
    nodes_.emplace_back(-1, -1);  // node 0 = constant
    node_of_[{}] = 0;
    auto node = [&](auto&& self, const SparseMonomial& mono) -> int {
      auto it = node_of_.find(mono);
      if (it != node_of_.end()) return it->second;
      SparseMonomial parent = mono;
      const int v = parent.back().first;
      if (--parent.back().second == 0) parent.pop_back();
      const int pid = self(self, parent);
      if (pid != 0) self(self, SparseMonomial{{v, 1}});  // the leaf factor
      nodes_.emplace_back(pid, v);
      const int id = static_cast<int>(nodes_.size()) - 1;
      node_of_[mono] = id;
      return id;
    };
    for (const auto& t : sys_.F.terms()) F_nodes_.push_back(node(node, t.monomial));
    // Control terms: node of z^beta_t y^gamma_q for every input term t of f_{input_q}.
    G_nodes_.assign(static_cast<std::size_t>(np), {});
    for (int q = 0; q < np; ++q) {
      const auto& term = law_.terms[static_cast<std::size_t>(q)];
      for (const auto& t : sys_.inputs[static_cast<std::size_t>(term.input)].terms()) {
        SparseMonomial mono = t.monomial;
        for (std::size_t r = 0; r < term.output_powers.size(); ++r)
          if (term.output_powers[r] > 0) mono.emplace_back(N + static_cast<int>(r), term.output_powers[r]);
        G_nodes_[static_cast<std::size_t>(q)].push_back(node(node, mono));
      }
    }
    value_.assign(nodes_.size(), Eigen::MatrixXcd::Zero(nh, S));  // row h + H
    leaf_of_.assign(nodes_.size(), -1);
    for (std::size_t k = 1; k < nodes_.size(); ++k) leaf_of_[k] = node_of_.at(SparseMonomial{{nodes_[k].second, 1}});
    value_[0](H, 0) = 1.0;

    const Eigen::MatrixXd Bm = sys_.mass();
    Bc_ = Bm.cast<cd>();
    rhs_.resize(N, nh);
    mixed_.resize(N, nh);
    detail::DenseCohomologicalSolver solver(sys_.A, Bm, master_.right, master_.left);

    detail::RecursionSetup setup;
    setup.set = &set;
    setup.lambda = master_.eigenvalues;
    setup.style = opt_.style;
    setup.normal_form_tolerance = opt_.normal_form_tolerance;
    setup.omega = setup.omega_reference = law_.omega;
    setup.conjugate_symmetry = symmetric_;  // real masters: conj m = m, the conjugate of h is -h
    for (int t = 0; t < nh; ++t)
      setup.tables.push_back({&e.W_[static_cast<std::size_t>(t)], &e.R_[static_cast<std::size_t>(t)], nullptr, t - H, nh - 1 - t});
    detail::solve_order_by_order(setup, *this, solver);

    e.summary_.resonance = std::move(report);
    e.summary_.coefficients = solved_;
    e.summary_.factorizations = solver.factorizations();
    e.summary_.min_rcond = solver.min_rcond();
    e.summary_.seconds = seconds_since(t0);
    return std::move(e_);
  }

  // The recursion's levels.
  [[nodiscard]] int levels() const override { return static_cast<int>(levels_.size()); }
  [[nodiscard]] std::vector<Eigen::Index> level(int l) const override { return levels_[static_cast<std::size_t>(l)]; }

  void tables_of(Eigen::Index i, std::vector<int>& tables) const override {
    tables.clear();
    if (linear(i)) return;  // no cohomological equation: set in begin_level
    const int hm = harmonics(i);
    for (int h = -hm; h <= hm; ++h) tables.push_back(h + H_);
  }

  [[nodiscard]] std::string describe(const detail::Equation& eq) const override {
    return "SSM coefficient m = " + display(set_->exponents(eq.index)) + ", h = " + std::to_string(eq.harmonic);
  }
  [[nodiscard]] double held_mb() const override { return 0; }

  void begin_level(int l) override {
    // The linear part: W_{e_j} = v_j, R_{e_j} = lambda_j e_j.
    for (const Eigen::Index i : levels_[static_cast<std::size_t>(l)]) {
      if (!linear(i)) continue;
      const auto m = set_->exponents(i);
      int j = 0;
      while (m[static_cast<std::size_t>(j)] == 0) ++j;
      e_.W_[static_cast<std::size_t>(H_)].col(i) = master_.right.col(j);
      e_.R_[static_cast<std::size_t>(H_)](j, i) = master_.eigenvalues(j);
    }
  }

  void assemble(std::span<detail::Equation> equations) override {
    const Eigen::Index i = equations.front().index;
    const MultiIndexSet& set = *set_;
    const int H = H_, d = master_.dimension(), np = law_.parameter_count();
    const auto m = set.exponents(i);
    const int hm = harmonics(i);
    const auto hb = [&](Eigen::Index x) { return harmonics(x); };
    // Product nodes at i (independent of W_i: both factors are non-constant).
    for (std::size_t k = 1; k < nodes_.size(); ++k) {
      const int pid = nodes_[k].first;
      if (pid == 0) continue;  // a leaf, set after the solve
      const int leaf = leaf_of_[k];
      auto& out = value_[k];
      for (const auto& [a, b] : pairs_[static_cast<std::size_t>(i)]) {
        const int ha = hb(a), hbb = hb(b);
        for (int x = -ha; x <= ha; ++x) {
          const cd pa = value_[static_cast<std::size_t>(pid)](x + H, a);
          if (pa == 0.0) continue;
          for (int y = symmetric_ ? std::max(-hbb, -x) : -hbb; y <= hbb; ++y)
            out(x + y + H, i) += pa * value_[static_cast<std::size_t>(leaf)](y + H, b);
        }
      }
      if (symmetric_)
        for (int h = 1; h <= hm; ++h) out(-h + H, i) = std::conj(out(h + H, i));
    }
    rhs_.setZero();
    // [F(W)]_{m,h}
    for (std::size_t t = 0; t < F_nodes_.size(); ++t) {
      const auto& c = sys_.F.terms()[t].coefficient;
      for (int h = -hm; h <= hm; ++h) {
        const cd val = value_[static_cast<std::size_t>(F_nodes_[t])](h + H, i);
        if (val != 0.0) rhs_.col(h + H) += c.cast<cd>() * val;
      }
    }
    // Control: D_q f_i(W) y^gamma_q trig_q(k phi) at m - e_{D_q}.
    for (int q = 0; q < np; ++q) {
      if (m[static_cast<std::size_t>(d + q)] == 0) continue;
      const Eigen::Index lo = set.lowered(i, d + q);
      const auto& term = law_.terms[static_cast<std::size_t>(q)];
      const int k = term.harmonic, hl = hb(lo);
      // e^{+ik phi} and e^{-ik phi} weights of the basis function.
      const cd wp = term.trig == Trig::cosine ? cd(k == 0 ? 1.0 : 0.5, 0) : cd(0, -0.5);
      const cd wm = term.trig == Trig::cosine ? cd(0.5, 0) : cd(0, 0.5);
      const auto& fterms = sys_.inputs[static_cast<std::size_t>(term.input)].terms();
      for (std::size_t t = 0; t < fterms.size(); ++t) {
        const Eigen::VectorXcd c = fterms[t].coefficient.cast<cd>();
        const auto& val = value_[static_cast<std::size_t>(G_nodes_[static_cast<std::size_t>(q)][t])];
        for (int h = -hl; h <= hl; ++h) {
          const cd x = val(h + H, lo);
          if (x == 0.0) continue;
          rhs_.col(h + k + H) += c * (wp * x);
          if (k > 0) rhs_.col(h - k + H) += c * (wm * x);
        }
      }
    }
    // Mixed [DW R]: pairs (a', b), a = a' + e_j, skipping b = e_j (the Lambda_m W_m term).
    mixed_.setZero();
    for (const auto& [ap, b] : pairs_[static_cast<std::size_t>(i)]) {
      if (b <= d) continue;  // indices 1..d are the linear p-monomials e_1..e_d
      const int hbb = hb(b);
      for (int j = 0; j < d; ++j) {
        const Eigen::Index a = set.raised(ap, j);
        if (a < 0) continue;  // beyond the p-order: truncated
        const double factor = set.exponents(ap)[static_cast<std::size_t>(j)] + 1.0;
        const int ha = hb(a);
        for (int y = -hbb; y <= hbb; ++y) {
          const cd rb = e_.R_[static_cast<std::size_t>(y + H)](j, b);
          if (rb == 0.0) continue;
          for (int x = symmetric_ ? std::max(-ha, -y) : -ha; x <= ha; ++x)
            mixed_.col(x + y + H) += (factor * rb) * e_.W_[static_cast<std::size_t>(x + H)].col(a);
        }
      }
    }
    rhs_ -= Bc_ * mixed_;
    // (A - s B) W - B V_J R = -h_{m,h}, with the gauge U_J^* B W = 0.
    for (detail::Equation& eq : equations) {
      eq.b = -rhs_.col(eq.harmonic + H);
      eq.c = Eigen::VectorXcd::Zero(static_cast<Eigen::Index>(eq.J.size()));
    }
  }

  void end_level(int l, const detail::LevelOutcome& out) override {
    solved_ += static_cast<long>(out.equations.size());
    for (const Eigen::Index i : levels_[static_cast<std::size_t>(l)]) set_leaves(i);
  }

 private:
  [[nodiscard]] bool linear(Eigen::Index i) const {
    return d_ord_[static_cast<std::size_t>(i)] == 0 && p_ord_[static_cast<std::size_t>(i)] == 1;
  }
  /// The highest harmonic of monomial i: law harmonics x its D-degree.
  [[nodiscard]] int harmonics(Eigen::Index i) const { return law_.max_harmonic() * d_ord_[static_cast<std::size_t>(i)]; }

  static std::string display(std::span<const int> m) {
    std::string s = "(";
    for (std::size_t j = 0; j < m.size(); ++j) s += (j ? ", " : "") + std::to_string(m[j]);
    return s + ")";
  }
  /// The leaves' series (state and output components) at monomial i, from the solved W.
  void set_leaves(Eigen::Index i) {
    const int N = sys_.dimension(), H = H_;
    for (const auto& [mono, id] : node_of_) {
      if (mono.size() != 1 || mono[0].second != 1) continue;
      const int v = mono[0].first;
      for (int h = -H; h <= H; ++h) {
        const auto& Wh = e_.W_[static_cast<std::size_t>(h + H)];
        value_[static_cast<std::size_t>(id)](h + H, i) = v < N ? Wh(v, i) : (sys_.H.row(v - N).cast<cd>() * Wh.col(i))(0);
      }
    }
  }

  const FirstOrderSystem& sys_;
  const MasterSubspace& master_;
  const PeriodicFeedbackLaw& law_;
  const SsmOptions& opt_;
  int eps_order_;
  int H_ = 0;
  bool symmetric_ = true;
  std::optional<MultiIndexSet> set_;
  std::vector<int> p_ord_, d_ord_;
  std::vector<std::vector<std::pair<Eigen::Index, Eigen::Index>>> pairs_;
  std::vector<std::vector<Eigen::Index>> levels_;
  std::map<SparseMonomial, int> node_of_;
  std::vector<std::pair<int, int>> nodes_;  // (parent node, leaf variable); node 0 = constant
  std::vector<int> F_nodes_;
  std::vector<std::vector<int>> G_nodes_;
  std::vector<Eigen::MatrixXcd> value_;
  std::vector<int> leaf_of_;
  Eigen::MatrixXcd Bc_, rhs_, mixed_;
  SsmExpansion e_;
  long solved_ = 0;
};

SsmExpansion autonomous_ssm(const FirstOrderSystem& system, const Spectrum& spectrum, const MasterSubspace& master,
                            const SsmOptions& options) {
  options.validate();
  system.validate();
  const PeriodicFeedbackLaw none;
  return SsmBuilder(system, master, none, options, 0).run(spectrum);
}

SsmExpansion periodic_ssm(const FirstOrderSystem& system, const Spectrum& spectrum, const MasterSubspace& master,
                          const PeriodicFeedbackLaw& law, const SsmOptions& options) {
  options.validate();
  system.validate();
  law.validate(system.input_count(), system.output_count());
  return SsmBuilder(system, master, law, options, options.eps_order).run(spectrum);
}

}  // namespace ssmkit::ssm
