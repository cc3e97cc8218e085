#include <ssmkit/ssm/polar_dynamics.hpp>

#include <ssmkit/core/error.hpp>

#include <algorithm>
#include <cmath>
#include <functional>
#include <limits>
#include <numbers>
#include <sstream>

namespace ssmkit::ssm {

namespace {

using cd = std::complex<double>;

bool finite(cd z) { return std::isfinite(z.real()) && std::isfinite(z.imag()); }

// Bisection for a sign change of f on [lo, hi] (f(lo) and f(hi) of different "inside" state,
// inside(x) = f(x) >= 0): returns the end of the final bracket on the inside, to the last bit.
double bisect(const std::function<double(double)>& f, double lo, double hi) {
  const bool lo_inside = f(lo) >= 0;
  for (int it = 0; it < 200; ++it) {
    const double mid = 0.5 * (lo + hi);
    if (mid <= std::min(lo, hi) || mid >= std::max(lo, hi)) break;
    if ((f(mid) >= 0) == lo_inside)
      lo = mid;
    else
      hi = mid;
  }
  return lo_inside ? lo : hi;
}

// One rho interval of the level set where eps^2|f|^2 - a^2 >= 0. Its curve is Omega_- for rho
// ascending, then Omega_+ back: closed when both ends are turning points (D = 0).
struct Interval {
  double r0 = 0, r1 = 0;
  bool left_root = false;   // r0 is a turning point; otherwise r0 is small enough that the curve is outside the range
  bool right_root = false;  // r1 is a turning point; otherwise r1 = rho_max (truncated)
};

struct Node {
  double u = 0;       // curve parameter: [0, 1] Omega_- half, [1, 2] Omega_+ half, taken mod 2 (closed curves wrap)
  bool plus = false;  // which half (decides u = 1 on a curve truncated at rho_max)
  double rho = 0;
  double omega = 0;
};

class CurveSampler {
 public:
  CurveSampler(const PolarNormalForm& form, double level, const Interval& iv, double omega_lo, double omega_hi)
      : form_(form), level_(level), iv_(iv), lo_(omega_lo), hi_(omega_hi) {}

  // rho on one half, s in [0, 1]: clustered (d rho / ds = 0) at turning points, where Omega ~ sqrt(rho - r).
  [[nodiscard]] double rho_of(double s) const {
    if (s <= 0) return iv_.r0;
    if (s >= 1) return iv_.r1;
    const double L = iv_.r1 - iv_.r0;
    constexpr double pi = std::numbers::pi;
    if (iv_.left_root && iv_.right_root) return iv_.r0 + L * 0.5 * (1 - std::cos(pi * s));
    if (iv_.left_root) return iv_.r0 + L * (1 - std::cos(0.5 * pi * s));
    if (iv_.right_root) return iv_.r0 + L * std::sin(0.5 * pi * s);
    return iv_.r0 + L * s;
  }

  [[nodiscard]] Node node(double u, bool plus_hint) const {
    const double v = u > 2 ? u - 2 : u;
    const bool minus = v < 1 || (v == 1 && !plus_hint);
    const double s = minus ? v : 2 - v;
    const double rho = rho_of(s);
    const bool at_root = (s <= 0 && iv_.left_root) || (s >= 1 && iv_.right_root);
    const double a = form_.a(rho);
    const double d = at_root ? 0.0 : std::max(0.0, (level_ - a) * (level_ + a));
    const double shift = std::sqrt(d) / rho;
    const double scaled = form_.b(rho) + (minus ? -shift : shift);  // h Omega
    return {u, !minus, rho, scaled / form_.harmonic};
  }

  // -1 below the range, 0 inside, +1 above.
  [[nodiscard]] int side(const Node& n) const { return n.omega < lo_ ? -1 : (n.omega > hi_ ? 1 : 0); }

