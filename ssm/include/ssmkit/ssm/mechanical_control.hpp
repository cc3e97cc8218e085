// The controlled reduced model of a large mechanical system on its SSM (docs/ARCHITECTURE.md,
// Non-autonomous part): for the closed loop
//     M x'' + C x' + K x + f(x) = sum_i b_i kappa_i(y, Omega t; D),   y = Hx x + Hv v,
// with kappa = sum_q D_q y^{alpha_q} trig(k_q phi) (ssm/feedback_law.hpp), the right-hand side is
// linear in D, and so is the O(eps) part of the SSM:
//     x = W0(p) + sum_q D_q W1^(q)(p, phi),   p' = R0(p) + sum_q D_q R1^(q)(p, phi).
// Each basis response is a Taylor-Fourier series, W1^(q) = sum_{m, h = +-k_q} W1^(q)_{m,h} p^m e^{i h phi},
// solved order by order in p with the shift Lambda_m + i h Omega. The forcing of a term is
// b_i [ (H (W0, V0))^{alpha_q} ]_m and its coupling to the autonomous part is D f(W0) W1 (the
// force composer over W0 + eps W1) and the mixed terms of D W R. Terms with the same (input,
// monomial, |k|) share one complex response (cos and sin are its real and imaginary parts), and
// every (m, h) shift is factorised once for all of them (MechanicalSsmBuilder's ShiftedSolver).
//
// The reduced model is kept in real coordinates: a complex pair (q, conj q) of masters becomes
// (Re q, Im q), a real master stays itself. The optimiser sees only these tables: the ROM's
// right-hand side (d rows) and the stored outputs [y; observed] (o + r rows), affine in D with
// coefficients polynomial in p and Fourier in phi; nothing N-sized.
#pragma once

#include <ssmkit/ssm/feedback_law.hpp>
#include <ssmkit/ssm/mechanical_ssm.hpp>

#include <Eigen/Core>
#include <Eigen/SparseCore>

#include <array>
#include <cmath>
#include <functional>
#include <string>
#include <vector>

namespace ssmkit::ssm {

/// Where a feedback law acts on a mechanical system and what it reads.
struct MechanicalControlPorts {
  Eigen::MatrixXd inputs;              ///< N x m: the force shape b_i of each law input
  Eigen::SparseMatrix<double> Hx, Hv;  ///< o x N each (0 x 0 = zero): the law's y = Hx x + Hv v
  Eigen::SparseMatrix<double> Ox, Ov;  ///< r x N each (0 x 0 = zero): observed outputs (e.g. the tracked tip displacement)
  /// A collocated actuator and sensor at free DOF `dof` of N: one unit force there, the law's
  /// y = (x_dof, v_dof), x_dof observed (a beam's tip). Throws ssmkit::Error unless 0 <= dof < N.
  [[nodiscard]] static MechanicalControlPorts collocated(Eigen::Index n, Eigen::Index dof);
  [[nodiscard]] int output_count() const;
  [[nodiscard]] int observed_count() const;
  /// Throws ssmkit::Error naming every mismatch: sizes against N and the law, non-finite entries.
  void validate(Eigen::Index n, const PeriodicFeedbackLaw& law) const;
};

struct ParametricPartOptions {
  /// Taylor order in p of the O(eps) part (0..the autonomous order - 1: its mixed terms reach
  /// W0 one order higher): order 0 is the forced
  /// response of the feedforward terms at p^0, order 1 adds the linear feedback, order k the
  /// terms up to p^k (a term y^alpha starts at p^|alpha|).
  int order = 3;
  /// The kept set of R1 is decided at this frequency (0: the law's Omega): near-resonant
  /// (m, h) with |Lambda_m + i h Omega_ref - lambda_j| <= normal_form_tolerance |lambda_j|.
  double omega_reference = 0;
  std::function<void(const std::string&)> progress;  ///< one line per order (may be empty)
  void validate(int autonomous_order) const;
};

/// The ROM p' = R(p, phi; D), z = [y; observed](p, phi; D) in real coordinates (see the top of this
/// file). Satisfies control::ReducedModel; evaluations cost a few thousand multiply-adds, also with
/// ceres::Jet.
class MechanicalControlledModel {
 public:
  MechanicalControlledModel() = default;

