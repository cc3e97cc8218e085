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
#pragma once

#include <ssmkit/core/error.hpp>
#include <ssmkit/core/mechanical_system.hpp>
#include <ssmkit/core/shifted_solver.hpp>

#include "order_recursion.hpp"
#include "shifted_operator.hpp"

#include <Eigen/Core>
#include <Eigen/LU>
#include <Eigen/SparseCore>

#include <complex>
#include <string>
#include <vector>

namespace ssmkit::ssm::detail {

class BorderedSolver {
 public:
  using Result = CohomologicalSolution;  ///< w: N x columns, r: |J| x columns; backward error of the worst column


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
  Result solve(std::complex<double> s, const std::vector<int>& J, const Eigen::MatrixXcd& b, const Eigen::MatrixXcd& c,
               const std::string& what, int lane = 0, bool block = true) {
    const Eigen::Index n = b.rows(), nb = b.cols(), k = static_cast<Eigen::Index>(J.size());
    Eigen::MatrixXcd P(n, k);
    Eigen::MatrixXcd G(k, k);
    for (Eigen::Index a = 0; a < k; ++a) {
      P.col(a) = border_column(J[static_cast<std::size_t>(a)], s);
      for (Eigen::Index e = 0; e < k; ++e) G(a, e) = phi_.col(J[static_cast<std::size_t>(a)]).transpose() * Mphi_.col(J[static_cast<std::size_t>(e)]);
    }
    // The shift the factor is taken at: s itself unless it is a kept eigenvalue (L(s) singular).
    std::complex<double> sf = s;
    for (const int j : J)
      if (std::abs(s - lambda_(j)) <= 1e-9 * std::abs(lambda_(j))) sf = s + 1e-6 * std::abs(lambda_(j));
    // One block solve for the right-hand sides and the border columns.
    Eigen::MatrixXcd rhs_block(n, nb + k);
    rhs_block << b, P;
    const Eigen::MatrixXcd Y = block_solve(sf, rhs_block, lane, block);
    const Eigen::MatrixXcd YP = Y.rightCols(k);
    Result out;
    Eigen::PartialPivLU<Eigen::MatrixXcd> schur;
    if (k > 0) {
      const Eigen::MatrixXcd S = G - P.transpose() * YP;
      schur.compute(S);
      out.schur_rcond = schur.rcond();
      if (!(out.schur_rcond > 1e-14))
        throw Error(what + ": the bordered cohomological equation at shift " + shift_text(s) +
                    " is singular (Schur complement rcond " + to_display(out.schur_rcond) +
                    "): the kept master directions do not make it regular — an exact resonance; change the master set");
    }
    auto eliminate = [&](const Eigen::MatrixXcd& yb, const Eigen::MatrixXcd& cc, Eigen::MatrixXcd& w, Eigen::MatrixXcd& r) {
      if (k == 0) {
        w = yb;
        r.resize(0, yb.cols());
        return;
      }
      r = schur.solve(cc - P.transpose() * yb);
      w = yb - YP * r;
    };
    eliminate(Y.leftCols(nb), c, out.w, out.r);
    const Eigen::MatrixXd absPr = P.cwiseAbs();
    for (;;) {
      // Residual of the whole bordered system and its componentwise backward error.
      const Eigen::MatrixXcd res1 = b - op_.apply(s, out.w) - P * out.r;
      const Eigen::MatrixXcd res2 = k > 0 ? Eigen::MatrixXcd(c - P.transpose() * out.w - G * out.r) : Eigen::MatrixXcd(0, nb);
      const Eigen::MatrixXd aw = out.w.cwiseAbs();
      const Eigen::MatrixXd ar = out.r.cwiseAbs();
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
      out.backward_error = err;
      if (err <= 0.01 * tol_ || out.steps >= max_steps_) break;
      // One refinement step with the same factor.
      const Eigen::MatrixXcd dy = block_solve(sf, res1, lane, block);
      Eigen::MatrixXcd dw, dr;
      eliminate(dy, res2, dw, dr);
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

  static std::string shift_text(std::complex<double> s) {
    return to_display(s.real()) + (s.imag() < 0 ? " - " : " + ") + to_display(std::abs(s.imag())) + "i";
  }

 private:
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
