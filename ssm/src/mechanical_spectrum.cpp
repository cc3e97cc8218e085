// mechanical_spectrum: undamped modes by shift-invert Lanczos, proportional damping, and the
// fastest-decay bound from lambda_max(C, M) (see the header for the mathematics).
#include <ssmkit/ssm/mechanical_spectrum.hpp>

#include <ssmkit/core/error.hpp>
#include <ssmkit/core/sparse_factorization.hpp>

#include <Eigen/Eigenvalues>

#include <algorithm>
#include <chrono>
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
  v.throw_if_any("MechanicalSpectrumOptions");
}

MechanicalSpectrum mechanical_spectrum(const MechanicalSystem& system, const MechanicalSpectrumOptions& options,
                                       const Eigen::SparseMatrix<double>& strain_operator) {
  const auto t0 = std::chrono::steady_clock::now();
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

  // Undamped modes, grown until they cover cover_frequency.
  SymmetricEigenOptions eo;
  eo.tolerance = options.tolerance;
  eo.count = options.count;
  SymmetricEigenResult eig;
  const int limit = static_cast<int>(std::min<Eigen::Index>(options.max_count, n - 1));
  for (;;) {
    eig = strain_form ? symmetric_eigenpairs_strain_form(strain_operator, system.M, eo)
                      : symmetric_eigenpairs(system.K, system.M, eo);
    if (!eig.summary.converged)
      throw Error("mechanical_spectrum: the Lanczos iteration for the " + std::to_string(eo.count) +
                  " slowest modes did not converge (" + eig.summary.message +
                  "); raise the tolerance or the Krylov dimension, or check the model for near-mechanisms");
    const double top = std::sqrt(std::max(0.0, eig.eigenvalues(eig.eigenvalues.size() - 1)));
    if (options.cover_frequency <= 0 || top > options.cover_frequency) break;
    if (eo.count >= limit)
      throw Error("mechanical_spectrum cover_frequency", to_display(options.cover_frequency) + " rad/s",
                  "reachable with at most max_count = " + std::to_string(limit) + " modes (the fastest of them has " +
                      to_display(top) + " rad/s); raise max_count or lower the SSM order");
    // Modes grow roughly like w^(2/dim); doubling is a safe, cheap step.
    eo.count = std::min(limit, 2 * eo.count);
  }

  MechanicalSpectrum s;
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
    double c = 0;
    if (options.rayleigh) {
      c = options.rayleigh->alpha + options.rayleigh->beta * w2;
    } else {
      const Eigen::VectorXd Cphi = C * phi, Mphi = system.M * phi;
      c = phi.dot(Cphi);
      const double cn = Cphi.norm();
      if (cn > 0) s.proportional_defect = std::max(s.proportional_defect, (Cphi - c * Mphi).norm() / cn);
    }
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
  if (s.proportional_defect > options.proportional_tolerance)
    throw Error("mechanical_spectrum damping", "||C phi - (phi^T C phi) M phi|| / ||C phi|| = " + to_display(s.proportional_defect),
                "proportional damping (C phi_k parallel to M phi_k for every computed mode, within " +
                    to_display(options.proportional_tolerance) +
                    "); non-proportional damping needs the quadratic-pencil eigen solver, which is not built yet — use "
                    "Rayleigh damping C = alpha M + beta K");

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
  s.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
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
    out.push_back(2 * k);
    out.push_back(2 * k + 1);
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