  [[nodiscard]] int dimension() const { return d_; }
  [[nodiscard]] int parameter_count() const { return np_; }
  [[nodiscard]] double omega() const { return omega_; }
  /// o + r: the stored outputs [y; observed] (the model's "full state" for control/).
  [[nodiscard]] int full_dimension() const { return rows_; }
  [[nodiscard]] int output_count() const { return o_; }
  [[nodiscard]] int observed_count() const { return rows_ - o_; }
  [[nodiscard]] int order() const { return p_order_; }          ///< Taylor order of the autonomous part
  [[nodiscard]] int parametric_order() const { return p1_order_; }  ///< Taylor order of the O(eps) part
  [[nodiscard]] const ParametricPartStatistics& statistics() const { return stats_; }
  [[nodiscard]] const std::vector<ShiftReport>& worst_solves() const { return worst_; }

  /// dp/dt = R(p, phi; D), d entries.
  template <class T>
  void reduced_rhs(const T* p, double phi, const T* D, T* dpdt) const {
    evaluate(R_, p, phi, D, dpdt);
  }
  /// z = [y; observed] at (p, phi; D), full_dimension() entries.
  template <class T>
  void full_state(const T* p, double phi, const T* D, T* z) const {
    evaluate(Z_, p, phi, D, z);
  }
  /// Reduced coordinates of stored outputs z0 ([y; observed]): the least-squares inverse of the
  /// outputs' linear part (exact for z0 = 0, the structure at rest). Throws when the outputs do
  /// not see every reduced coordinate (rank < d).
  [[nodiscard]] Eigen::VectorXd reduce(const Eigen::VectorXd& z0, double phi, const Eigen::VectorXd& D) const;

 private:
  friend MechanicalControlledModel controlled_model(MechanicalSsmBuilder&, const MechanicalSsm&, const PeriodicFeedbackLaw&,
                                                    const MechanicalControlPorts&, const ParametricPartOptions&);
  // A real table: for every term, out[row] += c * p^mono * (D_param or 1) * trig(h phi).
  struct Table {
    int rows = 0;
    struct Term {
      int monomial;   ///< index into parents_ (real monomials of p)
      int parameter;  ///< -1: the autonomous part
      int harmonic;   ///< h >= 0
      bool sine;      ///< sin(h phi) instead of cos(h phi)
      int row;
      double c;
    };
    std::vector<Term> terms;
  };
  static constexpr int kMaxHarmonic = 64;
  template <class T>
  void evaluate(const Table& table, const T* p, double phi, const T* D, T* out) const {
    std::array<double, 2 * (kMaxHarmonic + 1)> trig{};
    for (int h = 0; h <= max_harmonic_; ++h) {
      trig[static_cast<std::size_t>(2 * h)] = std::cos(h * phi);
      trig[static_cast<std::size_t>(2 * h + 1)] = std::sin(h * phi);
    }
    thread_local std::vector<T> mono;
    mono.resize(parents_.size());
    mono[0] = T(1.0);
    for (std::size_t i = 1; i < parents_.size(); ++i) {
      const auto [parent, var] = parents_[i];
      mono[i] = mono[static_cast<std::size_t>(parent)] * p[var];
    }
    for (int r = 0; r < table.rows; ++r) out[r] = T(0.0);
    for (const auto& t : table.terms) {
      const double c = t.c * trig[static_cast<std::size_t>(2 * t.harmonic + (t.sine ? 1 : 0))];
      if (t.parameter < 0)
        out[t.row] += c * mono[static_cast<std::size_t>(t.monomial)];
      else
        out[t.row] += c * (mono[static_cast<std::size_t>(t.monomial)] * D[t.parameter]);
    }
  }

  int d_ = 0, np_ = 0, o_ = 0, rows_ = 0, p_order_ = 0, p1_order_ = 0, max_harmonic_ = 0;
  double omega_ = 0;
  std::vector<std::pair<int, int>> parents_;  ///< real monomial i = parents_[i].first * p[parents_[i].second]
  Table R_, Z_;
  Eigen::MatrixXd linear_outputs_;            ///< (o + r) x d: the outputs' part linear in p at D = 0
  ParametricPartStatistics stats_;
  std::vector<ShiftReport> worst_;
};

/// The O(eps) part of `autonomous` (computed by `builder`) for the terms of `law` acting through
/// `ports`, and the real ROM. Throws ssmkit::Error on bad input (ports vs system and law, an
/// order above the autonomous one, a law without Omega), a resonant or inaccurate shifted solve.
MechanicalControlledModel controlled_model(MechanicalSsmBuilder& builder, const MechanicalSsm& autonomous,
                                           const PeriodicFeedbackLaw& law, const MechanicalControlPorts& ports,
                                           const ParametricPartOptions& options = {});

}  // namespace ssmkit::ssm
