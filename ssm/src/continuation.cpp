#include <ssmkit/ssm/continuation.hpp>

#include <ssmkit/core/error.hpp>

#include <Eigen/Eigenvalues>
#include <Eigen/LU>
#include <Eigen/SVD>

#include <algorithm>
#include <array>
#include <cmath>
#include <complex>
#include <limits>
#include <numbers>
#include <optional>
#include <sstream>
#include <utility>

namespace ssmkit::ssm {

const char* to_string(BifurcationType type) {
  switch (type) {
    case BifurcationType::fold: return "fold";
    case BifurcationType::hopf: return "hopf";
    case BifurcationType::branch_point: return "branch_point";
  }
  return "?";
}

const char* to_string(ContinuationStop stop) {
  switch (stop) {
    case ContinuationStop::not_run: return "not_run";
    case ContinuationStop::parameter_bound: return "parameter_bound";
    case ContinuationStop::max_points: return "max_points";
    case ContinuationStop::step_too_small: return "step_too_small";
    case ContinuationStop::closed_loop: return "closed_loop";
  }
  return "?";
}

void ContinuationOptions::validate() const {
  Violations v;
  const bool range_finite = std::isfinite(mu_min) && std::isfinite(mu_max);
  v.require(std::isfinite(mu_min), "ContinuationOptions.mu_min", mu_min, "finite");
  v.require(std::isfinite(mu_max), "ContinuationOptions.mu_max", mu_max, "finite");
  if (range_finite) v.require(mu_min < mu_max, "ContinuationOptions.mu_max", mu_max, "> mu_min = " + to_display(mu_min));
  v.require(std::isfinite(parameter_weight) && parameter_weight > 0, "ContinuationOptions.parameter_weight",
            parameter_weight, "finite and > 0");
  v.require(std::isfinite(min_step) && min_step > 0, "ContinuationOptions.min_step", min_step, "finite and > 0");
  v.require(std::isfinite(max_step) && max_step >= min_step, "ContinuationOptions.max_step", max_step,
            "finite and >= min_step = " + to_display(min_step));
  v.require(std::isfinite(initial_step) && initial_step >= min_step && initial_step <= max_step,
            "ContinuationOptions.initial_step", initial_step,
            "in [min_step, max_step] = [" + to_display(min_step) + ", " + to_display(max_step) + "]");
  v.require(std::isfinite(step_growth) && step_growth > 1, "ContinuationOptions.step_growth", step_growth,
            "finite and > 1");
  v.require(easy_iterations >= 1, "ContinuationOptions.easy_iterations", easy_iterations, ">= 1");
  v.require(max_newton_iterations >= 1, "ContinuationOptions.max_newton_iterations", max_newton_iterations, ">= 1");
  v.require(std::isfinite(residual_tolerance) && residual_tolerance > 0, "ContinuationOptions.residual_tolerance",
            residual_tolerance, "finite and > 0");
  v.require(std::isfinite(step_tolerance) && step_tolerance > 0, "ContinuationOptions.step_tolerance", step_tolerance,
            "finite and > 0");
  v.require(max_turn_angle > 0 && max_turn_angle <= std::numbers::pi / 2, "ContinuationOptions.max_turn_angle",
            max_turn_angle, "in (0, pi/2] rad");
  v.require(max_points >= 1, "ContinuationOptions.max_points", max_points, ">= 1");
  v.require(std::isfinite(event_tolerance) && event_tolerance > 0, "ContinuationOptions.event_tolerance",
            event_tolerance, "finite and > 0");
  v.throw_if_any("ContinuationOptions");
}

void SeedOptions::validate() const {
  Violations v;
  v.require(!parameters.empty(), "SeedOptions.parameters", "[]", "at least one mu");
  for (std::size_t k = 0; k < parameters.size(); ++k)
    v.require(std::isfinite(parameters[k]), "SeedOptions.parameters[" + std::to_string(k) + "]", parameters[k],
              "finite");
  v.require(!guesses.empty(), "SeedOptions.guesses", "[]", "at least one guess");
  for (std::size_t k = 0; k < guesses.size(); ++k)
    v.require(guesses[k].allFinite(), "SeedOptions.guesses[" + std::to_string(k) + "]", "non-finite entries",
              "finite");
  v.require(max_newton_iterations >= 1, "SeedOptions.max_newton_iterations", max_newton_iterations, ">= 1");
  v.require(duplicate_tolerance > 0 && duplicate_tolerance < 1, "SeedOptions.duplicate_tolerance",
            duplicate_tolerance, "in (0, 1)");
  v.throw_if_any("SeedOptions");
}

namespace {

constexpr int kStartIterations = 40;  // damped Newton at the start's mu (continuation.hpp)
// A branch point's position along a branch crossing it is determined to ~sqrt(eps) (1 + |y|) at best:
// F is quadratic across the two branches there, so a rounding error e in F moves the corrected point by
// ~e / (distance to the branch point). A fold within this of it is the same event.
constexpr double kBranchPointAccuracy = 1e-6;

using Eigen::MatrixXd;
using Eigen::VectorXd;
using cd = std::complex<double>;

int sign_of(double x) { return (x > 0) - (x < 0); }

// The problem in y = (u, w mu): F(y) and F_y = [F_u | F_mu / w]. Wrong sizes are misuse (thrown);
// non-finite values are numerical outcomes (the caller rejects the step).
class Scaled {
 public:
  Scaled(const ContinuationProblem& problem, Eigen::Index n, double weight) : p_(problem), n_(n), w_(weight) {}

