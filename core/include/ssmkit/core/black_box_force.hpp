// A user's nonlinear force known only by evaluation: x -> f(x), with f the nonlinear part of the
// internal force (M x'' + C x' + K x + f(x) = ...; f(0) = 0, Df(0) = 0), e.g. the internal-force
// routine of an existing FE code. The SSM needs the symmetric multilinear forms f2(a, b), f3(a, b, c)
// at complex arguments (NonlinearForce); they follow from real evaluations of f alone:
//  - along a real direction u: f(s u) = s^2 q(u) + s^3 c(u) for a cubic force, so
//      q(u) = f2(u, u) = (f(s u) + f(-s u)) / (2 s^2),   c(u) = f3(u, u, u) = (f(s u) - f(-s u)) / (2 s^3)
//    (two calls); the step s balances the two parts' rounding (|q| ~ s |c| for |u| = 1: found once
//    from a probe direction unless given);
//  - at a complex z = zr + i zi from q and c at zr, zi, zr + zi, zr - zi (eight calls):
//      Q(z) = f2(z, z) = q(zr) - q(zi) + i (q(zr + zi) - q(zr - zi)) / 2,
//      C(z) = f3(z, z, z) = c(zr) - i c(zi) + 3 i A - 3 B,   A = f3(zr, zr, zi), B = f3(zr, zi, zi),
//      A = (c(zr + zi) - c(zr - zi) - 2 c(zi)) / 6,   B = (c(zr + zi) + c(zr - zi) - 2 c(zr)) / 6;
//  - polarisation: f2(a, b) = (Q(a + b) - Q(a - b)) / 4 (16 calls),
//      f3(a, b, c) = (C(a + b + c) - C(a + b - c) - C(a - b + c) + C(a - b - c)) / 24 (32 calls),
//    each argument first scaled to unit norm (the result scaled back), so that arguments of very
//    different size (SSM coefficients of different orders) lose nothing to cancellation.
// Exact to rounding for a force that is a polynomial of degree <= 3 in x (St. Venant-Kirchhoff,
// von Karman). For another smooth force the forms are its Taylor forms at 0 up to the step's error:
// q_s = f2 + s^2 f4 + ..., c_s = f3 + s^2 f5 + ...; Richardson extrapolation over s and s/2
// (`richardson`) leaves O(s^4). degree_defect() measures how far the force is from cubic at the step.
// Every call of f is counted (calls()); a call that throws, returns the wrong size or a non-finite
// value is an ssmkit::Error naming the call and the DOF.
#pragma once

#include <ssmkit/core/nonlinear_force.hpp>

#include <Eigen/Core>
#include <Eigen/SparseCore>

#include <atomic>
#include <functional>
#include <string>
#include <vector>

namespace ssmkit {

/// f(x) into f (size N, to be overwritten). May throw; called from one thread at a time.
using ForceFunction = std::function<void(const Eigen::Ref<const Eigen::VectorXd>& x, Eigen::Ref<Eigen::VectorXd> f)>;
/// df/dx at x (N x N). Optional: only the full-model runs (Newton in the implicit integrator) need it.
using TangentFunction = std::function<Eigen::SparseMatrix<double>(const Eigen::Ref<const Eigen::VectorXd>& x)>;

struct BlackBoxForceOptions {
  /// The step s (units of x) of the evaluations f(+-s u) along unit directions u: > 0, or 0 to choose
  /// it from a probe direction (s = |q(u)| / |c(u)|, where the two parts' rounding errors balance).
  double step = 0;
  /// Richardson extrapolation over s and s / 2 (twice the calls): for forces that are not cubic
  /// polynomials, O(s^4) instead of O(s^2) error in f2, f3.
  bool richardson = false;
  /// At construction: f(0) = 0 (to 1e-12 of |f| at the step), else an ssmkit::Error saying the force
  /// must be the nonlinear part only (K x removed); check_linear_part tests Df(0) = 0 against K.
  bool check = true;
  std::string name = "force";  ///< for error messages (e.g. "plugin libpart.so:part_force")
  /// Without a tangent function: the sparsity pattern of df/dx (an FE internal force's is the
  /// stiffness matrix's), for a tangent by central differences over structurally orthogonal column
  /// groups (Curtis-Powell-Reid: 2 x groups calls, groups ~ the pattern's widest row, not N).
  /// Empty (0 x 0): no tangent.
  Eigen::SparseMatrix<double> tangent_pattern;
};

class BlackBoxForce final : public NonlinearForce {
 public:
  /// Throws ssmkit::Error for n < 1, an empty function, invalid options, or (check) f(0) != 0.
  BlackBoxForce(Eigen::Index n, ForceFunction force, BlackBoxForceOptions options = {}, TangentFunction tangent = {});

