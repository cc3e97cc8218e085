// Private: the one order recursion of the SSM (docs/ARCHITECTURE.md, Autonomous SSM and
// Non-autonomous part), shared by the large-scale autonomous SSM (mechanical_ssm.cpp), its O(eps)
// parts (mechanical_parametric.cpp) and the dense first-order SSM (ssm_recursion.cpp). Level by
// level (an order, or a part of one whose equations do not depend on each other), for every
// multi-index m of the level and every coefficient table ("channel": the autonomous SSM, one
// forcing, one Fourier harmonic h) it has an equation in:
//   shift      s = Lambda_m + i h Omega,   Lambda_m = sum_j m_j lambda_j over the master variables;
//              further variables are phase variables of eigenvalue i h_v Omega (the load's u = eps e^{i Omega t}
//              and conj(u): h_v = +1, -1, RecursionSetup::phase_harmonics), each adding h_v per exponent to h,
//              or parameters of eigenvalue 0 (the control coefficients D);
//   kept set   J = { j : graph style, or |Lambda_m + i h Omega_ref - lambda_j| <= tol |lambda_j| }
//              (none at m = 0, h = 0), the master directions that go into the reduced dynamics R;
//   right-hand sides from lower levels (the problem's assemble());
//   one cohomological solve per group of equal (s, J) (CohomologicalSolver, on lanes);
//   the tables: w_m, R_{j m} (j in J) and, for second-order systems, u_m = s w_m + sum_{j in J}
//   phi_j R_{j m} + mu_x; and the conjugate coefficient (conj m, -h) = conj((m, h)) where it is
//   a table too, so that only one of each conjugate pair is solved.
#pragma once

#include <ssmkit/core/multi_index_set.hpp>
#include <ssmkit/ssm/mechanical_ssm_result.hpp>
#include <ssmkit/ssm/ssm_expansion.hpp>

#include <Eigen/Core>

#include <complex>
#include <span>
#include <string>
#include <vector>