  [[nodiscard]] Eigen::Index n() const { return n_; }
  [[nodiscard]] double weight() const { return w_; }
  [[nodiscard]] double mu(const VectorXd& y) const { return y(n_) / w_; }

  [[nodiscard]] VectorXd scaled(const VectorXd& u, double mu) const {
    VectorXd y(n_ + 1);
    y.head(n_) = u;
    y(n_) = w_ * mu;
    return y;
  }

  [[nodiscard]] VectorXd residual(const VectorXd& y) const {
    VectorXd f = p_.residual(y.head(n_), mu(y));
    if (f.size() != n_)
      throw Error("ContinuationProblem.residual", "a vector of size " + std::to_string(f.size()),
                  "size n = " + std::to_string(n_) + " (the size of u)");
    return f;
  }

  [[nodiscard]] MatrixXd jacobian(const VectorXd& y) const {
    MatrixXd j = p_.jacobian(y.head(n_), mu(y));
    if (j.rows() != n_ || j.cols() != n_ + 1)
      throw Error("ContinuationProblem.jacobian",
                  "a " + std::to_string(j.rows()) + " x " + std::to_string(j.cols()) + " matrix",
                  std::to_string(n_) + " x " + std::to_string(n_ + 1) + " ([dF/du | dF/dmu])");
    j.col(n_) /= w_;
    return j;
  }

  // (du/ds, dmu/ds) from a scaled unit tangent.
  [[nodiscard]] VectorXd unscaled_tangent(const VectorXd& t) const {
    VectorXd out = t;
    out(n_) /= w_;
    return out;
  }

