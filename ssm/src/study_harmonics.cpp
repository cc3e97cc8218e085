// Multi-harmonic loads and base excitation in the study (study_harmonics.hpp): the load from the forcing's
// harmonics, the output harmonics of the ROM's and the full model's orbits, the base's displacement.
#include "study_harmonics.hpp"

#include <ssmkit/core/error.hpp>
#include <ssmkit/core/ode.hpp>

#include <fmt/format.h>

#include <Eigen/Core>

#include <algorithm>
#include <cmath>
#include <complex>
#include <map>
#include <numbers>

namespace ssmkit::ssm {

namespace {

using cd = std::complex<double>;

void check_harmonics(const std::vector<LoadHarmonic>& harmonics, const std::string& key) {
  require(!harmonics.empty(), key, "none", "at least one harmonic {k, cos, sin}");
  for (std::size_t h = 0; h < harmonics.size(); ++h) {
    const LoadHarmonic& a = harmonics[h];
    const std::string at = key + "[" + std::to_string(h) + "]";
    require(a.k >= 1, at + ".k", a.k, "a harmonic k >= 1 of cos(k Omega t) (k = 0, a static load, is not a periodic forcing)");
    for (std::size_t g = 0; g < h; ++g)
      require(harmonics[g].k != a.k, at + ".k", a.k,
              "a harmonic not given before (k = " + std::to_string(a.k) + " is " + key + "[" + std::to_string(g) + "]: add their cos and sin)");
    require(std::isfinite(a.cos) && std::isfinite(a.sin), at, "cos = " + to_display(a.cos) + ", sin = " + to_display(a.sin),
            "finite amplitudes");
    require(a.cos != 0 || a.sin != 0, at, "cos = sin = 0", "a nonzero harmonic (cos or sin)");
  }
}

}  // namespace

int study_output_harmonics(const StudyForcing& forcing) {
  if (forcing.output_harmonics >= 0) return forcing.output_harmonics;
  int top = forcing.harmonic;
  for (const StudyLoad& l : forcing.loads)
    for (const LoadHarmonic& h : l.harmonics) top = std::max(top, h.k);
  if (forcing.base)
    for (const LoadHarmonic& h : forcing.base->harmonics) top = std::max(top, h.k);
  return std::max(3, top);
}

PeriodicLoad study_load(const StudyForcing& forcing, const MechanicalSystem& system, const std::string& where) {
  const Eigen::Index n = system.dof();
  if (forcing.base) {
    const StudyBase& b = *forcing.base;
    require(forcing.loads.empty(), where + ".loads", forcing.loads.size(), "no loads with a base excitation (one kind of forcing)");
    require(b.field.size() == n, where + ".base.field", b.field.size(), "r on the N = " + std::to_string(n) + " free DOF");
    require(b.field.allFinite() && b.field.cwiseAbs().maxCoeff() > 0, where + ".base.direction", b.direction,
            "a direction the structure moves in: r vanishes on every free DOF (the direction is constrained everywhere)");
    require(b.inertia.size() == 0 || b.inertia.size() == n, where + ".base.inertia", b.inertia.size(),
            "empty (M r) or N = " + std::to_string(n));
    check_harmonics(b.harmonics, where + ".base.harmonics");
    const Eigen::VectorXd inertia = b.inertia.size() ? b.inertia : Eigen::VectorXd(system.M * b.field);
    StudyForcing as_load;
    as_load.eps = forcing.eps;  // the acceleration's amplitude a0
    as_load.loads.push_back({-inertia, "-M r", b.harmonics});
    return study_load(as_load, system, where);
  }
  if (forcing.loads.empty()) {
    require(forcing.shape.size() == n, where + ".load", forcing.shape.size(), "a load of N = " + std::to_string(n));
    require(forcing.harmonic >= 1, where + ".harmonic", forcing.harmonic, "a harmonic k >= 1 of cos(k Omega t)");
    return PeriodicLoad::cosine(forcing.shape, forcing.eps, forcing.harmonic);
  }
  std::map<int, Eigen::VectorXcd> by_k;
  for (std::size_t l = 0; l < forcing.loads.size(); ++l) {
    const StudyLoad& load = forcing.loads[l];
    const std::string key = where + ".loads[" + std::to_string(l) + "]";
    require(load.shape.size() == n, key + ".load", load.shape.size(), "a load of N = " + std::to_string(n));
    require(load.shape.allFinite(), key + ".load", "non-finite entries", "a finite load");
    check_harmonics(load.harmonics, key + ".harmonics");
    // cos cos(k phi) + sin sin(k phi) = ((cos - i sin) / 2) e^{ik phi} + c.c.
    for (const LoadHarmonic& h : load.harmonics) {
      by_k.try_emplace(h.k, Eigen::VectorXcd::Zero(n)).first->second += load.shape.cast<cd>() * cd(0.5 * h.cos, -0.5 * h.sin);
    }
  }
  PeriodicLoad out;
  out.eps = forcing.eps;
  out.coefficients.resize(n, static_cast<Eigen::Index>(by_k.size()));
  for (const auto& [k, c] : by_k) {
    out.coefficients.col(static_cast<Eigen::Index>(out.harmonics.size())) = c;
    out.harmonics.push_back(k);
  }
  return out;
}

}  // namespace ssmkit::ssm

