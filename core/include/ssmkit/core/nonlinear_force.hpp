// The nonlinear internal force of a second-order system M x'' + C x' + K x + f(x) = ...,
// f = f2 + f3 (quadratic + cubic, the von Kármán case; docs/ARCHITECTURE.md, Systems).
//
// Besides f(x) and its tangent, the SSM needs f applied to polynomial arguments order by
// order. For x(p) = sum_m X_m p^m the coefficient of p^m in f(x(p)) is
//     [f∘x]_m = sum_{m1+m2=m} f2(X_m1, X_m2) + sum_{m1+m2+m3=m} f3(X_m1, X_m2, X_m3),
// (ordered sums) where f2(a, b) and f3(a, b, c) are the symmetric multilinear forms with
// f2(x, x) = quadratic part, f3(x, x, x) = cubic part. The interface exposes exactly those forms
// (complex arguments, since SSM coefficients are complex); composition_coefficient() below is the
// hook that sums them for one multi-index once the caller has enumerated its splittings;
// make_composer() gives the order-by-order composer the SSM recursion uses (force_composer.hpp).
#pragma once

#include <ssmkit/core/force_composer.hpp>

#include <Eigen/Core>
#include <Eigen/SparseCore>

#include <array>
#include <complex>
#include <cstddef>
#include <memory>
#include <optional>
#include <span>
#include <vector>

namespace ssmkit {

class NonlinearForce {
 public:
  virtual ~NonlinearForce() = default;
  virtual Eigen::Index dof() const = 0;  ///< N, length of x and f
  /// f(x) = f2(x, x) + f3(x, x, x) into f (size N, overwritten).
  virtual void evaluate(const Eigen::Ref<const Eigen::VectorXd>& x, Eigen::Ref<Eigen::VectorXd> f) const = 0;
  /// Tangent df/dx at x (N x N sparse, symmetric for a potential force).
  virtual Eigen::SparseMatrix<double> tangent(const Eigen::Ref<const Eigen::VectorXd>& x) const = 0;
  /// Symmetric bilinear form f2(a, b), overwrites out.
  virtual void quadratic(const Eigen::Ref<const Eigen::VectorXcd>& a, const Eigen::Ref<const Eigen::VectorXcd>& b,
                         Eigen::Ref<Eigen::VectorXcd> out) const = 0;
  /// Symmetric trilinear form f3(a, b, c), overwrites out.
  virtual void cubic(const Eigen::Ref<const Eigen::VectorXcd>& a, const Eigen::Ref<const Eigen::VectorXcd>& b,
                     const Eigen::Ref<const Eigen::VectorXcd>& c, Eigen::Ref<Eigen::VectorXcd> out) const = 0;
  /// Bytes held by the representation (for the "memory per DOF" figures).
  virtual std::size_t memory_bytes() const = 0;
  /// A composer of f with a polynomial displacement field, order by order (force_composer.hpp).
  /// The default calls quadratic() and cubic() once per pair and triple; a force with a cheaper
  /// structure (fem::VonKarmanForce: quadrature-point products) overrides it. The composer
  /// refers to this force, which must outlive it.
  virtual std::unique_ptr<ForceComposer> make_composer() const;
  /// Evaluations of f made so far when the force is known only by them (BlackBoxForce::calls();
  /// the SSM reports them per order), else empty: a force whose forms are computed directly.
  [[nodiscard]] virtual std::optional<long> evaluation_count() const { return std::nullopt; }

  Eigen::VectorXd operator()(const Eigen::Ref<const Eigen::VectorXd>& x) const {
    Eigen::VectorXd f(dof());
    evaluate(x, f);
    return f;
  }
};

/// [f∘x]_m for one multi-index m: `coefficients` holds the coefficient vectors X_k of x(p) (columns),
/// `pairs` every ordered pair (k1, k2) of columns whose multi-indices sum to m, `triples` every
/// ordered triple. Throws ssmkit::Error for an index out of range or a size mismatch.
Eigen::VectorXcd composition_coefficient(const NonlinearForce& force, const Eigen::Ref<const Eigen::MatrixXcd>& coefficients,
                                         std::span<const std::array<int, 2>> pairs,
                                         std::span<const std::array<int, 3>> triples);

}  // namespace ssmkit
