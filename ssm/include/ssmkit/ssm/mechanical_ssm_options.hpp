// What the large-scale SSM builder (mechanical_ssm_builder.hpp) is asked to compute and how:
// the order and style of the expansion, the resonance and accuracy thresholds, the memory
// budget, the shifted-solver backend, the strain form and the threads.
#pragma once

#include <ssmkit/core/mechanical_system.hpp>
#include <ssmkit/core/shifted_solver.hpp>
#include <ssmkit/ssm/spectrum.hpp>
#include <ssmkit/ssm/ssm_expansion.hpp>

#include <functional>
#include <string>

namespace ssmkit::ssm {

/// K = B^T B and C = alpha M + beta K through the strain operator B (core's StrainForm): the
/// shifted solves go through the augmented system [[-g I, B], [B^T, (mu/g) M]] (cond ~ cond(B) =
/// sqrt(cond K)) and every product with K or C through B, so that the slow (bending) components
/// keep ~ eps sqrt(cond K) instead of eps cond(K) (a cantilever beam of 10^5 DOF: cond K ~ 1e18,
/// nothing left of them with the assembled K). The builder checks both identities against the
/// system's K and C (check_strain_form). Empty B (0 x 0, the default): the assembled K, C.
using ssmkit::StrainForm;

struct MechanicalSsmOptions {
  int order = 5;                                               ///< Taylor order in p, 1..25
  ParametrizationStyle style = ParametrizationStyle::normal_form;
  double normal_form_tolerance = 0.1;                          ///< keep (m, j) in R when |L - lambda_j| <= tol |lambda_j|, [0, 1)
  ResonanceOptions resonance;                                  ///< outer (near-)resonance reporting; a violation throws
  double memory_budget_mb = 16384;                             ///< coefficients + composer + cached factors, checked before each order
  double solve_tolerance = 1e-10;                              ///< backward error of every bordered solve after refinement, (0, 1)
  int refinement_steps = 3;                                    ///< iterative refinement steps at most, 0..10
  ShiftedSolverOptions solver;                                 ///< backend and factor cache (its budget is capped by the one above)
  StrainForm strain;                                           ///< K, C through the strain operator (default: assembled)
  /// Threads factorising and solving the distinct shifts of one order concurrently (each with a
  /// sibling ShiftedSolver sharing the symbolic analysis; 0: the hardware's threads). Each holds
  /// one factor at a time, and fewer are used when the memory budget does not hold them all.
  /// The coefficients are the same for any count: every shift's solve is the same computation.
  int threads = 0;
  /// Solve only one of each conjugate pair of multi-indices (m, conj m) and conjugate the other
  /// (half the solves for complex pairs). false: solve both (the ablation of bench; same result
  /// to rounding).
  bool conjugate_symmetry = true;
  /// All right-hand sides of a shift (and the border columns) in one block solve. false: one
  /// column at a time (the ablation of bench; same result).
  bool block_solves = true;
  /// The O(eps) parts (MechanicalSsmBuilder::parametric, forced): a shift near an earlier one of
  /// the same kept set (|s - s0| <= nearby_radius times the distance from s0 to the eigenvalues
  /// outside it) is solved by GMRES preconditioned with s0's factor, up to this many iterations
  /// (one solve with that factor each), instead of a factorisation of its own; one that misses
  /// the tolerance by then is factorised. The shifts Lambda_m + i k Omega of equal m_1 - m_2 and
  /// of neighbouring Omega are such families (docs/ARCHITECTURE.md, Shifted solves). 0 (the
  /// default): every shift factorised. Same coefficients to the solve tolerance. Off by default
  /// because on a quiet machine it did not pay on the cases measured (docs/BENCHMARKS.md, "Nearby
  /// shifts on a quiet machine": 0.92-1.04x the O(eps) part's time) and holds every Omega node's
  /// coefficients at once; 30 is a sensible value where a factorisation costs many solves.
  int nearby_shift_iterations = 0;
  /// Below this many DOF every shift is factorised (a factorisation takes milliseconds there), so that
  /// small problems, every test among them, stay reproducible run to run: whether the nearby solves pay
  /// is measured as the run goes (sparse_cohomological_solver.hpp), a timing.
  Eigen::Index nearby_shift_min_size = 10000;
  double nearby_radius = 0.5;  ///< in (0, 1): how near, relative to the nearest eigenvalue outside the kept set
  /// Anchor factors a lane holds at most (1..64, and no more than the memory budget leaves). The shifts one
  /// anchor serves are solved together on one lane (the O(eps) part at every Omega node in one recursion), so
  /// one held factor a lane is what the reuse needs; more keep anchors for later orders at one factor's memory
  /// each (a 60,006-DOF plate's factor: 214 MB).
  int nearby_held_factors = 1;
  std::function<void(const std::string&)> progress;            ///< called with one line per stage and order (may be empty)
  void validate() const;
};

}  // namespace ssmkit::ssm