namespace ssmkit::ssm::detail {

namespace {

/// C(:, h) = (2 / n) sum_j y_j e^{-i h 2 pi j / n} (h >= 1), the mean at h = 0, of samples y_j (columns).
Eigen::MatrixXcd dft(const Eigen::MatrixXd& y, int count) {
  const Eigen::Index n = y.cols();
  Eigen::MatrixXcd C = Eigen::MatrixXcd::Zero(y.rows(), count + 1);
  for (int h = 0; h <= count; ++h) {
    for (Eigen::Index j = 0; j < n; ++j) C.col(h) += y.col(j).cast<cd>() * std::polar(1.0, -2 * std::numbers::pi * h * static_cast<double>(j) / n);
    C.col(h) *= (h == 0 ? 1.0 : 2.0) / static_cast<double>(n);
  }
  C.col(0) = C.col(0).real().cast<cd>();
  return C;
}

}  // namespace

bool absolute_outputs(const StudyForcing& forcing) { return forcing.base && forcing.base->absolute; }

Eigen::MatrixXcd rom_harmonics(const ForcedDynamics& model, const Eigen::VectorXd& x, double omega, int count) {
  // Every harmonic the orbit carries is below n / 2 (samples_per_period() = 16 x its highest): the DFT is exact. The
  // same n whatever `count`, so that each harmonic is the same number however many are asked for.
  const int n = model.samples_per_period();
  count = std::min(count, n / 2 - 1);
  const Eigen::Index rows = model.output_map().outputs;
  Eigen::MatrixXd y(rows, n);
  const double T = 2 * std::numbers::pi / omega;
  for (int j = 0; j < n; ++j) y.col(j) = model.outputs_at(x, omega, T * j / n).head(rows);
  return dft(y, count);
}

Eigen::MatrixXcd full_model_harmonics(const MechanicalSystem& system, const PeriodicLoad& load, double omega, const Eigen::VectorXd& x0,
                                      const Eigen::VectorXd& v0, int count, int samples) {
  require(count >= 0 && 2 * count < samples, "full_model_harmonics: count", count, "0.." + std::to_string((samples - 1) / 2));
  MechanicalOde ode = MechanicalOde::of(system);
  ode.external = [&load, omega](double t, const Eigen::Ref<const Eigen::VectorXd>&, const Eigen::Ref<const Eigen::VectorXd>&,
                                Eigen::Ref<Eigen::VectorXd> g) {
    g.setZero();
    load.add_at(omega, t, g);
  };
  const double T = 2 * std::numbers::pi / omega;
  OdeOptions options;
  options.relative_tolerance = 1e-10;
  options.absolute_tolerance = 1e-13 * std::max(1e-300, x0.cwiseAbs().maxCoeff() + v0.cwiseAbs().maxCoeff() / omega);
  const Trajectory tr = integrate(ode, x0, v0, Eigen::VectorXd::LinSpaced(samples + 1, 0.0, T), options);
  require(tr.summary.success, "full model: one period at Omega = " + to_display(omega) + " rad/s", tr.summary.message,
          "an integration that succeeds (the orbit's harmonics)");
  const Eigen::MatrixXd H(system.outputs);
  Eigen::MatrixXd y(H.rows(), samples);
  for (int j = 0; j < samples; ++j) y.col(j) = H * tr.states.col(j).head(system.dof());
  return dft(y, count);
}

void add_base_displacement(Eigen::MatrixXcd& C, const StudyForcing& forcing, const MechanicalSystem& system, double omega) {
  if (!forcing.base) return;
  const Eigen::VectorXd Hr = system.outputs * forcing.base->field;
  for (const LoadHarmonic& h : forcing.base->harmonics) {
    if (h.k >= C.cols()) continue;
    // a = eps (cos cos + sin sin)(k Omega t) = Re(eps (cos - i sin) e^{ik Omega t}); d'' = a: d = -a / (k Omega)^2.
    const cd d = -forcing.eps * cd(h.cos, -h.sin) / std::pow(h.k * omega, 2);
    C.col(h.k).head(Hr.size()) += d * Hr.cast<cd>();
  }
}

double trigonometric_maximum(const Eigen::VectorXcd& c) {
  const Eigen::Index H = c.size() - 1;
  const auto f = [&](double theta) {
    double y = c(0).real();
    for (Eigen::Index h = 1; h <= H; ++h) y += (c(h) * std::polar(1.0, static_cast<double>(h) * theta)).real();
    return std::abs(y);
  };
  const int n = static_cast<int>(64 * (H + 1));
  const double dt = 2 * std::numbers::pi / n;
  std::vector<double> y(static_cast<std::size_t>(n));
  for (int i = 0; i < n; ++i) y[static_cast<std::size_t>(i)] = f(i * dt);
  const double top = *std::max_element(y.begin(), y.end());
  const double slack = 1.5 * 0.5 * std::pow(std::numbers::pi * static_cast<double>(H) / n, 2);
  const double r = (std::sqrt(5.0) - 1) / 2;
  double best = top;
  for (int i = 0; i < n; ++i) {
    const double v = y[static_cast<std::size_t>(i)];
    if (v < y[static_cast<std::size_t>((i + n - 1) % n)] || v < y[static_cast<std::size_t>((i + 1) % n)] || v < (1 - slack) * top) continue;
    double a = (i - 1) * dt, b = (i + 1) * dt;
    double x1 = b - r * (b - a), x2 = a + r * (b - a), f1 = f(x1), f2 = f(x2);
    for (int it = 0; it < 80 && b - a > 1e-14; ++it) {
      if (f1 > f2) b = x2, x2 = x1, f2 = f1, x1 = b - r * (b - a), f1 = f(x1);
      else a = x1, x1 = x2, f1 = f2, x2 = a + r * (b - a), f2 = f(x2);
    }
    best = std::max({best, f1, f2});
  }
  return best;
}

}  // namespace ssmkit::ssm::detail