 private:
  const ContinuationProblem& p_;
  Eigen::Index n_;
  double w_;
};

// Newton's convergence: ||F||_inf <= residual_tolerance and either the last update is small,
// |dy| <= step_tolerance (1 + |y|), or F is at rounding level, ||F||_inf <= 100 eps ||F_y||_inf (1 + |y|_inf):
// near a branch point the corrector's matrix is nearly singular and the update is rounding amplified by
// its inverse, measuring the conditioning rather than the distance to the curve.
bool converged(const VectorXd& f, const VectorXd& dy, const VectorXd& y, const MatrixXd& j,
               const ContinuationOptions& o) {
  const double fn = f.lpNorm<Eigen::Infinity>();
  if (fn > o.residual_tolerance) return false;
  if (dy.norm() <= o.step_tolerance * (1 + y.norm())) return true;
  constexpr double eps = std::numeric_limits<double>::epsilon();
  return fn <= 100 * eps * j.lpNorm<Eigen::Infinity>() * (1 + y.lpNorm<Eigen::Infinity>());
}

struct Corrected {
  VectorXd y;
  VectorXd f;
  MatrixXd jacobian;  // F_y at y
  int iterations = 0;
  bool converged = false;
  std::string failure;  // why not
};

// Newton on [F(y); normal^T y - target] = 0 from y (full Newton, dense LU), converged as converged() says.
Corrected correct(const Scaled& s, VectorXd y, const VectorXd& normal, double target, const ContinuationOptions& o,
                  int max_iterations) {
  Corrected c;
  const Eigen::Index n = s.n();
  VectorXd f = s.residual(y);
  if (!f.allFinite()) {
    c.failure = "the residual is not finite at the predictor";
    return c;
  }
  MatrixXd a(n + 1, n + 1);
  VectorXd rhs(n + 1);
  for (int it = 1; it <= max_iterations; ++it) {
    const MatrixXd j = s.jacobian(y);
    if (!j.allFinite()) {
      c.failure = "the Jacobian is not finite";
      return c;
    }
    a.topRows(n) = j;
    a.row(n) = normal.transpose();
    rhs.head(n) = -f;
    rhs(n) = target - normal.dot(y);
    const VectorXd dy = a.fullPivLu().solve(rhs);
    if (!dy.allFinite()) {
      c.failure = "the corrector's matrix is singular";
      return c;
    }
    y += dy;
    f = s.residual(y);
    if (!f.allFinite()) {
      c.failure = "the residual is not finite";
      return c;
    }
    if (converged(f, dy, y, j, o)) {
      c.iterations = it;
      c.jacobian = s.jacobian(y);
      if (!c.jacobian.allFinite()) {
        c.failure = "the Jacobian is not finite";
        return c;
      }
      c.converged = true;
      c.y = std::move(y);
      c.f = std::move(f);
      return c;
    }
  }
  std::ostringstream why;
  why << "the corrector did not converge in " << max_iterations << " iterations (||F||_inf = "
      << f.lpNorm<Eigen::Infinity>() << ")";
  c.failure = why.str();
  c.iterations = max_iterations;
  return c;
}

// The unit null vector of F_y (n x (n+1)), oriented along `reference` (when given).
VectorXd null_vector(const MatrixXd& j, const VectorXd* reference) {
  const Eigen::JacobiSVD<MatrixXd> svd(j, Eigen::ComputeFullV);
  VectorXd t = svd.matrixV().col(j.cols() - 1);
  if (reference && t.dot(*reference) < 0) t = -t;
  return t;
}

// The unit vector nearest `v` in the span of the right singular vectors of F_y's two smallest singular
// values (its null space at a branch point).
VectorXd project_on_null_plane(const MatrixXd& j, const VectorXd& v) {
  const Eigen::JacobiSVD<MatrixXd> svd(j, Eigen::ComputeFullV);
  const Eigen::Index n = j.rows();
  const VectorXd v1 = svd.matrixV().col(n - 1), v2 = svd.matrixV().col(n);
  VectorXd p = v1.dot(v) * v1 + v2.dot(v) * v2;
  return p / p.norm();
}

// Sign of the bialternate product det(2 A (.) I) = prod_{i<j} (lambda_i + lambda_j) from A's eigenvalues:
// a complex pair contributes sign(Re); a pair of reals sign(r_i + r_j); every other factor comes with its
// conjugate and is positive.
int hopf_sign(const Eigen::VectorXcd& ev) {
  std::vector<double> reals;
  int sign = 1;
  for (Eigen::Index i = 0; i < ev.size(); ++i) {
    if (ev(i).imag() == 0)
      reals.push_back(ev(i).real());
    else if (ev(i).imag() > 0)
      sign *= sign_of(ev(i).real());
  }
  for (std::size_t i = 0; i < reals.size(); ++i)
    for (std::size_t k = i + 1; k < reals.size(); ++k) sign *= sign_of(reals[i] + reals[k]);
  return sign;
}

struct Tests {
  int fold = 0, branch = 0, hopf = 0;
};

// One accepted point in scaled form, with what the test functions need.
struct Node {
  VectorXd y;
  VectorXd t;  // scaled unit tangent, oriented along the leg
  MatrixXd jacobian;
  Eigen::VectorXcd eigenvalues;
  Tests tests;
  int iterations = 0;
  double residual = 0;
  double arclength = 0;  // along the leg (>= 0)
};

Node make_node(const Corrected& c, const VectorXd& reference_tangent) {
  Node node;
  node.y = c.y;
  node.jacobian = c.jacobian;
  node.t = null_vector(c.jacobian, &reference_tangent);
  const Eigen::Index n = c.jacobian.rows();
  node.eigenvalues = Eigen::EigenSolver<MatrixXd>(c.jacobian.leftCols(n), false).eigenvalues();
  node.tests.fold = sign_of(node.t(n));
  MatrixXd bordered(n + 1, n + 1);
  bordered.topRows(n) = c.jacobian;
  bordered.row(n) = node.t.transpose();
  node.tests.branch = sign_of(bordered.partialPivLu().determinant());
  node.tests.hopf = hopf_sign(node.eigenvalues);
  node.iterations = c.iterations;
  node.residual = c.f.lpNorm<Eigen::Infinity>();
  return node;
}

// Which kind of zero the Hopf test found: the complex pair nearest the imaginary axis against the real
// pair whose sum is nearest zero, both relative to their size. Returns Im of the pair when Hopf.
std::optional<double> hopf_frequency(const Eigen::VectorXcd& ev) {
  double best_complex = std::numeric_limits<double>::infinity(), frequency = 0;
  double best_real = std::numeric_limits<double>::infinity();
  std::vector<double> reals;
  for (Eigen::Index i = 0; i < ev.size(); ++i) {
    if (ev(i).imag() == 0) {
      reals.push_back(ev(i).real());
    } else if (ev(i).imag() > 0) {
      const double r = std::abs(ev(i).real()) / std::abs(ev(i));
      if (r < best_complex) {
        best_complex = r;
        frequency = ev(i).imag();
      }
    }
  }
  for (std::size_t i = 0; i < reals.size(); ++i)
    for (std::size_t k = i + 1; k < reals.size(); ++k) {
      const double scale = std::abs(reals[i]) + std::abs(reals[k]);
      if (scale > 0) best_real = std::min(best_real, std::abs(reals[i] + reals[k]) / scale);
    }
  if (best_complex <= best_real) return frequency;
  return std::nullopt;
}

struct LegEvent {
  Bifurcation bifurcation;  // u, mu, eigenvalues, frequency, bracket, located, type
  VectorXd t;               // scaled tangent along the leg
  int segment = 0;          // between leg nodes segment and segment + 1
  double arclength = 0;     // along the leg
};

struct Leg {
  std::vector<Node> nodes;  // nodes[0] is the start
  std::vector<LegEvent> events;
  ContinuationLeg summary;
  bool closed = false;
  int neutral_saddles = 0;
  int unlocated = 0;
};

class Tracer {
 public:
  Tracer(const Scaled& s, const ContinuationOptions& o) : s_(s), o_(o) {}

