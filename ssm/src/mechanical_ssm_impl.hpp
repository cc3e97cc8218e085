// Private: the state the large-scale SSM builder shares between the autonomous expansion
// (mechanical_ssm.cpp) and its O(eps) parts (mechanical_parametric.cpp), and their helpers.
#pragma once

#include <ssmkit/ssm/mechanical_ssm.hpp>

#include <ssmkit/core/error.hpp>
#include <ssmkit/core/timing.hpp>

#include "bordered_solver.hpp"
#include "order_recursion.hpp"
#include "shifted_operator.hpp"
#include "sparse_cohomological_solver.hpp"

#include <fmt/format.h>

#include <complex>
#include <optional>
#include <string>
#include <vector>

namespace ssmkit::ssm::detail {

inline constexpr double kMb = 1024.0 * 1024.0;

/// The right-hand sides of a second-order cohomological equation at shift L = e.shift:
///   b = g_m shape - [f]_m - C mu_x - M mu_v - L M mu_x   (a forcing's coefficient g_m; shape nullptr: none),
///   c_a = -phi_{J_a}^T M mu_x,
/// and mu_x kept for the velocity u_m = L w_m + sum_j phi_j R_mj + mu_x.
inline void second_order_right_hand_sides(Equation& e, cd g_m, const Eigen::VectorXd* shape, const Eigen::VectorXcd& f,
                                          Eigen::VectorXcd mu_x, const Eigen::VectorXcd& mu_v,
                                          const Eigen::SparseMatrix<double>& M, const ShiftedOperator& op,
                                          const Eigen::MatrixXcd& phi) {
  const cd L = e.shift;
  const Eigen::VectorXcd Mmu_x = multiply(M, mu_x);
  if (shape)
    e.b = g_m * shape->cast<cd>() - f - op.damping(mu_x) - multiply(M, mu_v) - L * Mmu_x;
  else
    e.b = -f - op.damping(mu_x) - multiply(M, mu_v) - L * Mmu_x;
  e.c.resize(static_cast<Eigen::Index>(e.J.size()));
  for (std::size_t a = 0; a < e.J.size(); ++a) e.c(static_cast<Eigen::Index>(a)) = -(phi.col(e.J[a]).transpose() * Mmu_x)(0);
  e.mu_x = std::move(mu_x);
}

/// What an O(eps) part's recursion cost (parametric, phase_expansion): the shifted solves' work since it began,
/// its responses, the nonlinearity's seconds and the wall time since `start`.
inline ParametricPartStatistics part_statistics(const ShiftedSolverStats& work, long responses, double nonlinearity_s,
                                                Clock::time_point start) {
  ParametricPartStatistics st;
  st.responses = responses;
  st.factorizations = work.factorizations;
  st.solves = work.solves;
  st.rhs_columns = work.rhs_columns;
  st.factor_seconds = work.factor_seconds;
  st.solve_seconds = work.solve_seconds;
  st.nonlinearity_seconds = nonlinearity_s;
  st.seconds = seconds_since(start);
  return st;
}

}  // namespace ssmkit::ssm::detail

namespace ssmkit::ssm {

// The builder's state (mechanical_ssm.cpp documents the recursion).
struct MechanicalSsmBuilder::Impl {
  using cd = detail::cd;
  const MechanicalSystem& sys;
  const MechanicalSpectrum& spectrum;
  std::vector<int> master, conj;
  Eigen::VectorXcd lambda;
  Eigen::MatrixXcd phi;
  MechanicalSsmOptions options;
  Eigen::SparseMatrix<double> C;
  std::optional<detail::ShiftedOperator> op;
  std::optional<detail::BorderedSolver> bordered;
  /// The bordered solve behind the recursion; kept for the builder's life (it remembers which
  /// arithmetic's symbolic analysis is made).
  std::optional<detail::SparseCohomologicalSolver> cohomological;

  Impl(const MechanicalSystem& s, const MechanicalSpectrum& sp, std::vector<int> m, MechanicalSsmOptions o)
      : sys(s), spectrum(sp), master(std::move(m)), options(std::move(o)) {}

  void progress(const std::string& line) const {
    if (options.progress) options.progress(line);
  }

  /// The master directions kept in R at shift s.
  std::vector<int> kept(cd s) const {
    return detail::kept_directions(s, lambda, options.style, options.normal_form_tolerance);
  }

  /// The recursion's fixed data: the index set, the masters, the style and the conjugates
  /// (w_{conj m} = conj(w_m), R_{conj j, conj m} = conj(R_{j m})); no tables yet.
  detail::RecursionSetup recursion_setup(const MultiIndexSet& set, const std::vector<Eigen::Index>& cmap, double omega,
                                         double omega_reference, double shift_floor) const {
    detail::RecursionSetup s;
    s.set = &set;
    s.lambda = lambda;
    s.phi = &phi;
    s.style = options.style;
    s.normal_form_tolerance = options.normal_form_tolerance;
    s.omega = omega;
    s.omega_reference = omega_reference;
    s.conjugate_symmetry = options.conjugate_symmetry;
    s.conjugate_index = cmap;
    s.conjugate_row = conj;
    s.shift_floor = shift_floor;
    return s;
  }

  /// conj m for every multi-index of `set` (the master pairs' exponents swapped).
  std::vector<Eigen::Index> conjugate_map(const MultiIndexSet& set) const {
    std::vector<std::pair<int, int>> conj_pairs;
    for (int j = 0; j < static_cast<int>(master.size()); ++j)
      if (conj[static_cast<std::size_t>(j)] > j) conj_pairs.emplace_back(j, conj[static_cast<std::size_t>(j)]);
    return set.conjugate_map(conj_pairs);
  }

  int planned_lanes(int groups) const { return detail::SparseCohomologicalSolver::planned_lanes(options, groups); }

  double bytes_per_index() const {
    const double composer = sys.force ? static_cast<double>(sys.force->make_composer()->bytes_per_index()) : 0.0;
    return 2.0 * static_cast<double>(sys.dof()) * sizeof(cd) + composer;
  }
  /// Bytes of the coefficients and composer data of `set`: every index's w_m, v_m; the composer's
  /// per-index data for the solved ones, its (possibly smaller) per-conjugate data for the mirrored.
  double bytes_of(const MultiIndexSet& set) const {
    const auto conj = conjugate_map(set);
    const auto composer = sys.force ? sys.force->make_composer() : nullptr;
    double total = 0;
    for (Eigen::Index i = 0; i < set.size(); ++i) {
      total += 2.0 * static_cast<double>(sys.dof()) * sizeof(cd);
      if (!composer) continue;
      const bool mirrored = options.conjugate_symmetry && conj[static_cast<std::size_t>(i)] < i;  // as the recursion decides
      total += static_cast<double>(mirrored ? composer->bytes_per_conjugate_index() : composer->bytes_per_index());
    }
    return total;
  }
};

}  // namespace ssmkit::ssm
