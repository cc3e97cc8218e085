// Private: the bordered cohomological solve of the large-scale SSM (mechanical_ssm.hpp),
//   [ L(s)   P ] [w]   [b]      L(s) = K + s C + s^2 M,   P = [(C + (lambda_j + s) M) phi_j]_{j in J}
//   [ P^T    G ] [r] = [c]      G = [phi_i^T M phi_j]_{i, j in J}
// by block elimination through one factorisation of L(s) (ShiftedOperator: assembled or strain form): Y = L^{-1} [b, P] in one
// block solve, the |J| x |J| Schur complement G - P^T L^{-1} P, then iterative refinement on the
// whole bordered system until its componentwise backward error
//   max_i |res_i| / (|L| |w| + |P| |r| + |b|)_i   (border rows alike)
// meets the tolerance. L(s) near-singular (s close to a kept lambda_j: a lightly damped inner
// resonance) costs digits in L^{-1} alone, which the border and the refinement recover; a solve
// that still misses the tolerance throws, naming the shift. At an exact resonance (s = lambda_j
// with j kept, e.g. the linear O(eps) response of a feedback gain, m = e_j, k = 0) L(s) itself is
// singular: the factor is then taken at s (1 + 1e-6) and the refinement, whose residual is always
// formed at s, converges at a rate ~ 1e-6 |s| / (distance to the next eigenvalue outside J).
// solve_near solves the same system at s with the elimination of a nearby shift s0 as GMRES's
// preconditioner instead of a factorisation at s (sparse_cohomological_solver.hpp says when).
#pragma once

#include <ssmkit/core/error.hpp>
#include <ssmkit/core/mechanical_system.hpp>
#include <ssmkit/core/shifted_solver.hpp>

#include "order_recursion.hpp"
#include "shifted_operator.hpp"

#include <Eigen/Core>
#include <Eigen/LU>
#include <Eigen/SparseCore>

#include <algorithm>
#include <cmath>
#include <complex>
#include <limits>
#include <optional>
#include <string>
#include <vector>

namespace ssmkit::ssm::detail {

class BorderedSolver {
 public:
  using Result = CohomologicalSolution;  ///< w: N x columns, r: |J| x columns; backward error of the worst column

  /// The bordered matrix at one shift inverted by block elimination through one factor of L:
  /// the direct solve's refinement operator and, at a nearby shift, the Krylov solve's preconditioner.
  struct Elimination {
    std::complex<double> factor_shift;  ///< the factor of L behind it (the shift, or beside a kept eigenvalue)
    std::vector<int> J;
    Eigen::MatrixXcd P, YP;             ///< the border columns and L^{-1} P
    Eigen::MatrixXcd G;                 ///< phi_i^T M phi_j, i, j in J
    Eigen::PartialPivLU<Eigen::MatrixXcd> schur;  ///< of G - P^T L^{-1} P (empty without border)
    double schur_rcond = 1;
  };

  BorderedSolver(const Eigen::SparseMatrix<double>& M, ShiftedOperator& op, const Eigen::VectorXcd& lambda,
                 const Eigen::MatrixXcd& phi, double tolerance, int max_steps)
      : op_(op), lambda_(lambda), phi_(phi), tol_(tolerance), max_steps_(max_steps) {
    Mphi_ = multiply(M, phi_);
    Cphi_ = op_.damping(phi_);  // strain form: alpha M phi + beta B^T (B phi), exact for the slow modes
  }

  /// (C + (lambda_j + s) M) phi_j, the border column of master direction j at shift s.
  Eigen::VectorXcd border_column(int j, std::complex<double> s) const { return Cphi_.col(j) + (lambda_(j) + s) * Mphi_.col(j); }
  const Eigen::MatrixXcd& mass_times_phi() const { return Mphi_; }

