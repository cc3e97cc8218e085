// The controlled reduced-order model of the dense path, built from a time-periodic SSM (it meets
// control::ReducedModel, control/reduced_model.hpp):
//   p' = R(p, phi; D),   z = W(p, phi; D),   y = H W(p, phi; D),
// real-valued (real master eigenvalues, real reduced coordinates p), polynomial in p and in the
// control coefficients D (degree in D = eps order), Fourier in phi. Coefficients are stored as
// real cos/sin tables, so an evaluation is a few thousand multiply-adds: microseconds, also for
// T = ceres::Jet (the templated evaluation lives here; no Ceres include needed).
#pragma once

#include <ssmkit/ssm/feedback_law.hpp>
#include <ssmkit/ssm/first_order_system.hpp>
#include <ssmkit/ssm/spectrum.hpp>
#include <ssmkit/ssm/ssm_expansion.hpp>

#include <Eigen/Core>

#include <array>
#include <cmath>
#include <utility>
#include <vector>

namespace ssmkit::ssm {

class ControlledReducedModel {
 public:
  ControlledReducedModel() = default;
  /// From a computed expansion of `system` (real masters required; throws ssmkit::Error otherwise).
  ControlledReducedModel(const SsmExpansion& expansion, const FirstOrderSystem& system);

  [[nodiscard]] int dimension() const { return d_; }        ///< d
  [[nodiscard]] int parameter_count() const { return np_; }  ///< n_p
  [[nodiscard]] int eps_order() const { return eps_order_; } ///< highest power of D kept
  [[nodiscard]] int order() const { return p_order_; }       ///< Taylor order in p
  [[nodiscard]] int state_dimension() const { return n_; }   ///< N
  [[nodiscard]] int output_count() const { return o_; }
  [[nodiscard]] double omega() const { return omega_; }
  [[nodiscard]] const Eigen::VectorXd& master_eigenvalues() const { return lambda_; }

  /// dp/dt = R(p, phi; D).
  template <class T>
  void reduced_rhs(const T* p, double phi, const T* D, T* dpdt) const {
    evaluate_table(R_, p, phi, D, dpdt);
  }
  /// z = W(p, phi; D), length N (pendulum: theta, thetadot).
  template <class T>
  void full_state(const T* p, double phi, const T* D, T* z) const {
    evaluate_table(W_, p, phi, D, z);
  }
  /// y = H W(p, phi; D), rebuilt from the whole parametrisation (every harmonic), length o.
  template <class T>
  void output(const T* p, double phi, const T* D, T* y) const {
    evaluate_table(Y_, p, phi, D, y);
  }

  /// Reduced coordinates of a full state: the linear spectral projection p = U_E^* B z0 (left
  /// eigenvectors, U_E^* B V_E = I). In graph style U_E^* B W(p, phi; D) = p exactly, so this
  /// is the SSM point with the same master coordinates as z0; the fibre through z0 is
  /// approximated by the fast spectral subspace (exact at the equilibrium, accurate once the
  /// fast transient exp(lambda_fast t) has decayed). phi and D are accepted for the API and unused.
  [[nodiscard]] Eigen::VectorXd reduce(const Eigen::VectorXd& z0, double phi, const Eigen::VectorXd& D) const;

 private:
  // One real Taylor-Fourier table: for each stored monomial, `rows` blocks of (1 + 2 hb)
  // doubles: c_0, then (cos, sin) coefficients of h = 1..hb.
  struct Table {
    int rows = 0;
    std::vector<int> monomial;  ///< which monomial each entry block belongs to
    std::vector<int> harmonics; ///< hb of each block
    std::vector<int> offset;    ///< start in coef of each block (rows consecutive sub-blocks)
    std::vector<double> coef;
  };
  static constexpr int kMaxHarmonic = 31;

  template <class T>
  void evaluate_table(const Table& table, const T* p, double phi, const T* D, T* out) const {
    std::array<double, kMaxHarmonic + 1> c{}, s{};
    for (int h = 0; h <= max_harmonic_; ++h) {
      c[static_cast<std::size_t>(h)] = std::cos(h * phi);
      s[static_cast<std::size_t>(h)] = std::sin(h * phi);
    }
    thread_local std::vector<T> mono;
    mono.resize(parents_.size());
    mono[0] = T(1.0);
    for (std::size_t i = 1; i < parents_.size(); ++i) {
      const auto [parent, var] = parents_[i];
      mono[i] = mono[static_cast<std::size_t>(parent)] * (var < d_ ? p[var] : D[var - d_]);
    }
    for (int r = 0; r < table.rows; ++r) out[r] = T(0.0);
    for (std::size_t b = 0; b < table.monomial.size(); ++b) {
      const int hb = table.harmonics[b];
      const double* k = table.coef.data() + table.offset[b];
      const T& m = mono[static_cast<std::size_t>(table.monomial[b])];
      for (int r = 0; r < table.rows; ++r, k += 1 + 2 * hb) {
        double v = k[0];
        for (int h = 1; h <= hb; ++h)
          v += k[2 * h - 1] * c[static_cast<std::size_t>(h)] + k[2 * h] * s[static_cast<std::size_t>(h)];
        out[r] += v * m;
      }
    }
  }

  static Table make_table(const SsmExpansion& e, const std::vector<Eigen::MatrixXcd>& by_harmonic);

  int n_ = 0, d_ = 0, np_ = 0, o_ = 0, eps_order_ = 0, p_order_ = 0, max_harmonic_ = 0;
  double omega_ = 0;
  Eigen::VectorXd lambda_;
  Eigen::MatrixXd projection_;  ///< d x N: U_E^* B
  std::vector<std::pair<int, int>> parents_;
  Table R_, W_, Y_;
};

struct ControlledModelOptions {
  /// Taylor order in p (default 9), eps order (default 1), style, tolerances.
  SsmOptions ssm = [] {
    SsmOptions o;
    o.order = 9;
    o.eps_order = 1;
    return o;
  }();
  MasterSelection master;                      ///< default: the slowest eigenvalue
};

/// Spectrum, master subspace, time-periodic SSM and the real ROM in one call. Throws
/// ssmkit::Error for bad input, an unstable or resonant spectrum or complex masters.
ControlledReducedModel build_controlled_model(const FirstOrderSystem& system, const PeriodicFeedbackLaw& law,
                                              const ControlledModelOptions& options = {});

}  // namespace ssmkit::ssm
