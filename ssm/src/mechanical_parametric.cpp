// The O(eps) part of the large-scale SSM for forcings shape * y(p)^alpha * e^{i k phi}
// (mechanical_ssm.hpp, MechanicalSsmBuilder::parametric; the control model of
// mechanical_control.hpp is built from it). With W = W0 + eps X, V = V0 + eps U, R = R0 + eps S
// and phi' = Omega, the eps-terms of the invariance equations at multi-index m, harmonic k are
//     U_m = L X_m + sum_j phi_j S_mj + mu_x,
//     (K + L C + L^2 M) X_m + sum_j (C + (lambda_j + L) M) phi_j S_mj
//         = G_m - [D f(W0) X]_m - C mu_x - M mu_v - L M mu_x,         L = Lambda_m + i k Omega,
// the autonomous recursion's bordered system at a shifted L, where now
//     mu_x = [D X R0]_m (R0 of order >= 2) + [D W0 S]_m (W0 of order >= 2),
// mu_v the same with U and V0, both from lower orders of X and S only, and [D f(W0) X]_m the
// eps-coefficient of f(W0 + eps X): a second force composer over the index space of W0 followed
// by one block of X indices per forcing, whose splittings pair a W0 index with an X index (and
// two W0 indices with one X index for the cubic part).
#include <ssmkit/core/splittings.hpp>

#include "mechanical_ssm_impl.hpp"

#include <array>
#include <functional>
#include <cmath>
#include <string>

namespace ssmkit::ssm {

using detail::cd;
using detail::kMb;

namespace {

/// Every (a, c) with m_a + m_c = m_i for each i < count (a, c < count; the set is downward closed).
std::vector<std::vector<std::array<Eigen::Index, 2>>> differences(const MultiIndexSet& set, Eigen::Index count) {
  std::vector<std::vector<std::array<Eigen::Index, 2>>> out(static_cast<std::size_t>(count));
  std::vector<int> c(static_cast<std::size_t>(set.variables()));
  for (Eigen::Index i = 0; i < count; ++i) {
    const auto m = set.exponents(i);
    for (Eigen::Index a = 0; a < count; ++a) {
      const auto ma = set.exponents(a);
      bool inside = true;
      for (std::size_t j = 0; j < c.size() && inside; ++j) {
        c[j] = m[j] - ma[j];
        inside = c[j] >= 0;
      }
      if (inside) out[static_cast<std::size_t>(i)].push_back({a, set.index_of(c)});
    }
  }
  return out;
}

/// Truncated product of two scalar series over the first `count` indices.
Eigen::VectorXcd series_product(const std::vector<std::vector<std::array<Eigen::Index, 2>>>& diff, const Eigen::VectorXcd& a,
                                const Eigen::VectorXcd& b) {
  Eigen::VectorXcd out = Eigen::VectorXcd::Zero(a.size());
  for (Eigen::Index i = 0; i < a.size(); ++i)
    for (const auto& [x, y] : diff[static_cast<std::size_t>(i)]) out(i) += a(x) * b(y);
  return out;
}

Eigen::Index output_rows(const Eigen::SparseMatrix<double>& Hx, const Eigen::SparseMatrix<double>& Hv) {
  return std::max(Hx.rows(), Hv.rows());
}

/// The O(eps) part as levels of the order recursion: orders 0..P of p, one table per forcing
/// (harmonic k; conjugate multi-indices pair up for k = 0 only); the right-hand side of (m, k)
/// the forcing's p^m coefficient minus [D f(W0) X]_m and the mixed terms of lower orders.
class ParametricOrders final : public detail::RecursionProblem {
 public:
  using XSplittings = std::function<void(std::size_t, Eigen::Index, Splittings&)>;
  ParametricOrders(const MechanicalSsm& e, const std::vector<ParametricForcing>& forcings, int order, Eigen::Index S1,
                   std::vector<ParametricResponse>& responses, const std::vector<Eigen::VectorXcd>& power,
                   const std::vector<std::vector<std::array<Eigen::Index, 2>>>& diff, ForceComposer* composer,
                   XSplittings x_splittings, const Eigen::SparseMatrix<double>& M, const detail::ShiftedOperator& op,
                   const Eigen::MatrixXcd& phi, ParametricPart& out, double& nonlinearity_s,
                   const std::function<void(const std::string&)>& progress)
      : e_(e), set_(e.index_set()), forcings_(forcings), order_(order), S1_(S1), responses_(responses), power_(power),
        diff_(diff), composer_(composer), x_splittings_(std::move(x_splittings)), M_(M), op_(op), phi_(phi), out_(out),
        nonlinearity_s_(nonlinearity_s), progress_(progress) {}