  /// lane: the ShiftedOperator lane that factorises and solves (concurrent calls need distinct lanes).
  /// given: an elimination already made at s with J on this lane (its factor still held), used instead of a new one.
  Result solve(std::complex<double> s, const std::vector<int>& J, const Eigen::MatrixXcd& b, const Eigen::MatrixXcd& c,
               const std::string& what, int lane = 0, bool block = true, const Elimination* given = nullptr) {
    Eigen::MatrixXcd Yb;
    Elimination made;
    if (given) {
      Yb = block_solve(given->factor_shift, b, lane, block);
    } else {
      made = eliminate_at(s, J, what, lane, block, &b, &Yb);
    }
    const Elimination& e = given ? *given : made;
    Result out;
    out.schur_rcond = e.schur_rcond;
    back_substitute(e, Yb, c, out.w, out.r);
    Eigen::MatrixXcd res1, res2;
    for (;;) {
      out.backward_error = residual(s, e.P, e.G, b, c, out.w, out.r, res1, res2);
      if (out.backward_error <= 0.01 * tol_ || out.steps >= max_steps_) break;
      // One refinement step with the same factor.
      Eigen::MatrixXcd dw, dr;
      back_substitute(e, block_solve(e.factor_shift, res1, lane, block), res2, dw, dr);
      out.w += dw;
      out.r += dr;
      ++out.steps;
    }
    if (!(out.backward_error <= tol_))
      throw Error(what + ": the shifted solve at s = " + shift_text(s) + " is inaccurate (backward error " +
                  to_display(out.backward_error) + " after " + std::to_string(out.steps) + " refinement steps, tolerance " +
                  to_display(tol_) + "): the shifted matrix is too ill-conditioned; raise solve_tolerance to accept it, or "
                  "change the master set so that this shift is kept in the reduced dynamics");
    return out;
  }

  /// The elimination at s (factorising L there, or beside s when s is a kept eigenvalue and L(s)
  /// singular); with b, also L^{-1} b in the same block solve as the border columns.
  Elimination eliminate_at(std::complex<double> s, const std::vector<int>& J, const std::string& what, int lane, bool block,
                           const Eigen::MatrixXcd* b = nullptr, Eigen::MatrixXcd* Yb = nullptr) {
    const Eigen::Index n = Mphi_.rows(), k = static_cast<Eigen::Index>(J.size()), nb = b ? b->cols() : 0;
    Elimination e;
    e.J = J;
    e.G = border_gram(J);
    e.P = border_columns(J, s);
    // The shift the factor is taken at: s itself unless it is a kept eigenvalue (L(s) singular).
    e.factor_shift = s;
    for (const int j : J)
      if (std::abs(s - lambda_(j)) <= 1e-9 * std::abs(lambda_(j))) e.factor_shift = s + 1e-6 * std::abs(lambda_(j));
    if (nb + k == 0) {  // nothing to solve yet: only the factor
      op_.factor(e.factor_shift, lane);
      if (Yb) Yb->resize(n, 0);
      return e;
    }
    // One block solve for the right-hand sides and the border columns.
    Eigen::MatrixXcd rhs_block(n, nb + k);
    if (nb > 0) rhs_block.leftCols(nb) = *b;
    rhs_block.rightCols(k) = e.P;
    const Eigen::MatrixXcd Y = block_solve(e.factor_shift, rhs_block, lane, block);
    if (Yb) *Yb = Y.leftCols(nb);
    e.YP = Y.rightCols(k);
    if (k > 0) {
      const Eigen::MatrixXcd S = e.G - e.P.transpose() * e.YP;
      e.schur.compute(S);
      e.schur_rcond = e.schur.rcond();
      if (!(e.schur_rcond > 1e-14))
        throw Error(what + ": the bordered cohomological equation at shift " + shift_text(s) +
                    " is singular (Schur complement rcond " + to_display(e.schur_rcond) +
                    "): the kept master directions do not make it regular — an exact resonance; change the master set");
    }
    return e;
  }

