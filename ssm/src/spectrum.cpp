#include <ssmkit/ssm/spectrum.hpp>

#include <ssmkit/core/error.hpp>

#include "resonance_scan.hpp"

#include <Eigen/Eigenvalues>
#include <Eigen/LU>

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>
#include <sstream>

namespace ssmkit::ssm {

namespace {

using cd = std::complex<double>;

std::string display(cd z) {
  std::ostringstream s;
  s.precision(6);
  s << z.real() << (z.imag() < 0 ? " - " : " + ") << std::abs(z.imag()) << "i";
  return s.str();
}

void require_stable(const Spectrum& spectrum) {
  for (Eigen::Index j = 0; j < spectrum.eigenvalues.size(); ++j)
    if (!(spectrum.eigenvalues(j).real() < 0))
      throw Error("eigenvalue " + std::to_string(j), display(spectrum.eigenvalues(j)),
                  "Re lambda < 0 for every eigenvalue (an asymptotically stable equilibrium; the spectral "
                  "quotient and the slow SSM need it)");
}

}  // namespace

Spectrum dense_spectrum(const FirstOrderSystem& system) {
  system.validate();
  const Eigen::MatrixXd B = system.mass();
  const Eigen::MatrixXd BinvA = B.fullPivLu().solve(system.A);
  Eigen::ComplexEigenSolver<Eigen::MatrixXcd> eig(BinvA.cast<cd>());
  if (eig.info() != Eigen::Success) throw Error("dense_spectrum: the eigenvalue iteration did not converge");
  const auto n = BinvA.rows();
  const double scale = std::max(1.0, BinvA.norm());
  Eigen::VectorXcd lambda = eig.eigenvalues();
  Eigen::MatrixXcd V = eig.eigenvectors();
  // Clean up: real eigenvalues exactly real; order slowest first.
  const double real_tol = 1e-12 * scale;
  for (Eigen::Index j = 0; j < n; ++j)
    if (std::abs(lambda(j).imag()) <= real_tol) lambda(j) = lambda(j).real();
  std::vector<Eigen::Index> order(static_cast<std::size_t>(n));
  std::iota(order.begin(), order.end(), 0);
  std::stable_sort(order.begin(), order.end(), [&](Eigen::Index a, Eigen::Index b) {
    if (std::abs(lambda(a).real() - lambda(b).real()) > 1e-12 * scale) return lambda(a).real() > lambda(b).real();
    if (std::abs(std::abs(lambda(a).imag()) - std::abs(lambda(b).imag())) > 1e-12 * scale)
      return std::abs(lambda(a).imag()) < std::abs(lambda(b).imag());
    return lambda(a).imag() > lambda(b).imag();
  });
  Spectrum s;
  s.eigenvalues.resize(n);
  s.right.resize(n, n);
  for (Eigen::Index k = 0; k < n; ++k) {
    const auto j = order[static_cast<std::size_t>(k)];
    s.eigenvalues(k) = lambda(j);
    Eigen::VectorXcd v = V.col(j);
    Eigen::Index big = 0;
    v.cwiseAbs().maxCoeff(&big);
    v *= std::conj(v(big)) / std::abs(v(big));
    if (lambda(j).imag() == 0.0) v = v.real().cast<cd>();
    s.right.col(k) = v / v.norm();
  }
  // Exact conjugate pairs: lambda_{k+1} = conj(lambda_k), v_{k+1} = conj(v_k).
  for (Eigen::Index k = 0; k + 1 < n; ++k)
    if (s.eigenvalues(k).imag() > 0 && std::abs(s.eigenvalues(k + 1) - std::conj(s.eigenvalues(k))) <= 1e-9 * scale) {
      s.eigenvalues(k + 1) = std::conj(s.eigenvalues(k));
      s.right.col(k + 1) = s.right.col(k).conjugate();
      ++k;
    }
  Eigen::FullPivLU<Eigen::MatrixXcd> lu(s.right);
  const double rcond = lu.rcond();
  if (!(rcond > 1e-10))
    throw Error("dense_spectrum eigenvector matrix condition", to_display(1.0 / rcond),
                "a diagonalisable pencil (A, B) (defective or nearly defective eigenvalues are not supported)");
  // U^* = V^{-1} B^{-1}  =>  U^* B V = I and U^* A = Lambda U^* B.
  const Eigen::MatrixXcd Vinv = lu.inverse();
  const Eigen::MatrixXcd UH = B.cast<cd>().transpose().fullPivLu().solve(Vinv.transpose()).transpose();
  s.left = UH.adjoint();
  return s;
}

int spectral_quotient(const Spectrum& spectrum, const std::vector<int>& master_indices) {
  require_stable(spectrum);
  require(!master_indices.empty(), "spectral_quotient master_indices", "empty", "at least one index");
  double fastest = 0, slowest_in_E = -std::numeric_limits<double>::infinity();
  for (Eigen::Index j = 0; j < spectrum.eigenvalues.size(); ++j) fastest = std::min(fastest, spectrum.eigenvalues(j).real());
  for (int j : master_indices) {
    require(j >= 0 && j < spectrum.eigenvalues.size(), "spectral_quotient master index", j, "an eigenvalue index");
    slowest_in_E = std::max(slowest_in_E, spectrum.eigenvalues(j).real());
  }
  return static_cast<int>(std::floor(fastest / slowest_in_E));
}

MasterSubspace select_master(const Spectrum& spectrum, const MasterSelection& selection) {
  const auto n = static_cast<int>(spectrum.eigenvalues.size());
  require_stable(spectrum);
  std::vector<int> idx = selection.indices;
  if (idx.empty()) {
    require(selection.count >= 1 && selection.count < n, "MasterSelection.count", selection.count,
            "1.." + std::to_string(n - 1) + " (a proper subspace of the " + std::to_string(n) + " eigenvalues)");
    for (int j = 0; j < selection.count; ++j) idx.push_back(j);
  }
  std::sort(idx.begin(), idx.end());
  for (std::size_t k = 0; k < idx.size(); ++k) {
    require(idx[k] >= 0 && idx[k] < n, "MasterSelection.indices[" + std::to_string(k) + "]", idx[k],
            "an eigenvalue index in 0.." + std::to_string(n - 1));
    require(k == 0 || idx[k] != idx[k - 1], "MasterSelection.indices", idx[k], "distinct indices");
  }
  require(static_cast<int>(idx.size()) < n, "MasterSelection.indices size", idx.size(),
          "fewer than the " + std::to_string(n) + " eigenvalues");
  // Conjugate pairs stay together: the partner of a complex eigenvalue must be selected too.
  for (int j : idx) {
    const cd l = spectrum.eigenvalues(j);
    if (l.imag() == 0.0) continue;
    int partner = -1;
    for (int k = 0; k < n; ++k)
      if (k != j && spectrum.eigenvalues(k) == std::conj(l)) partner = k;
    if (!std::binary_search(idx.begin(), idx.end(), partner))
      throw Error("master eigenvalue " + std::to_string(j), display(l),
                  "its complex conjugate (eigenvalue " + std::to_string(partner) + ") in the master subspace too");
  }
  MasterSubspace m;
  m.indices = idx;
  for (int j = 0; j < n; ++j)
    if (!std::binary_search(idx.begin(), idx.end(), j)) m.outer.push_back(j);
  const auto d = static_cast<Eigen::Index>(idx.size());
  m.eigenvalues.resize(d);
  m.right.resize(spectrum.right.rows(), d);
  m.left.resize(spectrum.left.rows(), d);
  double slowest = -std::numeric_limits<double>::infinity(), fastest = 0;
  for (Eigen::Index k = 0; k < d; ++k) {
    const int j = idx[static_cast<std::size_t>(k)];
    m.eigenvalues(k) = spectrum.eigenvalues(j);
    m.right.col(k) = spectrum.right.col(j);
    m.left.col(k) = spectrum.left.col(j);
    m.real = m.real && spectrum.eigenvalues(j).imag() == 0.0;
    slowest = std::max(slowest, spectrum.eigenvalues(j).real());
  }
  for (Eigen::Index j = 0; j < n; ++j) fastest = std::min(fastest, spectrum.eigenvalues(j).real());
  m.quotient_ratio = fastest / slowest;
  m.spectral_quotient = static_cast<int>(std::floor(m.quotient_ratio));
  return m;
}

void ResonanceOptions::validate() const {
  Violations v;
  v.require(std::isfinite(resonance_tolerance) && resonance_tolerance >= 0, "ResonanceOptions.resonance_tolerance",
            resonance_tolerance, "a finite value >= 0");
  v.require(std::isfinite(near_resonance_tolerance) && near_resonance_tolerance >= resonance_tolerance,
            "ResonanceOptions.near_resonance_tolerance", near_resonance_tolerance, "a finite value >= resonance_tolerance");
  v.throw_if_any("ResonanceOptions");
}

std::string ResonanceItem::describe() const {
  std::ostringstream s;
  s << "m = (";
  for (std::size_t j = 0; j < multi_index.size(); ++j) s << (j ? ", " : "") << multi_index[j];
  s << ")";
  if (harmonic != 0) s << ", h = " << harmonic;
  s << ": Lambda = " << display(combination) << " vs lambda_" << eigenvalue << " = " << display(target)
    << " (relative distance " << relative_distance << (violation ? ", resonant" : ", near-resonant")
    << (real_part_condition ? "; theorem 1 real-part condition violated" : "") << ")";
  return s.str();
}

bool ResonanceReport::resonant() const {
  return std::any_of(items.begin(), items.end(), [](const ResonanceItem& i) { return i.violation; });
}

std::string ResonanceReport::summary() const {
  std::ostringstream s;
  s << "non-resonance up to order " << order;
  if (max_harmonic > 0) s << " with harmonics |h| <= " << max_harmonic << " of Omega = " << omega;
  s << ": minimum relative distance " << min_relative_distance;
  if (items.empty()) s << ", no near-resonance";
  for (const auto& i : items) s << "\n  " << i.describe();
  return s.str();
}

ResonanceReport check_nonresonance(const Spectrum& spectrum, const MasterSubspace& master, int order,
                                   const ResonanceOptions& options, int max_harmonic, double omega) {
  options.validate();
  require(order >= 1, "check_nonresonance order", order, "at least 1");
  require(max_harmonic >= 0, "check_nonresonance max_harmonic", max_harmonic, "at least 0");
  require(std::isfinite(omega), "check_nonresonance omega", omega, "a finite frequency");
  ResonanceReport r;
  r.order = order;
  r.max_harmonic = max_harmonic;
  r.omega = omega;
  r.min_relative_distance = std::numeric_limits<double>::infinity();
  detail::scan_resonances(master.eigenvalues, order, max_harmonic, omega, spectrum.eigenvalues, master.outer,
                          [&](const std::vector<int>& m, int k, int h, cd s, int l, cd target, double dist) {
                            r.min_relative_distance = std::min(r.min_relative_distance, dist);
                            const bool real_part = h == 0 && k <= master.spectral_quotient &&
                                                   std::abs(s.real() - target.real()) <=
                                                       options.resonance_tolerance * std::abs(target.real());
                            if (dist <= options.near_resonance_tolerance || real_part)
                              r.items.push_back({m, h, l, s, target, dist, dist <= options.resonance_tolerance, real_part});
                          });
  return r;
}

void require_nonresonant(const ResonanceReport& report) {
  if (!report.resonant()) return;
  std::string msg = "resonant spectrum for the requested order " + std::to_string(report.order) + ":";
  for (const auto& i : report.items)
    if (i.violation) msg.append(" ").append(i.describe()).append(";");
  msg += " lower the order or change the master subspace";
  throw Error(msg);
}

}  // namespace ssmkit::ssm
