// The dense SSM recursion (docs/ARCHITECTURE.md, Autonomous SSM and Non-autonomous part, beyond O(eps)):
// coefficients (m, h) in the order of the graded index set; at each, with
// s = Lambda_m + i h Omega, Lambda_m = sum_j (m_p)_j lambda_j (the D variables have eigenvalue 0),
//   (A - s B) W_{m,h} = B V_E R_{m,h} - h_{m,h},
//   h_{m,h} = [F(W)]_{m,h} + [sum_i f_i(W) kappa_i(H W, phi; D)]_{m,h} - B [DW R]^{mixed}_{m,h}.
// Every term of h_{m,h} involves only coefficients that come earlier in the ordering: F is at
// least quadratic and W_0 = 0; the control term carries a factor D_q (lower D-degree); the
// mixed DW R terms either have lower total order or (through R_{e_{D_q}}) a raised p- and a
// lowered D-exponent, which the lexicographically descending order (p variables first) puts earlier.
#include <ssmkit/ssm/ssm_expansion.hpp>

#include <ssmkit/core/error.hpp>
#include <ssmkit/core/multi_index_set.hpp>
#include <ssmkit/core/timing.hpp>

#include "cohomological_solver.hpp"

#include <cmath>
#include <map>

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

class SsmBuilder {
 public:
  SsmBuilder(const FirstOrderSystem& system, const MasterSubspace& master, const PeriodicFeedbackLaw& law,
             const SsmOptions& options, int eps_order)
      : sys_(system), master_(master), law_(law), opt_(options), eps_order_(eps_order) {}

  SsmExpansion run(const Spectrum& spectrum) {
    const auto t0 = Clock::now();
    const int N = sys_.dimension(), d = master_.dimension(), np = law_.parameter_count();
    const int Hlaw = law_.max_harmonic(), H = eps_order_ * Hlaw, P = opt_.order;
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
    const MultiIndexSet set(d + np, P + (np > 0 ? eps_order_ : 0), caps);
    const auto S = set.size();
    // p- and D-degree of each monomial; product pairs (a, b), a + b = m, both non-constant.
    std::vector<int> p_ord(static_cast<std::size_t>(S)), d_ord(static_cast<std::size_t>(S));
    for (Eigen::Index i = 0; i < S; ++i) {
      p_ord[static_cast<std::size_t>(i)] = set.order_in(i, 0, d);
      d_ord[static_cast<std::size_t>(i)] = set.order(i) - p_ord[static_cast<std::size_t>(i)];
    }
    std::vector<std::vector<std::pair<Eigen::Index, Eigen::Index>>> pairs(static_cast<std::size_t>(S));
    for (int k = 2; k <= set.max_order(); ++k)
      for (const auto& t : set.product_terms(k))
        if (t.left > 0 && t.right > 0) pairs[static_cast<std::size_t>(t.product)].emplace_back(t.left, t.right);
    SsmExpansion e;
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
      e.p_orders_.push_back(p_ord[static_cast<std::size_t>(i)]);
      e.parents_.push_back(i == 0 ? std::pair<Eigen::Index, int>{-1, -1} : set.parent(i));
      for (int j = 0; j < d; ++j) e.lowered_p_.push_back(set.lowered(i, j));
    }
    const int nh = 2 * H + 1;
    e.W_.assign(static_cast<std::size_t>(nh), Eigen::MatrixXcd::Zero(N, S));
    e.R_.assign(static_cast<std::size_t>(nh), Eigen::MatrixXcd::Zero(d, S));
    // Real system, real masters and real D: coefficient (m, -h) = conj (m, h), so only h >= 0
    // is computed (products, mixed terms and solves) and h < 0 filled by conjugation.
    const bool symmetric = master_.real;
    auto hb = [&](Eigen::Index i) { return Hlaw * d_ord[static_cast<std::size_t>(i)]; };