  /// The bordered system at s solved by GMRES, left-preconditioned by the elimination `near` at a
  /// nearby shift of the same J (whose factor the lane holds), on the correction relative to each
  /// component of the current solution; restarted until solve()'s componentwise backward error
  /// meets 0.01 tolerance, as solve() does. Each iteration costs one solve with that factor and one
  /// product with L(s). Returns nullopt after max_iterations per column (the caller then factorises
  /// at s); Result::steps holds the iterations of the worst column. *iterations: the iterations
  /// spent, converged or not.
  std::optional<Result> solve_near(std::complex<double> s, const Elimination& near, const Eigen::MatrixXcd& b,
                                   const Eigen::MatrixXcd& c, int lane, int max_iterations, long* iterations) {
    const std::vector<int>& J = near.J;
    const Eigen::Index n = b.rows(), k = static_cast<Eigen::Index>(J.size()), nb = b.cols(), N = n + k;
    const Eigen::MatrixXcd P = border_columns(J, s);
    const Eigen::MatrixXcd& G = near.G;
    const auto apply = [&](const Eigen::VectorXcd& x) {
      Eigen::VectorXcd y(N);
      y.head(n) = op_.apply(s, Eigen::MatrixXcd(x.head(n))).col(0);
      if (k > 0) {
        y.head(n) += P * x.tail(k);
        y.tail(k) = P.transpose() * x.head(n) + G * x.tail(k);
      }
      return y;
    };
    const auto precondition = [&](const Eigen::VectorXcd& v) {
      Eigen::MatrixXcd w, r;
      back_substitute(near, block_solve(near.factor_shift, Eigen::MatrixXcd(v.head(n)), lane, true),
                      Eigen::MatrixXcd(v.tail(k)), w, r);
      Eigen::VectorXcd x(N);
      x.head(n) = w.col(0);
      x.tail(k) = r.col(0);
      return x;
    };
    Result out;
    out.w.resize(n, nb);
    out.r.resize(k, nb);
    const double target = 0.01 * tol_;
    for (Eigen::Index col = 0; col < nb; ++col) {
      Eigen::VectorXcd rhs(N);
      rhs.head(n) = b.col(col);
      rhs.tail(k) = c.col(col);
      Eigen::VectorXcd x = precondition(rhs);
      int used = 0;
      double err = std::numeric_limits<double>::infinity();
      for (;;) {
        Eigen::MatrixXcd w = x.head(n), r = x.tail(k), res1, res2;
        err = residual(s, P, G, b.col(col), c.col(col), w, r, res1, res2);
        if (err <= target || used >= max_iterations) break;
        Eigen::VectorXcd r0(N);
        r0.head(n) = res1.col(0);
        r0.tail(k) = res2.col(0);
        // The anchor's correction (left preconditioning), relative to each component of x (column scaling):
        // the residual is checked componentwise, and the solution's components span many orders (axial and
        // transverse displacements, the border rows), so the Euclidean norm of the correction alone would
        // leave the small ones inaccurate.
        const Eigen::VectorXcd scale = x.cwiseAbs().cwiseMax(1e-10 * x.cwiseAbs().maxCoeff()).cwiseMax(1e-300).cast<cd>();
        const Eigen::VectorXcd z0 = precondition(r0).cwiseQuotient(scale);
        const double beta = z0.norm();
        if (!(beta > 0)) break;
        // Arnoldi (modified Gram-Schmidt) with Givens rotations on M0^{-1} A, near the identity; it stops
        // when the correction left is below the target relative to x (then the residual is checked again).
        const double inner = 0.1 * target;
        const int m = max_iterations - used;
        Eigen::MatrixXcd V(N, m + 1), H = Eigen::MatrixXcd::Zero(m + 1, m);
        Eigen::VectorXcd g = Eigen::VectorXcd::Zero(m + 1), cs(m), sn(m);
        V.col(0) = z0 / beta;
        g(0) = beta;
        int j = 0;
        for (; j < m; ++j) {
          Eigen::VectorXcd v = precondition(apply(V.col(j).cwiseProduct(scale))).cwiseQuotient(scale);
          for (int i = 0; i <= j; ++i) {
            H(i, j) = V.col(i).dot(v);
            v -= H(i, j) * V.col(i);
          }
          const double next = v.norm();
          H(j + 1, j) = next;
          if (next > 0) V.col(j + 1) = v / next;
          for (int i = 0; i < j; ++i) {
            const cd t = std::conj(cs(i)) * H(i, j) + std::conj(sn(i)) * H(i + 1, j);
            H(i + 1, j) = -sn(i) * H(i, j) + cs(i) * H(i + 1, j);
            H(i, j) = t;
          }
          const double h = std::hypot(std::abs(H(j, j)), std::abs(H(j + 1, j)));
          cs(j) = h > 0 ? H(j, j) / h : cd(1);
          sn(j) = h > 0 ? H(j + 1, j) / h : cd(0);
          H(j, j) = h;
          H(j + 1, j) = 0;
          g(j + 1) = -sn(j) * g(j);
          g(j) = std::conj(cs(j)) * g(j);
          ++used;
          if (std::abs(g(j + 1)) <= inner || next == 0) {  // converged, or the Krylov space is invariant
            ++j;
            break;
          }
        }
        if (j == 0) break;
        const Eigen::VectorXcd y = H.topLeftCorner(j, j).triangularView<Eigen::Upper>().solve(g.head(j));
        x += (V.leftCols(j) * y).cwiseProduct(scale);
      }
      if (iterations) *iterations += used;
      if (!(err <= target)) return std::nullopt;
      out.w.col(col) = x.head(n);
      out.r.col(col) = x.tail(k);
      out.backward_error = std::max(out.backward_error, err);
      out.steps = std::max(out.steps, used);
    }
    out.schur_rcond = near.schur_rcond;
    return out;
  }