namespace ssmkit::ssm::detail {

void require_regular_shifts(const StudySpectrum& spectrum, const MechanicalSsm& ssm, const PeriodicLoad& load, int K, double lo, double hi,
                            const std::string& where) {
  // A shift Lambda_m + i k Omega on an eigenvalue lambda_j of a mode that is not a master makes (m, k) a pole of
  // the O(eps) part: the shifted system is singular there (to rounding: |Re Lambda_m - Re lambda_j| tiny, an
  // undamped structure), and the Chebyshev interpolant over the range is meaningless. The masters' own near
  // resonances are the kept terms of R1.
  const Eigen::VectorXcd& lambda = ssm.master_eigenvalues();
  const MultiIndexSet& set = ssm.index_set();
  const auto columns = static_cast<Eigen::Index>(set.up_to_order(K).size());
  const Eigen::VectorXcd& all = spectrum.spectrum.eigenvalues;
  std::vector<bool> master(static_cast<std::size_t>(all.size()), false);
  for (int j : spectrum.master) master[static_cast<std::size_t>(j)] = true;
  for (std::size_t h = 0; h < load.harmonics.size(); ++h) {
    const int k = load.harmonics[h];
    if (k == 0) continue;
    for (Eigen::Index i = 0; i < columns; ++i) {
      const auto e = set.exponents(i);
      std::complex<double> Lambda = 0;
      for (Eigen::Index c = 0; c < lambda.size(); ++c) Lambda += static_cast<double>(e[static_cast<std::size_t>(c)]) * lambda(c);
      for (Eigen::Index j = 0; j < all.size(); ++j) {
        if (master[static_cast<std::size_t>(j)]) continue;
        const double omega = (all(j).imag() - Lambda.imag()) / k;  // where Im(Lambda_m + i k Omega) = Im lambda_j
        if (!(omega >= lo && omega <= hi)) continue;
        if (std::abs(Lambda.real() - all(j).real()) > 1e-10 * std::abs(all(j))) continue;
        std::string m;
        for (std::size_t c = 0; c < e.size(); ++c) m += fmt::format("{}{}", c ? "," : "", e[c]);
        throw Error(where + ".harmonics", fmt::format("k = {} at Omega = {:.8g} rad/s", k, omega),
                    fmt::format("a forcing frequency range where no shift Lambda_m + i k Omega is singular: at m = ({}) the shift "
                                "{:.8g}{:+.8g}i equals the eigenvalue {:.8g}{:+.8g}i of a mode that is not a master (an undamped "
                                "structure's exact resonance; the O(eps) part has a pole there): narrow omega_range to avoid it, "
                                "drop the harmonic, or add damping",
                                m, Lambda.real(), Lambda.imag() + k * omega, all(j).real(), all(j).imag()));
      }
    }
  }
}

}  // namespace ssmkit::ssm::detail