  [[nodiscard]] double distance(const Node& p, const Node& q, double rho_scale) const {
    return std::hypot((p.omega - q.omega) / (hi_ - lo_), (p.rho - q.rho) / rho_scale);
  }

  // Nodes on [u0, u1], refined until consecutive nodes are within tol (relative); segments
  // entirely on one side outside the range are not refined.
  void sample(double u0, double u1, int initial, double tol, double rho_scale, std::vector<Node>& out, int& budget,
              bool& exhausted) const {
    const bool plus = u0 >= 1;
    Node prev = node(u0, plus);
    out.push_back(prev);
    for (int j = 1; j <= initial; ++j) {
      const Node next = node(u0 + (u1 - u0) * j / initial, plus);
      refine(prev, next, tol, rho_scale, out, budget, exhausted, 0);
      prev = next;
    }
  }

  // Where Omega(u) crosses `bound` between a and b (one on each side of it).
  [[nodiscard]] Node crossing(Node a, Node b, double bound) const {
    const bool a_below = a.omega < bound;
    for (int it = 0; it < 200; ++it) {
      const double um = 0.5 * (a.u + b.u);
      if (um <= std::min(a.u, b.u) || um >= std::max(a.u, b.u)) break;
      const Node m = node(um, a.plus);
      if ((m.omega < bound) == a_below)
        a = m;
      else
        b = m;
    }
    return side(a) == 0 ? a : b;  // the end inside [lo, hi]
  }

  // Where the stability changes between a and b (of different stability): the final bracket,
  // both ends, a ~1e-16 apart in the parameter (a fold or a Hopf point sits between them).
  [[nodiscard]] std::pair<Node, Node> stability_change(Node a, Node b, double eps) const {
    const bool a_stable = make_fixed_point(form_, eps, a.omega, a.rho).stable;
    for (int it = 0; it < 200; ++it) {
      const double um = 0.5 * (a.u + b.u);
      if (um <= std::min(a.u, b.u) || um >= std::max(a.u, b.u)) break;
      const Node m = node(um, a.plus);
      if (make_fixed_point(form_, eps, m.omega, m.rho).stable == a_stable)
        a = m;
      else
        b = m;
    }
    return {a, b};
  }

  [[nodiscard]] double lo() const { return lo_; }
  [[nodiscard]] double hi() const { return hi_; }

 private:
  void refine(const Node& a, const Node& b, double tol, double rho_scale, std::vector<Node>& out, int& budget,
              bool& exhausted, int depth) const {
    const int sa = side(a), sb = side(b);
    const bool outside_together = sa == sb && sa != 0;
    if (!outside_together && depth < 60 && distance(a, b, rho_scale) > tol) {
      if (budget <= 0) {
        exhausted = true;
      } else {
        --budget;
        const Node m = node(0.5 * (a.u + b.u), a.plus);
        refine(a, m, tol, rho_scale, out, budget, exhausted, depth + 1);
        refine(m, b, tol, rho_scale, out, budget, exhausted, depth + 1);
        return;
      }
    }
    out.push_back(b);
  }

