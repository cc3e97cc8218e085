// The SSM over the master coordinates and the load's phase variables (MechanicalSsmBuilder::phase_expansion,
// mechanical_forcing.hpp PhaseExpansion; docs/ARCHITECTURE.md, "Beyond O(eps): the load as phase variables").
// With u = eps e^{i Omega t}, the load eps (c e^{i Omega t} + c.c.) is c u + conj(c) conj(u) and the forced system is
// autonomous in (x, v, u, conj u) with u' = i Omega u. Its SSM over z = (p, u, conj u) solves, at every index
// n = (m, a, b) with a + b >= 1, the autonomous recursion's bordered system at the shift L = Lambda_m + i (a - b) Omega
// (the phase variables are variables of the one order recursion with eigenvalues +-i Omega, never kept directions):
//   (K + L C + L^2 M) w_n + sum_{j in J} (C + (lambda_j + L) M) phi_j R_nj = g_n - [f(W)]_n - C mu_x - M mu_v - L M mu_x,
// g_n = c at n = (0, 1, 0) (conj(c) at its conjugate), 0 elsewhere;
//   mu_x = sum_j sum_{a' + c' = n + e_j, a' != e_j, c' != e_j} a'_j w_{a'} R_{j c'},
// mu_v the same with the velocities: lower total degrees only. The composition [f(W)]_n runs over the splittings
// of n in the extended set (one composer over every index, the autonomous ones registered first).
#include <ssmkit/core/splittings.hpp>

#include "mechanical_ssm_impl.hpp"

#include <cmath>
#include <functional>
#include <string>

namespace ssmkit::ssm {

using detail::cd;
using detail::kMb;

Eigen::VectorXcd PhaseExpansion::monomials(const Eigen::VectorXcd& p, double t) const {
  const int d = set->variables() - 2;
  require(p.size() == d, "PhaseExpansion::monomials: p", p.size(), std::to_string(d) + " master coordinates");
  Eigen::VectorXcd z(d + 2);
  z.head(d) = p;
  z(d) = std::polar(eps, omega * t);
  z(d + 1) = std::conj(z(d));
  Eigen::VectorXcd out(set->size());
  out(0) = 1.0;
  for (Eigen::Index i = 1; i < set->size(); ++i) {
    const auto [parent, j] = set->parent(i);
    out(i) = out(parent) * z(j);
  }
  return out;
}

namespace {

/// The indices with a + b >= 1, level by level in total degree; the right-hand sides above.
class PhaseOrders final : public detail::RecursionProblem {
 public:
  PhaseOrders(const MultiIndexSet& set, int d, PhaseExpansion& out, const Eigen::VectorXcd& load, ForceComposer* composer,
              const Eigen::SparseMatrix<double>& M, const detail::ShiftedOperator& op, const Eigen::MatrixXcd& phi,
              double& nonlinearity_s, const std::function<void(const std::string&)>& progress)
      : set_(set), d_(d), out_(out), load_(load), composer_(composer), M_(M), op_(op), phi_(phi),
        nonlinearity_s_(nonlinearity_s), progress_(progress) {
    std::vector<int> e(static_cast<std::size_t>(d + 2), 0);
    e[static_cast<std::size_t>(d)] = 1;
    u_index_ = set.index_of(e);
  }

  [[nodiscard]] int levels() const override { return set_.max_order() + 1; }
  [[nodiscard]] std::vector<Eigen::Index> level(int k) const override {
    std::vector<Eigen::Index> out;
    for (const Eigen::Index i : set_.of_order(k))
      if (phase_degree(i) > 0) out.push_back(i);
    return out;
  }
  void tables_of(Eigen::Index i, std::vector<int>& tables) const override {
    tables.clear();
    if (phase_degree(i) > 0) tables.push_back(0);
  }
  [[nodiscard]] std::string describe(const detail::Equation& eq) const override {
    return fmt::format("SSM phase expansion, order {}, (p, u, conj u) exponents {}, harmonic {}", set_.order(eq.index),
                       detail::multi_index_text(set_.exponents(eq.index)), eq.harmonic);
  }
  [[nodiscard]] double held_mb() const override {
    return (static_cast<double>(out_.w.size() + out_.u.size()) * sizeof(cd) + (composer_ ? static_cast<double>(composer_->bytes()) : 0.0)) / kMb;
  }
  void begin_level(int /*k*/) override {
    t_order_ = Clock::now();
    before_ = op_.stats();
  }

