// mechanical_spectrum: undamped modes by shift-invert Lanczos and proportional damping, or the
// quadratic pencil by Krylov-Schur with N x N shifted solves, and the fastest-decay bound from
// lambda_max(C, M) (see the header for the mathematics).
#include <ssmkit/ssm/mechanical_spectrum.hpp>

#include <ssmkit/core/error.hpp>
#include <ssmkit/core/krylov_schur.hpp>
#include <ssmkit/core/shifted_solver.hpp>
#include <ssmkit/core/sparse_factorization.hpp>
#include <ssmkit/core/symmetry.hpp>
#include <ssmkit/core/timing.hpp>

#include <Eigen/Eigenvalues>

#include <algorithm>
#include <array>
#include <cmath>
#include <complex>
#include <limits>
#include <random>
#include <set>

namespace ssmkit::ssm {
namespace {

using cd = std::complex<double>;

struct LanczosBound {
  double ritz = 0, residual = 0;
  int steps = 0;
};

/// Largest eigenvalue of the symmetric pencil (C, M) by Lanczos in the M inner product on
/// M^{-1} C, full reorthogonalisation. Some eigenvalue lies within `residual` of `ritz`
/// (Kato-Temple / Weinstein for the pencil); the top one is the one found with probability ~1.
LanczosBound largest_pencil_eigenvalue(const Eigen::SparseMatrix<double>& C, const Eigen::SparseMatrix<double>& M,
                                       int max_steps) {
  const Eigen::Index n = M.rows();
  SparseFactorization<double> mass(FactorizationBackend::cholmod, true);
  mass.factorize(M);
  const int k_max = static_cast<int>(std::min<Eigen::Index>(max_steps, n));
  Eigen::MatrixXd Q(n, k_max + 1), MQ(n, k_max + 1);
  std::mt19937 rng(7);
  std::normal_distribution<double> normal;
  Eigen::VectorXd q(n);
  for (Eigen::Index i = 0; i < n; ++i) q(i) = normal(rng);
  Eigen::VectorXd mq = M * q;
  double norm = std::sqrt(q.dot(mq));
  Q.col(0) = q / norm;
  MQ.col(0) = mq / norm;
  std::vector<double> alpha, beta;
  LanczosBound out;
  for (int j = 0; j < k_max; ++j) {
    const Eigen::VectorXd cq = C * Q.col(j);
    Eigen::VectorXd w = mass.solve(cq);  // M^{-1} C q_j
    alpha.push_back(Q.col(j).dot(cq));
    // Full reorthogonalisation in the M inner product (twice is enough).
    for (int pass = 0; pass < 2; ++pass) w -= Q.leftCols(j + 1) * (MQ.leftCols(j + 1).transpose() * w);
    const Eigen::VectorXd mw = M * w;
    const double b = std::sqrt(std::max(0.0, w.dot(mw)));
    const int k = j + 1;
    Eigen::MatrixXd T = Eigen::MatrixXd::Zero(k, k);
    for (int i = 0; i < k; ++i) {
      T(i, i) = alpha[static_cast<std::size_t>(i)];
      if (i + 1 < k) T(i, i + 1) = T(i + 1, i) = beta[static_cast<std::size_t>(i)];
    }
    Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> es(T);
    out.ritz = es.eigenvalues()(k - 1);
    out.residual = b * std::abs(es.eigenvectors()(k - 1, k - 1));
    out.steps = k;
    if (out.residual <= 1e-8 * std::abs(out.ritz) || b <= 1e-14 * std::abs(out.ritz) || k == k_max) break;
    beta.push_back(b);
    Q.col(k) = w / b;
    MQ.col(k) = mw / b;
  }
  return out;
}

/// max_j sum_i |a_ij|: the 1-norm (= the inf-norm of a symmetric matrix, >= its 2-norm).
double norm1(const Eigen::SparseMatrix<double>& A) {
  double m = 0;
  for (int j = 0; j < A.outerSize(); ++j) {
    double col = 0;
    for (Eigen::SparseMatrix<double>::InnerIterator it(A, j); it; ++it) col += std::abs(it.value());
    m = std::max(m, col);
  }
  return m;
}

/// The pencil's matrices and norms, for residuals.
struct Quadratic {
  const Eigen::SparseMatrix<double>& K;
  const Eigen::SparseMatrix<double>& C;
  const Eigen::SparseMatrix<double>& M;
  double k1, c1, m1;