  const PolarNormalForm& form_;
  double level_;
  Interval iv_;
  double lo_, hi_;
};

void require_forcing(const PolarNormalForm& form, double eps) {
  require(std::isfinite(eps) && eps > 0, "eps", eps, "a finite value > 0");
  require(std::abs(form.forcing) > 0, "PolarNormalForm.forcing", form.forcing,
          "nonzero: a forced response needs the resonant forcing coefficient f");
}

}  // namespace

// ---------------------------------------------------------------- PolarNormalForm

void PolarNormalForm::validate() const {
  Violations v;
  v.require(finite(lambda), "PolarNormalForm.lambda", lambda, "finite");
  v.require(lambda.imag() > 0, "PolarNormalForm.lambda", lambda,
            "Im lambda > 0 (q follows the member of the pair with positive frequency)");
  for (std::size_t k = 0; k < gamma.size(); ++k)
    v.require(finite(gamma[k]), "PolarNormalForm.gamma[" + std::to_string(k) + "]", gamma[k], "finite");
  v.require(finite(forcing), "PolarNormalForm.forcing", forcing, "finite");
  v.require(harmonic >= 1, "PolarNormalForm.harmonic", harmonic, "an integer >= 1");
  v.throw_if_any("PolarNormalForm");
}

double PolarNormalForm::a_over_rho(double rho) const {
  // Horner in r2 = rho^2: Re lambda + sum_k Re gamma_k r2^k.
  const double r2 = rho * rho;
  double s = 0;
  for (auto k = gamma.size(); k-- > 0;) s = (s + gamma[k].real()) * r2;
  return lambda.real() + s;
}

double PolarNormalForm::a(double rho) const { return rho * a_over_rho(rho); }

double PolarNormalForm::b(double rho) const {
  const double r2 = rho * rho;
  double s = 0;
  for (auto k = gamma.size(); k-- > 0;) s = (s + gamma[k].imag()) * r2;
  return lambda.imag() + s;
}

double PolarNormalForm::da(double rho) const {
  // Re lambda + sum (2k+1) Re gamma_k rho^{2k}
  const double r2 = rho * rho;
  double s = 0;
  for (auto k = gamma.size(); k-- > 0;) s = (s + (2.0 * static_cast<double>(k + 1) + 1) * gamma[k].real()) * r2;
  return lambda.real() + s;
}

double PolarNormalForm::db(double rho) const {
  // sum 2k Im gamma_k rho^{2k-1}
  const double r2 = rho * rho;
  double s = 0;
  for (auto k = gamma.size(); k-- > 0;) s = s * r2 + 2.0 * static_cast<double>(k + 1) * gamma[k].imag();
  return gamma.empty() ? 0.0 : s * rho;
}

// ---------------------------------------------------------------- backbone

void BackboneOptions::validate() const {
  Violations v;
  v.require(std::isfinite(rho_max) && rho_max > 0, "BackboneOptions.rho_max", rho_max, "a finite value > 0");
  v.require(points >= 2, "BackboneOptions.points", points, "an integer >= 2");
  v.throw_if_any("BackboneOptions");
}

std::vector<BackbonePoint> backbone(const PolarNormalForm& form, const BackboneOptions& options) {
  form.validate();
  options.validate();
  std::vector<BackbonePoint> out;
  out.reserve(static_cast<std::size_t>(options.points));
  for (int i = 0; i < options.points; ++i) {
    const double rho = options.rho_max * i / (options.points - 1);
    const double rate = -form.a_over_rho(rho);
    const double freq = form.b(rho);
    out.push_back({rho, freq, rate / std::abs(freq), rate});
  }
  return out;
}

// ---------------------------------------------------------------- polar system

std::array<double, 2> polar_vector_field(const PolarNormalForm& form, double eps, double omega, double rho,
                                         double psi) {
  const cd g = eps * form.forcing * std::exp(cd(0, -psi));
  return {form.a(rho) + g.real(), form.b(rho) - form.harmonic * omega + g.imag() / rho};
}

std::array<double, 4> polar_jacobian(const PolarNormalForm& form, double eps, double omega, double rho, double psi) {
  (void)omega;  // the Jacobian does not depend on Omega explicitly
  const cd g = eps * form.forcing * std::exp(cd(0, -psi));
  // d/dpsi Re(g) = Im(g), d/dpsi Im(g) = -Re(g)
  return {form.da(rho), g.imag(), form.db(rho) - g.imag() / (rho * rho), -g.real() / rho};
}

FixedPoint make_fixed_point(const PolarNormalForm& form, double eps, double omega, double rho) {
  FixedPoint p;
  p.omega = omega;
  p.rho = rho;
  // a + i rho (b - h Omega) = -eps f e^{-i psi}
  const cd z = cd(form.a(rho), rho * (form.b(rho) - form.harmonic * omega));
  p.psi = std::arg(eps * form.forcing) - std::arg(-z);
  if (p.psi <= -std::numbers::pi) p.psi += 2 * std::numbers::pi;
  if (p.psi > std::numbers::pi) p.psi -= 2 * std::numbers::pi;
  const auto J = polar_jacobian(form, eps, omega, rho, p.psi);
  const double tr = J[0] + J[3], det = J[0] * J[3] - J[1] * J[2];
  const cd root = std::sqrt(cd(0.25 * tr * tr - det, 0.0));
  p.eigenvalues = {0.5 * tr + root, 0.5 * tr - root};
  p.stable = p.eigenvalues[0].real() < 0 && p.eigenvalues[1].real() < 0;
  return p;
}

double orbit_phase(const PolarNormalForm& form, const FixedPoint& point, double t) {
  return form.harmonic * point.omega * t + point.psi;
}

std::complex<double> master_coordinate(const PolarNormalForm& form, const FixedPoint& point, double t) {
  return std::polar(point.rho, orbit_phase(form, point, t));
}

std::vector<FixedPoint> fixed_points_at(const PolarNormalForm& form, double eps, double omega, double rho_max,
                                        int rho_points) {
  form.validate();
  require_forcing(form, eps);
  require(std::isfinite(omega) && omega > 0, "omega", omega, "a finite value > 0 (rad/s)");
  require(std::isfinite(rho_max) && rho_max > 0, "rho_max", rho_max, "a finite value > 0");
  require(rho_points >= 16, "rho_points", rho_points, "an integer >= 16");
  const double level = eps * std::abs(form.forcing);
  const double scaled = form.harmonic * omega;
  // inside(rho) >= 0  <=>  |a + i rho (b - h Omega)| <= eps |f|; at rho -> 0 it is inside.
  const auto inside = [&](double rho) { return level - std::abs(cd(form.a(rho), rho * (form.b(rho) - scaled))); };
  std::vector<FixedPoint> out;
  double prev = 0;
  bool prev_in = true;
  for (int i = 1; i <= rho_points; ++i) {
    const double rho = rho_max * i / rho_points;
    const bool in = inside(rho) >= 0;
    if (in != prev_in) {
      const double lo = prev > 0 ? prev : rho * 1e-12;
      out.push_back(make_fixed_point(form, eps, omega, bisect(inside, lo, rho)));
    }
    prev = rho;
    prev_in = in;
  }
  return out;
}

// ---------------------------------------------------------------- forced response

void ForcedResponseOptions::validate() const {
  Violations v;
  v.require(std::isfinite(epsilon) && epsilon > 0, "ForcedResponseOptions.epsilon", epsilon, "a finite value > 0");
  v.require(std::isfinite(omega_min) && omega_min > 0, "ForcedResponseOptions.omega_min", omega_min,
            "a finite value > 0 (rad/s)");
  v.require(std::isfinite(omega_max) && omega_max > omega_min, "ForcedResponseOptions.omega_max", omega_max,
            "finite and > omega_min = " + to_display(omega_min));
  v.require(std::isfinite(rho_max) && rho_max > 0, "ForcedResponseOptions.rho_max", rho_max, "a finite value > 0");
  v.require(rho_points >= 16, "ForcedResponseOptions.rho_points", rho_points, "an integer >= 16");
  v.require(std::isfinite(tolerance) && tolerance > 0 && tolerance <= 0.1, "ForcedResponseOptions.tolerance",
            tolerance, "in (0, 0.1]");
  v.require(max_points >= 100, "ForcedResponseOptions.max_points", max_points, "an integer >= 100");
  v.throw_if_any("ForcedResponseOptions");
}

ForcedResponse forced_response(const PolarNormalForm& form, const ForcedResponseOptions& options) {
  form.validate();
  options.validate();
  require_forcing(form, options.epsilon);
  const double eps = options.epsilon;
  const double level = eps * std::abs(form.forcing);
  const double lo = options.omega_min, hi = options.omega_max;
  ForcedResponse result;
  auto& summary = result.summary;

  // 1. Turning points: sign changes of phi = eps|f| - |a| on the grid, refined by bisection.
  const auto phi = [&](double rho) { return level - std::abs(form.a(rho)); };
  std::vector<Interval> intervals;
  Interval current;  // starts at rho -> 0, where phi = eps|f| > 0
  bool open = true;
  double prev = 0;
  for (int i = 1; i <= options.rho_points; ++i) {
    const double rho = options.rho_max * i / options.rho_points;
    const bool in = phi(rho) >= 0;
    if (in != open) {
      const double r = bisect(phi, prev > 0 ? prev : rho * 1e-12, rho);
      if (open) {
        current.r1 = r;
        current.right_root = true;
        intervals.push_back(current);
      } else {
        current = Interval{r, 0, true, false};
      }
      open = in;
    }
    prev = rho;
  }
  if (open) {
    current.r1 = options.rho_max;
    current.right_root = false;
    intervals.push_back(current);
  }
  summary.level_set_intervals = static_cast<int>(intervals.size());

  // The interval from rho -> 0 is unbounded in Omega (Omega_+- ~ b +- eps|f|/rho): start it where
  // both halves are outside the range.
  if (!intervals.empty() && !intervals.front().left_root) {
    Interval& first = intervals.front();
    const double h = form.harmonic;
    double r = 0.5 * first.r1;
    for (int it = 0; it < 2000; ++it) {
      const double a = form.a(r);
      const double shift = std::sqrt(std::max(0.0, (level - a) * (level + a))) / r;
      if ((form.b(r) - shift) / h < lo && (form.b(r) + shift) / h > hi) break;
      r *= 0.5;
    }
    first.r0 = r;
  }

  // 2. Each interval's curve, sampled adaptively, then cut to [lo, hi].
  int budget = options.max_points;
  constexpr int initial = 128;  // nodes per half before refinement
  for (std::size_t k = 0; k < intervals.size(); ++k) {
    const Interval& iv = intervals[k];
    const std::size_t branches_before = result.branches.size();
    const CurveSampler sampler(form, level, iv, lo, hi);
    const double rho_scale = iv.r1 - (iv.left_root ? iv.r0 : 0.0);
    std::vector<Node> minus, plus;
    sampler.sample(0.0, 1.0, initial, options.tolerance, rho_scale, minus, budget, summary.point_budget_exhausted);
    sampler.sample(1.0, 2.0, initial, options.tolerance, rho_scale, plus, budget, summary.point_budget_exhausted);

    // Pieces of the curve in parameter order; a closed curve is walked once around from a node
    // outside the range (if any), so that a piece is never split at the parameter's origin.
    std::vector<std::vector<Node>> pieces;
    const bool closed = iv.left_root && iv.right_root;
    bool whole = false;
    if (iv.right_root) {
      std::vector<Node> all = minus;
      all.insert(all.end(), plus.begin() + 1, plus.end());
      if (closed) {
        all.pop_back();  // u = 2 repeats u = 0
        std::size_t start = 0;
        while (start < all.size() && sampler.side(all[start]) == 0) ++start;
        whole = start == all.size();  // entirely inside: one closed branch from u = 0
        if (whole) start = 0;
        std::vector<Node> rotated(all.begin() + static_cast<std::ptrdiff_t>(start), all.end());
        for (std::size_t i = 0; i <= start; ++i) {
          Node n = all[i];
          n.u += 2;  // once around: the parameter keeps increasing (node() takes it mod 2)
          rotated.push_back(n);
        }
        pieces.push_back(std::move(rotated));
      } else {
        pieces.push_back(std::move(all));
      }
    } else {
      pieces.push_back(std::move(minus));  // ends at rho_max
      std::vector<Node> rest(plus.begin(), plus.end());
      pieces.push_back(std::move(rest));   // starts at rho_max
    }

    for (std::size_t pi = 0; pi < pieces.size(); ++pi) {
      const auto& nodes = pieces[pi];
      ForcedResponseBranch branch;
      branch.interval = static_cast<int>(k);
      const auto is_rho_max_end = [&](std::size_t idx) {
        return !iv.right_root && ((pi == 0 && idx + 1 == nodes.size()) || (pi == 1 && idx == 0));
      };
      const auto flush = [&]() {
        if (branch.points.size() >= 2) result.branches.push_back(branch);
        branch.closed = false;
        branch.points.clear();
        branch.reaches_rho_max = false;
      };
      Node last;
      const auto add = [&](const Node& n) {
        FixedPoint p = make_fixed_point(form, eps, n.omega, n.rho);
        if (!branch.points.empty() && branch.points.back().stable != p.stable) {
          const auto [before, after] = sampler.stability_change(last, n, eps);
          branch.points.push_back(make_fixed_point(form, eps, before.omega, before.rho));
          branch.points.push_back(make_fixed_point(form, eps, after.omega, after.rho));
        }
        branch.points.push_back(p);
        last = n;
      };
      for (std::size_t i = 0; i < nodes.size(); ++i) {
        const int s = sampler.side(nodes[i]);
        if (i > 0) {
          const int sp = sampler.side(nodes[i - 1]);
          if (sp != s) {
            if (sp != 0) add(sampler.crossing(nodes[i - 1], nodes[i], sp < 0 ? lo : hi));  // entering
            if (sp != 0 && s != 0) {  // passed over the whole range in one step
              add(sampler.crossing(nodes[i - 1], nodes[i], s < 0 ? lo : hi));
              flush();
            }
            if (sp == 0 && s != 0) {  // leaving
              add(sampler.crossing(nodes[i - 1], nodes[i], s < 0 ? lo : hi));
              flush();
            }
          }
        }
        if (s == 0) {
          add(nodes[i]);
          if (is_rho_max_end(i)) branch.reaches_rho_max = true;
        }
      }
      branch.closed = whole;
      flush();
    }
    if (iv.left_root && iv.right_root && result.branches.size() > branches_before) ++summary.isolas;
  }

  // 3. Summary.
  for (const auto& br : result.branches) {
    summary.points += static_cast<int>(br.points.size());
    summary.reaches_rho_max = summary.reaches_rho_max || br.reaches_rho_max;
    for (std::size_t i = 1; i < br.points.size(); ++i)
      if (br.points[i].stable != br.points[i - 1].stable) ++summary.folds;
  }
  double bmin = std::numeric_limits<double>::infinity(), bmax = -bmin;
  for (int i = 0; i <= options.rho_points; ++i) {
    const double b = form.b(options.rho_max * i / options.rho_points) / form.harmonic;
    bmin = std::min(bmin, b);
    bmax = std::max(bmax, b);
  }
  summary.range_misses_backbone = hi < bmin || lo > bmax;
  std::ostringstream msg;
  if (result.branches.empty() || summary.range_misses_backbone)
    msg << (result.branches.empty() ? "no fixed point" : "only off-resonant fixed points") << " with Omega in [" << lo
        << ", " << hi << "] rad/s for rho <= " << options.rho_max << "; the backbone spans Omega in [" << bmin << ", "
        << bmax << "] rad/s there (the normal form keeps only the resonant forcing term): move the range to it";
  if (summary.reaches_rho_max)
    msg << (msg.tellp() > 0 ? "; " : "") << "the response curve leaves through rho_max = " << options.rho_max
        << ": raise rho_max (where the SSM still converges) or accept the truncation";
  if (summary.point_budget_exhausted)
    msg << (msg.tellp() > 0 ? "; " : "") << "max_points = " << options.max_points
        << " reached: the curve is coarser than tolerance somewhere (raise max_points or tolerance)";
  summary.message = msg.str();
  return result;
}

}  // namespace ssmkit::ssm
