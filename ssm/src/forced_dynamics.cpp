// The forced response model of a normal-form SSM (forced_dynamics.hpp): the SSM's kept R terms and the
// load's p^0 part, rotated by the ratios, and the output rows of the orbit.
#include <ssmkit/ssm/forced_dynamics.hpp>

#include "frequency_continuation.hpp"

#include <ssmkit/core/error.hpp>

#include <fmt/format.h>

#include <Eigen/LU>

#include <algorithm>
#include <array>
#include <cmath>
#include <functional>
#include <limits>
#include <span>
#include <numbers>
#include <utility>

namespace ssmkit::ssm {

namespace {

using cd = std::complex<double>;

/// The real M-normalised shape of a master vector phi (complex only by its scaling on the proportional
/// path; on the quadratic path the shape turned to its largest entry's phase, as MechanicalSpectrum::modes).
Eigen::VectorXd real_mode_shape(const Eigen::VectorXcd& phi, const Eigen::SparseMatrix<double>& M) {
  Eigen::Index k = 0;
  phi.cwiseAbs().maxCoeff(&k);
  const Eigen::VectorXd shape = (phi * std::polar(1.0, -std::arg(phi(k)))).real();
  const double norm2 = shape.dot(M * shape);
  require(norm2 > 0, "forced_dynamics: master vector", "phi^T M phi <= 0", "a vibration mode (M positive definite)");
  return shape / std::sqrt(norm2);
}

/// max over a 2 pi / Omega period of |y_r(t)| for every row r of `sample(t)`: N samples, then golden-section
/// refinement of each sampled local maximum that the sampling error could lift above the largest.
Eigen::VectorXd period_maxima(const std::function<Eigen::VectorXd(double)>& sample, double period, int n, int harmonic) {
  std::vector<Eigen::VectorXd> y(static_cast<std::size_t>(n));
  const double dt = period / n;
  for (int i = 0; i < n; ++i) y[static_cast<std::size_t>(i)] = sample(i * dt).cwiseAbs();
  const Eigen::Index rows = y.front().size();
  Eigen::VectorXd best(rows);
  // Bernstein: |y''| <= K^2 Omega^2 max|y|, so a sample within dt / 2 of the maximum is below it by at most
  // K^2 (pi / n)^2 / 2 of it (the 1.5 covers |y| where y changes sign, whose kink is not smooth).
  const double slack = 1.5 * 0.5 * std::pow(std::numbers::pi * harmonic / n, 2);
  const double r = (std::sqrt(5.0) - 1) / 2;
  for (Eigen::Index row = 0; row < rows; ++row) {
    double top = 0;
    for (const auto& v : y) top = std::max(top, v(row));
    double result = top;
    for (int i = 0; i < n; ++i) {
      const double v = y[static_cast<std::size_t>(i)](row);
      const double prev = y[static_cast<std::size_t>((i + n - 1) % n)](row), next = y[static_cast<std::size_t>((i + 1) % n)](row);
      if (v < prev || v < next || v < (1 - slack) * top || v == 0) continue;
      double a = (i - 1) * dt, b = (i + 1) * dt;
      const auto f = [&](double t) { return std::abs(sample(t)(row)); };
      double c = b - r * (b - a), d = a + r * (b - a), fc = f(c), fd = f(d);
      for (int it = 0; it < 80 && b - a > 1e-13 * period; ++it) {
        if (fc > fd) b = d, d = c, fd = fc, c = b - r * (b - a), fc = f(c);
        else a = c, c = d, fc = fd, d = a + r * (b - a), fd = f(d);
      }
      result = std::max({result, fc, fd});
    }
    best(row) = result;
  }
  return best;
}

}  // namespace

void ForcedDynamicsOptions::validate() const {
  Violations v;
  v.require(std::isfinite(omega_low) && omega_low > 0, where + ".omega_low", omega_low, "> 0 rad/s");
  v.require(std::isfinite(omega_high) && omega_high > omega_low, where + ".omega_high", omega_high,
            "finite and > omega_low = " + to_display(omega_low) + " rad/s");
  v.require(nodes >= 1 && nodes <= 64, where + ".nodes", nodes, "1..64 Chebyshev nodes");
  v.require(order >= 0, where + ".order", order, ">= 1 (0: the SSM's order)");
  v.require(nonautonomous_order >= 0, where + ".nonautonomous_order", nonautonomous_order, ">= 0");
  v.require(std::isfinite(omega_reference) && omega_reference >= 0, where + ".omega_reference", omega_reference,
            ">= 0 rad/s (0: the middle of the range)");
  v.require(ratio_tolerance > 0 && ratio_tolerance < 0.5, where + ".ratio_tolerance", ratio_tolerance, "in (0, 0.5)");
  v.throw_if_any(where);
}

ForcedDynamics forced_dynamics(const MechanicalSsm& ssm, MechanicalSsmBuilder& builder, const PeriodicLoad& load,
                               const ForcedDynamicsOptions& options) {
  options.validate();
  load.validate(builder.system().dof());
  return ForcedDynamics::make(ssm, builder.system(), &builder, load, options);
}

ForcedDynamics unforced_dynamics(const MechanicalSsm& ssm, const MechanicalSystem& system, const ForcedDynamicsOptions& options) {
  options.validate();
  PeriodicLoad none;
  none.eps = 0;
  none.coefficients.resize(system.dof(), 0);
  return ForcedDynamics::make(ssm, system, nullptr, none, options);
}

ForcedDynamics ForcedDynamics::make(const MechanicalSsm& ssm, const MechanicalSystem& system, MechanicalSsmBuilder* builder,
                                    const PeriodicLoad& load, const ForcedDynamicsOptions& options, Expansion expansion) {
  const std::string& where = options.where;
  require(ssm.dof() == system.dof(), where + ": SSM", ssm.dof(), "an SSM of the builder's system (N = " + std::to_string(system.dof()) + ")");
  require(ssm.style() == ParametrizationStyle::normal_form, where + ": SSM style", "graph",
          "a normal-form SSM (its kept terms are autonomous in the rotating frame; a graph-style R is not)");
  const int P = ssm.order();
  const int order = options.order == 0 ? P : options.order;
  require(order >= 1 && order <= P, where + ".order", order, "1.." + std::to_string(P) + " (the SSM's order)");
  const int K = options.nonautonomous_order;
  require(K <= order - 1, where + ".nonautonomous_order", K,
          "0.." + std::to_string(order - 1) + " (below the autonomous order " + std::to_string(order) +
              ": the O(eps) part's mixed terms reach W0 one order higher)");
  const int d = ssm.dimension();
  const Eigen::VectorXcd& lambda = ssm.master_eigenvalues();
  const std::vector<int>& conj = ssm.conjugate_coordinate();

  // The pairs: each master coordinate with Im lambda > 0 and its conjugate.
  std::vector<int> pair;
  for (int c = 0; c < d; ++c) {
    require(conj[static_cast<std::size_t>(c)] != c, where + ": master coordinate " + std::to_string(c), lambda(c),
            "complex-conjugate master pairs only (a real eigenvalue has no forced oscillation of its own)");
    if (lambda(c).imag() > 0) pair.push_back(c);
  }
  const int m = static_cast<int>(pair.size());
  require(2 * m == d, where + ": SSM dimension", d, "2m: masters closed under conjugation");

  const double lo = options.omega_low, hi = options.omega_high;
  const double reference = options.omega_reference > 0 ? options.omega_reference : 0.5 * (lo + hi);
  PhaseRotatedNormalForm form;
  Eigen::VectorXd omega(m);
  for (int j = 0; j < m; ++j) {
    omega(j) = lambda(pair[static_cast<std::size_t>(j)]).imag();
    const int r = static_cast<int>(std::lround(omega(j) / reference));
    const double detuning = std::abs(r * reference - omega(j)) / omega(j);
    require(r >= 1 && detuning <= options.ratio_tolerance, where + ": master pair " + std::to_string(j + 1),
            fmt::format("omega = {:.6g} rad/s = {:.4g} Omega_ref", omega(j), omega(j) / reference),
            fmt::format("an integer multiple r Omega_ref of the forcing frequency Omega_ref = {:.6g} rad/s within the ratio "
                        "tolerance {:g} (the masters lack the ratio: choose masters resonant with the load, or another range)",
                        reference, options.ratio_tolerance));
    form.ratios.push_back(r);
  }

  // Exponents of a multi-index in pair order (q_0, conj q_0, q_1, ...).
  const MultiIndexSet& set = ssm.index_set();
  const auto pair_exponents = [&](std::span<const int> e) {
    std::vector<int> out(static_cast<std::size_t>(2 * m));
    for (int j = 0; j < m; ++j) {
      const int c = pair[static_cast<std::size_t>(j)];
      out[static_cast<std::size_t>(2 * j)] = e[static_cast<std::size_t>(c)];
      out[static_cast<std::size_t>(2 * j + 1)] = e[static_cast<std::size_t>(conj[static_cast<std::size_t>(c)])];
    }
    return out;
  };
  const auto columns = static_cast<Eigen::Index>(set.up_to_order(order).size());
  for (Eigen::Index i = 0; i < columns; ++i)
    for (int j = 0; j < m; ++j) {
      const cd c = ssm.reduced()(pair[static_cast<std::size_t>(j)], i);
      if (c != 0.0) form.monomials.push_back({j, pair_exponents(set.exponents(i)), c});
    }

  // The O(eps) part at the Chebyshev nodes: R1's kept coefficients and the output rows of w1.
  const Eigen::SparseMatrix<double>& H = system.outputs;
  std::vector<Eigen::VectorXd> shapes;
  for (int j = 0; j < m; ++j) shapes.push_back(real_mode_shape(ssm.master_vectors().col(pair[static_cast<std::size_t>(j)]), system.M));
  const Eigen::Index o = H.rows(), rows = o + m;
  Eigen::MatrixXd modal(m, system.dof());  // phi_j^T M
  for (int j = 0; j < m; ++j) modal.row(j) = (system.M * shapes[static_cast<std::size_t>(j)]).transpose();
  const auto output_rows = [&](const Eigen::MatrixXcd& w) {
    Eigen::MatrixXcd y(rows, w.cols());
    if (o > 0) y.topRows(o) = H.cast<cd>() * w;
    y.bottomRows(m) = modal.cast<cd>() * w;
    return y;
  };

  // The O(eps) part to order K in p at every node: the load harmonic k's response X_k(p) e^{ik Omega t} and,
  // on real points, its conjugate conj(X_k(p)) e^{-ik Omega t}, whose coefficient at the swapped multi-index
  // conj(m) and row conj(c) is conj(S_k(c, m)) (k = 0: the response is real already and has no partner).
  const std::vector<double> nodes = OmegaSeries::nodes(lo, hi, options.nodes);
  const auto nh = static_cast<Eigen::Index>(load.harmonics.size());
  const auto columns1 = static_cast<Eigen::Index>(set.up_to_order(K).size());
  std::vector<std::pair<int, int>> conj_pairs;
  for (int c = 0; c < d; ++c)
    if (conj[static_cast<std::size_t>(c)] > c) conj_pairs.emplace_back(c, conj[static_cast<std::size_t>(c)]);
  const std::vector<Eigen::Index> cmap = set.conjugate_map(conj_pairs);
  // Values at the nodes: S_k(c, m) for every (h, m, pair j) and its conjugate partner, Y1 rows of w_k,m.
  const auto term_index = [&](Eigen::Index h, Eigen::Index i, int j, int partner) {
    return static_cast<std::size_t>(((h * columns1 + i) * m + j) * 2 + partner);
  };
  std::vector<std::vector<cd>> forcing_values(static_cast<std::size_t>(nh * columns1 * m * 2));
  std::vector<std::vector<Eigen::VectorXcd>> output_values(static_cast<std::size_t>(nh * columns1));
  ForcedDynamicsStatistics stats;
  stats.nodes = options.nodes;
  stats.nonautonomous_order = K;
  // With nearby shifts the load's part at every node in one recursion (a nearby shift's factor serves the other
  // nodes' shifts while held); otherwise, and for a given expansion (parametric_dynamics'), node by node, each
  // node's coefficients dropped once read.
  std::vector<ForcedExpansion> parts;
  ParametricPartStatistics solved;  // over every node
  const bool together = builder && !expansion && builder->nearby_shifts();
  if (together) {
    ForcedExpansions all = builder->forced(ssm, load, nodes, K, reference);
    parts = std::move(all.at);
    solved.add(all.statistics);
  }
  for (std::size_t node = 0; builder && node < nodes.size(); ++node) {
    if (!together) {
      parts.assign(1, expansion ? expansion(*builder, nodes[node], K, reference) : builder->forced(ssm, load, nodes[node], K, reference));
      solved.add(parts.front().statistics);
    }
    ForcedExpansion& part = together ? parts[node] : parts.front();
    for (Eigen::Index h = 0; h < nh; ++h) {
      const ParametricResponse& X = part.responses[static_cast<std::size_t>(h)];
      const Eigen::MatrixXcd y = output_rows(X.w);
      for (Eigen::Index i = 0; i < columns1; ++i) {
        output_values[static_cast<std::size_t>(h * columns1 + i)].push_back(y.col(i));
        for (int j = 0; j < m; ++j) {
          const int c = pair[static_cast<std::size_t>(j)];
          forcing_values[term_index(h, i, j, 0)].push_back(X.R(c, i));
          forcing_values[term_index(h, i, j, 1)].push_back(std::conj(X.R(conj[static_cast<std::size_t>(c)], i)));
        }
      }
    }
    part = {};  // its N x columns coefficients are no longer needed
  }
  if (builder) builder->release_factors();  // the nodes' anchors served their last Omega
  stats.factorizations = solved.factorizations;
  stats.solves = solved.solves;
  stats.nearby_solves = solved.nearby_solves;
  stats.nearby_iterations = solved.nearby_iterations;
  stats.nearby_fallbacks = solved.nearby_fallbacks;
  stats.seconds = solved.seconds;
  stats.max_backward_error = solved.max_backward_error;
  stats.seconds_per_node = stats.seconds / options.nodes;
  // The kept terms (nonzero at a node: the kept set is decided at Omega_ref, the same at every node), each
  // resonant at the ratios; the p^0 term of the harmonic k = r_j must be among them.
  const auto phase_of = [&](const std::vector<int>& e, int h) {
    int phase = h;
    for (int l = 0; l < m; ++l) phase += form.ratios[static_cast<std::size_t>(l)] * (e[static_cast<std::size_t>(2 * l)] - e[static_cast<std::size_t>(2 * l + 1)]);
    return phase;
  };
  for (Eigen::Index h = 0; h < nh; ++h) {
    const int k = load.harmonics[static_cast<std::size_t>(h)];
    for (Eigen::Index i = 0; i < columns1; ++i)
      for (int j = 0; j < m; ++j)
        for (int partner = 0; partner < (k == 0 ? 1 : 2); ++partner) {
          const std::vector<cd>& values = forcing_values[term_index(h, i, j, partner)];
          const bool kept = std::any_of(values.begin(), values.end(), [](cd v) { return v != 0.0; });
          const std::vector<int> e = pair_exponents(set.exponents(partner ? cmap[static_cast<std::size_t>(i)] : i));
          const int harmonic = partner ? -k : k;
          const bool resonant = phase_of(e, harmonic) == form.ratios[static_cast<std::size_t>(j)];
          const bool leading = i == 0 && partner == 0;
          if (kept && !resonant)
            throw Error(where + ": load harmonic " + std::to_string(k),
                        fmt::format("kept in R at Omega_ref = {:.6g} rad/s for master pair {} at multi-index {} (phase {} against "
                                    "the ratio {})",
                                    reference, j + 1, i, phase_of(e, harmonic), form.ratios[static_cast<std::size_t>(j)]),
                        "the SSM's normal-form tolerance to keep only the terms resonant at the ratios (adjust "
                        "normal_form_tolerance or the range)");
          require(!leading || kept == resonant, where + ": load harmonic " + std::to_string(k),
                  fmt::format("not kept in R at Omega_ref = {:.6g} rad/s for master pair {} (omega = {:.6g} rad/s, ratio {})",
                              reference, j + 1, omega(j), form.ratios[static_cast<std::size_t>(j)]),
                  "the SSM's normal-form tolerance to keep exactly the harmonics k = r_j resonant with a pair (adjust "
                  "normal_form_tolerance or the range)");
          if (kept) form.forcing.push_back({j, e, harmonic, OmegaSeries::interpolate(lo, hi, values)});
        }
  }
  if (builder && !expansion && std::none_of(form.forcing.begin(), form.forcing.end(), [](const ForcingMonomial& f) {
        return std::all_of(f.exponents.begin(), f.exponents.end(), [](int e) { return e == 0; });
      })) {
    std::string harmonics, frequencies;
    for (int k : load.harmonics) harmonics += (harmonics.empty() ? "" : ", ") + std::to_string(k);
    for (int j = 0; j < m; ++j) frequencies += (j ? ", " : "") + fmt::format("{:.6g}", omega(j));
    throw Error(where + ": load", "harmonics " + harmonics + " of Omega_ref = " + fmt::format("{:.6g}", reference) + " rad/s",
                "a load resonant with a master pair (harmonic k = r_j, k Omega near omega_j = " + frequencies +
                    " rad/s): this load is resonant with no master");
  }

  ForcedDynamics out{RotatingDynamics(std::move(form))};
  out.ssm_ = &ssm;
  out.load_ = load;
  out.expansion_ = std::move(expansion);
  out.pair_ = pair;
  out.conj_ = conj;
  out.omega_ = omega;
  out.order_ = order;
  out.nonautonomous_order_ = K;
  out.columns_ = columns;
  out.lo_ = lo;
  out.hi_ = hi;
  out.reference_ = reference;
  ForcedOutputMap& map = out.outputs_;
  map.outputs = static_cast<int>(o);
  for (Eigen::Index r = 0; r < o; ++r)
    map.names.push_back(static_cast<std::size_t>(r) < system.output_names.size() && !system.output_names[static_cast<std::size_t>(r)].empty()
                            ? system.output_names[static_cast<std::size_t>(r)]
                            : "output " + std::to_string(r + 1));
  for (int j = 0; j < m; ++j) map.names.push_back("pair " + std::to_string(j + 1));
  map.autonomous = output_rows(ssm.displacement().leftCols(columns));
  // Output terms eps (Y1 p^m e^{ik Omega t} + c.c.); for k = 0 one of each conjugate pair (m, conj m), the
  // self-conjugate ones counted once.
  for (Eigen::Index h = 0; builder && h < nh; ++h)
    for (Eigen::Index i = 0; i < columns1; ++i) {
      const int k = load.harmonics[static_cast<std::size_t>(h)];
      const Eigen::Index ci = cmap[static_cast<std::size_t>(i)];
      if (k == 0 && ci < i) continue;
      ForcedOutputTerm term;
      const auto e = set.exponents(i);
      term.exponents.assign(e.begin(), e.end());
      term.harmonic = k;
      term.self_conjugate = k == 0 && ci == i;
      for (Eigen::Index r = 0; r < rows; ++r) {
        std::vector<cd> values;
        for (const auto& y : output_values[static_cast<std::size_t>(h * columns1 + i)]) values.push_back(y(r));
        term.rows.push_back(OmegaSeries::interpolate(lo, hi, values));
      }
      map.forced.push_back(std::move(term));
    }
  // The interpolation error from each series' tail |c_{n-2}| + |c_{n-1}| (for coefficients falling by at
  // least 2 per degree it bounds the interpolant's error 2 sum_{k >= n} |c_k|, aliasing included), summed
  // over a row's terms weighted by U^|m| and relative to their sizes sum |c_n| so weighted: the relative
  // error of the O(eps) part at the linear response's amplitude U = max_j eps |f_j| / |Re lambda_j|.
  double U = 0;
  for (const ForcingMonomial& f : out.form().forcing)
    if (std::all_of(f.exponents.begin(), f.exponents.end(), [](int e) { return e == 0; })) {
      const cd l = lambda(pair[static_cast<std::size_t>(f.row)]);
      U = std::max(U, std::abs(load.eps) * std::abs(f.coefficient.value(reference)) / std::max(std::abs(l.real()), 1e-6 * std::abs(l)));
    }
  const auto tail_and_size = [](const OmegaSeries& s) {
    const auto& c = s.coefficients();
    double size = 0;
    for (const cd& a : c) size += std::abs(a);
    return std::pair{c.size() < 2 ? 0.0 : std::abs(c[c.size() - 1]) + std::abs(c[c.size() - 2]), size};
  };
  const auto weight = [&](const std::vector<int>& e) {
    int degree = 0;
    for (int a : e) degree += a;
    return std::pow(U, degree);
  };
  std::vector<std::array<double, 2>> forcing_rows(static_cast<std::size_t>(m), {0.0, 0.0}), output_rows_error(static_cast<std::size_t>(rows), {0.0, 0.0});
  for (const ForcingMonomial& f : out.form().forcing) {
    const auto [tail, size] = tail_and_size(f.coefficient);
    forcing_rows[static_cast<std::size_t>(f.row)][0] += weight(f.exponents) * tail;
    forcing_rows[static_cast<std::size_t>(f.row)][1] += weight(f.exponents) * size;
  }
  for (const ForcedOutputTerm& t : map.forced)
    for (Eigen::Index r = 0; r < rows; ++r) {
      const auto [tail, size] = tail_and_size(t.rows[static_cast<std::size_t>(r)]);
      output_rows_error[static_cast<std::size_t>(r)][0] += weight(t.exponents) * tail;
      output_rows_error[static_cast<std::size_t>(r)][1] += weight(t.exponents) * size;
    }
  for (const auto& [tail, size] : forcing_rows) stats.forcing_tail = std::max(stats.forcing_tail, size > 0 ? tail / size : 0.0);
  for (const auto& [tail, size] : output_rows_error) stats.output_tail = std::max(stats.output_tail, size > 0 ? tail / size : 0.0);
  stats.response_scale = U;
  out.statistics_ = stats;
  // The highest harmonic of y(t): sum_l r_l |a_l - b_l| <= order max r over the autonomous part, and the
  // forced terms' harmonic plus their exponents' share.
  const int r_max = *std::max_element(out.form().ratios.begin(), out.form().ratios.end());
  int harmonic = order * r_max;
  for (const ForcedOutputTerm& t : map.forced) {
    int e = 0;
    for (int c : t.exponents) e += c;
    harmonic = std::max(harmonic, t.harmonic + e * r_max);
  }
  out.harmonic_ = harmonic;
  out.samples_ = std::max(128, 16 * harmonic);
  return out;
}

Eigen::VectorXcd ForcedDynamics::coordinates(const Eigen::VectorXd& x, double omega, double t) const {
  const int m = modes();
  require(x.size() == 2 * m, "ForcedDynamics: state", x.size(), "2m = " + std::to_string(2 * m) + " entries (Re w_0, Im w_0, ...)");
  Eigen::VectorXcd p(2 * m);
  for (int j = 0; j < m; ++j) {
    const cd q = cd(x(2 * j), x(2 * j + 1)) * std::polar(1.0, form().ratios[static_cast<std::size_t>(j)] * omega * t);
    const int c = pair_[static_cast<std::size_t>(j)];
    p(c) = q;
    p(conj_[static_cast<std::size_t>(c)]) = std::conj(q);
  }
  return p;
}

Eigen::VectorXd ForcedDynamics::outputs_at(const Eigen::VectorXd& x, double omega, double t, bool with_load) const {
  const Eigen::VectorXcd p = coordinates(x, omega, t);
  const Eigen::VectorXcd mono = ssm_->monomials(p, order_).head(columns_);
  Eigen::VectorXd y = (outputs_.autonomous * mono).real();
  for (const ForcedOutputTerm& term : with_load ? outputs_.forced : std::vector<ForcedOutputTerm>{}) {
    cd factor = std::polar(load_.eps, term.harmonic * omega * t);
    for (std::size_t l = 0; l < term.exponents.size(); ++l)
      if (term.exponents[l]) factor *= std::pow(p(static_cast<Eigen::Index>(l)), term.exponents[l]);
    const double weight = term.self_conjugate ? 1.0 : 2.0;
    for (Eigen::Index r = 0; r < y.size(); ++r) y(r) += weight * (term.rows[static_cast<std::size_t>(r)].value(omega) * factor).real();
  }
  return y;
}

Eigen::VectorXd ForcedDynamics::amplitudes(const Eigen::VectorXd& x, double omega, bool with_load) const {
  require(std::isfinite(omega) && omega > 0, "ForcedDynamics: Omega", omega, "> 0 rad/s");
  return period_maxima([&](double t) { return outputs_at(x, omega, t, with_load); }, 2 * std::numbers::pi / omega, samples_, harmonic_);
}

void ForcedDynamics::full_state(MechanicalSsmBuilder& builder, const Eigen::VectorXd& x, double omega, Eigen::VectorXd& x0,
                                Eigen::VectorXd& v0) const {
  const Eigen::VectorXcd p = coordinates(x, omega, 0.0);
  x0 = ssm_->displacement_at(p, order_).real();
  v0 = ssm_->velocity_at(p, order_).real();
  if (load_.harmonics.empty()) return;
  const ForcedExpansion part = expansion_ ? expansion_(builder, omega, nonautonomous_order_, reference_)
                                          : builder.forced(*ssm_, load_, omega, nonautonomous_order_, reference_);
  const Eigen::VectorXcd mono = ssm_->monomials(p, nonautonomous_order_).head(part.columns);
  for (std::size_t h = 0; h < part.harmonics.size(); ++h) {
    const double weight = part.harmonics[h] == 0 ? 1.0 : 2.0;
    x0 += part.eps * weight * (part.responses[h].w * mono).real();
    v0 += part.eps * weight * (part.responses[h].u * mono).real();
  }
}


}  // namespace ssmkit::ssm