  void assemble(std::span<detail::Equation> equations) override {
    const Eigen::Index n = out_.w.rows();
    for (detail::Equation& eq : equations) {
      const Eigen::Index i = eq.index;
      Eigen::VectorXcd f = Eigen::VectorXcd::Zero(n);
      if (composer_ && set_.order(i) >= 2) {
        const auto t0 = Clock::now();
        splittings(set_, i, split_, true);
        composer_->compose(i, split_.pairs, split_.triples, f);
        nonlinearity_s_ += seconds_since(t0);
      }
      Eigen::VectorXcd mu_x = Eigen::VectorXcd::Zero(n), mu_v = Eigen::VectorXcd::Zero(n);
      const auto target = set_.exponents(i);
      std::vector<int> a(target.size());
      for (Eigen::Index c = 1; c < set_.size() && set_.order(c) <= set_.order(i); ++c) {
        const auto mc = set_.exponents(c);
        for (int j = 0; j < d_; ++j) {
          const cd r = out_.R(j, c);
          if (r == 0.0 || (set_.order(c) == 1 && mc[static_cast<std::size_t>(j)] == 1)) continue;  // c = e_j: Lambda w_n
          bool inside = true;
          for (std::size_t v = 0; v < a.size() && inside; ++v) {
            a[v] = target[v] + (static_cast<int>(v) == j ? 1 : 0) - mc[v];
            inside = a[v] >= 0;
          }
          if (!inside || a[static_cast<std::size_t>(j)] == 0) continue;
          const Eigen::Index ai = set_.find(a);
          if (ai < 0 || (set_.order(ai) == 1)) continue;  // a = e_j: the unknown phi_j R_nj
          const double factor = a[static_cast<std::size_t>(j)];
          mu_x += (factor * r) * out_.w.col(ai);
          mu_v += (factor * r) * out_.u.col(ai);
        }
      }
      detail::second_order_right_hand_sides(eq, 0.0, nullptr, f, std::move(mu_x), mu_v, M_, op_, phi_);
      if (i == u_index_) eq.b += load_;
    }
  }

  void end_level(int k, const detail::LevelOutcome& result) override {
    result.report(set_, out_.worst_solves);
    if (composer_) {
      const auto t0 = Clock::now();
      for (const detail::Equation& eq : result.equations) {
        composer_->add(eq.index, out_.w.col(eq.index));
        if (eq.mirror >= 0) {
          splittings(set_, eq.mirror, split_, true);
          composer_->add_conjugate(eq.mirror, eq.index, out_.w.col(eq.mirror), split_.pairs, split_.triples);
        }
      }
      nonlinearity_s_ += seconds_since(t0);
    }
    out_.statistics.max_backward_error = std::max(out_.statistics.max_backward_error, result.max_backward_error);
    out_.statistics.shifts += static_cast<long>(result.groups.size());
    const ShiftedSolverStats work = op_.stats().since(before_);
    if (progress_ && !result.equations.empty())
      progress_(fmt::format("phase expansion order {}: {} shifts, {} factorisations, {:.2f} s, backward error {:.1e}", k,
                            result.groups.size(), work.factorizations, seconds_since(t_order_), result.max_backward_error));
  }

 private:
  [[nodiscard]] int phase_degree(Eigen::Index i) const { return set_.order_in(i, d_, 2); }