  // The leg from `start` along start.t. start_is_branch_point: the fold and branch-point tests are 0 there up
  // to rounding (the branch leaving a pitchfork has dmu/ds = 0), so the segments touching the start (the
  // first, and the last when the branch closes) report neither: what they would find is the start itself.
  Leg run(const Node& start, bool start_is_branch_point) const {
    Leg leg;
    leg.nodes.push_back(start);
    const Eigen::Index n = s_.n();
    const double lo = o_.mu_min * s_.weight(), hi = o_.mu_max * s_.weight();
    double h = o_.initial_step;
    while (true) {
      if (static_cast<int>(leg.nodes.size()) - 1 >= o_.max_points) {
        finish(leg, ContinuationStop::max_points,
               "stopped after max_points = " + std::to_string(o_.max_points) + " points at mu = " +
                   to_display(s_.mu(leg.nodes.back().y)));
        return leg;
      }
      const Node& prev = leg.nodes.back();
      const VectorXd predictor = prev.y + h * prev.t;
      Corrected c = correct(s_, predictor, prev.t, prev.t.dot(prev.y) + h, o_, o_.max_newton_iterations);
      std::string failure = c.failure;
      if (c.converged && (c.y - predictor).norm() > h) failure = "the corrector left the predictor's neighbourhood";
      std::optional<Node> next;
      if (failure.empty()) {
        next = make_node(c, prev.t);
        const double turn = std::acos(std::clamp(next->t.dot(prev.t), -1.0, 1.0));
        if (turn > o_.max_turn_angle)
          failure = "the tangent turned by " + to_display(turn) + " rad > max_turn_angle";
      }
      bool at_bound = false;
      if (failure.empty() && (next->y(n) < lo || next->y(n) > hi)) {
        // The step left the range: the leg's last point is the one on the bound it crossed.
        const double bound = next->y(n) < lo ? lo : hi;
        const double sigma = (bound - prev.y(n)) / (next->y(n) - prev.y(n));
        if (sigma <= 0) {
          finish(leg, ContinuationStop::parameter_bound,
                 "reached mu = " + to_display(bound / s_.weight()) + " (the range's end) after " +
                     std::to_string(leg.nodes.size() - 1) + " points");
          return leg;
        }
        VectorXd e = VectorXd::Zero(n + 1);
        e(n) = 1;
        Corrected b = correct(s_, prev.y + sigma * (next->y - prev.y), e, bound, o_, o_.max_newton_iterations);
        if (b.converged) {
          next = make_node(b, prev.t);
          next->y(n) = bound;
          at_bound = true;
        } else {
          failure = "the point on the bound mu = " + to_display(bound / s_.weight()) + " failed: " + b.failure;
        }
      }
      if (!failure.empty()) {
        ++leg.summary.rejected_steps;
        if (h <= o_.min_step) {
          finish(leg, ContinuationStop::step_too_small,
                 "a step of " + to_display(h) + " (min_step) from mu = " + to_display(s_.mu(prev.y)) +
                     " failed: " + failure);
          return leg;
        }
        h = std::max(0.5 * h, o_.min_step);
        continue;
      }
      next->arclength = prev.arclength + (next->y - prev.y).norm();
      const int segment = static_cast<int>(leg.nodes.size()) - 1;
      // Closed curve: the new segment passes by the start, heading the way the leg left it.
      if (segment >= 2 && !at_bound) {
        const VectorXd chord = next->y - prev.y;
        const double len2 = chord.squaredNorm();
        const double tau = (start.y - prev.y).dot(chord) / len2;
        if (tau >= 0 && tau <= 1 && next->arclength > 3 * std::sqrt(len2) &&
            (prev.y + tau * chord - start.y).norm() <= 0.25 * std::sqrt(len2) && next->t.dot(start.t) > 0) {
          Node back = start;
          back.arclength = prev.arclength + (start.y - prev.y).norm();
          detect(leg, prev, back, segment, start_is_branch_point);
          leg.closed = true;
          finish(leg, ContinuationStop::closed_loop,
                 "came back to the start after " + std::to_string(leg.nodes.size() - 1) +
                     " points (arclength " + to_display(back.arclength) + "): a closed branch");
          return leg;
        }
      }
      detect(leg, prev, *next, segment, start_is_branch_point && segment == 0);
      const int iterations = next->iterations;
      leg.nodes.push_back(std::move(*next));
      ++leg.summary.points;
      if (at_bound) {
        finish(leg, ContinuationStop::parameter_bound,
               "reached mu = " + to_display(s_.mu(leg.nodes.back().y)) + " (the range's end) after " +
                   std::to_string(leg.nodes.size() - 1) + " points");
        return leg;
      }
      if (iterations <= o_.easy_iterations) h = std::min(h * o_.step_growth, o_.max_step);
    }
  }

 private:
  static void finish(Leg& leg, ContinuationStop stop, std::string message) {
    leg.summary.stop = stop;
    leg.summary.message = std::move(message);
  }

