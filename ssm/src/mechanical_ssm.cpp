// The large-scale SSM recursion (mechanical_ssm.hpp): order by order, each order's
// representatives (one multi-index of each conjugate pair) get their right-hand sides from lower
// orders (force composition, mixed DW R terms), are grouped by shift and kept set, and solved by
// one bordered block solve per group through the shared ShiftedSolver.
#include <ssmkit/ssm/mechanical_ssm.hpp>

#include <ssmkit/core/blas.hpp>
#include <ssmkit/core/error.hpp>
#include <ssmkit/core/mechanical_operator.hpp>
#include <ssmkit/core/splittings.hpp>

#include "mechanical_ssm_impl.hpp"
#include "resonance_scan.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <tuple>
#include <atomic>
#include <cmath>
#include <limits>
#include <map>
#include <numeric>
#include <optional>
#include <sstream>
#include <thread>

namespace ssmkit::ssm {

using detail::cd;
using detail::kMb;

namespace {
void check_strain_form(const MechanicalSystem& system, const StrainForm& sf) {
  ssmkit::check_strain_form(system.M, system.C, system.K, sf, "MechanicalSsmOptions.strain");
}

/// The autonomous SSM as levels of the order recursion: orders 2..P, one table (w, u, R); the
/// right-hand sides from the force composition [f∘W]_m and the mixed [DW R]_m terms of lower
/// orders; after each order its coefficients join the composition and its statistics are kept.
/// The evaluations a black-box force has made so far, -1 for a force that does not count them.
long force_calls(const NonlinearForce* force) {
  if (!force) return -1;
  return force->evaluation_count().value_or(-1);
}

class AutonomousOrders final : public detail::RecursionProblem {
 public:
  struct Tables {
    const Eigen::MatrixXcd &w, &u, &R;
  };
  AutonomousOrders(const MultiIndexSet& set, int order, Tables tables, const std::vector<Splittings>& split,
                   ForceComposer* composer, const NonlinearForce* force, const Eigen::SparseMatrix<double>& M,
                   const detail::ShiftedOperator& op, const Eigen::MatrixXcd& phi, double coefficients_mb,
                   std::vector<OrderStatistics>& stats, std::vector<ShiftReport>& worst,
                   const std::function<void(const std::string&)>& progress)
      : set_(set), order_(order), t_(tables), split_(split), composer_(composer), force_(force), M_(M), op_(op), phi_(phi),
        coefficients_mb_(coefficients_mb), stats_(stats), worst_(worst), progress_(progress) {}

  [[nodiscard]] int levels() const override { return order_ - 1; }
  [[nodiscard]] std::vector<Eigen::Index> level(int l) const override {
    const auto range = set_.of_order(l + 2);
    return {range.begin(), range.end()};
  }
  void tables_of(Eigen::Index /*i*/, std::vector<int>& tables) const override { tables.assign(1, 0); }
  [[nodiscard]] double held_mb() const override { return coefficients_mb_; }
  [[nodiscard]] std::string describe(const detail::Equation& e) const override {
    return "SSM order " + std::to_string(set_.order(e.index)) + ", m = " + detail::multi_index_text(set_.exponents(e.index));
  }

  void begin_level(int l) override {
    t_order_ = Clock::now();
    before_ = op_.stats();
    calls_before_ = force_calls(force_);
    st_ = OrderStatistics{};
    st_.order = l + 2;
  }

  void assemble(std::span<detail::Equation> equations) override {
    const int dim = static_cast<int>(phi_.cols());
    for (detail::Equation& eq : equations) {
      const Eigen::Index i = eq.index;
      const Splittings& s = split_[static_cast<std::size_t>(i)];
      // Force composition [f∘W]_m.
      Eigen::VectorXcd f = Eigen::VectorXcd::Zero(phi_.rows());
      if (composer_) {
        const auto t0 = Clock::now();
        composer_->compose(i, s.pairs, s.triples, f);
        st_.nonlinearity_seconds += seconds_since(t0);
      }
      // Mixed [DW R]_m terms: a = a' + e_j with |a| >= 2, R_b with |b| >= 2, a' + b = m.
      Eigen::VectorXcd mu_x = Eigen::VectorXcd::Zero(phi_.rows()), mu_v = Eigen::VectorXcd::Zero(phi_.rows());
      for (const auto& [ap, b] : s.pairs) {
        if (b <= dim) continue;  // R of order 1 belongs to the L W_m term
        for (int j = 0; j < dim; ++j) {
          const cd rb = t_.R(j, b);
          if (rb == 0.0) continue;
          const Eigen::Index a = set_.raised(ap, j);
          if (a < 0) continue;
          const double factor = set_.exponents(ap)[static_cast<std::size_t>(j)] + 1.0;
          mu_x += (factor * rb) * t_.w.col(a);
          mu_v += (factor * rb) * t_.u.col(a);
        }
      }
      detail::second_order_right_hand_sides(eq, 0, nullptr, f, std::move(mu_x), mu_v, M_, op_, phi_);
    }
  }

