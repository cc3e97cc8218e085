// The von Kármán internal force in factored quadrature form (element.hpp): with all
// integration points stacked,
//     a = Bm x,  t = G x,  eps_p = a_p + 1/2 S(t_p),  N_p = W_p eps_p  (W_p = weight_p Dm_p),
//     f(x) = Bm^T W S(t)/2 + G^T J(t)^T N,      J(t) = d(S/2)/dt,
// i.e. the gradient of sum_p 1/2 eps_p^T W_p eps_p minus its linear part (K holds that).
// Memory: the sparse rows of Bm and G plus r^2 doubles per point; for the beam (5 points per
// element, 2 + 4 nonzeros per point) about 150 bytes per DOF, for the flat shell (one centroid
// point per triangle) about 100 (benchmarks/fem_assembly.cpp reports it).
// f(x) costs two sparse products each way. The tangent is scattered point by point into a
// sparsity pattern built on the first tangent() call and kept (about as large as K's pattern).
#pragma once

#include <ssmkit/core/nonlinear_force.hpp>
#include <ssmkit/core/tensor_force.hpp>
#include <ssmkit/fem/element.hpp>

#include <Eigen/SparseCore>

#include <memory>
#include <mutex>
#include <vector>

namespace ssmkit::fem {

class VonKarmanForce final : public NonlinearForce {
 public:
  using RowMatrix = Eigen::SparseMatrix<double, Eigen::RowMajor, int>;
  /// Bm: r P x N, G: s P x N (point p owns rows p r .. p r + r - 1 resp. p s ..), weighted_dm:
  /// P r^2 values, W_p row-major. Throws ssmkit::Error on inconsistent sizes.
  VonKarmanForce(VonKarmanKind kind, RowMatrix Bm, RowMatrix G, std::vector<double> weighted_dm);

  Eigen::Index dof() const override { return Bm_.cols(); }
  void evaluate(const Eigen::Ref<const Eigen::VectorXd>& x, Eigen::Ref<Eigen::VectorXd> f) const override;
  Eigen::SparseMatrix<double> tangent(const Eigen::Ref<const Eigen::VectorXd>& x) const override;
  void quadratic(const Eigen::Ref<const Eigen::VectorXcd>& a, const Eigen::Ref<const Eigen::VectorXcd>& b,
                 Eigen::Ref<Eigen::VectorXcd> out) const override;
  void cubic(const Eigen::Ref<const Eigen::VectorXcd>& a, const Eigen::Ref<const Eigen::VectorXcd>& b,
             const Eigen::Ref<const Eigen::VectorXcd>& c, Eigen::Ref<Eigen::VectorXcd> out) const override;
  std::size_t memory_bytes() const override;
  /// The quadrature-point composer (no global tensors, no quadratic()/cubic() calls): per added
  /// index it keeps t_m = G x_m and N_m = W (Bm x_m + S_m/2) at the points, S_m = sum over the
  /// pairs (a, b) of m of S(t_a, t_b), so that
  ///     [f∘x]_m = Bm^T W S_m/2 + G^T sum_{(a,b)} J(t_a)^T N_b,
  /// which holds the cubic part through the S_b of composed b: compose() ignores `triples`, and
  /// its pairs must list (a, b) with (b, a). One scatter with Bm^T and G^T per m; each unordered
  /// pair is one pass over the points. Memory per index 2 (r + s) P doubles: 4 P for the beam
  /// (P = 5 per element), 10 P for the plate (P = triangles).
  std::unique_ptr<ForceComposer> make_composer() const override;

  /// The nonlinear part of the membrane energy, sum_p [1/2 eps_p^T W_p eps_p - 1/2 a_p^T W_p a_p];
  /// its gradient is f(x).
  double energy(const Eigen::Ref<const Eigen::VectorXd>& x) const;
  /// The same force as sparse symmetric coefficient tensors (for export / cross-checks).
  TensorForce to_tensor_force() const;

  VonKarmanKind kind() const { return kind_; }
  Eigen::Index point_count() const { return static_cast<Eigen::Index>(W_.size()) / (r_ * r_); }
  const RowMatrix& membrane_operator() const { return Bm_; }
  const RowMatrix& slope_operator() const { return G_; }
  const std::vector<double>& weighted_dm() const { return W_; }  ///< P r^2 values, W_p row-major

 private:
  VonKarmanKind kind_;
  int r_, s_;
  RowMatrix Bm_, G_;
  std::vector<double> W_;
  struct TangentPattern {
    std::once_flag once;
    Eigen::SparseMatrix<double> matrix;  // the pattern of sum_p [Bm_p; G_p]^T [Bm_p; G_p], values 0
  };
  std::shared_ptr<TangentPattern> pattern_ = std::make_shared<TangentPattern>();  // shared by copies (same Bm, G)
  // Sorted union of the columns of point p's rows of Bm and G.
  void point_columns(Eigen::Index p, std::vector<int>& columns) const;
};

}  // namespace ssmkit::fem