namespace ssmkit::ssm {

ForcedDynamics ForcedDynamics::truncated(int order) const {
  require(order >= 1 && order <= order_, "ForcedDynamics::truncated: order", order, "1.." + std::to_string(order_));
  PhaseRotatedNormalForm form = this->form();
  std::erase_if(form.monomials, [&](const ResonantMonomial& t) {
    int degree = 0;
    for (int e : t.exponents) degree += e;
    return degree > order;
  });
  ForcedDynamics out{RotatingDynamics(std::move(form))};
  out.outputs_ = outputs_;
  out.columns_ = static_cast<Eigen::Index>(ssm_->index_set().up_to_order(order).size());
  out.outputs_.autonomous = outputs_.autonomous.leftCols(out.columns_);
  out.ssm_ = ssm_;
  out.load_ = load_;
  out.expansion_ = expansion_;
  out.pair_ = pair_;
  out.conj_ = conj_;
  out.omega_ = omega_;
  out.order_ = order;
  out.samples_ = samples_;
  out.harmonic_ = harmonic_;
  out.lo_ = lo_;
  out.hi_ = hi_;
  out.reference_ = reference_;
  out.nonautonomous_order_ = nonautonomous_order_;
  out.statistics_ = statistics_;
  return out;
}

ForcedDynamics ForcedDynamics::truncated(int order, int nonautonomous_order) const {
  ForcedDynamics out = truncated(order);
  const int K = nonautonomous_order;
  require(K >= 0 && K <= std::min(nonautonomous_order_, order - 1), "ForcedDynamics::truncated: nonautonomous_order", K,
          "0.." + std::to_string(std::min(nonautonomous_order_, order - 1)) + " (at most the model's " +
              std::to_string(nonautonomous_order_) + " and below the autonomous order " + std::to_string(order) + ")");
  const auto degree = [](const std::vector<int>& e) {
    int sum = 0;
    for (int a : e) sum += a;
    return sum;
  };
  PhaseRotatedNormalForm form = out.form();
  std::erase_if(form.forcing, [&](const ForcingMonomial& f) { return degree(f.exponents) > K; });
  out.dynamics_ = RotatingDynamics(std::move(form));
  std::erase_if(out.outputs_.forced, [&](const ForcedOutputTerm& t) { return degree(t.exponents) > K; });
  out.nonautonomous_order_ = K;
  return out;
}

ForcedDynamics ForcedDynamics::with_eps(double eps) const {
  require(std::isfinite(eps) && eps >= 0, "ForcedDynamics::with_eps: eps", eps, "finite, >= 0");
  ForcedDynamics out = *this;
  out.load_.eps = eps;
  return out;
}

double ForcedDynamics::linear_scale() const {
  const int m = modes();
  std::vector<cd> lambda(static_cast<std::size_t>(m), cd(0));
  for (const ResonantMonomial& t : form().monomials) {
    std::vector<int> linear(static_cast<std::size_t>(2 * m), 0);
    linear[static_cast<std::size_t>(2 * t.row)] = 1;
    if (t.exponents == linear) lambda[static_cast<std::size_t>(t.row)] += t.coefficient;
  }
  double scale = 0;
  for (const ForcingMonomial& f : form().forcing) {
    if (std::any_of(f.exponents.begin(), f.exponents.end(), [](int e) { return e != 0; })) continue;
    const cd l = lambda[static_cast<std::size_t>(f.row)];
    scale = std::max(scale, eps() * std::abs(f.coefficient.value(reference_)) / std::max(std::abs(l.real()), 1e-6 * std::abs(l)));
  }
  return scale;
}

void FrequencySweepOptions::validate() const {
  Violations v;
  v.require(seed_frequencies >= 0, "FrequencySweepOptions.seed_frequencies", seed_frequencies, ">= 0");
  v.require(seed_amplitudes >= 1, "FrequencySweepOptions.seed_amplitudes", seed_amplitudes, ">= 1");
  v.require(std::isfinite(max_seed_amplitude) && max_seed_amplitude > 0, "FrequencySweepOptions.max_seed_amplitude",
            max_seed_amplitude, "> 0");
  v.require(std::isfinite(max_step) && max_step > 0, "FrequencySweepOptions.max_step", max_step, "> 0");
  v.require(max_points >= 1, "FrequencySweepOptions.max_points", max_points, ">= 1");
  v.require(max_branches >= 1, "FrequencySweepOptions.max_branches", max_branches, ">= 1");
  v.require(std::isfinite(max_amplitude) && max_amplitude > 0, "FrequencySweepOptions.max_amplitude", max_amplitude, "> 0");
  v.require(std::isfinite(scale) && scale >= 0, "FrequencySweepOptions.scale", scale, ">= 0 (0: the model's linear scale)");
  v.throw_if_any("FrequencySweepOptions");
}

namespace {

std::string leg_warning(const ContinuationLeg& leg, const char* name, int branch) {
  if (leg.stop == ContinuationStop::step_too_small || leg.stop == ContinuationStop::max_points)
    return fmt::format("branch {} {} leg stopped early ({}): {}; its points so far are kept", branch, name, to_string(leg.stop),
                       leg.message);
  return {};
}

}  // namespace

FrequencySweep frequency_sweep(const ForcedDynamics& model, const FrequencySweepOptions& options) {
  options.validate();
  const int n = 2 * model.modes();
  for (std::size_t k = 0; k < options.guesses.size(); ++k)
    require(options.guesses[k].size() == n && options.guesses[k].allFinite(), "FrequencySweepOptions.guesses[" + std::to_string(k) + "]",
            options.guesses[k].size(), "a finite state of 2m = " + std::to_string(n) + " entries");
  FrequencySweep out;
  const double lo = model.omega_low(), hi = model.omega_high(), reference = model.omega_reference();
  const double U = out.scale = options.scale > 0 ? options.scale : model.linear_scale() > 0 ? model.linear_scale() : 1.0;
  const double eps = model.eps();
  const RotatingDynamics f = model.dynamics();
  const ContinuationProblem problem = detail::scaled_frequency_problem(f, U, eps, reference);
  ContinuationOptions co = detail::frequency_continuation_options(lo, hi, options.max_step, options.max_points);
  std::vector<ContinuationBranch> branches;

  const auto note_legs = [&](const ContinuationBranch& b, int id) {
    for (const auto& [leg, name] : {std::pair{&b.summary.forward, "forward"}, std::pair{&b.summary.backward, "backward"}}) {
      const std::string w = leg_warning(*leg, name, id);
      if (!w.empty()) out.warnings.push_back(w);
    }
  };
  const auto linear_response = [&](double omega) {
    const Eigen::VectorXd zero = Eigen::VectorXd::Zero(n);
    return Eigen::VectorXd(-problem.jacobian(zero, omega).leftCols(n).partialPivLu().solve(problem.residual(zero, omega)));
  };
  // From the linear response at the low end, then at the high end unless the first branch reached it there.
  {
    ContinuationBranch b = continue_branch(problem, linear_response(lo), lo, co);
    if (!b.summary.start_converged)
      out.warnings.push_back(fmt::format("the forced response cannot start from the linear response at Omega = {:.6g} rad/s: {}", lo,
                                         b.summary.message));
    else {
      note_legs(b, 0);
      branches.push_back(std::move(b));
    }
  }
  const auto seed = [&](const std::vector<double>& parameters, const std::vector<Eigen::VectorXd>& guesses, bool count) {
    if (parameters.empty() || guesses.empty() || static_cast<int>(branches.size()) >= options.max_branches) return;
    SeedOptions so;
    so.parameters = parameters;
    so.guesses = guesses;
    const SeededBranches s = seed_branches(problem, co, so, branches);
    if (count) {
      out.seeds.tried += s.summary.tried;
      out.seeds.converged += s.summary.converged;
      out.seeds.duplicates += s.summary.duplicates;
      out.seeds.branches += s.summary.branches;
    }
    for (const ContinuationBranch& b : s.branches) {
      if (static_cast<int>(branches.size()) >= options.max_branches) {
        out.warnings.push_back(fmt::format("stopped at {} branches (max_branches): more solutions were found", options.max_branches));
        break;
      }
      double smallest = std::numeric_limits<double>::infinity();
      for (const ContinuationPoint& p : b.points) smallest = std::min(smallest, p.u.norm());
      if (smallest > options.max_amplitude) {
        ++out.dropped;
        continue;
      }
      note_legs(b, static_cast<int>(branches.size()));
      branches.push_back(b);
    }
  };
  seed({hi}, {linear_response(hi)}, false);
  if (branches.empty())
    out.warnings.push_back(fmt::format("the forced response cannot start from the linear response at either end of [{:.6g}, {:.6g}] rad/s",
                                       lo, hi));

  // Isolas: a grid of amplitudes and phases per pair at interior frequencies, and the caller's guesses.
  std::vector<double> parameters;
  for (int k = 1; k <= options.seed_frequencies; ++k) parameters.push_back(lo + (hi - lo) * k / (options.seed_frequencies + 1));
  std::vector<Eigen::VectorXd> guesses{Eigen::VectorXd::Zero(n)};
  for (int j = 0; j < model.modes(); ++j) {
    std::vector<Eigen::VectorXd> grown;
    for (const Eigen::VectorXd& g : guesses) {
      grown.push_back(g);  // pair j at rest
      for (int a = 1; a <= options.seed_amplitudes; ++a)
        for (int phase = 0; phase < 4; ++phase) {
          Eigen::VectorXd h = g;
          const cd w = std::polar(options.max_seed_amplitude * a / options.seed_amplitudes, (phase + 0.5) * std::numbers::pi / 2);
          h(2 * j) = w.real();
          h(2 * j + 1) = w.imag();
          grown.push_back(h);
        }
    }
    guesses = std::move(grown);
    if (guesses.size() > 4000) break;  // 8 pairs would be 13^8: the first pairs' grid only
  }
  for (const Eigen::VectorXd& g : options.guesses) guesses.push_back(g / U);
  seed(parameters, guesses, true);

  // The other branch through every branch point, until no new one appears.
  for (std::size_t b = 0; options.branch_switching && b < branches.size(); ++b)
    for (std::size_t e = 0; e < branches[b].bifurcations.size(); ++e) {
      const Bifurcation bp = branches[b].bifurcations[e];
      if (bp.type != BifurcationType::branch_point || !bp.located) continue;
      if (static_cast<int>(branches.size()) >= options.max_branches) break;
      ContinuationBranch other = continue_from_branch_point(problem, bp, co);
      // A known branch when its points a few steps from the branch point lie on one.
      const std::size_t s = static_cast<std::size_t>(other.start_index);
      bool known = other.points.size() < 2;
      for (std::size_t k : {s + 3, s >= 3 ? s - 3 : other.points.size()})
        if (k < other.points.size() && detail::on_branches(other.points[k].u, other.points[k].mu, co.parameter_weight, branches)) known = true;
      if (known) continue;
      note_legs(other, static_cast<int>(branches.size()));
      branches.push_back(std::move(other));
    }

  // Back to physical units.
  for (ContinuationBranch& b : branches) detail::unscale(b, U, reference);
  out.branches = std::move(branches);
  return out;
}

}  // namespace ssmkit::ssm