  void end_level(int /*l*/, const detail::LevelOutcome& out) override {
    OrderStatistics& st = st_;
    const int k = st.order;
    st.coefficients = static_cast<long>(set_.of_order(k).size());
    st.solved = static_cast<long>(out.equations.size());
    st.shifts = static_cast<long>(out.groups.size());
    st.threads = out.lanes;
    st.max_backward_error = out.max_backward_error;
    st.refinement_steps = out.max_steps;
    out.report(set_, worst_);
    // The new coefficients join the composition of later orders.
    if (composer_) {
      const auto t0 = Clock::now();
      for (const detail::Equation& eq : out.equations) {
        composer_->add(eq.index, t_.w.col(eq.index));
        if (eq.mirror >= 0) {
          const Splittings& s = split_[static_cast<std::size_t>(eq.mirror)];
          composer_->add_conjugate(eq.mirror, eq.index, t_.w.col(eq.mirror), s.pairs, s.triples);
        }
      }
      st.nonlinearity_seconds += seconds_since(t0);
    }
    if (calls_before_ >= 0) st.force_calls = force_calls(force_) - calls_before_;
    const ShiftedSolverStats work = op_.stats().since(before_);
    st.factorizations = work.factorizations;
    st.solves = work.solves;
    st.rhs_columns = work.rhs_columns;
    st.factor_seconds = work.factor_seconds;
    st.solve_seconds = work.solve_seconds;
    st.seconds = seconds_since(t_order_);
    st.memory_mb = (static_cast<double>(set_.up_to_order(k).size()) * 2.0 * static_cast<double>(phi_.rows()) * sizeof(cd) +
                    (composer_ ? static_cast<double>(composer_->bytes()) : 0.0)) / kMb;
    if (progress_)
      progress_(fmt::format("order {}: {} coefficients ({} solved), {} shifts, {} factorisations, {} solves, {:.2f} s on {} "
                            "thread{} (work: factor {:.2f} s, solve {:.2f} s, nonlinearity {:.2f} s; {:.2f}x the serial "
                            "factor+solve limit), backward error {:.1e}, {:.0f} MB{}",
                            k, st.coefficients, st.solved, st.shifts, st.factorizations, st.solves, st.seconds, st.threads,
                            st.threads == 1 ? "" : "s", st.factor_seconds, st.solve_seconds, st.nonlinearity_seconds,
                            st.overhead_ratio(), st.max_backward_error, st.memory_mb,
                            st.force_calls >= 0 ? fmt::format(", {} force calls", st.force_calls) : std::string()));
    stats_.push_back(st);
  }