namespace ssmkit::ssm::detail {

using cd = std::complex<double>;

/// Where one channel's coefficients go (column = multi-index), and which channel holds their
/// conjugates. The matrices are the caller's; the recursion writes their columns.
struct CoefficientTable {
  Eigen::MatrixXcd* w = nullptr;  ///< N x columns: the state part (displacement, or z)
  Eigen::MatrixXcd* R = nullptr;  ///< d x columns: the reduced dynamics
  Eigen::MatrixXcd* u = nullptr;  ///< N x columns: the velocity of second-order systems (nullptr: none)
  int harmonic = 0;               ///< h of the channel's shifts
  int conjugate = -1;             ///< the table of (conj m, -h) (itself for h = 0; -1: not stored)
  double omega = 0;               ///< Omega of this table's shifts (0: RecursionSetup::omega), so that one
                                  ///< recursion can solve the O(eps) part at several frequencies
};

/// One cohomological equation of a level.
struct Equation {
  Eigen::Index index = 0;   ///< the multi-index m, the column it fills
  int table = 0;            ///< its CoefficientTable
  int harmonic = 0;         ///< h
  cd shift;                 ///< s
  std::vector<int> J;       ///< kept master directions, ascending
  Eigen::VectorXcd b, c;    ///< right-hand sides: N state rows, |J| border rows (assemble() fills them)
  Eigen::VectorXcd mu_x;    ///< second order: the velocity's lower-order part (empty: none)
  Eigen::Index mirror = -1; ///< the conjugate multi-index filled from this one (-1: none), in table mirror_table
  int mirror_table = -1;
};

/// The solution of one group of equations (equal shift and kept set), one column each.
struct CohomologicalSolution {
  Eigen::MatrixXcd w;          ///< N x group
  Eigen::MatrixXcd r;          ///< |J| x group, the kept rows of R
  double backward_error = 0;   ///< worst column after refinement (0: the solver does not measure it)
  int steps = 0;               ///< refinement steps taken
  double schur_rcond = 1;      ///< reciprocal condition of the border's Schur complement (1 without border)
};

/// The cohomological solve behind the recursion: the dense first-order bordered solve
/// (cohomological_solver.hpp) or the sparse bordered N x N solve of second-order systems
/// (sparse_cohomological_solver.hpp).
class CohomologicalSolver {
 public:
  virtual ~CohomologicalSolver() = default;
  /// Whether equations of equal (s, J) share one factorisation and one block solve (then the
  /// recursion groups them); false: each equation is a group of its own.
  [[nodiscard]] virtual bool groups_shifts() const { return true; }
  /// The lanes (threads) for a level of `groups` independent groups while `held_mb` MB of
  /// coefficients are held; >= 1.
  virtual int lanes(int groups, double held_mb) = 0;
  /// Asked once per group, in order, before a level's solves: true when that group must be
  /// solved alone before the others (so that what it sets up does not depend on the lanes).
  virtual bool solve_first(cd shift) = 0;
  /// Told of every group, in order, before a level's solves (after solve_first): what a solver
  /// decides here (which factor serves which shift) does not depend on the lanes.
  virtual void plan_group(const Equation& /*first*/) {}
  /// After plan_group, per group: groups of a level with the same key >= 0 are solved in order on
  /// one lane (e.g. those sharing one factor, which the lane then makes once); -1: a group alone.
  [[nodiscard]] virtual int chain(const Equation& /*first*/) const { return -1; }
  /// Solves one group on `lane` (concurrent calls use distinct lanes); `what` names it in errors.
  virtual CohomologicalSolution solve(std::span<const Equation* const> group, const std::string& what, int lane) = 0;
};

/// What a level solved: the equations in the order of the level's multi-indices and of their
/// tables, their groups and one solution per group.
struct LevelOutcome {
  std::vector<Equation> equations;
  std::vector<std::vector<std::size_t>> groups;  ///< indices into equations
  std::vector<CohomologicalSolution> solutions;  ///< per group
  int lanes = 1;
  double max_backward_error = 0;
  int max_steps = 0;
  /// One ShiftReport per group (its first equation), appended to `out`.
  void report(const MultiIndexSet& set, std::vector<ShiftReport>& out) const;
};

/// The fixed data of one recursion.
struct RecursionSetup {
  const MultiIndexSet* set = nullptr;
  Eigen::VectorXcd lambda;                 ///< the master eigenvalues: the set's first lambda.size() variables
  const Eigen::MatrixXcd* phi = nullptr;   ///< second order: N x d master vectors (for u); nullptr otherwise
  ParametrizationStyle style = ParametrizationStyle::normal_form;
  double normal_form_tolerance = 0.1;
  double omega = 0;                        ///< Omega of the shifts
  double omega_reference = 0;              ///< Omega the kept sets are decided at
  bool conjugate_symmetry = true;          ///< solve one of each conjugate pair, fill the other
  std::vector<Eigen::Index> conjugate_index;  ///< conj m per multi-index (empty: every m its own)
  std::vector<int> conjugate_row;          ///< conj j per master direction (empty: every j its own)
  double shift_floor = 0;                  ///< absolute floor of the shift comparison (group_by_shift)
  /// h_v of the variables after the masters, in order: variable lambda.size() + v has eigenvalue i h_v Omega
  /// and is never a kept direction (empty, or past its end: eigenvalue 0).
  std::vector<int> phase_harmonics;
  std::vector<CoefficientTable> tables;
};

/// What differs between the recursions: the levels, the tables each multi-index has an
/// equation in, the right-hand sides, the names of the solves, and what follows a level.
class RecursionProblem {
 public:
  virtual ~RecursionProblem() = default;
  [[nodiscard]] virtual int levels() const = 0;
  /// The multi-indices of level l; their equations depend on lower levels only.
  [[nodiscard]] virtual std::vector<Eigen::Index> level(int l) const = 0;
  /// The tables multi-index i has an equation in, in order (cleared first).
  virtual void tables_of(Eigen::Index i, std::vector<int>& tables) const = 0;
  /// Fills b, c (and mu_x) of the equations of one multi-index (index, table, shift, J set).
  virtual void assemble(std::span<Equation> equations) = 0;
  /// Names an equation in the errors of its solve (called from the lanes: no side effects).
  [[nodiscard]] virtual std::string describe(const Equation& equation) const = 0;
  /// MB of coefficients held while the level's factors are (for the lane count).
  [[nodiscard]] virtual double held_mb() const = 0;
  virtual void begin_level(int /*l*/) {}
  /// After the level's solutions (and their conjugates) are in the tables.
  virtual void end_level(int l, const LevelOutcome& outcome) = 0;
};

/// The master directions kept in R at shift s (graph: all; normal form: the near-resonant).
std::vector<int> kept_directions(cd s, const Eigen::VectorXcd& lambda, ParametrizationStyle style, double tolerance);

/// Lambda_m = sum_j m_j lambda_j over the first lambda.size() exponents.
cd eigenvalue_combination(std::span<const int> m, const Eigen::VectorXcd& lambda);

/// Solution column a of `solution` (solved at `shift`) into column `column` of `table`: w, the
/// kept rows of R and, with a velocity table, u = shift w + mu_x + sum_q r_q phi_{J_q}.
void store_solution(const CoefficientTable& table, Eigen::Index column, const Equation& equation, cd shift,
                    const CohomologicalSolution& solution, Eigen::Index a, const Eigen::MatrixXcd* phi);

/// The worst `keep` reports, worst first.
void keep_worst(std::vector<ShiftReport>& reports, std::size_t keep = 8);

/// Every level of `problem` in turn, each solved by `solver` on its lanes.
void solve_order_by_order(RecursionSetup& setup, RecursionProblem& problem, CohomologicalSolver& solver);

/// (m_1,...,m_d) as text.
std::string multi_index_text(std::span<const int> m);

}  // namespace ssmkit::ssm::detail