  Eigen::Index dof() const override { return n_; }
  void evaluate(const Eigen::Ref<const Eigen::VectorXd>& x, Eigen::Ref<Eigen::VectorXd> f) const override;
  /// The user's tangent, else central differences on options.tangent_pattern (relative error ~ 1e-10:
  /// step h = eps^(1/3) max(|x|_inf, 1e-3 step)), else an ssmkit::Error (full-model runs need one).
  Eigen::SparseMatrix<double> tangent(const Eigen::Ref<const Eigen::VectorXd>& x) const override;
  void quadratic(const Eigen::Ref<const Eigen::VectorXcd>& a, const Eigen::Ref<const Eigen::VectorXcd>& b,
                 Eigen::Ref<Eigen::VectorXcd> out) const override;
  void cubic(const Eigen::Ref<const Eigen::VectorXcd>& a, const Eigen::Ref<const Eigen::VectorXcd>& b,
             const Eigen::Ref<const Eigen::VectorXcd>& c, Eigen::Ref<Eigen::VectorXcd> out) const override;
  std::size_t memory_bytes() const override { return 0; }

  /// Throws ssmkit::Error when f has a linear part: |Df(0) u| > 1e-4 |K u| along a probe direction
  /// (Df(0) u by the extrapolation 2 r(h/2) - r(h), r(h) = f(h u) / h, h = 1e-3 step: cancellation
  /// in a user's F(x) - K x costs ~ 1e-16 |K|, far below the threshold). Two calls.
  void check_linear_part(const Eigen::SparseMatrix<double>& K) const;

  [[nodiscard]] long calls() const { return calls_.load(); }  ///< evaluations of f so far
  [[nodiscard]] std::optional<long> evaluation_count() const override { return calls(); }
  [[nodiscard]] double step() const { return step_; }         ///< the step s in use
  [[nodiscard]] bool has_tangent() const { return static_cast<bool>(tangent_) || groups_ > 0; }
  [[nodiscard]] int tangent_groups() const { return groups_; }  ///< column groups of the difference tangent (0: none)
  /// On the probe direction: max(|q_s - q_{s/2}| / |q_s|, |c_s - c_{s/2}| / |c_s|): rounding level
  /// (~1e-13) for a cubic polynomial; otherwise the size of the neglected higher-order terms at s.
  [[nodiscard]] double degree_defect() const { return degree_defect_; }

 private:
  struct Parts {
    Eigen::VectorXd q, c;  // f2(u, u), f3(u, u, u)
  };
  Parts parts(const Eigen::VectorXd& u) const;                 // at step s (Richardson if asked)
  Parts parts_at(const Eigen::VectorXd& u, double s) const;    // one step
  void complex_forms(const Eigen::VectorXcd& z, Eigen::VectorXcd* Q, Eigen::VectorXcd* C) const;
  Eigen::VectorXd call(const Eigen::VectorXd& x) const;
  void color_columns();

  Eigen::Index n_;
  ForceFunction force_;
  TangentFunction tangent_;
  BlackBoxForceOptions options_;
  double step_ = 1;
  double degree_defect_ = 0;
  std::vector<int> group_;  // column -> its group of structurally orthogonal columns
  int groups_ = 0;
  mutable std::atomic<long> calls_{0};
};

}  // namespace ssmkit
