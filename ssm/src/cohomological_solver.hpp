// Private: the one place where the cohomological equations of the SSM recursion are solved,
//   (A - s B) w - B V_J r = rhs,   U_J^* B w = 0,
// for a shift s and the set J of master directions kept in the reduced dynamics (graph style:
// every master; normal form: the near-resonant ones). Bordered so that s = lambda_j (j in J)
// is regular. Dense LU per distinct (s, J), cached: the small-system path; large models take
// the bordered sparse N x N solve instead (bordered_solver.hpp, docs/ARCHITECTURE.md, Autonomous SSM).
#pragma once

#include <Eigen/Core>
#include <Eigen/LU>

#include <complex>
#include <cstdint>
#include <map>
#include <tuple>

namespace ssmkit::ssm::detail {

class DenseCohomologicalSolver {
 public:
  DenseCohomologicalSolver(Eigen::MatrixXd A, Eigen::MatrixXd B, Eigen::MatrixXcd V, Eigen::MatrixXcd U)
      : A_(std::move(A)), B_(std::move(B)), BV_(B_.cast<std::complex<double>>() * V), UB_(U.adjoint() * B_.cast<std::complex<double>>()) {}

  /// Solves for one right-hand side; `kept` is a bit mask over the d master directions.
  /// Returns false (leaving w, r untouched) when the bordered matrix is numerically singular.
  bool solve(std::complex<double> s, std::uint64_t kept, const Eigen::VectorXcd& rhs, Eigen::VectorXcd& w, Eigen::VectorXcd& r) {
    const auto n = A_.rows();
    const auto key = std::make_tuple(s.real(), s.imag(), kept);
    auto it = cache_.find(key);
    if (it == cache_.end()) {
      std::vector<Eigen::Index> J;
      for (Eigen::Index j = 0; j < BV_.cols(); ++j)
        if (kept >> j & 1U) J.push_back(j);
      const auto k = static_cast<Eigen::Index>(J.size());
      Eigen::MatrixXcd M = Eigen::MatrixXcd::Zero(n + k, n + k);
      M.topLeftCorner(n, n) = A_.cast<std::complex<double>>() - s * B_.cast<std::complex<double>>();
      for (Eigen::Index c = 0; c < k; ++c) {
        M.block(0, n + c, n, 1) = -BV_.col(J[static_cast<std::size_t>(c)]);
        M.block(n + c, 0, 1, n) = UB_.row(J[static_cast<std::size_t>(c)]);
      }
      Entry e{Eigen::PartialPivLU<Eigen::MatrixXcd>(M), J, 0.0};
      e.rcond = e.lu.rcond();
      min_rcond_ = std::min(min_rcond_, e.rcond);
      it = cache_.emplace(key, std::move(e)).first;
    }
    const Entry& e = it->second;
    if (!(e.rcond > 1e-13)) return false;
    Eigen::VectorXcd b = Eigen::VectorXcd::Zero(n + static_cast<Eigen::Index>(e.kept.size()));
    b.head(n) = rhs;
    const Eigen::VectorXcd x = e.lu.solve(b);
    w = x.head(n);
    r = Eigen::VectorXcd::Zero(BV_.cols());
    for (std::size_t c = 0; c < e.kept.size(); ++c) r(e.kept[c]) = x(n + static_cast<Eigen::Index>(c));
    return true;
  }

  [[nodiscard]] long factorizations() const { return static_cast<long>(cache_.size()); }
  [[nodiscard]] double min_rcond() const { return min_rcond_; }

 private:
  struct Entry {
    Eigen::PartialPivLU<Eigen::MatrixXcd> lu;
    std::vector<Eigen::Index> kept;
    double rcond;
  };
  Eigen::MatrixXd A_, B_;
  Eigen::MatrixXcd BV_, UB_;
  std::map<std::tuple<double, double, std::uint64_t>, Entry> cache_;
  double min_rcond_ = 1.0;
};

}  // namespace ssmkit::ssm::detail
