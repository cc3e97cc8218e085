// The superharmonic resonance model (superharmonic.hpp): the phase expansion at the Chebyshev nodes, its kept R
// terms rotated at the ratio k, and the output rows of the orbit.
#include <ssmkit/ssm/superharmonic.hpp>

#include "frequency_continuation.hpp"

#include <ssmkit/core/error.hpp>

#include <fmt/format.h>

#include <Eigen/LU>

#include <algorithm>
#include <cmath>
#include <numbers>
#include <utility>

namespace ssmkit::ssm {

namespace {

using cd = std::complex<double>;

/// z^n for every index of `set` (z: the values of its variables).
Eigen::VectorXcd monomials_of(const MultiIndexSet& set, const Eigen::VectorXcd& z) {
  Eigen::VectorXcd out(set.size());
  out(0) = 1.0;
  for (Eigen::Index i = 1; i < set.size(); ++i) {
    const auto [parent, j] = set.parent(i);
    out(i) = out(parent) * z(j);
  }
  return out;
}

/// |c_{n-2}| + |c_{n-1}| and sum |c_i| of a series.
std::pair<double, double> tail_and_size(const OmegaSeries& s) {
  const auto& c = s.coefficients();
  double size = 0;
  for (const cd& a : c) size += std::abs(a);
  return {c.size() < 2 ? 0.0 : std::abs(c[c.size() - 1]) + std::abs(c[c.size() - 2]), size};
}

}  // namespace

void SuperharmonicOptions::validate() const {
  Violations v;
  v.require(std::isfinite(omega_low) && omega_low > 0, where + ".omega_range", omega_low, "a lower end > 0 rad/s");
  v.require(std::isfinite(omega_high) && omega_high > omega_low, where + ".omega_range", omega_high,
            "an upper end finite and > the lower end " + to_display(omega_low) + " rad/s");
  v.require(ratio >= 2, where + ".k", ratio, "an integer k >= 2 (the resonance Omega ~ omega / k; k = 1 is the primary one)");
  v.require(eps_order == 0 || eps_order >= ratio, where + ".order_in_eps", eps_order,
            fmt::format(">= k = {} (the term eps^k e^(i k Omega t) that drives the resonance is of degree k in the load; 0: k)", ratio));
  v.require(nodes >= 1 && nodes <= 64, where + ".nodes", nodes, "1..64 Chebyshev nodes");
  v.require(std::isfinite(omega_reference) && omega_reference >= 0, where + ".omega_reference", omega_reference, ">= 0 rad/s");
  v.require(ratio_tolerance > 0 && ratio_tolerance < 0.5, where + ".ratio_tolerance", ratio_tolerance, "in (0, 0.5)");
  v.throw_if_any(where);
}

SuperharmonicDynamics superharmonic_dynamics(const MechanicalSsm& ssm, MechanicalSsmBuilder& builder, const PeriodicLoad& load,
                                             const SuperharmonicOptions& options) {
  options.validate();
  const MechanicalSystem& system = builder.system();
  load.validate(system.dof());
  const std::string& where = options.where;
  require(ssm.style() == ParametrizationStyle::normal_form, where + ": SSM style", "graph",
          "a normal-form SSM (its kept terms are autonomous in the rotating frame)");
  require(ssm.dimension() == 2 && ssm.conjugate_coordinate()[0] == 1, where + ": SSM dimension", ssm.dimension(),
          "a 2-D SSM of one complex pair");
  const int k = options.ratio;
  const int eps_order = options.eps_order == 0 ? k : options.eps_order;
  require(eps_order <= ssm.order(), where + ".order_in_eps", eps_order,
          fmt::format("<= the SSM's order {} (the total degree in (p, u) bounds it; the resonance needs order >= k = {})", ssm.order(), k));
  const Eigen::VectorXcd& lambda = ssm.master_eigenvalues();
  const int pair = lambda(0).imag() > 0 ? 0 : 1, conj = 1 - pair;
  const double omega = lambda(pair).imag();
  const double lo = options.omega_low, hi = options.omega_high;
  const double reference = options.omega_reference > 0 ? options.omega_reference : 0.5 * (lo + hi);
  require(std::abs(k * reference - omega) <= options.ratio_tolerance * omega, where + ".omega_range",
          fmt::format("[{:.6g}, {:.6g}] rad/s (Omega_ref = {:.6g} = omega / {:.4g})", lo, hi, reference, omega / reference),
          fmt::format("a range around omega / k = {:.6g} rad/s (omega = {:.6g} rad/s, k = {}) within the ratio tolerance {:g}",
                      omega / k, omega, k, options.ratio_tolerance));

  // The output rows: the system's outputs and the master's modal amplitude phi^T M x (phi real, M-normalised).
  const Eigen::SparseMatrix<double>& H = system.outputs;
  Eigen::VectorXd shape;
  {
    const Eigen::VectorXcd phi = ssm.master_vectors().col(pair);
    Eigen::Index top = 0;
    phi.cwiseAbs().maxCoeff(&top);
    shape = (phi * std::polar(1.0, -std::arg(phi(top)))).real();
    shape /= std::sqrt(shape.dot(system.M * shape));
  }
  const Eigen::VectorXd modal = system.M * shape;
  const Eigen::Index o = H.rows(), rows = o + 1;

  const std::vector<double> nodes = OmegaSeries::nodes(lo, hi, options.nodes);
  std::shared_ptr<const MultiIndexSet> set;
  std::vector<std::vector<cd>> r_values;                 // per index: R(pair, n) at the nodes
  std::vector<std::vector<std::vector<cd>>> y_values;    // per row, per index
  SuperharmonicStatistics stats;
  stats.nodes = options.nodes;
  for (const double w : nodes) {
    const PhaseExpansion e = builder.phase_expansion(ssm, load, w, eps_order, reference);
    stats.factorizations += e.statistics.factorizations;
    stats.seconds += e.statistics.seconds;
    stats.max_backward_error = std::max(stats.max_backward_error, e.statistics.max_backward_error);
    if (!set) {
      set = e.set;
      r_values.resize(static_cast<std::size_t>(set->size()));
      y_values.assign(static_cast<std::size_t>(rows), std::vector<std::vector<cd>>(static_cast<std::size_t>(set->size())));
    }
    Eigen::MatrixXcd y(rows, e.w.cols());
    if (o > 0) y.topRows(o) = H.cast<cd>() * e.w;
    y.row(o) = modal.cast<cd>().transpose() * e.w;
    for (Eigen::Index i = 0; i < set->size(); ++i) {
      r_values[static_cast<std::size_t>(i)].push_back(e.R(pair, i));
      for (Eigen::Index r = 0; r < rows; ++r) y_values[static_cast<std::size_t>(r)][static_cast<std::size_t>(i)].push_back(y(r, i));
    }
  }
  stats.seconds_per_node = stats.seconds / options.nodes;

  PhaseRotatedNormalForm form;
  form.ratios = {k};
  const int d = 2;
  bool driven = false;
  cd drive{};
  for (Eigen::Index i = 1; i < set->size(); ++i) {
    const auto n = set->exponents(i);
    const std::vector<int> e{n[static_cast<std::size_t>(pair)], n[static_cast<std::size_t>(conj)]};
    const int a = n[d], b = n[d + 1];
    const std::vector<cd>& values = r_values[static_cast<std::size_t>(i)];
    if (std::all_of(values.begin(), values.end(), [](cd v) { return v == 0.0; })) continue;
    const int phase = k * (e[0] - e[1]) + (a - b);
    if (phase != k)
      throw Error(where + ": kept term", fmt::format("(q, conj q, u, conj u) exponents ({}, {}, {}, {}) in R at Omega_ref = {:.6g} rad/s "
                                                     "(phase {} against the ratio {})", e[0], e[1], a, b, reference, phase, k),
                  "the SSM's normal-form tolerance to keep only the terms resonant at the ratio (adjust normal_form_tolerance or "
                  "the range)");
    if (a + b == 0) {
      form.monomials.push_back({0, e, values.front()});
      continue;
    }
    form.forcing.push_back({0, e, a - b, OmegaSeries::interpolate(lo, hi, values), a + b});
    if (e[0] == 0 && e[1] == 0 && a == k && b == 0) {
      driven = true;
      drive = form.forcing.back().coefficient.value(reference);
    }
  }
  require(driven, where + ": load", fmt::format("no kept term eps^{} e^(i {} Omega t) at Omega_ref = {:.6g} rad/s", k, k, reference),
          "the drive u^k of the superharmonic resonance kept in R (the SSM's normal-form tolerance keeps |k i Omega_ref - lambda| "
          "<= tol |lambda|: adjust it or the range)");

  SuperharmonicDynamics out{RotatingDynamics(std::move(form))};
  out.ssm_ = &ssm;
  out.load_ = load;
  out.set_ = set;
  out.ratio_ = k;
  out.eps_order_ = eps_order;
  out.pair_ = pair;
  out.conj_ = conj;
  out.lo_ = lo;
  out.hi_ = hi;
  out.reference_ = reference;
  out.lambda_ = lambda(pair);
  for (Eigen::Index r = 0; r < o; ++r)
    out.names_.push_back(static_cast<std::size_t>(r) < system.output_names.size() && !system.output_names[static_cast<std::size_t>(r)].empty()
                             ? system.output_names[static_cast<std::size_t>(r)]
                             : "output " + std::to_string(r + 1));
  out.names_.push_back("pair 1");
  out.rows_.resize(static_cast<std::size_t>(rows));
  for (Eigen::Index r = 0; r < rows; ++r)
    for (Eigen::Index i = 0; i < set->size(); ++i) {
      const OmegaSeries s = OmegaSeries::interpolate(lo, hi, y_values[static_cast<std::size_t>(r)][static_cast<std::size_t>(i)]);
      if (set->order_in(i, d, 2) > 0) {
        const auto [tail, size] = tail_and_size(s);
        if (size > 0) stats.output_tail = std::max(stats.output_tail, tail / size);
      }
      out.rows_[static_cast<std::size_t>(r)].push_back(s);
    }
  for (const ForcingMonomial& f : out.dynamics_.form().forcing) {
    const auto [tail, size] = tail_and_size(f.coefficient);
    if (size > 0) stats.forcing_tail = std::max(stats.forcing_tail, tail / size);
  }
  const cd l = lambda(pair);
  stats.response_scale = std::pow(std::abs(load.eps), k) * std::abs(drive) / std::max(std::abs(l.real()), 1e-6 * std::abs(l));
  out.statistics_ = stats;
  return out;
}

Eigen::VectorXcd SuperharmonicDynamics::coordinates(const Eigen::VectorXd& x, double omega, double t) const {
  require(x.size() == 2, "SuperharmonicDynamics: state", x.size(), "2 entries (Re w, Im w)");
  const cd q = cd(x(0), x(1)) * std::polar(1.0, ratio_ * omega * t);
  Eigen::VectorXcd p(2);
  p(pair_) = q;
  p(conj_) = std::conj(q);
  return p;
}

Eigen::VectorXd SuperharmonicDynamics::outputs_at(const Eigen::VectorXd& x, double omega, double t) const {
  const Eigen::VectorXcd p = coordinates(x, omega, t);
  Eigen::VectorXcd z(4);
  z.head(2) = p;
  z(2) = std::polar(load_.eps, omega * t);
  z(3) = std::conj(z(2));
  const Eigen::VectorXcd mono = monomials_of(*set_, z);
  Eigen::VectorXd y(static_cast<Eigen::Index>(rows_.size()));
  for (std::size_t r = 0; r < rows_.size(); ++r) {
    cd sum = 0;
    for (Eigen::Index i = 0; i < set_->size(); ++i) sum += rows_[r][static_cast<std::size_t>(i)].value(omega) * mono(i);
    y(static_cast<Eigen::Index>(r)) = sum.real();
  }
  return y;
}

Eigen::VectorXd SuperharmonicDynamics::harmonic_amplitudes(const Eigen::VectorXd& x, double omega, int h) const {
  require(h >= 1, "SuperharmonicDynamics::harmonic_amplitudes: h", h, ">= 1");
  require(std::isfinite(omega) && omega > 0, "SuperharmonicDynamics: Omega", omega, "> 0 rad/s");
  // y(t) has harmonics up to k * order (p^m: k |m1 - m2|, u^a conj(u)^b: |a - b|): 4 k order samples resolve them.
  const int n = std::max(64, 4 * ratio_ * set_->max_order() + 2 * h);
  const double period = 2 * std::numbers::pi / omega;
  Eigen::VectorXcd sum = Eigen::VectorXcd::Zero(static_cast<Eigen::Index>(rows_.size()));
  for (int s = 0; s < n; ++s) {
    const double t = s * period / n;
    sum += outputs_at(x, omega, t).cast<cd>() * std::polar(1.0, -h * omega * t);
  }
  return (2.0 / n) * sum.cwiseAbs();
}

Eigen::VectorXd SuperharmonicDynamics::amplitudes(const Eigen::VectorXd& x, double omega) const {
  require(std::isfinite(omega) && omega > 0, "SuperharmonicDynamics: Omega", omega, "> 0 rad/s");
  const int n = 64 * ratio_ * set_->max_order();
  const double period = 2 * std::numbers::pi / omega, dt = period / n;
  const auto rows = static_cast<Eigen::Index>(rows_.size());
  Eigen::VectorXd best = Eigen::VectorXd::Zero(rows);
  Eigen::VectorXd at = Eigen::VectorXd::Zero(rows);
  for (int s = 0; s < n; ++s) {
    const Eigen::VectorXd y = outputs_at(x, omega, s * dt).cwiseAbs();
    for (Eigen::Index r = 0; r < rows; ++r)
      if (y(r) > best(r)) best(r) = y(r), at(r) = s * dt;
  }
  // Golden section on |y_r| around the sampled maximum (a smooth maximum, or a kink where y changes sign).
  const double g = (std::sqrt(5.0) - 1) / 2;
  for (Eigen::Index r = 0; r < rows; ++r) {
    const auto f = [&](double t) { return std::abs(outputs_at(x, omega, t)(r)); };
    double a = at(r) - dt, b = at(r) + dt, c = b - g * (b - a), d = a + g * (b - a), fc = f(c), fd = f(d);
    for (int it = 0; it < 80 && b - a > 1e-13 * period; ++it) {
      if (fc > fd) b = d, d = c, fd = fc, c = b - g * (b - a), fc = f(c);
      else a = c, c = d, fc = fd, d = a + g * (b - a), fd = f(d);
    }
    best(r) = std::max({best(r), fc, fd});
  }
  return best;
}

void SuperharmonicDynamics::full_state(MechanicalSsmBuilder& builder, const Eigen::VectorXd& x, double omega, Eigen::VectorXd& x0,
                                       Eigen::VectorXd& v0) const {
  const PhaseExpansion e = builder.phase_expansion(*ssm_, load_, omega, eps_order_, reference_);
  const Eigen::VectorXcd mono = e.monomials(coordinates(x, omega, 0.0), 0.0);
  x0 = (e.w * mono).real();
  v0 = (e.u * mono).real();
}

Eigen::VectorXd SuperharmonicDynamics::linear_state(double omega) const {
  cd drive = 0;
  for (const ForcingMonomial& f : dynamics_.form().forcing)
    if (f.exponents[0] == 0 && f.exponents[1] == 0 && f.harmonic == ratio_ && f.eps_power == ratio_) drive = f.coefficient.value(omega);
  const cd w = -std::pow(load_.eps, ratio_) * drive / (lambda_ - cd(0, ratio_ * omega));
  return (Eigen::VectorXd(2) << w.real(), w.imag()).finished();
}

ContinuationBranch superharmonic_sweep(const SuperharmonicDynamics& model, double max_step, int max_points) {
  require(std::isfinite(max_step) && max_step > 0, "superharmonic_sweep: max_step", max_step, "> 0");
  require(max_points >= 1, "superharmonic_sweep: max_points", max_points, ">= 1");
  const double lo = model.omega_low(), hi = model.omega_high(), reference = model.omega_reference();
  const double U = model.statistics().response_scale > 0 ? model.statistics().response_scale : 1.0;
  const double eps = model.eps();
  const RotatingDynamics f = model.dynamics();
  const ContinuationProblem problem = detail::scaled_frequency_problem(f, U, eps, reference);
  ContinuationOptions co = detail::frequency_continuation_options(lo, hi, max_step, max_points);
  co.direction = ContinuationDirection::forward;
  ContinuationBranch b = continue_branch(problem, model.linear_state(lo) / U, lo, co);
  detail::unscale(b, U, reference);
  return b;
}

}  // namespace ssmkit::ssm
