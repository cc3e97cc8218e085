// MechanicalOperator (mechanical_operator.hpp): the products keep their operation order
// (each product apart, a term's scalar applied to the product), so the SSM's right-hand sides,
// its residuals and the integrator's linear force are what they were before they shared it.
#include <ssmkit/core/mechanical_operator.hpp>

#include <ssmkit/core/error.hpp>

#include <cmath>
#include <optional>
#include <string>
#include <utility>
#include <vector>

namespace ssmkit {

namespace {

using Sparse = Eigen::SparseMatrix<double>;

/// r_i = -sum_k value[k] z[inner[k]] over row i, in Dot2 arithmetic. Cloned for CPUs with and
/// without FMA (ifunc dispatch at load time): with it the exact product error is one instruction,
/// without it std::fma is a library call.
__attribute__((target_clones("fma", "default"))) void compensated_rows(Eigen::Index rows, const int* outer,
                                                                       const int* inner, const double* value,
                                                                       const double* z, double* r) {
  for (Eigen::Index i = 0; i < rows; ++i) {
    double sum = 0, correction = 0;
    for (int k = outer[i]; k < outer[i + 1]; ++k) {
      const double a = value[k], b = z[inner[k]];
      const double p = a * b, p_error = std::fma(a, b, -p);
      const double t = sum + p, bp = t - sum;
      correction += ((sum - (t - bp)) + (p - bp)) + p_error;
      sum = t;
    }
    r[i] = -(sum + correction);
  }
}

/// r = [A1 A2] [a; b] with every row summed in compensated arithmetic (Ogita-Rump-Oishi Dot2:
/// each product split exactly by an fma, each addition by TwoSum), so r is as accurate as if
/// computed in twice the working precision. Why: on a fine mesh the terms K_ij x_j are ~10^11
/// times larger than their sum (12 EI/h^3 x at h = L/3334), and the rounding of a plain sum,
/// ~eps |K||x| with no spatial structure, reaches the slow modes through the Newton solve: at
/// 10^4 beam DOF it perturbed the velocities by 1e-6 of their amplitude each step, so CVODE's
/// error test kept cutting the step (bench_control_beam_closed_loop measures it). The rounding
/// of x itself is harmless: K dx has K's structure and barely touches the slow modes.
class CompensatedPairProduct {
 public:
  CompensatedPairProduct(const Sparse& A1, const Sparse& A2) {
    const Eigen::Index c1 = A1.cols();
    Sparse a(A1.rows(), c1 + A2.cols());
    std::vector<Eigen::Triplet<double>> t;
    t.reserve(static_cast<std::size_t>(A1.nonZeros() + A2.nonZeros()));
    for (int j = 0; j < A1.outerSize(); ++j)
      for (Sparse::InnerIterator it(A1, j); it; ++it) t.emplace_back(static_cast<int>(it.row()), j, it.value());
    for (int j = 0; j < A2.outerSize(); ++j)
      for (Sparse::InnerIterator it(A2, j); it; ++it)
        t.emplace_back(static_cast<int>(it.row()), static_cast<int>(c1) + j, it.value());
    a.setFromTriplets(t.begin(), t.end());
    rows_ = a;
    rows_.makeCompressed();
  }
  /// r = -[A1 A2] z.
  void apply_negated(const Eigen::Ref<const Eigen::VectorXd>& z, Eigen::Ref<Eigen::VectorXd> r) const {
    compensated_rows(rows_.rows(), rows_.outerIndexPtr(), rows_.innerIndexPtr(), rows_.valuePtr(), z.data(), r.data());
  }

