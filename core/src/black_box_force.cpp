#include <ssmkit/core/black_box_force.hpp>

#include <ssmkit/core/error.hpp>

#include <cmath>
#include <exception>
#include <limits>
#include <string>
#include <utility>

namespace ssmkit {
namespace {

using cd = std::complex<double>;

// A fixed direction with every component nonzero and of varied size (not a mode, not a symmetry
// axis of a structured mesh), unit norm: the probe of the step and of the checks.
Eigen::VectorXd probe_direction(Eigen::Index n) {
  Eigen::VectorXd u(n);
  for (Eigen::Index k = 0; k < n; ++k) u(k) = std::sin(1.0 + 2.3 * static_cast<double>(k)) + 0.5 * std::cos(0.7 * static_cast<double>(k));
  return u / u.norm();
}

double relative_difference(const Eigen::VectorXd& a, const Eigen::VectorXd& b) {
  const double scale = std::max(a.norm(), b.norm());
  return scale > 0 ? (a - b).norm() / scale : 0.0;
}

}  // namespace

BlackBoxForce::BlackBoxForce(Eigen::Index n, ForceFunction force, BlackBoxForceOptions options, TangentFunction tangent)
    : n_(n), force_(std::move(force)), tangent_(std::move(tangent)), options_(std::move(options)) {
  const std::string& name = options_.name;
  require(n >= 1, name + ": dof", n, ">= 1");
  require(static_cast<bool>(force_), name + ": function", "empty", "a callable f(x, out)");
  require(std::isfinite(options_.step) && options_.step >= 0, name + ": step", options_.step, "> 0, or 0 to choose it");
  const Eigen::VectorXd u = probe_direction(n);
  if (options_.step > 0) {
    step_ = options_.step;
  } else {
    // Unit step first; the balance |q| = s |c| then sets it (exact parts for any s: rounding only).
    const Parts p = parts_at(u, 1.0);
    const double qn = p.q.norm(), cn = p.c.norm();
    step_ = qn > 0 && cn > 0 ? qn / cn : 1.0;
    require(std::isfinite(step_) && step_ > 0, name + ": step", step_, "a finite step from the probe (give options.step)");
  }
  if (options_.tangent_pattern.size() > 0 && !tangent_) color_columns();
  const Parts full = parts_at(u, step_), half = parts_at(u, 0.5 * step_);
  degree_defect_ = std::max(relative_difference(full.q, half.q), relative_difference(full.c, half.c));
  if (options_.check) {
    const Eigen::VectorXd f0 = call(Eigen::VectorXd::Zero(n));
    Eigen::Index dof = 0;
    const double f0_max = f0.cwiseAbs().maxCoeff(&dof);
    const double scale = call(step_ * u).cwiseAbs().maxCoeff();
    if (f0_max > 1e-12 * scale)
      throw Error(name + ": f(0)",
                  "max |f_i(0)| = " + std::to_string(f0_max) + " at DOF " + std::to_string(dof) + " (|f| = " + std::to_string(scale) +
                      " at |x| = " + std::to_string(step_) + ")",
                  "0: the nonlinear part of the internal force only (f(x) = F(x) - K x, F the full internal force)");
  }
}

void BlackBoxForce::check_linear_part(const Eigen::SparseMatrix<double>& K) const {
  require(K.rows() == n_ && K.cols() == n_, options_.name + ": check_linear_part K", K.rows(), "N x N with N = " + std::to_string(n_));
  // r(h) = f(h u) / h = h q(u) + h^2 c(u) + L u for a linear part L: 2 r(h/2) - r(h) = L u + O(h^2).
  const Eigen::VectorXd u = probe_direction(n_);
  const double h = 1e-3 * step_;
  const Eigen::VectorXd r1 = call(h * u) / h, r2 = call(0.5 * h * u) / (0.5 * h);
  const Eigen::VectorXd linear = 2 * r2 - r1;
  const double ku = (K * u).norm();
  Eigen::Index dof = 0;
  linear.cwiseAbs().maxCoeff(&dof);
  if (ku > 0 && linear.norm() > 1e-4 * ku)
    throw Error(options_.name + ": linear part",
                "|Df(0) u| = " + std::to_string(linear.norm() / ku * 100) + " % of |K u| along a probe direction (largest at DOF " +
                    std::to_string(dof) + ")",
                "a force with no linear part: give f(x) = F(x) - K x, with K the model's stiffness (the full internal force F "
                "counts K twice)");
}

Eigen::VectorXd BlackBoxForce::call(const Eigen::VectorXd& x) const {
  const long number = ++calls_;
  Eigen::VectorXd f = Eigen::VectorXd::Zero(n_);
  try {
    force_(x, f);
  } catch (const std::exception& e) {
    throw Error(options_.name + ": call " + std::to_string(number) + " failed: " + e.what());
  }
  for (Eigen::Index k = 0; k < n_; ++k)
    if (!std::isfinite(f(k)))
      throw Error(options_.name + ": call " + std::to_string(number), "f at DOF " + std::to_string(k) + " = " + std::to_string(f(k)),
                  "finite values (x has norm " + std::to_string(x.norm()) + ")");
  return f;
}

void BlackBoxForce::evaluate(const Eigen::Ref<const Eigen::VectorXd>& x, Eigen::Ref<Eigen::VectorXd> f) const {
  require(x.size() == n_ && f.size() == n_, options_.name + ": evaluate size", x.size(), "N = " + std::to_string(n_));
  f = call(x);
}

void BlackBoxForce::color_columns() {
  const Eigen::SparseMatrix<double>& P = options_.tangent_pattern;
  require(P.rows() == n_ && P.cols() == n_, options_.name + ": tangent_pattern", std::to_string(P.rows()) + " x " + std::to_string(P.cols()),
          "N x N with N = " + std::to_string(n_));
  // Greedy distance-2 colouring: two columns sharing a row never share a group, so one difference
  // along the sum of a group's unit vectors gives each of its columns' entries apart.
  const Eigen::SparseMatrix<double, Eigen::RowMajor> rows = P;
  group_.assign(static_cast<std::size_t>(n_), -1);
  std::vector<Eigen::Index> seen;  // group -> the last column that marked it forbidden
  for (Eigen::Index j = 0; j < n_; ++j) {
    for (Eigen::SparseMatrix<double>::InnerIterator r(P, j); r; ++r)
      for (Eigen::SparseMatrix<double, Eigen::RowMajor>::InnerIterator k(rows, r.row()); k; ++k) {
        const int g = group_[static_cast<std::size_t>(k.col())];
        if (g >= 0) seen[static_cast<std::size_t>(g)] = j;
      }
    int g = 0;
    while (g < groups_ && seen[static_cast<std::size_t>(g)] == j) ++g;
    if (g == groups_) {
      ++groups_;
      seen.push_back(-1);
    }
    group_[static_cast<std::size_t>(j)] = g;
  }
}

Eigen::SparseMatrix<double> BlackBoxForce::tangent(const Eigen::Ref<const Eigen::VectorXd>& x) const {
  if (!tangent_ && groups_ > 0) {
    require(x.size() == n_, options_.name + ": tangent x", x.size(), "N = " + std::to_string(n_));
    const double h = std::cbrt(std::numeric_limits<double>::epsilon()) * std::max(x.cwiseAbs().maxCoeff(), 1e-3 * step_);
    const Eigen::SparseMatrix<double>& P = options_.tangent_pattern;
    std::vector<Eigen::VectorXd> columns(static_cast<std::size_t>(groups_));
    for (int g = 0; g < groups_; ++g) {
      Eigen::VectorXd d = Eigen::VectorXd::Zero(n_);
      for (Eigen::Index j = 0; j < n_; ++j)
        if (group_[static_cast<std::size_t>(j)] == g) d(j) = h;
      columns[static_cast<std::size_t>(g)] = (call(x + d) - call(x - d)) / (2 * h);
    }
    std::vector<Eigen::Triplet<double>> entries;
    entries.reserve(static_cast<std::size_t>(P.nonZeros()));
    for (Eigen::Index j = 0; j < n_; ++j)
      for (Eigen::SparseMatrix<double>::InnerIterator r(P, j); r; ++r)
        entries.emplace_back(r.row(), j, columns[static_cast<std::size_t>(group_[static_cast<std::size_t>(j)])](r.row()));
    Eigen::SparseMatrix<double> t(n_, n_);
    t.setFromTriplets(entries.begin(), entries.end());
    return t;
  }
  if (!tangent_)
    throw Error(options_.name + ": tangent", "not given",
                "a tangent function df/dx or options.tangent_pattern: the full-model runs (implicit time integration) need "
                "one; the SSM does not");
  Eigen::SparseMatrix<double> t = tangent_(x);
  require(t.rows() == n_ && t.cols() == n_, options_.name + ": tangent size", std::to_string(t.rows()) + " x " + std::to_string(t.cols()),
          "N x N with N = " + std::to_string(n_));
  return t;
}

BlackBoxForce::Parts BlackBoxForce::parts_at(const Eigen::VectorXd& u, double s) const {
  const Eigen::VectorXd plus = call(s * u), minus = call(-s * u);
  return {(plus + minus) / (2 * s * s), (plus - minus) / (2 * s * s * s)};
}

BlackBoxForce::Parts BlackBoxForce::parts(const Eigen::VectorXd& u) const {
  const double scale = u.norm();
  if (scale == 0) return {Eigen::VectorXd::Zero(n_), Eigen::VectorXd::Zero(n_)};
  // Along u / |u| at the step, then back: q is quadratic and c cubic in u.
  const Eigen::VectorXd unit = u / scale;
  Parts p = parts_at(unit, step_);
  if (options_.richardson) {
    // q_s = f2 + s^2 f4 + O(s^4): (4 q_{s/2} - q_s) / 3 removes the s^2 term (c likewise).
    const Parts h = parts_at(unit, 0.5 * step_);
    p.q = (4 * h.q - p.q) / 3;
    p.c = (4 * h.c - p.c) / 3;
  }
  p.q *= scale * scale;
  p.c *= scale * scale * scale;
  return p;
}

void BlackBoxForce::complex_forms(const Eigen::VectorXcd& z, Eigen::VectorXcd* Q, Eigen::VectorXcd* C) const {
  const Eigen::VectorXd zr = z.real(), zi = z.imag();
  const Parts r = parts(zr), i = parts(zi), sum = parts(zr + zi), diff = parts(zr - zi);
  if (Q) *Q = (r.q - i.q).cast<cd>() + cd(0, 0.5) * (sum.q - diff.q).cast<cd>();
  if (C) {
    // c(zr + s zi) = c(zr) + 3 s A + 3 s^2 B + s^3 c(zi) at s = +-1 gives A and B.
    const Eigen::VectorXd A = (sum.c - diff.c - 2 * i.c) / 6, B = (sum.c + diff.c - 2 * r.c) / 6;
    *C = (r.c - 3 * B).cast<cd>() + cd(0, 1) * (3 * A - i.c).cast<cd>();
  }
}

void BlackBoxForce::quadratic(const Eigen::Ref<const Eigen::VectorXcd>& a, const Eigen::Ref<const Eigen::VectorXcd>& b,
                              Eigen::Ref<Eigen::VectorXcd> out) const {
  const double na = a.norm(), nb = b.norm();
  if (na == 0 || nb == 0) {
    out.setZero();
    return;
  }
  const Eigen::VectorXcd ua = a / na, ub = b / nb;
  Eigen::VectorXcd plus, minus;
  complex_forms(ua + ub, &plus, nullptr);
  complex_forms(ua - ub, &minus, nullptr);
  out = (na * nb / 4) * (plus - minus);
}

void BlackBoxForce::cubic(const Eigen::Ref<const Eigen::VectorXcd>& a, const Eigen::Ref<const Eigen::VectorXcd>& b,
                          const Eigen::Ref<const Eigen::VectorXcd>& c, Eigen::Ref<Eigen::VectorXcd> out) const {
  const double na = a.norm(), nb = b.norm(), nc = c.norm();
  if (na == 0 || nb == 0 || nc == 0) {
    out.setZero();
    return;
  }
  const Eigen::VectorXcd ua = a / na, ub = b / nb, uc = c / nc;
  Eigen::VectorXcd t1, t2, t3, t4;
  complex_forms(ua + ub + uc, nullptr, &t1);
  complex_forms(ua + ub - uc, nullptr, &t2);
  complex_forms(ua - ub + uc, nullptr, &t3);
  complex_forms(ua - ub - uc, nullptr, &t4);
  out = (na * nb * nc / 24) * (t1 - t2 - t3 + t4);
}

}  // namespace ssmkit