    // Scalar series nodes: products of leaves z_0..z_{N-1}, y_0..y_{o-1} (leaf variable v >= N: y_{v-N}).
    std::map<SparseMonomial, int> node_of;
    std::vector<std::pair<int, int>> nodes;  // (parent node, leaf variable); node 0 = constant
    nodes.emplace_back(-1, -1);
    node_of[{}] = 0;
    auto node = [&](auto&& self, const SparseMonomial& mono) -> int {
      auto it = node_of.find(mono);
      if (it != node_of.end()) return it->second;
      SparseMonomial parent = mono;
      const int v = parent.back().first;
      if (--parent.back().second == 0) parent.pop_back();
      const int pid = self(self, parent);
      if (pid != 0) self(self, SparseMonomial{{v, 1}});  // the leaf factor
      nodes.emplace_back(pid, v);
      const int id = static_cast<int>(nodes.size()) - 1;
      node_of[mono] = id;
      return id;
    };
    std::vector<int> F_nodes;
    for (const auto& t : sys_.F.terms()) F_nodes.push_back(node(node, t.monomial));
    // Control terms: node of z^beta_t y^gamma_q for every input term t of f_{input_q}.
    std::vector<std::vector<int>> G_nodes(static_cast<std::size_t>(np));
    for (int q = 0; q < np; ++q) {
      const auto& term = law_.terms[static_cast<std::size_t>(q)];
      for (const auto& t : sys_.inputs[static_cast<std::size_t>(term.input)].terms()) {
        SparseMonomial mono = t.monomial;
        for (std::size_t r = 0; r < term.output_powers.size(); ++r)
          if (term.output_powers[r] > 0) mono.emplace_back(N + static_cast<int>(r), term.output_powers[r]);
        G_nodes[static_cast<std::size_t>(q)].push_back(node(node, mono));
      }
    }
    std::vector<Eigen::MatrixXcd> value(nodes.size(), Eigen::MatrixXcd::Zero(nh, S));  // row h + H
    std::vector<int> leaf_of(nodes.size(), -1);
    for (std::size_t k = 1; k < nodes.size(); ++k) leaf_of[k] = node_of.at(SparseMonomial{{nodes[k].second, 1}});
    value[0](H, 0) = 1.0;

    const Eigen::MatrixXd Bm = sys_.mass();
    const Eigen::MatrixXcd Bc = Bm.cast<cd>();
    detail::DenseCohomologicalSolver solver(sys_.A, Bm, master_.right, master_.left);
    Eigen::MatrixXcd rhs(N, nh), mixed(N, nh);
    Eigen::VectorXcd w, r;
    long solved = 0;