  // Sign changes of the test functions between a and b (consecutive on the leg), each bisected.
  void detect(Leg& leg, const Node& a, const Node& b, int segment, bool touches_branch_point) const {
    const std::array<std::pair<BifurcationType, bool>, 3> kinds{
        {{BifurcationType::fold, o_.detect_folds && !touches_branch_point},
         {BifurcationType::branch_point, o_.detect_branch_points && !touches_branch_point},
         {BifurcationType::hopf, o_.detect_hopf}}};
    std::vector<LegEvent> found;
    for (const auto& [type, on] : kinds) {
      if (!on) continue;
      const int sa = test_of(a.tests, type), sb = test_of(b.tests, type);
      if (sa == 0 || sb == 0 || sa == sb) continue;
      LegEvent e = locate(a, b, type, sa);
      if (type == BifurcationType::hopf) {
        const std::optional<double> freq = hopf_frequency(e.bifurcation.eigenvalues);
        if (!freq) {
          ++leg.neutral_saddles;
          continue;
        }
        e.bifurcation.frequency = *freq;
      }
      if (!e.bifurcation.located) ++leg.unlocated;
      e.segment = segment;
      found.push_back(std::move(e));
    }
    // A branch leaving a pitchfork (tangent to mu = const at the branch point) turns in mu there: its fold
    // is the branch point, reported once, at the fold's position (the fold test is well conditioned there,
    // the branch point's only to ~sqrt(eps): continuation.hpp).
    for (LegEvent& b : found) {
      if (b.bifurcation.type != BifurcationType::branch_point) continue;
      const double accuracy = kBranchPointAccuracy * (1 + b.bifurcation.u.norm() + std::abs(b.bifurcation.mu));
      for (LegEvent& f : found) {
        if (f.bifurcation.type != BifurcationType::fold || !f.bifurcation.located) continue;
        if (std::abs(b.arclength - f.arclength) > accuracy + f.bifurcation.bracket) continue;
        const VectorXd t = b.t;
        b.bifurcation = f.bifurcation;
        b.bifurcation.type = BifurcationType::branch_point;
        b.arclength = f.arclength;
        b.t = t;
        f.bifurcation.located = false;  // marks it for removal
        f.bifurcation.bracket = -1;
      }
    }
    std::erase_if(found, [](const LegEvent& f) { return f.bifurcation.bracket < 0; });
    std::sort(found.begin(), found.end(), [](const LegEvent& x, const LegEvent& y) { return x.arclength < y.arclength; });
    for (LegEvent& e : found) leg.events.push_back(std::move(e));
  }

  static int test_of(const Tests& t, BifurcationType type) {
    switch (type) {
      case BifurcationType::fold: return t.fold;
      case BifurcationType::branch_point: return t.branch;
      case BifurcationType::hopf: return t.hopf;
    }
    return 0;
  }

  // Bisection along the chord a -> b: the point at fraction sigma is corrected on the hyperplane
  // orthogonal to the chord through a + sigma (b - a) (one intersection with the curve: the step
  // control keeps the tangent within max_turn_angle < pi/2 of the chord).
  LegEvent locate(const Node& a, const Node& b, BifurcationType type, int sign_a) const {
    const VectorXd chord = b.y - a.y;
    const double length = chord.norm();
    const VectorXd d = chord / length;
    double lo = 0, hi = 1;
    bool located = true;
    std::optional<Node> best;
    double best_sigma = 0;
    // The predictor interpolates the bracket's corrected ends, not the segment's: near a pitchfork the
    // crossing branch passes close to the segment's chord, and a corrector started there can land on it.
    VectorXd y_lo = a.y, y_hi = b.y;
    auto at = [&](double sigma) -> std::optional<Node> {
      const VectorXd predictor = y_lo + (sigma - lo) / (hi - lo) * (y_hi - y_lo);
      Corrected c = correct(s_, predictor, d, d.dot(a.y) + sigma * length, o_, o_.max_newton_iterations);
      if (!c.converged) return std::nullopt;
      return make_node(c, a.t);
    };
    while ((hi - lo) * length > o_.event_tolerance) {
      const double mid = 0.5 * (lo + hi);
      if (mid <= lo || mid >= hi) break;
      std::optional<Node> m = at(mid);
      if (!m) {
        located = false;
        break;
      }
      const int sm = test_of(m->tests, type);
      if (sm == 0) {
        best = std::move(m);
        best_sigma = lo = hi = mid;
        break;
      }
      (sm == sign_a ? y_lo : y_hi) = m->y;
      (sm == sign_a ? lo : hi) = mid;
      best = std::move(m);
      best_sigma = mid;
    }
    if (located && lo != hi) {
      const double mid = 0.5 * (lo + hi);
      if (std::optional<Node> m = at(mid)) {
        best = std::move(m);
        best_sigma = mid;
      }
    }
    if (!best) {  // not one corrector converged inside the segment: report its start
      best = a;
      best_sigma = 0;
      located = false;
    }
    LegEvent e;
    const Eigen::Index n = s_.n();
    e.bifurcation.type = type;
    e.bifurcation.u = best->y.head(n);
    e.bifurcation.mu = s_.mu(best->y);
    e.bifurcation.eigenvalues = best->eigenvalues;
    e.bifurcation.bracket = located ? (hi - lo) * length : length;
    e.bifurcation.located = located;
    if (type == BifurcationType::branch_point) {
      // F_y's null space is 2-D here and its SVD picks any vector of it: the branch's own tangent is the one
      // interpolated between the segment's (regular) ends, projected onto that null space.
      const VectorXd ti = a.t + best_sigma * (b.t - a.t);
      e.t = project_on_null_plane(best->jacobian, ti);
    } else {
      e.t = best->t;
    }
    e.arclength = a.arclength + best_sigma * (b.arclength - a.arclength);
    return e;
  }