  const MultiIndexSet& set_;
  int d_;
  PhaseExpansion& out_;
  const Eigen::VectorXcd& load_;
  ForceComposer* composer_;
  const Eigen::SparseMatrix<double>& M_;
  const detail::ShiftedOperator& op_;
  const Eigen::MatrixXcd& phi_;
  double& nonlinearity_s_;
  const std::function<void(const std::string&)>& progress_;
  Eigen::Index u_index_ = -1;
  Splittings split_;
  Clock::time_point t_order_;
  ShiftedSolverStats before_;
};

}  // namespace

PhaseExpansion MechanicalSsmBuilder::phase_expansion(const MechanicalSsm& e, const PeriodicLoad& load, double omega, int eps_order,
                                                     double omega_reference) {
  const auto t_start = Clock::now();
  Impl& d = *impl_;
  const Eigen::Index n = d.sys.dof();
  const int dim = static_cast<int>(d.master.size());
  require(e.dof() == n && e.dimension() == dim && e.master_indices() == d.master, "phase_expansion: autonomous SSM",
          "N = " + std::to_string(e.dof()) + ", d = " + std::to_string(e.dimension()),
          "the SSM this builder computed (N = " + std::to_string(n) + ", the same masters)");
  load.validate(n);
  Violations v;
  v.require(load.harmonics.size() == 1 && load.harmonics[0] == 1, "phase_expansion: load harmonics",
            load.harmonics.size() == 1 ? std::to_string(load.harmonics[0]) : std::to_string(load.harmonics.size()) + " harmonics",
            "one harmonic k = 1 (u = eps e^{i Omega t} carries it)");
  v.require(eps_order >= 1 && eps_order <= e.order(), "phase_expansion: eps_order", eps_order,
            "1.." + std::to_string(e.order()) + " (the SSM's order bounds the total degree)");
  v.require(std::isfinite(omega) && omega > 0, "phase_expansion: Omega", omega, "a positive frequency (rad/s)");
  v.require(e.style() == ParametrizationStyle::normal_form, "phase_expansion: SSM style", "graph", "a normal-form SSM");
  v.throw_if_any("MechanicalSsmBuilder::phase_expansion");
  const double ref = omega_reference > 0 ? omega_reference : omega;

  PhaseExpansion out;
  out.omega = omega;
  out.eps = load.eps;
  out.order = e.order();
  out.eps_order = eps_order;
  auto set = std::make_shared<MultiIndexSet>(dim + 2, e.order(), std::vector<DegreeCap>{{dim, 2, eps_order}});
  out.set = set;
  const Eigen::Index S = set->size();
  out.w = Eigen::MatrixXcd::Zero(n, S);
  out.u = Eigen::MatrixXcd::Zero(n, S);
  out.R = Eigen::MatrixXcd::Zero(dim, S);
  // The autonomous columns (a = b = 0), registered with the composer in order.
  std::unique_ptr<ForceComposer> composer = d.sys.force ? d.sys.force->make_composer() : nullptr;
  Splittings split;
  double nonlinearity_s = 0;
  const MultiIndexSet& auto_set = e.index_set();
  {
    const auto t0 = Clock::now();
    Eigen::VectorXcd unused(n);
    for (Eigen::Index i = 1; i < S; ++i) {
      if (set->order_in(i, dim, 2) > 0) continue;
      const auto m = set->exponents(i);
      const Eigen::Index a = auto_set.index_of(m.first(static_cast<std::size_t>(dim)));
      out.w.col(i) = e.displacement().col(a);
      out.u.col(i) = e.velocity().col(a);
      out.R.col(i) = e.reduced().col(a);
      if (!composer) continue;
      if (set->order(i) >= 2) {
        splittings(*set, i, split, true);
        composer->compose(i, split.pairs, split.triples, unused);
      }
      composer->add(i, out.w.col(i));
    }
    nonlinearity_s += seconds_since(t0);
  }
  // Conjugates: the master pairs and (u, conj u).
  std::vector<std::pair<int, int>> pairs;
  for (int j = 0; j < dim; ++j)
    if (d.conj[static_cast<std::size_t>(j)] > j) pairs.emplace_back(j, d.conj[static_cast<std::size_t>(j)]);
  pairs.emplace_back(dim, dim + 1);
  detail::RecursionSetup setup = d.recursion_setup(*set, set->conjugate_map(pairs), omega, ref, 1.0);
  setup.phase_harmonics = {1, -1};
  setup.tables.push_back({&out.w, &out.R, &out.u, 0, 0});
  const Eigen::VectorXcd c = load.coefficients.col(0);
  const ShiftedSolverStats before_all = d.op->stats();
  PhaseOrders orders(*set, dim, out, c, composer.get(), d.sys.M, *d.op, d.phi, nonlinearity_s, d.options.progress);
  detail::solve_order_by_order(setup, orders, *d.cohomological);
  const ShiftedSolverStats work = d.op->stats().since(before_all);
  out.statistics = detail::part_statistics(work, 1, nonlinearity_s, t_start);
  detail::keep_worst(out.worst_solves);
  return out;
}

}  // namespace ssmkit::ssm