  [[nodiscard]] int levels() const override { return order_ + 1; }
  [[nodiscard]] std::vector<Eigen::Index> level(int k) const override {
    const auto range = set_.of_order(k);
    return {range.begin(), range.end()};
  }
  void tables_of(Eigen::Index /*i*/, std::vector<int>& tables) const override {
    tables.resize(forcings_.size());
    for (std::size_t b = 0; b < forcings_.size(); ++b) tables[b] = static_cast<int>(b);
  }
  [[nodiscard]] std::string describe(const detail::Equation& eq) const override {
    return fmt::format("SSM eps-part, order {}, m = {}, harmonic {}", set_.order(eq.index),
                       detail::multi_index_text(set_.exponents(eq.index)), eq.harmonic);
  }
  [[nodiscard]] double held_mb() const override {
    const Eigen::Index n = e_.dof();
    return (static_cast<double>(static_cast<Eigen::Index>(forcings_.size()) * S1_) * 2.0 * static_cast<double>(n) * sizeof(cd) +
            (composer_ ? static_cast<double>(composer_->bytes()) : 0.0)) / kMb +
           e_.displacement().size() * 2.0 * sizeof(cd) / kMb;
  }

  void begin_level(int /*k*/) override {
    t_order_ = Clock::now();
    before_ = op_.stats();
  }

  void assemble(std::span<detail::Equation> equations) override {
    const int dim = e_.dimension();
    const Eigen::Index n = e_.dof();
    for (detail::Equation& eq : equations) {
      const auto b = static_cast<std::size_t>(eq.table);
      const Eigen::Index i = eq.index;
      const ParametricResponse& X = responses_[b];
      // [D f(W0) X]_m.
      Eigen::VectorXcd f = Eigen::VectorXcd::Zero(n);
      if (composer_ && set_.order(i) >= 1) {
        const auto t0 = Clock::now();
        x_splittings_(b, i, split_);
        composer_->compose(x_index(b, i), split_.pairs, split_.triples, f);
        nonlinearity_s_ += seconds_since(t0);
      }
      // mu_x, mu_v from lower orders.
      Eigen::VectorXcd mu_x = Eigen::VectorXcd::Zero(n), mu_v = Eigen::VectorXcd::Zero(n);
      for (const auto& [a, c] : diff_[static_cast<std::size_t>(i)]) {
        const auto ma = set_.exponents(a);
        for (int j = 0; j < dim; ++j) {
          const double factor = ma[static_cast<std::size_t>(j)] + 1.0;
          if (set_.order(c) >= 2) {  // D X R0 with R0 nonlinear: X_{a + e_j}, |a + e_j| < |m|
            const cd r0 = e_.reduced()(j, c);
            const Eigen::Index x = set_.raised(a, j);
            if (r0 != 0.0 && x >= 0 && x < S1_) {
              mu_x += (factor * r0) * X.w.col(x);
              mu_v += (factor * r0) * X.u.col(x);
            }
          }
          if (set_.order(a) >= 1) {  // D W0 S with W0 nonlinear: w0_{a + e_j}, S_c with |c| < |m|
            const cd s = X.R(j, c);
            const Eigen::Index x = set_.raised(a, j);
            if (s != 0.0 && x >= 0) {
              mu_x += (factor * s) * e_.displacement().col(x);
              mu_v += (factor * s) * e_.velocity().col(x);
            }
          }
        }
      }
      const ParametricForcing& forcing = forcings_[b];
      if (forcing.stiffness.rows() > 0) {
        // -K_p W0(p) e^{ik phi}: its p^m coefficient -K_p w0_m enters as the force K_p w0_m is subtracted.
        if (set_.order(i) >= 1) f += detail::multiply(forcing.stiffness, Eigen::VectorXcd(e_.displacement().col(i)));
        detail::second_order_right_hand_sides(eq, 0, nullptr, f, std::move(mu_x), mu_v, M_, op_, phi_);
      } else {
        detail::second_order_right_hand_sides(eq, power_[b](i), &forcing.shape, f, std::move(mu_x), mu_v, M_, op_, phi_);
      }
    }
  }