    for (Eigen::Index i = 1; i < S; ++i) {
      const auto m = set.exponents(i);
      const int pd = p_ord[static_cast<std::size_t>(i)], dd = d_ord[static_cast<std::size_t>(i)], hm = hb(i);
      // Product nodes at i (independent of W_i: both factors are non-constant).
      for (std::size_t k = 1; k < nodes.size(); ++k) {
        const int pid = nodes[k].first;
        if (pid == 0) continue;  // a leaf, set after the solve
        const int leaf = leaf_of[k];
        auto& out = value[k];
        for (const auto& [a, b] : pairs[static_cast<std::size_t>(i)]) {
          const int ha = hb(a), hbb = hb(b);
          for (int x = -ha; x <= ha; ++x) {
            const cd pa = value[static_cast<std::size_t>(pid)](x + H, a);
            if (pa == 0.0) continue;
            for (int y = symmetric ? std::max(-hbb, -x) : -hbb; y <= hbb; ++y)
              out(x + y + H, i) += pa * value[static_cast<std::size_t>(leaf)](y + H, b);
          }
        }
        if (symmetric)
          for (int h = 1; h <= hm; ++h) out(-h + H, i) = std::conj(out(h + H, i));
      }
      if (dd == 0 && pd == 1) {  // the linear part: W_{e_j} = v_j, R_{e_j} = lambda_j e_j
        int j = 0;
        while (m[static_cast<std::size_t>(j)] == 0) ++j;
        e.W_[static_cast<std::size_t>(H)].col(i) = master_.right.col(j);
        e.R_[static_cast<std::size_t>(H)](j, i) = master_.eigenvalues(j);
        set_leaves(e, value, node_of, i, H);
        continue;
      }
      rhs.setZero();
      // [F(W)]_{m,h}
      for (std::size_t t = 0; t < F_nodes.size(); ++t) {
        const auto& c = sys_.F.terms()[t].coefficient;
        for (int h = -hm; h <= hm; ++h) {
          const cd val = value[static_cast<std::size_t>(F_nodes[t])](h + H, i);
          if (val != 0.0) rhs.col(h + H) += c.cast<cd>() * val;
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
          const auto& val = value[static_cast<std::size_t>(G_nodes[static_cast<std::size_t>(q)][t])];
          for (int h = -hl; h <= hl; ++h) {
            const cd x = val(h + H, lo);
            if (x == 0.0) continue;
            rhs.col(h + k + H) += c * (wp * x);
            if (k > 0) rhs.col(h - k + H) += c * (wm * x);
          }
        }
      }
      // Mixed [DW R]: pairs (a', b), a = a' + e_j, skipping b = e_j (the Lambda_m W_m term).
      mixed.setZero();
      for (const auto& [ap, b] : pairs[static_cast<std::size_t>(i)]) {
        if (b <= d) continue;  // indices 1..d are the linear p-monomials e_1..e_d
        const int hbb = hb(b);
        for (int j = 0; j < d; ++j) {
          const Eigen::Index a = set.raised(ap, j);
          if (a < 0) continue;  // beyond the p-order: truncated
          const double factor = set.exponents(ap)[static_cast<std::size_t>(j)] + 1.0;
          const int ha = hb(a);
          for (int y = -hbb; y <= hbb; ++y) {
            const cd rb = e.R_[static_cast<std::size_t>(y + H)](j, b);
            if (rb == 0.0) continue;
            for (int x = symmetric ? std::max(-ha, -y) : -ha; x <= ha; ++x)
              mixed.col(x + y + H) += (factor * rb) * e.W_[static_cast<std::size_t>(x + H)].col(a);
          }
        }
      }
      rhs -= Bc * mixed;
      cd lambda_m = 0;
      for (int j = 0; j < d; ++j) lambda_m += static_cast<double>(m[static_cast<std::size_t>(j)]) * master_.eigenvalues(j);
      for (int h = symmetric ? 0 : -hm; h <= hm; ++h) {
        const cd s = lambda_m + cd(0, h * law_.omega);
        std::uint64_t kept = 0;
        for (int j = 0; j < d; ++j) {
          const cd lj = master_.eigenvalues(j);
          if (opt_.style == ParametrizationStyle::graph || std::abs(s - lj) <= opt_.normal_form_tolerance * std::abs(lj))
            kept |= std::uint64_t{1} << j;
        }
        if (!solver.solve(s, kept, -rhs.col(h + H), w, r))
          throw Error("SSM coefficient m = " + display(m) + ", h = " + std::to_string(h), "shift " + std::to_string(s.real()) + " + " + std::to_string(s.imag()) + "i",
                      "a non-singular cohomological equation (resonance with an outer eigenvalue)");
        e.W_[static_cast<std::size_t>(h + H)].col(i) = w;
        e.R_[static_cast<std::size_t>(h + H)].col(i) = r;
        if (symmetric && h > 0) {
          e.W_[static_cast<std::size_t>(H - h)].col(i) = w.conjugate();
          e.R_[static_cast<std::size_t>(H - h)].col(i) = r.conjugate();
        }
        ++solved;
      }
      set_leaves(e, value, node_of, i, H);
    }
    e.summary_.resonance = std::move(report);
    e.summary_.coefficients = solved;
    e.summary_.factorizations = solver.factorizations();
    e.summary_.min_rcond = solver.min_rcond();
    e.summary_.seconds = seconds_since(t0);
    return e;
  }

 private:
  static std::string display(std::span<const int> m) {
    std::string s = "(";
    for (std::size_t j = 0; j < m.size(); ++j) s += (j ? ", " : "") + std::to_string(m[j]);
    return s + ")";
  }
  void set_leaves(const SsmExpansion& e, std::vector<Eigen::MatrixXcd>& value, const std::map<SparseMonomial, int>& node_of,
                  Eigen::Index i, int H) const {
    const int N = sys_.dimension();
    for (const auto& [mono, id] : node_of) {
      if (mono.size() != 1 || mono[0].second != 1) continue;
      const int v = mono[0].first;
      for (int h = -H; h <= H; ++h) {
        const auto& Wh = e.W_[static_cast<std::size_t>(h + H)];
        value[static_cast<std::size_t>(id)](h + H, i) = v < N ? Wh(v, i) : (sys_.H.row(v - N).cast<cd>() * Wh.col(i))(0);
      }
    }
  }

  const FirstOrderSystem& sys_;
  const MasterSubspace& master_;
  const PeriodicFeedbackLaw& law_;
  const SsmOptions& opt_;
  int eps_order_;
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
