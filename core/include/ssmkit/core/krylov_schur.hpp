// The eigenvalues of largest modulus of a linear operator known only by its action (a
// shift-invert operator: nu = 1/(lambda - sigma)), by complex Krylov-Schur (Stewart 2001):
//  - Arnoldi expansion, classical Gram-Schmidt reorthogonalised once; the start vector is the
//    operator applied to a random vector (components along infinite eigenvalues are filtered);
//  - the Schur form of the Rayleigh quotient ordered by |nu|, thick restart keeping its leading
//    Schur vectors;
//  - converged: the Ritz residual |b^T y| / ||y|| <= tolerance |nu| for the nev leading values
//    (nev = count + guard pairs, so a multiple eigenvalue at the edge of the wanted set is not lost).
// The Ritz residual is the operator's; callers recompute the true residual of their own problem
// (mechanical_spectrum: the quadratic pencil).
#pragma once

#include <Eigen/Core>

#include <functional>
#include <string>

namespace ssmkit {

struct KrylovSchurOptions {
  int count = 6;              ///< wanted eigenvalues, 1..n-2 (guard pairs are added internally)
  double tolerance = 1e-10;   ///< relative Ritz residual, in (0, 1)
  int max_iterations = 1000;  ///< restarts, >= 1
  int krylov_dimension = 0;   ///< 0: automatic (max(2 nev + 1, nev + 20), at most n); else count < ncv <= n
  bool real_start = false;    ///< a real random start vector (a real operator then keeps the Krylov space real)
  unsigned seed = 12345;      ///< of the random start vector
  void validate(Eigen::Index n) const;
};

struct KrylovSchurResult {
  Eigen::VectorXcd values;   ///< the converged leading Ritz values nu, |nu| descending (count + guards at most)
  Eigen::MatrixXcd vectors;  ///< their Ritz vectors, unit 2-norm
  int nev = 0, ncv = 0, iterations = 0;
  long applications = 0;     ///< of the operator
  bool converged = false;    ///< the nev leading Ritz values met the tolerance
  std::string failure;       ///< why not, in words (empty when converged)
};

/// y = Op x for x, y of size n.
using LinearOperator = std::function<Eigen::VectorXcd(const Eigen::VectorXcd&)>;

/// The `count` eigenvalues of largest modulus of `apply` (size n >= 3). Throws ssmkit::Error for
/// invalid options; non-convergence comes back in the result.
KrylovSchurResult krylov_schur_largest(const LinearOperator& apply, Eigen::Index n, const KrylovSchurOptions& options = {});

}  // namespace ssmkit