  const Scaled& s_;
  const ContinuationOptions& o_;
};

ContinuationPoint public_point(const Scaled& s, const Node& node, double orientation) {
  ContinuationPoint p;
  const Eigen::Index n = s.n();
  p.u = node.y.head(n);
  p.mu = s.mu(node.y);
  p.tangent = s.unscaled_tangent(orientation * node.t);
  p.arclength = orientation * node.arclength;
  p.eigenvalues = node.eigenvalues;
  p.stable = (node.eigenvalues.real().array() < 0).all();
  p.newton_iterations = node.iterations;
  p.residual_norm = node.residual;
  return p;
}

std::string leg_line(const char* name, const ContinuationLeg& leg) {
  return std::string(name) + ": " + to_string(leg.stop) + (leg.message.empty() ? "" : " (" + leg.message + ")");
}

// Both legs from `start` (tangent start.t, already oriented forward) assembled into one branch.
ContinuationBranch trace(const Scaled& s, const ContinuationOptions& o, const Node& start, bool start_is_branch_point,
                         ContinuationDirection direction) {
  const Tracer tracer(s, o);
  ContinuationBranch branch;
  branch.summary.start_converged = true;
  branch.summary.start_iterations = start.iterations;
  Leg forward, backward;
  if (direction != ContinuationDirection::backward) forward = tracer.run(start, start_is_branch_point);
  if (direction != ContinuationDirection::forward && !forward.closed) {
    Node back = start;
    back.t = -start.t;
    back.tests.fold = -back.tests.fold;
    // det [F_y; t^T] is linear in t's last row: its sign flips with t.
    back.tests.branch = -back.tests.branch;
    backward = tracer.run(back, start_is_branch_point);
  }
  const int nb = static_cast<int>(backward.nodes.size()) - (backward.nodes.empty() ? 0 : 1);
  for (int k = nb; k >= 1; --k) branch.points.push_back(public_point(s, backward.nodes[static_cast<std::size_t>(k)], -1));
  branch.start_index = nb;
  if (!forward.nodes.empty()) {
    for (const Node& node : forward.nodes) branch.points.push_back(public_point(s, node, 1));
  } else {
    branch.points.push_back(public_point(s, start, 1));
  }
  for (auto it = backward.events.rbegin(); it != backward.events.rend(); ++it) {
    Bifurcation b = it->bifurcation;
    b.tangent = s.unscaled_tangent(-it->t);
    b.arclength = -it->arclength;
    // Leg segment k joins leg nodes k and k + 1, i.e. branch points nb - k and nb - k - 1; the closing
    // segment (k = nb, back to the start) is the branch's last-to-first one.
    b.segment = it->segment == nb ? nb : nb - it->segment - 1;
    branch.bifurcations.push_back(std::move(b));
  }
  for (const LegEvent& e : forward.events) {
    Bifurcation b = e.bifurcation;
    b.tangent = s.unscaled_tangent(e.t);
    b.arclength = e.arclength;
    b.segment = nb + e.segment;
    branch.bifurcations.push_back(std::move(b));
  }
  branch.closed = forward.closed || backward.closed;
  branch.summary.forward = forward.summary;
  branch.summary.backward = backward.summary;
  branch.summary.unlocated_events = forward.unlocated + backward.unlocated;
  branch.summary.neutral_saddles = forward.neutral_saddles + backward.neutral_saddles;
  branch.summary.message = leg_line("forward", forward.summary) + "; " + leg_line("backward", backward.summary);
  return branch;
}

void check_callbacks(const ContinuationProblem& problem) {
  Violations v;
  v.require(static_cast<bool>(problem.residual), "ContinuationProblem.residual", "empty", "a callable F(u, mu)");
  v.require(static_cast<bool>(problem.jacobian), "ContinuationProblem.jacobian", "empty",
            "a callable [dF/du | dF/dmu](u, mu)");
  v.throw_if_any("ContinuationProblem");
}

void check_start(const Eigen::VectorXd& u0, double mu0, const ContinuationOptions& o, const char* context,
                 const char* u_name, const char* mu_name) {
  Violations v;
  v.require(u0.size() >= 1, u_name, "a vector of size 0", "at least one unknown");
  v.require(u0.allFinite(), u_name, "non-finite entries", "finite");
  v.require(std::isfinite(mu0) && mu0 >= o.mu_min && mu0 <= o.mu_max, mu_name, mu0,
            "in [mu_min, mu_max] = [" + to_display(o.mu_min) + ", " + to_display(o.mu_max) + "]");
  v.throw_if_any(context);
}

// Newton at fixed mu with backtracking on ||F||_2 (seeding from coarse guesses); undamped when damped = false.
Corrected newton_at_fixed_mu(const Scaled& s, const VectorXd& u, double mu, const ContinuationOptions& o,
                             int max_iterations, bool damped) {
  Corrected c;
  const Eigen::Index n = s.n();
  VectorXd y = s.scaled(u, mu);
  VectorXd f = s.residual(y);
  if (!f.allFinite()) {
    c.failure = "the residual is not finite at the guess";
    return c;
  }
  for (int it = 1; it <= max_iterations; ++it) {
    MatrixXd j = s.jacobian(y);
    if (!j.allFinite()) {
      c.failure = "the Jacobian is not finite";
      return c;
    }
    const VectorXd du = j.leftCols(n).fullPivLu().solve(-f);
    if (!du.allFinite()) {
      c.failure = "F_u is singular";
      return c;
    }
    double lambda = 1;
    VectorXd trial = y;
    VectorXd ft;
    while (true) {
      trial.head(n) = y.head(n) + lambda * du;
      ft = s.residual(trial);
      if (!damped || (ft.allFinite() && ft.norm() <= (1 - 1e-4 * lambda) * f.norm()) || lambda < 1.0 / 1024) break;
      lambda *= 0.5;
    }
    if (!ft.allFinite()) {
      c.failure = "the residual is not finite";
      return c;
    }
    y = trial;
    f = ft;
    if (converged(f, (lambda * du).eval(), y, j, o)) {
      c.iterations = it;
      c.jacobian = s.jacobian(y);
      c.converged = c.jacobian.allFinite();
      if (!c.converged) c.failure = "the Jacobian is not finite";
      c.y = std::move(y);
      c.f = std::move(f);
      return c;
    }
  }
  std::ostringstream why;
  why << "Newton at mu = " << mu << " did not converge in " << max_iterations << " iterations (||F||_inf = "
      << f.lpNorm<Eigen::Infinity>() << ")";
  c.failure = why.str();
  return c;
}

Node start_node(const Corrected& c) {
  const Eigen::Index n = c.jacobian.rows();
  VectorXd reference = VectorXd::Zero(n + 1);
  reference(n) = 1;
  Node node = make_node(c, reference);
  // At a fold of the start (dmu/ds = 0) the SVD's sign stands.
  return node;
}

}  // namespace

ContinuationBranch continue_branch(const ContinuationProblem& problem, const Eigen::VectorXd& u0, double mu0,
                                   const ContinuationOptions& options) {
  options.validate();
  check_callbacks(problem);
  check_start(u0, mu0, options, "continue_branch", "u0", "mu0");
  const Scaled s(problem, u0.size(), options.parameter_weight);
  const Corrected c = newton_at_fixed_mu(s, u0, mu0, options, kStartIterations, true);
  if (!c.converged) {
    ContinuationBranch branch;
    branch.summary.start_converged = false;
    branch.summary.message = "no branch: the start did not converge: " + c.failure;
    return branch;
  }
  return trace(s, options, start_node(c), false, options.direction);
}

ContinuationBranch continue_from_branch_point(const ContinuationProblem& problem, const Bifurcation& point,
                                              const ContinuationOptions& options) {
  options.validate();
  check_callbacks(problem);
  if (point.type != BifurcationType::branch_point)
    throw Error("continue_from_branch_point: point.type", to_string(point.type), "branch_point");
  check_start(point.u, point.mu, options, "continue_from_branch_point", "point.u", "point.mu");
  const Eigen::Index n = point.u.size();
  if (point.tangent.size() != n + 1)
    throw Error("continue_from_branch_point: point.tangent", "size " + std::to_string(point.tangent.size()),
                "size n + 1 = " + std::to_string(n + 1));
  const Scaled s(problem, n, options.parameter_weight);
  const VectorXd y = s.scaled(point.u, point.mu);
  const MatrixXd j = s.jacobian(y);
  VectorXd t = point.tangent;
  t(n) *= s.weight();
  t.normalize();
  // The two right singular vectors of the smallest singular values span the null space at the branch point.
  const Eigen::JacobiSVD<MatrixXd> svd(j, Eigen::ComputeFullV);
  const VectorXd v1 = svd.matrixV().col(n - 1), v2 = svd.matrixV().col(n);
  VectorXd t2 = -v2.dot(t) * v1 + v1.dot(t) * v2;
  t2.normalize();
  if (t2(n) < 0) t2 = -t2;
  Corrected c;
  c.y = y;
  c.f = s.residual(y);
  c.jacobian = j;
  Node start = make_node(c, t2);
  start.t = t2;  // the new branch's direction, not the null vector of the (singular) F_y's SVD
  MatrixXd bordered(n + 1, n + 1);
  bordered.topRows(n) = j;
  bordered.row(n) = t2.transpose();
  start.tests.fold = sign_of(t2(n));
  start.tests.branch = sign_of(bordered.partialPivLu().determinant());
  return trace(s, options, start, true, options.direction);
}

std::vector<Eigen::VectorXd> grid_guesses(const Eigen::VectorXd& lower, const Eigen::VectorXd& upper,
                                          const Eigen::VectorXi& counts) {
  Violations v;
  v.require(lower.size() >= 1, "grid_guesses: lower", "size 0", "at least one coordinate");
  v.require(upper.size() == lower.size(), "grid_guesses: upper", "size " + std::to_string(upper.size()),
            "size " + std::to_string(lower.size()) + " (lower's)");
  v.require(counts.size() == lower.size(), "grid_guesses: counts", "size " + std::to_string(counts.size()),
            "size " + std::to_string(lower.size()) + " (lower's)");
  v.require(lower.allFinite() && upper.allFinite(), "grid_guesses: lower/upper", "non-finite entries", "finite");
  double total = 1;
  for (Eigen::Index k = 0; k < counts.size(); ++k) {
    v.require(counts(k) >= 1, "grid_guesses: counts(" + std::to_string(k) + ")", counts(k), ">= 1");
    total *= std::max(1, counts(k));
  }
  v.require(total <= 1e6, "grid_guesses: prod(counts)", total, "<= 10^6 points");
  v.throw_if_any("grid_guesses");
  std::vector<Eigen::VectorXd> out;
  out.reserve(static_cast<std::size_t>(total));
  Eigen::VectorXi index = Eigen::VectorXi::Zero(counts.size());
  while (true) {
    Eigen::VectorXd g(lower.size());
    for (Eigen::Index k = 0; k < g.size(); ++k)
      g(k) = counts(k) == 1 ? lower(k) : lower(k) + (upper(k) - lower(k)) * index(k) / (counts(k) - 1);
    out.push_back(std::move(g));
    Eigen::Index k = 0;
    while (k < counts.size() && ++index(k) == counts(k)) index(k++) = 0;
    if (k == counts.size()) break;
  }
  return out;
}

SeededBranches seed_branches(const ContinuationProblem& problem, const ContinuationOptions& options,
                             const SeedOptions& seeds, const std::vector<ContinuationBranch>& known) {
  options.validate();
  seeds.validate();
  check_callbacks(problem);
  const Eigen::Index n = seeds.guesses.front().size();
  {
    Violations v;
    for (std::size_t k = 0; k < seeds.guesses.size(); ++k)
      v.require(seeds.guesses[k].size() == n, "SeedOptions.guesses[" + std::to_string(k) + "]",
                "size " + std::to_string(seeds.guesses[k].size()), "size " + std::to_string(n) + " (guesses[0]'s)");
    for (std::size_t k = 0; k < seeds.parameters.size(); ++k)
      v.require(seeds.parameters[k] >= options.mu_min && seeds.parameters[k] <= options.mu_max,
                "SeedOptions.parameters[" + std::to_string(k) + "]", seeds.parameters[k],
                "in [mu_min, mu_max] = [" + to_display(options.mu_min) + ", " + to_display(options.mu_max) + "]");
    for (std::size_t b = 0; b < known.size(); ++b)
      for (std::size_t k = 0; k < known[b].points.size(); ++k)
        if (known[b].points[k].u.size() != n) {
          v.add("known[" + std::to_string(b) + "].points[" + std::to_string(k) + "].u",
                "size " + std::to_string(known[b].points[k].u.size()), "size " + std::to_string(n));
          break;
        }
    v.throw_if_any("seed_branches");
  }
  const Scaled s(problem, n, options.parameter_weight);

  // A known solution at one seed mu: y, and how far a duplicate may be (the crossing's Newton failed:
  // the chord's interpolation, good to the segment's length).
  struct Known {
    VectorXd y;
    double radius = 0;
  };
  std::vector<std::vector<Known>> at_mu(seeds.parameters.size());
  auto add_crossings = [&](const ContinuationBranch& branch) {
    const std::size_t m = branch.points.size();
    if (m == 0) return;
    const std::size_t segments = branch.closed ? m : m - 1;
    for (std::size_t p = 0; p < seeds.parameters.size(); ++p) {
      const double mu = seeds.parameters[p];
      if (m == 1) {
        at_mu[p].push_back({s.scaled(branch.points[0].u, branch.points[0].mu), 0});
        continue;
      }
      for (std::size_t k = 0; k < segments; ++k) {
        const ContinuationPoint& a = branch.points[k];
        const ContinuationPoint& b = branch.points[(k + 1) % m];
        if ((a.mu - mu) * (b.mu - mu) > 0) continue;
        const VectorXd ya = s.scaled(a.u, a.mu), yb = s.scaled(b.u, b.mu);
        const double sigma = a.mu == b.mu ? 0.5 : (mu - a.mu) / (b.mu - a.mu);
        const VectorXd guess = ya + sigma * (yb - ya);
        const Corrected c = newton_at_fixed_mu(s, guess.head(n), mu, options, options.max_newton_iterations, false);
        if (c.converged && (c.y - guess).norm() <= (yb - ya).norm())
          at_mu[p].push_back({c.y, 0});
        else
          at_mu[p].push_back({guess, (yb - ya).norm()});
      }
    }
  };
  for (const ContinuationBranch& b : known) add_crossings(b);

  SeededBranches out;
  for (std::size_t p = 0; p < seeds.parameters.size(); ++p) {
    const double mu = seeds.parameters[p];
    for (const VectorXd& guess : seeds.guesses) {
      ++out.summary.tried;
      const Corrected c = newton_at_fixed_mu(s, guess, mu, options, seeds.max_newton_iterations, true);
      if (!c.converged) continue;
      ++out.summary.converged;
      const double tol = seeds.duplicate_tolerance * (1 + c.y.norm());
      const bool duplicate = std::any_of(at_mu[p].begin(), at_mu[p].end(), [&](const Known& k) {
        return (k.y - c.y).norm() <= std::max(tol, k.radius);
      });
      if (duplicate) {
        ++out.summary.duplicates;
        continue;
      }
      ContinuationBranch branch = trace(s, options, start_node(c), false, ContinuationDirection::both);
      // The seed itself is on the new branch whatever its crossings give.
      at_mu[p].push_back({c.y, 0});
      add_crossings(branch);
      out.branches.push_back(std::move(branch));
      ++out.summary.branches;
    }
  }
  return out;
}

}  // namespace ssmkit::ssm
