// Private: the dense first-order cohomological solve behind the order recursion
// (order_recursion.hpp), the small-system path:
//   (A - s B) w - B V_J r = b,   U_J^* B w = c,
// for a shift s and the set J of master directions kept in the reduced dynamics (graph style:
// every master; normal form: the near-resonant ones). Bordered so that s = lambda_j (j in J) is
// regular. Dense LU per distinct (s, J), cached; each equation solved on its own (one column).
// Large models take the sparse bordered N x N solve instead (sparse_cohomological_solver.hpp).
#pragma once

#include <ssmkit/core/error.hpp>

#include "order_recursion.hpp"

#include <Eigen/Core>
#include <Eigen/LU>

#include <complex>
#include <cstdint>
#include <map>
#include <string>
#include <tuple>

namespace ssmkit::ssm::detail {

class DenseCohomologicalSolver final : public CohomologicalSolver {
 public:
  DenseCohomologicalSolver(Eigen::MatrixXd A, Eigen::MatrixXd B, Eigen::MatrixXcd V, Eigen::MatrixXcd U)
      : A_(std::move(A)), B_(std::move(B)), BV_(B_.cast<std::complex<double>>() * V), UB_(U.adjoint() * B_.cast<std::complex<double>>()) {}

  [[nodiscard]] bool groups_shifts() const override { return false; }
  int lanes(int /*groups*/, double /*held_mb*/) override { return 1; }
  bool solve_first(cd /*shift*/) override { return false; }

  /// Throws ssmkit::Error naming `what` when the bordered matrix is numerically singular (a
  /// resonance with an outer eigenvalue). backward_error is not measured (0).
  CohomologicalSolution solve(std::span<const Equation* const> group, const std::string& what, int /*lane*/) override {
    const auto n = A_.rows();
    CohomologicalSolution out;
    out.w.resize(n, static_cast<Eigen::Index>(group.size()));
    out.r.resize(static_cast<Eigen::Index>(group.front()->J.size()), static_cast<Eigen::Index>(group.size()));
    for (std::size_t a = 0; a < group.size(); ++a) {
      const Equation& eq = *group[a];
      const Entry& e = factor(eq.shift, eq.J);
      if (!(e.rcond > 1e-13))
        throw Error(what, "shift " + std::to_string(eq.shift.real()) + " + " + std::to_string(eq.shift.imag()) + "i",
                    "a non-singular cohomological equation (resonance with an outer eigenvalue)");
      const auto k = static_cast<Eigen::Index>(eq.J.size());
      Eigen::VectorXcd b = Eigen::VectorXcd::Zero(n + k);
      b.head(n) = eq.b;
      b.tail(k) = eq.c;
      const Eigen::VectorXcd x = e.lu.solve(b);
      out.w.col(static_cast<Eigen::Index>(a)) = x.head(n);
      out.r.col(static_cast<Eigen::Index>(a)) = x.tail(k);
    }
    return out;
  }

  [[nodiscard]] long factorizations() const { return static_cast<long>(cache_.size()); }
  [[nodiscard]] double min_rcond() const { return min_rcond_; }

 private:
  struct Entry {
    Eigen::PartialPivLU<Eigen::MatrixXcd> lu;
    double rcond;
  };

  /// The LU of [[A - s B, -B V_J], [U_J^* B, 0]], made on first use of (s, J).
  const Entry& factor(std::complex<double> s, const std::vector<int>& J) {
    std::uint64_t kept = 0;
    for (const int j : J) kept |= std::uint64_t{1} << j;
    const auto key = std::make_tuple(s.real(), s.imag(), kept);
    auto it = cache_.find(key);
    if (it != cache_.end()) return it->second;
    const auto n = A_.rows();
    const auto k = static_cast<Eigen::Index>(J.size());
    Eigen::MatrixXcd M = Eigen::MatrixXcd::Zero(n + k, n + k);
    M.topLeftCorner(n, n) = A_.cast<std::complex<double>>() - s * B_.cast<std::complex<double>>();
    for (Eigen::Index c = 0; c < k; ++c) {
      M.block(0, n + c, n, 1) = -BV_.col(J[static_cast<std::size_t>(c)]);
      M.block(n + c, 0, 1, n) = UB_.row(J[static_cast<std::size_t>(c)]);
    }
    Entry e{Eigen::PartialPivLU<Eigen::MatrixXcd>(M), 0.0};
    e.rcond = e.lu.rcond();
    min_rcond_ = std::min(min_rcond_, e.rcond);
    return cache_.emplace(key, std::move(e)).first->second;
  }

  Eigen::MatrixXd A_, B_;
  Eigen::MatrixXcd BV_, UB_;
  std::map<std::tuple<double, double, std::uint64_t>, Entry> cache_;
  double min_rcond_ = 1.0;
};

}  // namespace ssmkit::ssm::detail
