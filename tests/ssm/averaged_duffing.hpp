// Test helper: the closed form of the averaged (van der Pol) forced response of a Duffing oscillator,
//   x'' + 2 zeta w x' + w^2 x + gamma x^3 = F cos(Omega t),   x = Re(z e^{i Omega t}),
//   z' = -(i / (2 Omega)) ((Omega^2 - w^2 - 2 i zeta w Omega) z - c |z|^2 z + F),   c = 3 gamma / 4.
// With a = |z|^2 and X = Omega^2 its fixed points satisfy
//   G(a, X) = a [(w^2 + c a - X)^2 + 4 zeta^2 w^2 X] - F^2 = 0,
// and the Jacobian of the slow flow has trace -2 zeta w and determinant G_a / (4 X), where
//   G_a = dG/da = (w^2 + c a - X)^2 + 4 zeta^2 w^2 X + 2 c a (w^2 + c a - X):
// a fixed point is stable iff G_a > 0, and G = G_a = 0 is a fold in Omega (dOmega/da = 0 on G = 0).
#pragma once

#include <algorithm>
#include <array>
#include <cmath>
#include <functional>
#include <vector>

namespace ssmkit::testing {

// Roots a in (a_lo, a_hi) of h(a, X(a)) for both branches X(a) of a quadratic in X: bracketed on a
// fine grid, bisected to the last bit. Each root (a, X) is returned.
inline std::vector<std::array<double, 2>> roots_along(const std::function<double(double, double)>& h,
                                                       const std::function<std::array<double, 2>(double)>& X_of,
                                                       double a_lo, double a_hi) {
  std::vector<std::array<double, 2>> out;
  const int grid = 20000;
  for (int branch = 0; branch < 2; ++branch) {
    auto value = [&](double a) {
      const double x = X_of(a)[static_cast<std::size_t>(branch)];
      return std::isnan(x) ? NAN : h(a, x);
    };
    double a0 = a_lo, v0 = value(a0);
    for (int i = 1; i <= grid; ++i) {
      const double a1 = a_lo + (a_hi - a_lo) * i / grid, v1 = value(a1);
      if (!std::isnan(v0) && !std::isnan(v1) && (v0 > 0) != (v1 > 0)) {
        double lo = a0, hi = a1;
        const bool lo_pos = v0 > 0;
        while (true) {
          const double mid = 0.5 * (lo + hi);
          if (mid <= lo || mid >= hi) break;
          ((value(mid) > 0) == lo_pos ? lo : hi) = mid;
        }
        out.push_back({lo, X_of(lo)[static_cast<std::size_t>(branch)]});
      }
      a0 = a1;
      v0 = v1;
    }
  }
  return out;
}

struct AveragedDuffing {
  double w = 1, zeta = 0.02, c = 0.75, force = 0.02;

  [[nodiscard]] double G(double a, double x) const {
    const double d = w * w + c * a - x;
    return a * (d * d + 4 * zeta * zeta * w * w * x) - force * force;
  }
  [[nodiscard]] double G_a(double a, double x) const {
    const double d = w * w + c * a - x;
    return d * d + 4 * zeta * zeta * w * w * x + 2 * c * a * d;
  }
  // Omega^2 on G = 0 at amplitude^2 a: both roots of the quadratic in X (NaN when none).
  [[nodiscard]] std::array<double, 2> X_of(double a) const {
    const double p = w * w + c * a, q = 2 * zeta * zeta * w * w;
    const double disc = (p - q) * (p - q) - p * p + force * force / a;
    if (disc < 0) return {NAN, NAN};
    return {p - q - std::sqrt(disc), p - q + std::sqrt(disc)};
  }
  // The folds (a, X) with a in (a_lo, a_hi), largest amplitude first: G_a = 0 is quadratic in X,
  // X^2 - (2p + 2ca - 4 zeta^2 w^2) X + p^2 + 2cap = 0 with p = w^2 + ca, and G = 0 is then solved along it.
  [[nodiscard]] std::vector<std::array<double, 2>> folds(double a_lo, double a_hi) const {
    auto X_fold = [&](double a) {
      const double p = w * w + c * a, q = 4 * zeta * zeta * w * w;
      const double b = 2 * p + 2 * c * a - q, cc = p * p + 2 * c * a * p, disc = b * b - 4 * cc;
      if (disc < 0) return std::array<double, 2>{NAN, NAN};
      return std::array<double, 2>{(b - std::sqrt(disc)) / 2, (b + std::sqrt(disc)) / 2};
    };
    auto out = roots_along([&](double a, double x) { return G(a, x); }, X_fold, a_lo, a_hi);
    std::sort(out.begin(), out.end(), [](const auto& p, const auto& q) { return p[0] > q[0]; });
    return out;
  }
};

}  // namespace ssmkit::testing