  void end_level(int k, const detail::LevelOutcome& result) override {
    result.report(set_, out_.worst_solves);
    if (composer_) {
      const auto t0 = Clock::now();
      for (const detail::Equation& eq : result.equations) {
        const auto b = static_cast<std::size_t>(eq.table);
        const ParametricResponse& X = responses_[b];
        composer_->add(x_index(b, eq.index), X.w.col(eq.index));
        if (eq.mirror >= 0) {
          x_splittings_(b, eq.mirror, split_);
          composer_->add_conjugate(x_index(b, eq.mirror), x_index(b, eq.index), X.w.col(eq.mirror), split_.pairs,
                                   split_.triples);
        }
      }
      nonlinearity_s_ += seconds_since(t0);
    }
    out_.statistics.max_backward_error = std::max(out_.statistics.max_backward_error, result.max_backward_error);
    out_.statistics.shifts += static_cast<long>(result.groups.size());
    const ShiftedSolverStats work = op_.stats().since(before_);
    if (progress_)
      progress_(fmt::format("eps-part order {}: {} forcings x {} multi-indices, {} shifts, {} factorisations, {} solves, "
                            "{:.2f} s on {} thread{}, backward error {:.1e}",
                            k, forcings_.size(), set_.of_order(k).size(), result.groups.size(), work.factorizations,
                            work.solves, seconds_since(t_order_), result.lanes, result.lanes == 1 ? "" : "s",
                            result.max_backward_error));
  }

 private:
  /// The composer's index of X index (b, i): after W0's S indices, one block of S1 per forcing.
  [[nodiscard]] Eigen::Index x_index(std::size_t b, Eigen::Index i) const {
    return set_.size() + static_cast<Eigen::Index>(b) * S1_ + i;
  }