 private:
  Eigen::SparseMatrix<double, Eigen::RowMajor> rows_;
};

std::string size_text(const Sparse& a) { return std::to_string(a.rows()) + "x" + std::to_string(a.cols()); }

}  // namespace

struct MechanicalOperator::Impl {
  const Sparse* M = nullptr;
  const Sparse* C = nullptr;  // never null: zero_C when C is 0 x 0
  const Sparse* K = nullptr;
  const Sparse* B = nullptr;  // strain form only
  Sparse zero_C, Bt, alpha_M;
  double alpha = 0, beta = 0, g = 1;
  bool strain = false, magnitudes = false, compensated = false;
  std::optional<CompensatedPairProduct> strains, forces;  // compensated: -(B x + beta B v), -(B^T s + alpha M v) or -(K x + C v)
  Eigen::VectorXd sz;                                     // [s; v] of the strain form's linear force

  [[nodiscard]] Eigen::Index n() const { return M->rows(); }
};

MechanicalOperator::MechanicalOperator(const Sparse& M, const Sparse& C, const Sparse& K, const StrainForm& strain,
                                       MechanicalOperatorOptions options)
    : impl_(std::make_unique<Impl>()) {
  Impl& d = *impl_;
  const Eigen::Index n = M.rows();
  require(n >= 1 && M.cols() == n, "MechanicalOperator M", size_text(M), "a square matrix of size >= 1");
  require(C.size() == 0 || (C.rows() == n && C.cols() == n), "MechanicalOperator C", size_text(C),
          "0x0 (zero) or " + std::to_string(n) + "x" + std::to_string(n) + " like M");
  d.M = &M;
  if (C.size() == 0) d.zero_C = Sparse(n, n);
  d.C = C.size() == 0 ? &d.zero_C : &C;
  d.K = &K;
  d.strain = strain.enabled();
  d.magnitudes = options.magnitudes;
  d.compensated = options.compensated;
  if (d.strain) {
    require(strain.B.cols() == n, "MechanicalOperator strain.B columns", strain.B.cols(), "N = " + std::to_string(n));
    d.B = &strain.B;
    d.alpha = strain.alpha;
    d.beta = strain.beta;
    d.Bt = strain.B.transpose();
    const double mmax = M.diagonal().cwiseAbs().maxCoeff();
    d.g = std::abs(options.reference_eigenvalue) * std::sqrt(mmax);
    if (!(d.g > 0 && std::isfinite(d.g))) d.g = 1;
    if (d.compensated) {
      d.alpha_M = d.alpha * M;
      d.strains.emplace(strain.B, d.beta * strain.B);
      d.forces.emplace(d.Bt, d.alpha_M);
    }
    d.sz.resize(strain.B.rows() + n);
  } else {
    require(K.rows() == n && K.cols() == n, "MechanicalOperator K", size_text(K), std::to_string(n) + "x" + std::to_string(n) + " like M");
    if (d.compensated) d.forces.emplace(K, *d.C);
  }
}

MechanicalOperator::MechanicalOperator(const MechanicalSystem& system, MechanicalOperatorOptions options)
    : MechanicalOperator(system.M, system.C, system.K, system.strain, options) {}

MechanicalOperator::~MechanicalOperator() = default;
MechanicalOperator::MechanicalOperator(MechanicalOperator&&) noexcept = default;
MechanicalOperator& MechanicalOperator::operator=(MechanicalOperator&&) noexcept = default;

bool MechanicalOperator::strain_form() const { return impl_->strain; }
Eigen::Index MechanicalOperator::size() const { return impl_->n(); }

Eigen::MatrixXcd MechanicalOperator::stiffness(const Eigen::MatrixXcd& x) const {
  const Impl& d = *impl_;
  return d.strain ? multiply(d.Bt, multiply(*d.B, x)) : multiply(*d.K, x);
}

Eigen::MatrixXcd MechanicalOperator::damping(const Eigen::MatrixXcd& x) const {
  const Impl& d = *impl_;
  if (!d.strain) return multiply(*d.C, x);
  Eigen::MatrixXcd y = Eigen::MatrixXcd::Zero(x.rows(), x.cols());
  if (d.alpha != 0) y += d.alpha * multiply(*d.M, x);
  if (d.beta != 0) y += d.beta * stiffness(x);
  return y;
}

// The real products below are the real parts of the complex ones, bit for bit (a sparse times a
// dense block sums each column as it sums a vector).
Eigen::VectorXd MechanicalOperator::stiffness(const Eigen::VectorXd& x) const {
  const Impl& d = *impl_;
  return d.strain ? Eigen::VectorXd(d.Bt * (*d.B * x)) : Eigen::VectorXd(*d.K * x);
}

Eigen::VectorXd MechanicalOperator::damping(const Eigen::VectorXd& v) const {
  const Impl& d = *impl_;
  if (!d.strain) return *d.C * v;
  Eigen::VectorXd y = Eigen::VectorXd::Zero(v.size());
  if (d.alpha != 0) y += d.alpha * Eigen::VectorXd(*d.M * v);  // the product first: Eigen would fold alpha into it
  if (d.beta != 0) y += d.beta * stiffness(v);
  return y;
}

Eigen::MatrixXcd MechanicalOperator::shifted(std::complex<double> s, const Eigen::MatrixXcd& x) const {
  const Impl& d = *impl_;
  if (!d.strain) return multiply(*d.K, x) + s * multiply(*d.C, x) + (s * s) * multiply(*d.M, x);
  return (1.0 + d.beta * s) * stiffness(x) + (d.alpha * s + s * s) * multiply(*d.M, x);
}

Eigen::MatrixXd MechanicalOperator::magnitude(std::complex<double> s, const Eigen::MatrixXd& ax) const {
  const Impl& d = *impl_;
  require(d.magnitudes, "MechanicalOperator::magnitude", "called", "an operator made with MechanicalOperatorOptions::magnitudes");
  // |A| x as a lazy expression: the products read A's values through the absolute value, so no
  // copy of |K|, |C|, |M| is kept (on a 3-D solid they would be as large as K, C, M themselves).
  const Sparse& M = *d.M;
  if (!d.strain) return d.K->cwiseAbs() * ax + std::abs(s) * (d.C->cwiseAbs() * ax) + std::norm(s) * (M.cwiseAbs() * ax);
  const Eigen::MatrixXd bx = d.B->cwiseAbs() * ax;
  return std::abs(1.0 + d.beta * s) * (d.Bt.cwiseAbs() * bx) + std::abs(d.alpha * s + s * s) * (M.cwiseAbs() * ax);
}

Eigen::VectorXd MechanicalOperator::inertia_damping_stiffness(const Eigen::VectorXd& x, const Eigen::VectorXd& v,
                                                              const Eigen::VectorXd& a) const {
  const Eigen::Index n = size();
  require(x.size() == n && v.size() == n && a.size() == n, "MechanicalOperator::inertia_damping_stiffness vector sizes",
          std::to_string(x.size()) + ", " + std::to_string(v.size()) + ", " + std::to_string(a.size()), "N = " + std::to_string(n));
  // M a + C v + K x in this order: the residual sits near rounding at high orders.
  const Eigen::VectorXd Ma = *impl_->M * a;
  const Eigen::VectorXd Cv = damping(v), Kx = stiffness(x);
  return Ma + Cv + Kx;
}

void MechanicalOperator::linear_force_negated(const Eigen::Ref<const Eigen::VectorXd>& z, Eigen::Ref<Eigen::VectorXd> r) {
  Impl& d = *impl_;
  const Eigen::Index n = d.n();
  const auto x = z.head(n), v = z.tail(n);
  if (!d.strain) {
    if (d.compensated)
      d.forces->apply_negated(z, r);
    else
      r.noalias() = -(*d.C * v) - *d.K * x;
    return;
  }
  const Eigen::Index q = d.B->rows();
  // sz = [-s; v] with s = B (x + beta v); then r = -(B^T s + alpha M v) = -[B^T alpha M] [s; v].
  if (d.compensated) {
    d.strains->apply_negated(z, d.sz.head(q));
    d.sz.head(q) = -d.sz.head(q);
    d.sz.tail(n) = v;
    d.forces->apply_negated(d.sz, r);
  } else {
    if (d.alpha_M.size() == 0) d.alpha_M = d.alpha * *d.M;
    d.sz.head(q).noalias() = *d.B * (x + d.beta * v);
    r.noalias() = -(d.Bt * d.sz.head(q)) - d.alpha_M * v;
  }
}

ShiftedSolver MechanicalOperator::shifted_solver(ShiftedSolverOptions options) const {
  const Impl& d = *impl_;
  if (!d.strain) return ShiftedSolver(*d.K, *d.C, *d.M, options);
  const Sparse& B = *d.B;
  const Eigen::Index n = d.n(), r = B.rows();
  std::vector<Eigen::Triplet<double>> k, c;
  k.reserve(static_cast<std::size_t>(r + 2 * B.nonZeros()));
  for (Eigen::Index i = 0; i < r; ++i) k.emplace_back(i, i, -d.g);
  for (Eigen::Index j = 0; j < B.outerSize(); ++j)
    for (Sparse::InnerIterator it(B, j); it; ++it) {
      k.emplace_back(it.row(), r + it.col(), it.value());
      k.emplace_back(r + it.col(), it.row(), it.value());
    }
  for (Eigen::Index j = 0; j < d.M->outerSize(); ++j)
    for (Sparse::InnerIterator it(*d.M, j); it; ++it) c.emplace_back(r + it.row(), r + it.col(), it.value());
  Sparse Ka(r + n, r + n), Ca(r + n, r + n);
  Ka.setFromTriplets(k.begin(), k.end());
  Ca.setFromTriplets(c.begin(), c.end());
  // The augmented matrix is indefinite: CHOLMOD would only fail on it. MUMPS factorises it
  // as it is, symmetric indefinite LDL^T (SYM = 2) with 2x2 pivots.
  if (options.backend != FactorizationBackend::mumps) options.backend = FactorizationBackend::umfpack;
  // UMFPACK's symmetric strategy (its choice for this symmetric pattern) wants diagonal
  // pivots, which here are the small -g and (mu/g) M: delayed pivots fill the factor densely
  // (5 s per factor at 9000 unknowns); the unsymmetric strategy pivots across the blocks.
  options.umfpack_unsymmetric_strategy = true;
  return ShiftedSolver(std::move(Ka), std::move(Ca), Sparse(), options);
}

std::complex<double> MechanicalOperator::solver_shift(std::complex<double> s) const {
  const Impl& d = *impl_;
  if (!d.strain) return s;
  return (d.alpha * s + s * s) / (1.0 + d.beta * s) / d.g;
}

Eigen::MatrixXcd MechanicalOperator::solve(ShiftedSolver& solver, std::complex<double> s, const Eigen::MatrixXcd& b) const {
  const Impl& d = *impl_;
  if (!d.strain) return solver.solve(s, b);
  const std::complex<double> denom = 1.0 + d.beta * s;
  require(std::abs(denom) > 0, "strain-form shift 1 + beta s", denom, "nonzero (s = -1/beta is not a shift the strain form can take)");
  const std::complex<double> mu = (d.alpha * s + s * s) / denom;
  const Eigen::Index r = d.B->rows(), n = d.n();
  Eigen::MatrixXcd rhs = Eigen::MatrixXcd::Zero(r + n, b.cols());
  rhs.bottomRows(n) = b / (d.g * denom);
  return solver.solve(mu / d.g, rhs).bottomRows(n);
}

Eigen::VectorXd MechanicalOperator::static_solve(ShiftedSolver& solver, const Eigen::VectorXd& b) const {
  const Impl& d = *impl_;
  if (!d.strain) return solver.solve(0.0, Eigen::MatrixXd(b));
  const Eigen::Index r = d.B->rows(), n = d.n();
  Eigen::MatrixXd rhs = Eigen::MatrixXd::Zero(r + n, 1);
  rhs.bottomRows(n) = b / d.g;
  return solver.solve(0.0, rhs).bottomRows(n);
}

}  // namespace ssmkit