  /// ||(lambda^2 M + lambda C + K) phi|| / ((|lambda|^2 ||M|| + |lambda| ||C|| + ||K||) ||phi||).
  double residual(const Eigen::VectorXcd& phi, cd lambda) const {
    const Eigen::VectorXcd r = lambda * lambda * (M * phi) + lambda * (C * phi) + K * phi;
    const double a = std::abs(lambda);
    const double den = (a * a * m1 + a * c1 + k1) * phi.norm();
    return den > 0 ? r.norm() / den : std::numeric_limits<double>::infinity();
  }
  /// The root of phi^T (lambda^2 M + lambda C + K) phi = 0 nearest `guess` (the two-sided Rayleigh
  /// quotient: phi is its own left vector, so the error is quadratic in phi's).
  cd rayleigh_quotient(const Eigen::VectorXcd& phi, cd guess) const {
    const cd a = phi.transpose() * (M * phi), b = phi.transpose() * (C * phi), c = phi.transpose() * (K * phi);
    if (a == 0.0) return guess;
    const cd root = std::sqrt(b * b - 4.0 * a * c);
    const cd q = -0.5 * (b + (std::real(std::conj(b) * root) >= 0 ? root : -root));  // no cancellation
    const cd l1 = q / a, l2 = q != 0.0 ? c / q : l1;
    return std::abs(l1 - guess) <= std::abs(l2 - guess) ? l1 : l2;
  }
};

struct QuadraticMode {
  cd lambda;            // Im >= 0
  Eigen::VectorXcd phi; // unit 2-norm (real for a real lambda)
  bool real = false;
  double distance = 0;  // min(|lambda - s|, |conj(lambda) - s|)
};

struct QuadraticModes {
  std::vector<QuadraticMode> modes;  // nearest the shift first
  double radius = 0;                 // every eigenvalue within it of the shift is among the modes
  EigenSummary summary;
};

/// An orthonormal basis of the vectors of `modes` whose eigenvalue is within 1e-6 |lambda| of lambda.
std::vector<Eigen::VectorXcd> basis_of(const std::vector<QuadraticMode>& modes, cd lambda) {
  std::vector<Eigen::VectorXcd> basis;
  for (const QuadraticMode& m : modes) {
    if (std::abs(m.lambda - lambda) > 1e-6 * std::abs(lambda)) continue;
    Eigen::VectorXcd v = m.phi;
    for (int pass = 0; pass < 2; ++pass)
      for (const Eigen::VectorXcd& b : basis) v -= b * b.dot(v);
    if (v.norm() > 1e-6) basis.push_back(v.normalized());
  }
  return basis;
}

/// The `count` modes (conjugate pairs or real eigenvalues) of the quadratic pencil nearest the shift s.
//
// First-order form (docs/ARCHITECTURE.md, Systems): B z' = A z, z = (x, v), A = [[-K, 0], [0, M]], B = [[C, M], [M, 0]];
// (A - lambda B)(phi, lambda phi) = 0  <=>  (lambda^2 M + lambda C + K) phi = 0.
// Shift-invert: Op = (A - s B)^{-1} B has eigenvalues nu = 1/(lambda - s) with the same vectors.
// (x, v) = Op (a, b) solves (A - s B)(x, v) = B (a, b) = (C a + M b, M a):
//   second block row:  -s M x + M v = M a              =>  v = s x + a   (M regular: no solve with M)
//   first block row:   -(K + s C) x - s M v = C a + M b
//                  =>  -(K + s C) x - s M (s x + a) = C a + M b
//                  =>  (K + s C + s^2 M) x = -(C a + M (b + s a)).
// One N x N solve with K + s C + s^2 M per application, nothing of size 2N but the vectors.
QuadraticModes quadratic_modes(ShiftedSolver& solver, const Quadratic& q, int count, cd shift, double tolerance,
                               int max_iterations) {
  const auto t0 = Clock::now();
  const Eigen::Index n = q.M.rows();
  const bool real_shift = shift.imag() == 0;
  const long solves_before = solver.stats().solves;
  const auto t_factor = Clock::now();
  try {
    solver.factor(shift);
  } catch (const Error& e) {
    if (shift == 0.0)
      throw Error(std::string("mechanical_spectrum: K is singular (a free structure or a mechanism), so the quadratic "
                              "pencil cannot be shift-inverted at 0: set MechanicalSpectrumOptions.shift to a non-zero "
                              "value near the frequencies wanted (e.g. 0.1 i w_1) with damping = non_proportional; the "
                              "eigenvalue 0 is then accepted if damping holds it, refused if undamped (") +
                  e.what() + ")");
    throw Error("mechanical_spectrum shift", to_display(shift),
                std::string("a shift where K + s C + s^2 M is regular (not an eigenvalue): ") + e.what());
  }
  QuadraticModes out;
  EigenSummary& summary = out.summary;
  summary.factor_seconds = seconds_since(t_factor);
  summary.requested = count;
  const Eigen::SparseMatrix<cd> Cc = q.C.cast<cd>(), Mc = q.M.cast<cd>();
  const auto apply = [&](const Eigen::VectorXcd& z) -> Eigen::VectorXcd {
    const auto a = z.head(n), b = z.tail(n);
    Eigen::VectorXcd out_z(2 * n);
    if (real_shift && z.imag().cwiseAbs().maxCoeff() == 0) {  // a real Krylov space: real solves
      const Eigen::VectorXd ar = a.real(), br = b.real();
      const Eigen::VectorXd rhs = -(q.C * ar + q.M * (br + shift.real() * ar));
      const Eigen::VectorXd x = solver.solve(shift.real(), Eigen::MatrixXd(rhs));
      out_z.head(n) = x.cast<cd>();
      out_z.tail(n) = (shift.real() * x + ar).cast<cd>();
      return out_z;
    }
    const Eigen::VectorXcd rhs = -(Cc * a + Mc * (b + shift * a));
    const Eigen::VectorXcd x = solver.solve(shift, Eigen::MatrixXcd(rhs));
    out_z.head(n) = x;
    out_z.tail(n) = shift * x + a;
    return out_z;
  };
  KrylovSchurOptions ko;
  ko.count = static_cast<int>(std::min<Eigen::Index>(2 * count, 2 * n - 2));
  ko.tolerance = tolerance;
  ko.max_iterations = max_iterations;
  ko.real_start = real_shift;
  const KrylovSchurResult ks = krylov_schur_largest(apply, 2 * n, ko);
  summary.iterations = ks.iterations;
  summary.krylov_dimension = ks.ncv;
  summary.computed_count = ks.nev;

  // Ritz pairs -> modes: the displacement part phi, lambda refined by the Rayleigh quotient, a real
  // lambda made real, an eigenvalue below the real axis turned into its conjugate partner, and the
  // partner of a pair already found dropped (both members come out of a real Krylov space).
  std::vector<QuadraticMode> found;
  for (Eigen::Index i = 0; i < ks.values.size(); ++i) {
    Eigen::VectorXcd phi = ks.vectors.col(i).head(n);
    if (phi.norm() == 0) continue;
    phi.normalize();
    const cd guess = shift + 1.0 / ks.values(i);
    cd lambda = q.rayleigh_quotient(phi, guess);
    if (q.residual(phi, guess) < q.residual(phi, lambda)) lambda = guess;
    QuadraticMode mode;
    // Real, to the accuracy of lambda - s (the Ritz value's relative accuracy is in nu = 1/(lambda - s)).
    if (std::abs(lambda.imag()) <= 1e-8 * std::max(std::abs(lambda), std::abs(lambda - shift))) {
      // Real: phi is a complex multiple of a real vector; turn it by the phase of largest real part.
      const cd tt = phi.transpose() * phi;
      const Eigen::VectorXd r = (std::polar(1.0, -0.5 * std::arg(tt)) * phi).real();
      const Eigen::VectorXcd pr = r.normalized().cast<cd>();
      const cd lr = q.rayleigh_quotient(pr, cd(lambda.real(), 0));
      mode.phi = pr;
      mode.lambda = cd(lr.real(), 0);
      mode.real = true;
    } else if (lambda.imag() < 0) {
      mode.phi = phi.conjugate();
      mode.lambda = std::conj(lambda);
    } else {
      mode.phi = phi;
      mode.lambda = lambda;
    }
    mode.distance = std::min(std::abs(mode.lambda - shift), std::abs(std::conj(mode.lambda) - shift));
    // A second copy (the conjugate partner of a pair found, turned up) lies in the span of the
    // vectors already found at that eigenvalue; a second vector of a double eigenvalue does not.
    Eigen::VectorXcd rest = mode.phi;
    for (int pass = 0; pass < 2; ++pass)
      for (const Eigen::VectorXcd& b : basis_of(found, mode.lambda)) rest -= b * b.dot(rest);
    if (rest.norm() > 1e-6) found.push_back(std::move(mode));
  }
  std::stable_sort(found.begin(), found.end(), [](const QuadraticMode& a, const QuadraticMode& b) { return a.distance < b.distance; });
  if (found.size() > static_cast<std::size_t>(count)) found.resize(static_cast<std::size_t>(count));
  out.radius = found.empty() ? 0 : found.back().distance;
  for (const QuadraticMode& f : found) {
    const double r = q.residual(f.phi, f.lambda);
    if (!(r <= summary.max_backward_error)) summary.max_backward_error = r;  // NaN-safe max
  }
  summary.max_relative_residual = summary.max_backward_error;
  summary.converged_count = static_cast<int>(found.size());
  summary.solves = solver.stats().solves - solves_before;
  summary.converged = ks.converged && summary.converged_count == count && summary.max_backward_error <= tolerance;
  const std::string residual_check = "largest quadratic residual " + to_display(summary.max_backward_error) +
                                     (summary.max_backward_error <= tolerance ? " <= " : " > ") + "tolerance " + to_display(tolerance);
  if (summary.converged)
    summary.message = "converged: " + std::to_string(count) + " modes, " + residual_check;
  else if (!ks.converged)
    summary.message = "not converged: " + ks.failure + ", " + residual_check;
  else if (summary.converged_count < count)
    summary.message = "not converged: " + std::to_string(summary.converged_count) + " of " + std::to_string(count) +
                      " modes among the converged Ritz pairs (raise krylov sizes or count), " + residual_check;
  else
    summary.message = "not converged: the Ritz estimates met the tolerance but the quadratic residuals do not (" + residual_check +
                      "); a tolerance below their rounding floor cannot be met";
  summary.message += "; ncv = " + std::to_string(ks.ncv) + " vectors of length 2N";
  summary.total_seconds = seconds_since(t0);
  out.modes = std::move(found);
  return out;
}

/// max_k ||C phi_k - (phi_k^T C phi_k) M phi_k|| / ||C phi_k|| over M-normalised undamped modes.
double proportional_defect(const Eigen::SparseMatrix<double>& C, const Eigen::SparseMatrix<double>& M, const Eigen::MatrixXd& modes) {
  double defect = 0;
  for (Eigen::Index k = 0; k < modes.cols(); ++k) {
    const Eigen::VectorXd Cphi = C * modes.col(k), Mphi = M * modes.col(k);
    const double c = modes.col(k).dot(Cphi), cn = Cphi.norm();
    if (cn > 0) defect = std::max(defect, (Cphi - c * Mphi).norm() / cn);
  }
  return defect;
}

}  // namespace

void MechanicalSpectrumOptions::validate(Eigen::Index n) const {
  Violations v;
  v.require(count >= 1 && count < n, "MechanicalSpectrumOptions.count", count, "1..N-1 with N = " + std::to_string(n));
  v.require(std::isfinite(cover_frequency) && cover_frequency >= 0, "MechanicalSpectrumOptions.cover_frequency",
            cover_frequency, "a finite frequency >= 0 rad/s");
  v.require(max_count >= count, "MechanicalSpectrumOptions.max_count", max_count, "at least count");
  v.require(tolerance > 0 && tolerance < 1, "MechanicalSpectrumOptions.tolerance", tolerance, "in (0, 1)");
  v.require(proportional_tolerance > 0 && proportional_tolerance < 1, "MechanicalSpectrumOptions.proportional_tolerance",
            proportional_tolerance, "in (0, 1)");
  if (rayleigh)
    v.require(std::isfinite(rayleigh->alpha) && std::isfinite(rayleigh->beta) && rayleigh->alpha >= 0 && rayleigh->beta >= 0,
              "MechanicalSpectrumOptions.rayleigh", to_display(rayleigh->alpha) + ", " + to_display(rayleigh->beta),
              "finite alpha, beta >= 0");
  v.require(std::isfinite(shift.real()) && std::isfinite(shift.imag()), "MechanicalSpectrumOptions.shift", shift,
            "a finite complex number");
  v.require(shift == 0.0 || damping == DampingModel::non_proportional, "MechanicalSpectrumOptions.shift", shift,
            "0 unless damping = non_proportional (the undamped modes are computed about 0)");
  v.require(max_iterations >= 1, "MechanicalSpectrumOptions.max_iterations", max_iterations, ">= 1");
  v.require(backend != FactorizationBackend::mumps || mumps_available(), "MechanicalSpectrumOptions.backend", "mumps",
            "a backend of this build (configured without MUMPS: SSMKIT_WITH_MUMPS=OFF)");
  v.require(min_rcond >= 0 && min_rcond <= 1e-6, "MechanicalSpectrumOptions.min_rcond", min_rcond, "in [0, 1e-6]");
  v.throw_if_any("MechanicalSpectrumOptions");
}

MechanicalSpectrum mechanical_spectrum(const MechanicalSystem& system, const MechanicalSpectrumOptions& options,
                                       const Eigen::SparseMatrix<double>& strain_operator) {
  const auto t0 = Clock::now();
  system.validate();
  const Eigen::Index n = system.dof();
  options.validate(n);
  const bool strain_form = strain_operator.rows() > 0;
  if (strain_form)
    require(strain_operator.cols() == n, "mechanical_spectrum strain_operator.cols", strain_operator.cols(),
            "the system's N = " + std::to_string(n));
  const Eigen::SparseMatrix<double> C = system.C.rows() == 0 ? Eigen::SparseMatrix<double>(n, n) : system.C;
  if (options.rayleigh) {
    // The modal damping is taken from alpha, beta: they must describe this C.
    const Eigen::SparseMatrix<double> defect = C - (options.rayleigh->alpha * system.M + options.rayleigh->beta * system.K);
    const double scale = std::max(C.norm(), 1e-300);
    require(defect.norm() <= 1e-12 * scale || (C.nonZeros() == 0 && options.rayleigh->alpha == 0 && options.rayleigh->beta == 0),
            "MechanicalSpectrumOptions.rayleigh", to_display(options.rayleigh->alpha) + ", " + to_display(options.rayleigh->beta),
            "the coefficients of the system's C = alpha M + beta K (||C - alpha M - beta K|| / ||C|| = " +
                to_display(defect.norm() / scale) + ")");
  }

  const int limit = static_cast<int>(std::min<Eigen::Index>(options.max_count, n - 1));
  MechanicalSpectrum s;
  s.proportional_defect = std::numeric_limits<double>::quiet_NaN();
  std::string why_quadratic = "damping = non_proportional";

  // Undamped modes, grown until they cover cover_frequency (unless the damping rules them out).
  bool quadratic = options.damping == DampingModel::non_proportional;
  SymmetricEigenOptions eo;
  eo.tolerance = options.tolerance;
  eo.count = options.count;
  eo.backend = options.backend;
  eo.min_rcond = options.min_rcond;
  SymmetricEigenResult eig;
  if (options.rayleigh) s.proportional_defect = 0;  // by construction
  while (!quadratic) {
    eig = strain_form ? symmetric_eigenpairs_strain_form(strain_operator, system.M, eo)
                      : symmetric_eigenpairs(system.K, system.M, eo);
    if (!eig.summary.converged)
      throw Error("mechanical_spectrum: the Lanczos iteration for the " + std::to_string(eo.count) +
                  " slowest modes did not converge (" + eig.summary.message +
                  "); raise the tolerance or the Krylov dimension, or check the model for near-mechanisms");
    if (!options.rayleigh) {
      s.proportional_defect = proportional_defect(C, system.M, eig.vectors);
      if (s.proportional_defect > options.proportional_tolerance) {
        if (options.damping == DampingModel::proportional)
          throw Error("mechanical_spectrum damping", "||C phi - (phi^T C phi) M phi|| / ||C phi|| = " + to_display(s.proportional_defect),
                      "proportional damping (C phi_k parallel to M phi_k for every computed mode, within " +
                          to_display(options.proportional_tolerance) +
                          ") with MechanicalSpectrumOptions.damping = proportional; use damping = automatic or "
                          "non_proportional for the quadratic-pencil eigenvalues");
        why_quadratic = "non-proportional damping: ||C phi - (phi^T C phi) M phi|| / ||C phi|| = " + to_display(s.proportional_defect) +
                        " > " + to_display(options.proportional_tolerance) + " over the " + std::to_string(eo.count) +
                        " slowest undamped modes";
        quadratic = true;
        break;
      }
    }
    const double top = std::sqrt(std::max(0.0, eig.eigenvalues(eig.eigenvalues.size() - 1)));
    if (options.cover_frequency <= 0 || top > options.cover_frequency) break;
    if (eo.count >= limit)
      throw Error("mechanical_spectrum cover_frequency", to_display(options.cover_frequency) + " rad/s",
                  "reachable with at most max_count = " + std::to_string(limit) + " modes (the fastest of them has " +
                      to_display(top) + " rad/s); raise max_count or lower the SSM order");
    // Modes grow roughly like w^(2/dim); doubling is a safe, cheap step.
    eo.count = std::min(limit, 2 * eo.count);
  }

  if (quadratic) {
    // The quadratic pencil, with the assembled K (the strain operator serves the proportional path only).
    s.proportional = false;
    require(is_symmetric(C), "mechanical_spectrum damping C", "asymmetric (relative asymmetry " + to_display(relative_asymmetry(C)) + ")",
            "a symmetric C (the quadratic path uses phi as its own left eigenvector)");
    const Quadratic qp{system.K, C, system.M, norm1(system.K), norm1(C), norm1(system.M)};
    ShiftedSolverOptions solver_options;
    solver_options.backend = options.backend;
    solver_options.min_rcond = options.min_rcond;
    ShiftedSolver solver(system.K, C, system.M, solver_options);
    const cd shift = options.shift;
    int count = options.count;
    QuadraticModes qm;
    for (;;) {
      qm = quadratic_modes(solver, qp, count, shift, options.tolerance, options.max_iterations);
      if (!qm.summary.converged)
        throw Error("mechanical_spectrum: the Krylov-Schur iteration for the " + std::to_string(count) +
                    " quadratic-pencil modes nearest " + to_display(shift) + " did not converge (" + qm.summary.message +
                    "); raise the tolerance or max_iterations");
      const double covered = std::max(0.0, qm.radius - std::abs(shift));
      if (options.cover_frequency <= 0 || covered > options.cover_frequency) break;
      if (count >= limit)
        throw Error("mechanical_spectrum cover_frequency", to_display(options.cover_frequency) + " rad/s",
                    "reachable with at most max_count = " + std::to_string(limit) + " modes (they cover |lambda| <= " +
                        to_display(covered) + " rad/s); raise max_count or lower the SSM order");
      count = std::min(limit, 2 * count);
    }
    s.summary = qm.summary;
    s.covered_frequency = std::max(0.0, qm.radius - std::abs(shift));
    // Modes in ascending |lambda|; each normalised phi^T (C + 2 lambda M) phi = 1, partner conj(phi).
    std::vector<QuadraticMode>& modes = qm.modes;
    std::stable_sort(modes.begin(), modes.end(), [](const QuadraticMode& a, const QuadraticMode& b) {
      return std::abs(a.lambda) < std::abs(b.lambda);
    });
    const int nm = static_cast<int>(modes.size());
    int values = 0;
    for (const QuadraticMode& m : modes) values += m.real ? 1 : 2;
    s.frequencies.resize(nm);
    s.damping_ratios.resize(nm);
    s.modes.resize(n, nm);
    s.eigenvalues.resize(values);
    s.vectors.resize(n, values);
    const Eigen::SparseMatrix<cd> Mc = system.M.cast<cd>(), Cc = C.cast<cd>();
    const Eigen::SparseMatrix<double> absC = C.cwiseAbs();
    std::vector<Eigen::VectorXcd> normalised;  // phi of each mode's first eigenvalue
    double worst = 0, unorthogonal = 0;
    int e = 0;
    for (int k = 0; k < nm; ++k) {
      const QuadraticMode& m = modes[static_cast<std::size_t>(k)];
      const cd lam = m.lambda;
      // A multiple eigenvalue's vectors made B-orthogonal, v_i^T B v_k = phi_i^T (C + (lambda_i + lambda_k) M) phi_k = 0
      // (automatic for distinct eigenvalues), so that the SSM's projections v_j^T B stay biorthogonal.
      // When the Ritz vectors of the copies are nearly parallel (their difference, the second vector, then
      // carries residual / sin(angle)), the orthogonalised vector may miss the tolerance: the Ritz vector is
      // kept and the coupling reported (biorthogonality of that eigenspace is then not achieved).
      Eigen::VectorXcd v = m.phi;
      double coupling = 0;
      for (int i = 0; i < k; ++i) {
        const QuadraticMode& o = modes[static_cast<std::size_t>(i)];
        if (std::abs(o.lambda - lam) > 1e-6 * std::abs(lam)) continue;
        const Eigen::VectorXcd& pi = normalised[static_cast<std::size_t>(i)];
        const cd coef = (pi.transpose() * (Cc * v + (o.lambda + lam) * (Mc * v)))(0);
        coupling = std::max(coupling, std::abs(coef));
        v -= coef * pi;
      }
      v.normalize();
      if (coupling > 0 && !(qp.residual(v, lam) <= options.tolerance)) {
        v = m.phi;
        unorthogonal = std::max(unorthogonal, coupling);
      }
      const cd ctc = (v.transpose() * (Cc * v))(0), mtm = (v.transpose() * (Mc * v))(0);
      const cd scale2 = ctc + 2.0 * lam * mtm;
      // lambda ~ 0 (only reachable with a shift: K singular): a rigid-body mode or mechanism, K phi = 0. Held by
      // damping (phi^T C phi comparable to |phi|^T |C| |phi|, e.g. a dashpot to ground) it is a simple eigenvalue
      // 0; undamped (C phi = 0: phi^T C phi cancels) it is a Jordan pair, split by rounding into garbage.
      if (shift != 0.0 && std::abs(lam) <= 1e-6 * std::abs(shift)) {
        const Eigen::VectorXd av = v.cwiseAbs();
        if (!(std::abs(ctc) > 1e-7 * av.dot(absC * av)))
          throw Error("mechanical_spectrum eigenvalue " + to_display(lam), "~0 (|lambda| <= 1e-6 |shift|) with C phi ~ 0",
                      "no undamped rigid-body mode or mechanism (K phi = 0 = C phi: a defective eigenvalue 0, which no "
                      "normalisation or SSM can take); constrain the structure or damp the motion");
      }
      // phi^T C phi + 2 lambda phi^T M phi cancels at a defective eigenvalue (critical damping: c = 2 w m,
      // lambda = -w; computed, a Jordan pair splits by ~ sqrt(eps) w, so the two terms cancel to ~1e-8):
      // it cannot be normalised, and its condition number (~ the inverse of the cancellation) is beyond use.
      const double terms = std::abs(ctc) + 2 * std::abs(lam) * std::abs(mtm);
      if (!(std::abs(scale2) > 1e-7 * terms))
        throw Error("mechanical_spectrum eigenvalue " + to_display(lam),
                    "phi^T (C + 2 lambda M) phi = " + to_display(scale2) + " of terms " + to_display(terms),
                    "a simple eigenvalue that can be normalised (no cancellation below 1e-7): this one is (nearly) "
                    "defective, e.g. a critically damped mode");
      const Eigen::VectorXcd phi = v / std::sqrt(scale2);
      normalised.push_back(phi);
      worst = std::max(worst, qp.residual(phi, lam));
      s.frequencies(k) = std::abs(lam);
      s.damping_ratios(k) = lam == 0.0 ? 0.0 : -lam.real() / std::abs(lam);
      const cd tt = phi.transpose() * phi;
      const Eigen::VectorXd shape = (std::polar(1.0, -0.5 * std::arg(tt)) * phi).real();
      s.modes.col(k) = shape / std::sqrt(shape.dot(system.M * shape));
      s.eigenvalues(e) = lam;
      s.vectors.col(e) = phi;
      s.mode_of.push_back(k);
      ++e;
      if (!m.real) {
        s.eigenvalues(e) = std::conj(lam);
        s.vectors.col(e) = phi.conjugate();
        s.mode_of.push_back(k);
        ++e;
      }
    }
    // The returned vectors' own residuals (the orthogonalisation above changed some).
    s.summary.max_backward_error = s.summary.max_relative_residual = std::max(s.summary.max_backward_error, worst);
    if (!(worst <= options.tolerance))
      throw Error("mechanical_spectrum: the normalised quadratic-pencil eigenvectors have residual " + to_display(worst) +
                  " > tolerance " + to_display(options.tolerance) + " (a cluster of nearly equal eigenvalues?)");
    s.method = "quadratic pencil (" + why_quadratic + "): " + std::to_string(nm) + " modes nearest " + to_display(shift) +
               " by Krylov-Schur on the first-order shift-invert operator, one solve with K + s C + s^2 M each (" +
               std::to_string(qm.summary.solves) + " solves); " + qm.summary.message +
               (strain_form ? "; K assembled, not in strain form (the strain operator serves proportional damping only)" : "") +
               (unorthogonal > 0 ? "; warning: the vectors of a multiple eigenvalue are not B-orthogonal (coupling " +
                                       to_display(unorthogonal) + "): do not use both as SSM masters"
                                 : "");
  } else {
    s.summary = eig.summary;
    const int modes = static_cast<int>(eig.eigenvalues.size());
    s.modes = eig.vectors;
    s.frequencies.resize(modes);
    s.damping_ratios.resize(modes);
    s.eigenvalues.resize(2 * modes);
    s.vectors.resize(n, 2 * modes);
    for (int k = 0; k < modes; ++k) {
      const Eigen::VectorXd phi = eig.vectors.col(k);
      const double w2 = eig.eigenvalues(k);
      require(w2 > 0, "mechanical_spectrum mode " + std::to_string(k + 1) + " w^2", w2,
              "positive (K must be positive definite on the free DOF)");
      const double w = std::sqrt(w2);
      const double c = options.rayleigh ? options.rayleigh->alpha + options.rayleigh->beta * w2 : phi.dot(C * phi);
      s.frequencies(k) = w;
      s.damping_ratios(k) = c / (2 * w);
      const double disc = w2 - 0.25 * c * c;
      std::array<cd, 2> lambdas;
      if (disc > 0) lambdas = {cd(-0.5 * c, std::sqrt(disc)), cd(-0.5 * c, -std::sqrt(disc))};
      else lambdas = {cd(-0.5 * c + std::sqrt(-disc), 0), cd(-0.5 * c - std::sqrt(-disc), 0)};
      for (int t = 0; t < 2; ++t) {
        const cd lam = lambdas[static_cast<std::size_t>(t)];
        const cd scale = 1.0 / std::sqrt(c + 2.0 * lam);  // phi^T (C + 2 lambda M) phi = c + 2 lambda (phi M-normalised)
        s.eigenvalues(2 * k + t) = lam;
        s.vectors.col(2 * k + t) = scale * phi.cast<cd>();
        s.mode_of.push_back(k);
      }
    }
    s.covered_frequency = s.frequencies(modes - 1);
    s.method = std::string("undamped modes by shift-invert Lanczos") + (strain_form ? " (K = B^T B in strain form)" : "") +
               ", proportional damping (" +
               (options.rayleigh ? std::string("Rayleigh, given") : "checked: defect " + to_display(s.proportional_defect)) + ")";
  }

  s.fastest_decay_bound = -std::numeric_limits<double>::infinity();
  if (C.nonZeros() == 0) {
    s.lambda_max_cm = 0;
    s.fastest_decay_bound = 0;
    s.fastest_decay_method = "undamped (C = 0): every eigenvalue has Re lambda = 0";
  } else if (options.bound_fastest_decay) {
    const LanczosBound b = largest_pencil_eigenvalue(C, system.M, 80);
    s.lambda_max_cm = b.ritz + b.residual;
    s.fastest_decay_bound = -s.lambda_max_cm;
    s.fastest_decay_method = "Re lambda >= -lambda_max(C, M) for every eigenvalue of K + lambda C + lambda^2 M; lambda_max(C, M) <= " +
                             to_display(b.ritz) + " + " + to_display(b.residual) + " (Lanczos Ritz value + residual, " +
                             std::to_string(b.steps) + " steps)";
  } else {
    s.fastest_decay_method = "not computed (bound_fastest_decay = false)";
  }
  s.seconds = seconds_since(t0);
  return s;
}

std::vector<int> eigenvalues_of_modes(const MechanicalSpectrum& spectrum, const std::vector<int>& modes) {
  require(!modes.empty(), "master modes", "none", "at least one mode");
  std::set<int> seen;
  std::vector<int> out;
  for (int k : modes) {
    require(k >= 0 && k < spectrum.mode_count(), "master mode", k + 1,
            "a computed mode, 1.." + std::to_string(spectrum.mode_count()) + " (raise the number of modes computed)");
    require(seen.insert(k).second, "master mode", k + 1, "each mode once");
    for (std::size_t e = 0; e < spectrum.mode_of.size(); ++e)
      if (spectrum.mode_of[e] == k) out.push_back(static_cast<int>(e));
  }
  std::sort(out.begin(), out.end());
  return out;
}

std::vector<int> modes_in_range(const MechanicalSpectrum& spectrum, double low, double high) {
  require(std::isfinite(low) && std::isfinite(high) && low <= high, "master frequency range",
          to_display(low) + ".." + to_display(high), "finite bounds with low <= high (rad/s)");
  std::vector<int> out;
  for (int k = 0; k < spectrum.mode_count(); ++k)
    if (spectrum.frequencies(k) >= low && spectrum.frequencies(k) <= high) out.push_back(k);
  if (out.empty())
    throw Error("master frequency range", to_display(low) + ".." + to_display(high) + " rad/s",
                "a range containing a computed mode (computed: " + to_display(spectrum.frequencies(0)) + " .. " +
                    to_display(spectrum.frequencies(spectrum.mode_count() - 1)) + " rad/s)");
  return out;
}

}  // namespace ssmkit::ssm