 private:
  const MultiIndexSet& set_;
  int order_;
  Tables t_;
  const std::vector<Splittings>& split_;
  ForceComposer* composer_;
  const NonlinearForce* force_;
  const Eigen::SparseMatrix<double>& M_;
  const detail::ShiftedOperator& op_;
  const Eigen::MatrixXcd& phi_;
  double coefficients_mb_;
  std::vector<OrderStatistics>& stats_;
  std::vector<ShiftReport>& worst_;
  const std::function<void(const std::string&)>& progress_;
  Clock::time_point t_order_;
  ShiftedSolverStats before_;
  long calls_before_ = -1;
  OrderStatistics st_;
};
}  // namespace

void MechanicalSsmOptions::validate() const {
  Violations v;
  v.require(order >= 1 && order <= 25, "MechanicalSsmOptions.order", order, "a Taylor order in 1..25");
  v.require(std::isfinite(normal_form_tolerance) && normal_form_tolerance >= 0 && normal_form_tolerance < 1,
            "MechanicalSsmOptions.normal_form_tolerance", normal_form_tolerance, "a relative distance in [0, 1)");
  v.require(std::isfinite(memory_budget_mb) && memory_budget_mb > 0, "MechanicalSsmOptions.memory_budget_mb",
            memory_budget_mb, "a positive number of MB");
  v.require(solve_tolerance > 0 && solve_tolerance < 1, "MechanicalSsmOptions.solve_tolerance", solve_tolerance, "in (0, 1)");
  v.require(refinement_steps >= 0 && refinement_steps <= 10, "MechanicalSsmOptions.refinement_steps", refinement_steps,
            "0..10");
  v.require(threads >= 0 && threads <= 256, "MechanicalSsmOptions.threads", threads, "0 (the hardware's threads) .. 256");
  v.require(nearby_shift_iterations >= 0 && nearby_shift_iterations <= 500, "MechanicalSsmOptions.nearby_shift_iterations",
            nearby_shift_iterations, "0 (factorise every shift) .. 500");
  v.require(nearby_shift_min_size >= 0, "MechanicalSsmOptions.nearby_shift_min_size", nearby_shift_min_size, ">= 0 DOF");
  v.require(nearby_radius > 0 && nearby_radius < 1, "MechanicalSsmOptions.nearby_radius", nearby_radius, "in (0, 1)");
  v.require(nearby_held_factors >= 1 && nearby_held_factors <= 64, "MechanicalSsmOptions.nearby_held_factors", nearby_held_factors,
            "1..64 factors a lane");
  v.require(std::isfinite(strain.alpha), "MechanicalSsmOptions.strain.alpha", strain.alpha, "a finite Rayleigh coefficient");
  v.require(std::isfinite(strain.beta), "MechanicalSsmOptions.strain.beta", strain.beta, "a finite Rayleigh coefficient");
  v.throw_if_any("MechanicalSsmOptions");
  resonance.validate();
  solver.validate();
}

double OrderStatistics::overhead_ratio() const {
  const double limit = factor_seconds + solve_seconds;
  return limit > 0 ? seconds / limit : 0;
}

PeriodicLoad PeriodicLoad::cosine(const Eigen::VectorXd& shape, double eps, int harmonic) {
  PeriodicLoad load;
  load.harmonics = {harmonic};
  load.coefficients = (harmonic == 0 ? 1.0 : 0.5) * shape.cast<cd>();
  load.eps = eps;
  return load;
}

void PeriodicLoad::add_at(double omega, double t, Eigen::Ref<Eigen::VectorXd> g) const {
  for (std::size_t h = 0; h < harmonics.size(); ++h) {
    const int k = harmonics[h];
    g += eps * (k == 0 ? 1.0 : 2.0) * (coefficients.col(static_cast<Eigen::Index>(h)) * std::polar(1.0, k * omega * t)).real();
  }
}

void PeriodicLoad::validate(Eigen::Index n) const {
  Violations v;
  v.require(!harmonics.empty(), "PeriodicLoad.harmonics", "none", "at least one harmonic");
  v.require(coefficients.rows() == n && coefficients.cols() == static_cast<Eigen::Index>(harmonics.size()),
            "PeriodicLoad.coefficients", std::to_string(coefficients.rows()) + "x" + std::to_string(coefficients.cols()),
            "N x harmonics = " + std::to_string(n) + "x" + std::to_string(harmonics.size()));
  for (std::size_t i = 0; i < harmonics.size(); ++i) {
    v.require(harmonics[i] >= 0, "PeriodicLoad.harmonics", harmonics[i], "k >= 0");
    for (std::size_t j = 0; j < i; ++j) v.require(harmonics[i] != harmonics[j], "PeriodicLoad.harmonics", harmonics[i], "distinct");
  }
  v.require(std::isfinite(eps), "PeriodicLoad.eps", eps, "finite");
  v.require(coefficients.allFinite(), "PeriodicLoad.coefficients", "non-finite", "finite entries");
  v.throw_if_any("PeriodicLoad");
}

// ---------------------------------------------------------------------------------------------
// Resonances

std::string MechanicalResonanceReport::summary() const {
  std::ostringstream s;
  s << outer.summary();
  if (!inner.empty()) {
    s << "\ninner near-resonances (kept in the reduced dynamics):";
    for (const auto& i : inner) s << "\n  " << i.describe();
  }
  if (!complete)
    s << "\nthe computed spectrum covers " << covered_frequency << " rad/s of the " << needed_frequency
      << " rad/s the order reaches: the outer check is incomplete";
  return s.str();
}

MechanicalResonanceReport check_mechanical_resonance(const MechanicalSpectrum& spectrum, const std::vector<int>& master,
                                                     int order, const ResonanceOptions& options) {
  options.validate();
  require(order >= 1, "check_mechanical_resonance order", order, "at least 1");
  MechanicalResonanceReport r;
  r.outer.order = order;
  r.outer.min_relative_distance = std::numeric_limits<double>::infinity();
  const int d = static_cast<int>(master.size());
  std::vector<bool> is_master(static_cast<std::size_t>(spectrum.eigenvalues.size()), false);
  double fastest = 0;
  for (int j : master) {
    is_master[static_cast<std::size_t>(j)] = true;
    fastest = std::max(fastest, std::abs(spectrum.eigenvalues(j)));  // |Lambda_m| <= order max_j |lambda_j|
  }
  r.needed_frequency = order * fastest;
  r.covered_frequency = spectrum.covered_frequency;
  r.complete = r.covered_frequency >= r.needed_frequency * (1 + options.near_resonance_tolerance);
  Eigen::VectorXcd master_lambda(d);
  for (int j = 0; j < d; ++j) master_lambda(j) = spectrum.eigenvalues(master[static_cast<std::size_t>(j)]);
  std::vector<int> every(static_cast<std::size_t>(spectrum.eigenvalues.size()));
  std::iota(every.begin(), every.end(), 0);
  detail::scan_resonances(master_lambda, order, 0, 0, spectrum.eigenvalues, every,
                          [&](const std::vector<int>& m, int, int, cd L, int l, cd target, double dist) {
                            if (is_master[static_cast<std::size_t>(l)]) {
                              if (dist <= options.near_resonance_tolerance) r.inner.push_back({m, 0, l, L, target, dist, false, false});
                              return;
                            }
                            r.outer.min_relative_distance = std::min(r.outer.min_relative_distance, dist);
                            if (dist <= options.near_resonance_tolerance)
                              r.outer.items.push_back({m, 0, l, L, target, dist, dist <= options.resonance_tolerance, false});
                          });
  return r;
}

// ---------------------------------------------------------------------------------------------
// Evaluation of a computed SSM

Eigen::VectorXcd MechanicalSsm::monomials(const Eigen::VectorXcd& p, int max_order) const {
  require(p.size() == d_, "MechanicalSsm p.size", p.size(), "the SSM dimension " + std::to_string(d_));
  const int top = max_order <= 0 ? order_ : std::min(max_order, order_);
  Eigen::VectorXcd mono = Eigen::VectorXcd::Zero(set_.size());
  mono(0) = 1.0;
  for (Eigen::Index i = 1; i < set_.size(); ++i) {
    if (set_.order(i) > top) break;
    const auto [parent, j] = set_.parent(i);
    mono(i) = mono(parent) * p(j);
  }
  return mono;
}

Eigen::VectorXcd MechanicalSsm::displacement_at(const Eigen::VectorXcd& p, int max_order) const { return w_ * monomials(p, max_order); }
Eigen::VectorXcd MechanicalSsm::velocity_at(const Eigen::VectorXcd& p, int max_order) const { return u_ * monomials(p, max_order); }
Eigen::VectorXcd MechanicalSsm::reduced_at(const Eigen::VectorXcd& p, int max_order) const { return R_ * monomials(p, max_order); }

double MechanicalSsm::invariance_residual(const MechanicalSystem& system, ShiftedSolver& solver, const Eigen::VectorXcd& p,
                                          int max_order) const {
  require(system.dof() == n_, "invariance_residual system.dof", system.dof(), "the SSM's N = " + std::to_string(n_));
  require(solver.size() == n_, "invariance_residual solver size", solver.size(), "the SSM's N = " + std::to_string(n_));
  return residual_with(system, p, max_order, MechanicalOperator(system.M, system.C, system.K), solver);  // the solver's K: assembled
}

double MechanicalSsm::invariance_residual(MechanicalSsmBuilder& builder, const Eigen::VectorXcd& p, int max_order) const {
  const MechanicalSystem& system = builder.system();
  require(system.dof() == n_, "invariance_residual builder's system.dof", system.dof(), "the SSM's N = " + std::to_string(n_));
  return residual_with(system, p, max_order, builder.mechanical_operator(), builder.solver());
}

double MechanicalSsm::residual_with(const MechanicalSystem& system, const Eigen::VectorXcd& p, int max_order,
                                    const MechanicalOperator& linear, ShiftedSolver& solver) const {
  const Eigen::VectorXcd mono = monomials(p, max_order);
  const Eigen::VectorXcd R = R_ * mono;
  // d/dt p^m = sum_j m_j p^{m - e_j} R_j(p).
  Eigen::VectorXcd rate = Eigen::VectorXcd::Zero(set_.size());
  for (Eigen::Index i = 1; i < set_.size(); ++i) {
    if (mono(i) == 0.0 && set_.order(i) > 1) continue;
    const auto m = set_.exponents(i);
    for (int j = 0; j < d_; ++j) {
      if (m[static_cast<std::size_t>(j)] == 0) continue;
      rate(i) += static_cast<double>(m[static_cast<std::size_t>(j)]) * mono(set_.lowered(i, j)) * R(j);
    }
  }
  const Eigen::VectorXd x = (w_ * mono).real(), v = (u_ * mono).real();
  const Eigen::VectorXd xdot = (w_ * rate).real(), vdot = (u_ * rate).real();
  Eigen::VectorXd f = Eigen::VectorXd::Zero(n_);
  if (system.force) system.force->evaluate(x, f);
  const Eigen::VectorXd static_error = linear.static_solve(solver, Eigen::VectorXd(linear.inertia_damping_stiffness(x, v, vdot) + f));
  const double r1 = static_error.norm() / std::max(1e-300, x.norm());
  const double r2 = (xdot - v).norm() / std::max(1e-300, v.norm());
  return std::max(r1, r2);
}

// ---------------------------------------------------------------------------------------------
// The builder

MechanicalSsmBuilder::MechanicalSsmBuilder(const MechanicalSystem& system, const MechanicalSpectrum& spectrum,
                                           std::vector<int> master, MechanicalSsmOptions options)
    : impl_(std::make_unique<Impl>(system, spectrum, std::move(master), std::move(options))) {
  Impl& d = *impl_;
  d.options.validate();
  system.validate();
  const Eigen::Index n = system.dof();
  require(spectrum.dof() == n, "MechanicalSsmBuilder spectrum", spectrum.dof(), "a spectrum of this system (N = " + std::to_string(n) + ")");
  require(!d.master.empty() && d.master.size() <= 16, "master eigenvalues", d.master.size(), "1..16 of them");
  std::sort(d.master.begin(), d.master.end());
  const int dim = static_cast<int>(d.master.size());
  d.lambda.resize(dim);
  d.phi.resize(n, dim);
  for (int j = 0; j < dim; ++j) {
    const int e = d.master[static_cast<std::size_t>(j)];
    require(e >= 0 && e < spectrum.eigenvalues.size(), "master eigenvalue index", e,
            "0.." + std::to_string(spectrum.eigenvalues.size() - 1));
    require(j == 0 || e != d.master[static_cast<std::size_t>(j) - 1], "master eigenvalue index", e, "each index once");
    d.lambda(j) = spectrum.eigenvalues(e);
    d.phi.col(j) = spectrum.vectors.col(e);
    require(d.lambda(j).real() < 0, "master eigenvalue " + std::to_string(e), d.lambda(j),
            "a decaying mode (Re lambda < 0): the SSM needs a stable, damped master subspace");
  }
  // Conjugate coordinates: a complex eigenvalue's partner must be in the set.
  d.conj.assign(static_cast<std::size_t>(dim), -1);
  for (int j = 0; j < dim; ++j) {
    if (d.lambda(j).imag() == 0) {
      d.conj[static_cast<std::size_t>(j)] = j;
      continue;
    }
    for (int i = 0; i < dim; ++i)
      if (i != j && std::abs(d.lambda(i) - std::conj(d.lambda(j))) <= 1e-12 * std::abs(d.lambda(j)))
        d.conj[static_cast<std::size_t>(j)] = i;
    require(d.conj[static_cast<std::size_t>(j)] >= 0, "master eigenvalue " + std::to_string(d.master[static_cast<std::size_t>(j)]),
            d.lambda(j), "its complex conjugate in the master set too (a pair is split)");
  }
  if (system.force) require(system.force->dof() == n, "system.force dof", system.force->dof(), "N = " + std::to_string(n));
  d.C = system.C.rows() == 0 ? Eigen::SparseMatrix<double>(n, n) : system.C;
  ShiftedSolverOptions so = d.options.solver;
  so.memory_budget_mb = std::min(so.memory_budget_mb, d.options.memory_budget_mb);
  // The lanes factorise side by side, MUMPS's calls take turns: with L lanes MUMPS must be L
  // times faster than UMFPACK to pay, the probe's charge (auto_concurrency). It never was at
  // 10^4-10^5 DOF (0.58-1.0x UMFPACK's time), and the probe costs a factorisation and MUMPS's
  // analysis: the 101,406-DOF plate's 2-D SSM to O(7) on 2 threads took 18.4 s with it (UMFPACK
  // kept) against 15.0 s without (bench_ssm_large --case plate2d --backend auto|umfpack). So on
  // several lanes automatic is UMFPACK without a probe; on one lane the probe decides.
  const int lanes = d.planned_lanes(1 << 20);
  so.auto_concurrency = std::max(so.auto_concurrency, lanes);
  if (lanes > 1 && so.backend == FactorizationBackend::automatic) so.auto_probe_min_size = std::numeric_limits<Eigen::Index>::max();
  if (d.options.strain.enabled()) check_strain_form(system, d.options.strain);
  cd slowest = d.lambda(0);
  for (int j = 1; j < dim; ++j)
    if (std::abs(d.lambda(j)) < std::abs(slowest)) slowest = d.lambda(j);
  d.op.emplace(system.K, d.C, system.M, d.options.strain, slowest, so);  // d.options and d.C outlive d.op
  d.bordered.emplace(system.M, *d.op, d.lambda, d.phi, d.options.solve_tolerance, d.options.refinement_steps);
  d.cohomological.emplace(*d.op, *d.bordered, d.options, d.lambda, spectrum.eigenvalues, spectrum.covered_frequency);
}

MechanicalSsmBuilder::~MechanicalSsmBuilder() = default;
MechanicalSsmBuilder::MechanicalSsmBuilder(MechanicalSsmBuilder&&) noexcept = default;
MechanicalSsmBuilder& MechanicalSsmBuilder::operator=(MechanicalSsmBuilder&&) noexcept = default;

ShiftedSolverStats MechanicalSsmBuilder::solver_stats() const { return impl_->op->stats(); }
std::vector<ShiftAccuracy> MechanicalSsmBuilder::shift_records() const { return impl_->op->records(); }
void MechanicalSsmBuilder::release_factors() { impl_->cohomological->release_nearby(); }
double MechanicalSsmBuilder::factorisation_seconds(std::complex<double> s) const { return impl_->op->factorisation_seconds(s); }
ShiftedSolver& MechanicalSsmBuilder::solver() { return impl_->op->solver(); }
bool MechanicalSsmBuilder::strain_form() const { return impl_->op->strain_form(); }
const MechanicalSystem& MechanicalSsmBuilder::system() const { return impl_->sys; }
bool MechanicalSsmBuilder::nearby_shifts() const {
  return impl_->options.nearby_shift_iterations > 0 && impl_->sys.dof() >= impl_->options.nearby_shift_min_size;
}

const MechanicalOperator& MechanicalSsmBuilder::mechanical_operator() const { return impl_->op->mechanical(); }

MechanicalResonanceReport MechanicalSsmBuilder::resonance_report() const {
  return check_mechanical_resonance(impl_->spectrum, impl_->master, impl_->options.order, impl_->options.resonance);
}

double MechanicalSsmBuilder::estimated_memory_mb() const {
  const Impl& d = *impl_;
  return d.bytes_of(MultiIndexSet(static_cast<int>(d.master.size()), d.options.order)) / kMb;
}

SsmMemoryEstimate MechanicalSsmBuilder::memory_estimate(std::complex<double> shift) const {
  const Impl& d = *impl_;
  SsmMemoryEstimate e;
  e.coefficients_mb = estimated_memory_mb();
  std::tie(e.factor_mb, e.factorization_peak_mb) = d.op->factor_megabytes(shift);
  // The most distinct shifts an order can have: its multi-indices (conjugates share a factor,
  // so half of them, rounded up, bound the groups of an order that has complex pairs).
  const int dim = static_cast<int>(d.master.size());
  long widest = 1;
  for (int k = 2; k <= d.options.order; ++k) widest = std::max<long>(widest, MultiIndexSet::count(dim, k) - MultiIndexSet::count(dim, k - 1));
  // Right-hand sides, block solves and results of the widest order: twice its coefficients'
  // w_m, u_m (the composer's data of every index, this order's included, are in coefficients_mb).
  const double vectors = 2.0 * static_cast<double>(d.sys.dof()) * sizeof(cd);
  e.workspace_mb = 2.0 * static_cast<double>(widest) * vectors / kMb;
  e.lanes = d.planned_lanes(static_cast<int>(std::min<long>((widest + 1) / 2, 1 << 20)));
  return e;
}

MechanicalSsm MechanicalSsmBuilder::compute() {
  Impl& d = *impl_;
  const auto& opt = d.options;
  const Eigen::Index n = d.sys.dof();
  const int dim = static_cast<int>(d.master.size()), P = opt.order;

  // 1. Resonances first: an outer violation stops here, before any factorisation.
  MechanicalResonanceReport report = resonance_report();
  if (!report.complete)
    d.progress(fmt::format("warning: the computed spectrum reaches {:.6g} rad/s, the order reaches {:.6g} rad/s: "
                           "outer resonances above are not checked (compute more modes)",
                           report.covered_frequency, report.needed_frequency));
  if (report.outer.resonant()) {
    std::string msg = fmt::format("outer resonance up to order {}:", P);
    for (const auto& i : report.outer.items)
      if (i.violation) msg += fmt::format(" {};", i.describe());
    throw Error(msg + " add the resonant mode to the master set, lower the order, or accept it by lowering "
                      "resonance.resonance_tolerance");
  }
  for (const auto& i : report.outer.items)
    d.progress("near outer resonance (solved, check accuracy): " + i.describe());

  // 2. Memory: coefficients and composer data to order P, against the budget, before starting.
  const double estimate = estimated_memory_mb();
  if (estimate > opt.memory_budget_mb)
    throw Error("MechanicalSsmOptions.order", std::to_string(P),
                fmt::format("an order whose coefficients fit the memory budget: order {} needs about {:.0f} MB "
                            "(N = {}, {} multi-indices, at most {:.0f} B each), budget {:.0f} MB; lower the order or raise memory_budget_mb",
                            P, estimate, n, MultiIndexSet::count(dim, P), d.bytes_per_index(), opt.memory_budget_mb));

  MechanicalSsm e;
  e.n_ = n;
  e.d_ = dim;
  e.order_ = P;
  e.style_ = opt.style;
  e.set_ = MultiIndexSet(dim, P);
  e.lambda_ = d.lambda;
  e.phi_ = d.phi;
  e.master_ = d.master;
  e.conj_ = d.conj;
  e.resonance_ = report.outer;
  // Spectral quotient from the fastest-decay bound.
  double slowest = -std::numeric_limits<double>::infinity();
  for (int j = 0; j < dim; ++j) slowest = std::max(slowest, d.lambda(j).real());
  if (std::isfinite(d.spectrum.fastest_decay_bound) && slowest < 0) {
    e.quotient_ratio_ = d.spectrum.fastest_decay_bound / slowest;
    e.spectral_quotient_ = static_cast<int>(std::min(1e9, std::floor(e.quotient_ratio_)));
  }
  const MultiIndexSet& set = e.set_;
  const Eigen::Index S = set.size();
  e.w_ = Eigen::MatrixXcd::Zero(n, S);
  e.u_ = Eigen::MatrixXcd::Zero(n, S);
  e.R_ = Eigen::MatrixXcd::Zero(dim, S);

  const std::vector<Eigen::Index> cmap = d.conjugate_map(set);

  // Splittings of every multi-index: ordered pairs (a, b), a + b = m, and triples, non-constant.
  std::vector<Splittings> split(static_cast<std::size_t>(S));
  for (Eigen::Index m = 0; m < S; ++m) splittings(set, m, split[static_cast<std::size_t>(m)], d.sys.force != nullptr);

  const long calls_before = force_calls(d.sys.force.get());
  std::unique_ptr<ForceComposer> composer = d.sys.force ? d.sys.force->make_composer() : nullptr;
  // The linear part: w_{e_j} = phi_j, u = lambda_j phi_j, R_{e_j} = lambda_j e_j.
  for (int j = 0; j < dim; ++j) {
    const Eigen::Index i = 1 + j;
    e.w_.col(i) = d.phi.col(j);
    e.u_.col(i) = d.lambda(j) * d.phi.col(j);
    e.R_(j, i) = d.lambda(j);
    if (composer) composer->add(i, e.w_.col(i));
  }
  {
    OrderStatistics first;
    first.order = 1;
    first.coefficients = dim;
    if (calls_before >= 0) first.force_calls = force_calls(d.sys.force.get()) - calls_before;
    first.memory_mb = (dim * 2.0 * static_cast<double>(n) * sizeof(cd) + (composer ? static_cast<double>(composer->bytes()) : 0.0)) / kMb;
    e.stats_.push_back(first);
  }

  detail::RecursionSetup setup = d.recursion_setup(set, cmap, 0, 0, 0);
  setup.tables.push_back({&e.w_, &e.R_, &e.u_, 0, 0});
  AutonomousOrders orders(set, P, {e.w_, e.u_, e.R_}, split, composer.get(), d.sys.force.get(), d.sys.M, *d.op, d.phi, estimate, e.stats_,
                          e.worst_, d.options.progress);
  detail::solve_order_by_order(setup, orders, *d.cohomological);
  detail::keep_worst(e.worst_);  // only the worst few solves for the report
  return e;
}

ForcedPart MechanicalSsmBuilder::forced(const PeriodicLoad& load, double omega, double omega_reference) {
  Impl& d = *impl_;
  const Eigen::Index n = d.sys.dof();
  load.validate(n);
  require(std::isfinite(omega) && omega > 0, "forcing frequency Omega", omega, "a positive frequency (rad/s)");
  const double ref = omega_reference > 0 ? omega_reference : omega;
  ForcedPart out;
  out.omega = omega;
  out.eps = load.eps;
  out.harmonics = load.harmonics;
  const auto nh = static_cast<Eigen::Index>(load.harmonics.size());
  const int dim = static_cast<int>(d.master.size());
  out.w.resize(n, nh);
  out.u.resize(n, nh);
  out.R = Eigen::MatrixXcd::Zero(dim, nh);
  for (Eigen::Index h = 0; h < nh; ++h) {
    const int k = load.harmonics[static_cast<std::size_t>(h)];
    const cd s(0, k * omega);
    // The kept set is decided at the reference frequency, so it is the same along a sweep.
    const std::vector<int> J = k == 0 ? std::vector<int>{} : d.kept(cd(0, k * ref));
    const Eigen::MatrixXcd b = load.coefficients.col(h);
    const Eigen::MatrixXcd c = Eigen::MatrixXcd::Zero(static_cast<Eigen::Index>(J.size()), 1);
    const auto result = d.bordered->solve(s, J, b, c, fmt::format("forced SSM part, harmonic {} at Omega = {:.6g} rad/s", k, omega));
    detail::Equation eq;
    eq.shift = s;
    eq.J = J;
    detail::store_solution({&out.w, &out.R, &out.u}, h, eq, s, result, 0, &d.phi);
    out.solves.push_back({s, {}, J, result.backward_error, result.schur_rcond});
  }
  d.op->clear();
  return out;
}

}  // namespace ssmkit::ssm