  const MechanicalSsm& e_;
  const MultiIndexSet& set_;
  const std::vector<ParametricForcing>& forcings_;
  int order_;
  Eigen::Index S1_;
  std::vector<ParametricResponse>& responses_;
  const std::vector<Eigen::VectorXcd>& power_;
  const std::vector<std::vector<std::array<Eigen::Index, 2>>>& diff_;
  ForceComposer* composer_;
  XSplittings x_splittings_;
  const Eigen::SparseMatrix<double>& M_;
  const detail::ShiftedOperator& op_;
  const Eigen::MatrixXcd& phi_;
  ParametricPart& out_;
  double& nonlinearity_s_;
  const std::function<void(const std::string&)>& progress_;
  Splittings split_;
  Clock::time_point t_order_;
  ShiftedSolverStats before_;
};

}  // namespace

ParametricPart MechanicalSsmBuilder::parametric(const MechanicalSsm& e, const std::vector<ParametricForcing>& forcings,
                                                const Eigen::SparseMatrix<double>& Hx, const Eigen::SparseMatrix<double>& Hv,
                                                double omega, int order, double omega_reference) {
  const auto t_start = Clock::now();
  Impl& d = *impl_;
  const Eigen::Index n = d.sys.dof();
  const int dim = static_cast<int>(d.master.size());
  require(e.dof() == n && e.dimension() == dim && e.master_indices() == d.master, "parametric: autonomous SSM",
          "N = " + std::to_string(e.dof()) + ", d = " + std::to_string(e.dimension()),
          "the SSM this builder computed (N = " + std::to_string(n) + ", the same masters)");
  require(order >= 0 && order <= e.order() - 1, "parametric part order", order,
          "0.." + std::to_string(e.order() - 1) + " (the autonomous order - 1: its mixed terms reach W0 one order higher)");
  require(!forcings.empty(), "parametric part forcings", 0, "at least one forcing");
  Violations v;
  const Eigen::Index o = output_rows(Hx, Hv);
  v.require(Hx.rows() == 0 || (Hx.cols() == n && Hx.rows() == o), "parametric Hx", std::to_string(Hx.rows()) + " x " + std::to_string(Hx.cols()),
            "o x N = " + std::to_string(o) + " x " + std::to_string(n) + " or 0 x 0");
  v.require(Hv.rows() == 0 || (Hv.cols() == n && Hv.rows() == o), "parametric Hv", std::to_string(Hv.rows()) + " x " + std::to_string(Hv.cols()),
            "o x N = " + std::to_string(o) + " x " + std::to_string(n) + " or 0 x 0");
  bool periodic = false;
  for (std::size_t b = 0; b < forcings.size(); ++b) {
    const ParametricForcing& f = forcings[b];
    const std::string name = "parametric forcing " + std::to_string(b);
    if (f.stiffness.size() > 0) {
      v.require(f.stiffness.rows() == n && f.stiffness.cols() == n, name + " stiffness",
                std::to_string(f.stiffness.rows()) + " x " + std::to_string(f.stiffness.cols()), "N x N = " + std::to_string(n) + " x " + std::to_string(n));
      v.require(f.shape.size() == 0 && f.powers.empty(), name + " shape and powers", f.shape.size(), "none with a stiffness");
    } else {
      v.require(f.shape.size() == n && f.shape.allFinite(), name + " shape", f.shape.size(), "N = " + std::to_string(n) + " finite entries");
      v.require(f.powers.empty() || static_cast<Eigen::Index>(f.powers.size()) == o, name + " powers", f.powers.size(),
                "one exponent per output (" + std::to_string(o) + ") or none");
    }
    for (const int a : f.powers) v.require(a >= 0, name + " power", a, "an exponent >= 0");
    v.require(f.harmonic >= 0, name + " harmonic", f.harmonic, "k >= 0");
    v.require(std::isfinite(f.omega) && f.omega >= 0, name + " Omega", f.omega, "a frequency >= 0 rad/s (0: the call's)");
    periodic = periodic || (f.harmonic > 0 && !(f.omega > 0));
  }
  v.require(!periodic || (std::isfinite(omega) && omega > 0), "parametric Omega", omega, "a positive frequency (rad/s) for harmonics k > 0");
  v.throw_if_any("MechanicalSsmBuilder::parametric");
  const double ref = omega_reference > 0 ? omega_reference : omega;

  const MultiIndexSet& set = e.index_set();
  const Eigen::Index S = set.size(), S1 = MultiIndexSet::count(dim, order);
  ParametricPart out;
  out.omega = omega;
  out.order = order;
  out.columns = S1;
  out.responses.resize(forcings.size());
  for (auto& r : out.responses) {
    r.w = Eigen::MatrixXcd::Zero(n, S1);
    r.u = Eigen::MatrixXcd::Zero(n, S1);
    r.R = Eigen::MatrixXcd::Zero(dim, S1);
  }
  const auto diff = differences(set, S1);

  // The forcing series: y_m = Hx w_m + Hv u_m along the SSM, then y^alpha by truncated products.
  Eigen::MatrixXcd Y = Eigen::MatrixXcd::Zero(o, S1);
  if (Hx.rows() > 0) Y += detail::multiply(Hx, Eigen::MatrixXcd(e.displacement().leftCols(S1)));
  if (Hv.rows() > 0) Y += detail::multiply(Hv, Eigen::MatrixXcd(e.velocity().leftCols(S1)));
  std::vector<Eigen::VectorXcd> power(forcings.size());
  for (std::size_t b = 0; b < forcings.size(); ++b) {
    Eigen::VectorXcd s = Eigen::VectorXcd::Zero(S1);
    s(0) = 1.0;
    for (std::size_t r = 0; r < forcings[b].powers.size(); ++r)
      for (int k = 0; k < forcings[b].powers[r]; ++k) s = series_product(diff, s, Y.row(static_cast<Eigen::Index>(r)).transpose());
    power[b] = std::move(s);
  }

  // D f(W0) X: a composer over W0 (indices 0..S-1, replayed to this order) and one block of
  // X indices per forcing (S + b S1 + i).
  std::unique_ptr<ForceComposer> composer = d.sys.force ? d.sys.force->make_composer() : nullptr;
  const auto x_index = [&](std::size_t b, Eigen::Index i) { return S + static_cast<Eigen::Index>(b) * S1 + i; };
  Splittings split;
  double nonlinearity_s = 0;
  if (composer) {
    const auto t0 = Clock::now();
    Eigen::VectorXcd unused(n);
    for (Eigen::Index i = 1; i < S1; ++i) {
      if (set.order(i) >= 2) {
        splittings(set, i, split, true);
        composer->compose(i, split.pairs, split.triples, unused);
      }
      composer->add(i, e.displacement().col(i));
    }
    nonlinearity_s += seconds_since(t0);
  }
  // The splittings of X index (b, i): (W0 a, X c) both ways, and (W0 a1, W0 a2, X c) in every
  // position, with |a|, |a1|, |a2| >= 1.
  const auto x_splittings = [&](std::size_t b, Eigen::Index i, Splittings& s) {
    s.pairs.clear();
    s.triples.clear();
    for (const auto& [a, c] : diff[static_cast<std::size_t>(i)]) {
      if (set.order(a) == 0) continue;
      s.pairs.push_back({a, x_index(b, c)});
      s.pairs.push_back({x_index(b, c), a});
      for (const auto& [a1, a2] : diff[static_cast<std::size_t>(a)]) {
        if (set.order(a1) == 0 || set.order(a2) == 0) continue;
        s.triples.push_back({a1, a2, x_index(b, c)});
        s.triples.push_back({a1, x_index(b, c), a2});
        s.triples.push_back({x_index(b, c), a1, a2});
      }
    }
  };

  // A real forcing (k = 0) responds with conjugate coefficients at conjugate multi-indices:
  // X_{conj m} = conj(X_m), S_{j', conj m} = conj(S_{j, m}); only one of each pair is solved.
  // (shift floor 1: the shift 0 of a constant forcing at p^0)
  detail::RecursionSetup setup = d.recursion_setup(set, d.conjugate_map(set), omega, ref, 1.0);
  for (std::size_t b = 0; b < forcings.size(); ++b) {
    const int h = forcings[b].harmonic;
    ParametricResponse& X = out.responses[b];
    setup.tables.push_back({&X.w, &X.R, &X.u, h, h == 0 ? static_cast<int>(b) : -1, forcings[b].omega});
  }
  const ShiftedSolverStats before_all = d.op->stats();
  const auto nearby_before = d.cohomological->nearby_stats();
  ParametricOrders orders(e, forcings, order, S1, out.responses, power, diff, composer.get(), x_splittings, d.sys.M, *d.op,
                          d.phi, out, nonlinearity_s, d.options.progress);
  // Its shifts come in near families (within one call and across Omega): nearby solves on, their
  // anchors' factors kept for the next call (release_factors drops them).
  struct NearbyScope {
    detail::SparseCohomologicalSolver& s;
    ~NearbyScope() { s.set_nearby(false); }
  } scope{*d.cohomological};
  d.cohomological->set_nearby(true);
  detail::solve_order_by_order(setup, orders, *d.cohomological);
  const ShiftedSolverStats work = d.op->stats().since(before_all);
  const auto nearby = d.cohomological->nearby_stats();
  out.statistics = detail::part_statistics(work, static_cast<long>(forcings.size()), nonlinearity_s, t_start);
  out.statistics.nearby_solves = nearby.solves - nearby_before.solves;
  out.statistics.nearby_iterations = nearby.iterations - nearby_before.iterations;
  out.statistics.nearby_fallbacks = nearby.fallbacks - nearby_before.fallbacks;
  detail::keep_worst(out.worst_solves);
  return out;
}

ParametricPartStatistics& ParametricPartStatistics::add(const ParametricPartStatistics& o) {
  responses += o.responses;
  shifts += o.shifts;
  factorizations += o.factorizations;
  solves += o.solves;
  rhs_columns += o.rhs_columns;
  max_backward_error = std::max(max_backward_error, o.max_backward_error);
  seconds += o.seconds;
  nonlinearity_seconds += o.nonlinearity_seconds;
  factor_seconds += o.factor_seconds;
  solve_seconds += o.solve_seconds;
  nearby_solves += o.nearby_solves;
  nearby_iterations += o.nearby_iterations;
  nearby_fallbacks += o.nearby_fallbacks;
  return *this;
}

ForcedExpansion MechanicalSsmBuilder::forced(const MechanicalSsm& e, const PeriodicLoad& load, double omega, int order,
                                             double omega_reference) {
  require(std::isfinite(omega) && omega > 0, "forcing frequency Omega", omega, "a positive frequency (rad/s)");
  ForcedExpansions all = forced(e, load, std::span<const double>(&omega, 1), order, omega_reference > 0 ? omega_reference : omega);
  ForcedExpansion out = std::move(all.at.front());
  out.statistics = all.statistics;
  out.worst_solves = std::move(all.worst_solves);
  return out;
}

ForcedExpansions MechanicalSsmBuilder::forced(const MechanicalSsm& e, const PeriodicLoad& load, std::span<const double> omegas,
                                              int order, double omega_reference) {
  const Eigen::Index n = impl_->sys.dof();
  load.validate(n);
  require(!omegas.empty(), "forcing frequencies", 0, "at least one Omega");
  for (const double omega : omegas)
    require(std::isfinite(omega) && omega > 0, "forcing frequency Omega", omega, "a positive frequency (rad/s)");
  require(std::isfinite(omega_reference) && omega_reference > 0, "forcing reference frequency Omega_ref", omega_reference,
          "a positive frequency (rad/s): where the kept sets are decided, the same at every Omega");
  // One recursion for all frequencies only where it pays: with nearby solves, whose anchors then serve the
  // other frequencies' shifts. Without them it would only hold every frequency's coefficients at once.
  if (omegas.size() > 1 && !nearby_shifts()) {
    ForcedExpansions all;
    for (const double& omega : omegas) {
      ForcedExpansions one = forced(e, load, std::span<const double>(&omega, 1), order, omega_reference);
      all.statistics.add(one.statistics);
      all.worst_solves.insert(all.worst_solves.end(), one.worst_solves.begin(), one.worst_solves.end());
      all.at.push_back(std::move(one.at.front()));
    }
    detail::keep_worst(all.worst_solves);
    return all;
  }
  // c_k = a_k + i b_k: the response to c_k e^{ik phi} is X(a_k) + i X(b_k), both real forcings of
  // parametric(); an imaginary part that is zero (a cosine load) is not solved for.
  // Per Omega, per harmonic: the forcings of a_k and b_k (-1: none).
  std::vector<ParametricForcing> forcings;
  std::vector<std::vector<std::array<int, 2>>> parts(omegas.size());
  for (std::size_t w = 0; w < omegas.size(); ++w)
    for (std::size_t h = 0; h < load.harmonics.size(); ++h) {
      const Eigen::VectorXcd c = load.coefficients.col(static_cast<Eigen::Index>(h));
      std::array<int, 2> at{-1, -1};
      at[0] = static_cast<int>(forcings.size());
      forcings.push_back({c.real(), {}, load.harmonics[h], {}, omegas[w]});
      if (c.imag().cwiseAbs().maxCoeff() > 0) {
        at[1] = static_cast<int>(forcings.size());
        forcings.push_back({c.imag(), {}, load.harmonics[h], {}, omegas[w]});
      }
      parts[w].push_back(at);
    }
  ParametricPart part = parametric(e, forcings, {}, {}, omegas.front(), order, omega_reference);
  ForcedExpansions all;
  for (std::size_t w = 0; w < omegas.size(); ++w) {
    ForcedExpansion out;
    out.omega = omegas[w];
    out.eps = load.eps;
    out.order = order;
    out.columns = part.columns;
    out.harmonics = load.harmonics;
    for (const auto& [re, im] : parts[w]) {
      ParametricResponse r = std::move(part.responses[static_cast<std::size_t>(re)]);
      if (im >= 0) {
        ParametricResponse& b = part.responses[static_cast<std::size_t>(im)];
        r.w += cd(0, 1) * b.w;
        r.u += cd(0, 1) * b.u;
        r.R += cd(0, 1) * b.R;
        b = {};  // its memory back before the next Omega's
      }
      out.responses.push_back(std::move(r));
    }
    all.at.push_back(std::move(out));
  }
  all.statistics = part.statistics;
  all.worst_solves = std::move(part.worst_solves);
  return all;
}

}  // namespace ssmkit::ssm