  static std::string shift_text(std::complex<double> s) {
    return to_display(s.real()) + (s.imag() < 0 ? " - " : " + ") + to_display(std::abs(s.imag())) + "i";
  }

 private:
  /// P = [border_column(j, s)]_{j in J}.
  Eigen::MatrixXcd border_columns(const std::vector<int>& J, std::complex<double> s) const {
    Eigen::MatrixXcd P(Mphi_.rows(), static_cast<Eigen::Index>(J.size()));
    for (std::size_t a = 0; a < J.size(); ++a) P.col(static_cast<Eigen::Index>(a)) = border_column(J[a], s);
    return P;
  }

  /// G = [phi_i^T M phi_j]_{i, j in J}.
  Eigen::MatrixXcd border_gram(const std::vector<int>& J) const {
    const auto k = static_cast<Eigen::Index>(J.size());
    Eigen::MatrixXcd G(k, k);
    for (Eigen::Index a = 0; a < k; ++a)
      for (Eigen::Index e = 0; e < k; ++e) G(a, e) = phi_.col(J[static_cast<std::size_t>(a)]).transpose() * Mphi_.col(J[static_cast<std::size_t>(e)]);
    return G;
  }

  /// [w; r] from L^{-1} b1 = yb and the border rows b2 through the elimination e.
  static void back_substitute(const Elimination& e, const Eigen::MatrixXcd& yb, const Eigen::MatrixXcd& b2, Eigen::MatrixXcd& w,
                              Eigen::MatrixXcd& r) {
    if (e.J.empty()) {
      w = yb;
      r.resize(0, yb.cols());
      return;
    }
    r = e.schur.solve(b2 - e.P.transpose() * yb);
    w = yb - e.YP * r;
  }

  /// The residual of the whole bordered system at s and its componentwise backward error
  ///   max_i |res_i| / (|L| |w| + |P| |r| + |b|)_i   (border rows alike).
  double residual(std::complex<double> s, const Eigen::MatrixXcd& P, const Eigen::MatrixXcd& G, const Eigen::MatrixXcd& b, const Eigen::MatrixXcd& c,
                  const Eigen::MatrixXcd& w, const Eigen::MatrixXcd& r, Eigen::MatrixXcd& res1, Eigen::MatrixXcd& res2) const {
    const Eigen::Index n = b.rows(), nb = b.cols(), k = P.cols();
    res1 = b - op_.apply(s, w) - P * r;
    res2 = k > 0 ? Eigen::MatrixXcd(c - P.transpose() * w - G * r) : Eigen::MatrixXcd(0, nb);
    const Eigen::MatrixXd aw = w.cwiseAbs(), ar = r.cwiseAbs(), absPr = P.cwiseAbs();
    Eigen::MatrixXd scale1 = op_.magnitude(s, aw) + b.cwiseAbs();
    if (k > 0) scale1 += absPr * ar;
    double err = 0;
    for (Eigen::Index j = 0; j < nb; ++j) {
      const double floor = 1e-300 + 1e-30 * scale1.col(j).maxCoeff();
      for (Eigen::Index i = 0; i < n; ++i) err = std::max(err, std::abs(res1(i, j)) / std::max(scale1(i, j), floor));
    }
    if (k > 0) {
      const Eigen::MatrixXd scale2 = absPr.transpose() * aw + G.cwiseAbs() * ar + c.cwiseAbs();
      for (Eigen::Index j = 0; j < nb; ++j)
        for (Eigen::Index i = 0; i < k; ++i) err = std::max(err, std::abs(res2(i, j)) / std::max(scale2(i, j), 1e-300));
    }
    return err;
  }

  /// L(s)^{-1} X in one block solve, or column by column (block = false).
  Eigen::MatrixXcd block_solve(std::complex<double> s, const Eigen::MatrixXcd& x, int lane, bool block) {
    if (block) return op_.solve(s, x, lane);
    Eigen::MatrixXcd y(x.rows(), x.cols());
    for (Eigen::Index j = 0; j < x.cols(); ++j) y.col(j) = op_.solve(s, x.col(j), lane);
    return y;
  }

  ShiftedOperator& op_;
  Eigen::VectorXcd lambda_;
  Eigen::MatrixXcd phi_;
  double tol_;
  int max_steps_;
  Eigen::MatrixXcd Mphi_, Cphi_;
};

}  // namespace ssmkit::ssm::detail
