// The O(eps) parts of the large-scale SSM (MechanicalSsmBuilder::forced and ::parametric;
// docs/ARCHITECTURE.md, Non-autonomous part): the periodic loads and feedback forcings they are
// asked for, and the coefficient tables they return.
#pragma once

#include <ssmkit/ssm/mechanical_ssm_result.hpp>

#include <ssmkit/core/multi_index_set.hpp>

#include <Eigen/Core>
#include <Eigen/SparseCore>

#include <string>
#include <memory>
#include <vector>

namespace ssmkit::ssm {

/// A time-periodic load eps g(Omega t): g = sum_{k >= 1} (c_k e^{i k Omega t} + conj(c_k) e^{-i k Omega t}) + c_0
/// (c_0 real). f0 cos(k Omega t) is c_k = f0 / 2; f0 sin(k Omega t) is c_k = -i f0 / 2.
struct PeriodicLoad {
  std::vector<int> harmonics;       ///< k >= 0, distinct
  Eigen::MatrixXcd coefficients;    ///< N x harmonics, c_k
  double eps = 1;                   ///< the amplitude factor eps
  static PeriodicLoad cosine(const Eigen::VectorXd& shape, double eps, int harmonic = 1);
  void validate(Eigen::Index n) const;
  /// g += eps g(Omega t), the load at time t (g of size N).
  void add_at(double omega, double t, Eigen::Ref<Eigen::VectorXd> g) const;
};

/// The leading-order (p^0) eps-part of the SSM for a periodic load at forcing frequency Omega:
///   x = W(p) + eps sum_k (w1_k e^{i k Omega t} + c.c.),   R = R0(p) + eps sum_k (R1_k e^{i k Omega t} + c.c.),
/// with shifts i k Omega; the (k, j) with |i k Omega_ref - lambda_j| <= tol |lambda_j| kept in R1
/// (normal form: near-resonant forcing; graph: all). Omega_ref fixes the kept set for a whole
/// frequency sweep (the FRC stays continuous in Omega).
struct ForcedPart {
  double omega = 0, eps = 1;
  std::vector<int> harmonics;
  Eigen::MatrixXcd w, u;     ///< N x harmonics
  Eigen::MatrixXcd R;        ///< d x harmonics
  std::vector<ShiftReport> solves;
};

/// One forcing of the O(eps) part (mechanical_control.hpp builds them from a feedback law):
///   shape * [y(p)^powers] * e^{i harmonic phi},   y(p) = Hx W0(p) + Hv V0(p),
/// the law's outputs along the autonomous SSM (W0, V0); or, with a stiffness, -stiffness W0(p) e^{i harmonic phi}
/// (a time-periodic stiffness acting on the autonomous SSM: parametric excitation, parametric_dynamics.hpp).
struct ParametricForcing {
  Eigen::VectorXd shape;    ///< N: the input's force shape b_i (empty with a stiffness)
  std::vector<int> powers;  ///< alpha: one exponent >= 0 per output (empty: y^0 = 1; empty with a stiffness)
  int harmonic = 0;         ///< k >= 0
  Eigen::SparseMatrix<double> stiffness = {};  ///< N x N: the forcing is -stiffness W0(p) e^{i k phi} (0 x 0: shape y^alpha)
  /// rad/s, >= 0: the Omega of this forcing's shifts Lambda_m + i k Omega (0: the call's), so that one call solves
  /// the part at several frequencies (MechanicalSsmBuilder::forced over Omega nodes)
  double omega = 0;
};

/// A time-periodic stiffness: the full model M x'' + C x' + K x + f(x) + eps cos(harmonic Omega t) K_p x = 0
/// (parametric excitation; K_p a point stiffness, a geometric stiffness, any symmetric N x N matrix).
struct PeriodicStiffness {
  Eigen::SparseMatrix<double> matrix;  ///< K_p, N x N symmetric (N/m)
  double eps = 1;                      ///< the amplitude factor eps, finite
  int harmonic = 1;                    ///< k >= 1: cos(k Omega t)
  /// Throws ssmkit::Error naming `where` unless K_p is N x N, finite, symmetric to 1e-12 of its largest entry
  /// and not zero, eps finite, k >= 1.
  void validate(Eigen::Index n, const std::string& where = "PeriodicStiffness") const;
};

/// The response to one forcing, over the multi-indices of MechanicalSsm::index_set() up to the
/// part's order (the first `columns` indices): x = sum_m w_m p^m e^{i k phi}, v = sum_m u_m p^m
/// e^{i k phi}, p' gains sum_m R_m p^m e^{i k phi}. The real forcing shape y^alpha cos(k phi)
/// responds with the real part on real points (conjugate p), sin(k phi) with the imaginary part.
struct ParametricResponse {
  Eigen::MatrixXcd w, u;  ///< N x columns
  Eigen::MatrixXcd R;     ///< d x columns
};

/// What the parametric part cost and how well it was solved.
struct ParametricPartStatistics {
  long responses = 0;  ///< forcings solved for
  long shifts = 0, factorizations = 0, solves = 0, rhs_columns = 0;
  double max_backward_error = 0;
  double seconds = 0, nonlinearity_seconds = 0, factor_seconds = 0, solve_seconds = 0;
  /// Shifts solved by GMRES against a nearby shift's factor (MechanicalSsmOptions.nearby_shift_iterations),
  /// its iterations (one solve each), and those that missed the tolerance and were factorised.
  long nearby_solves = 0, nearby_iterations = 0, nearby_fallbacks = 0;
  /// Adds another part's counts and seconds (the backward error: the worse of the two).
  ParametricPartStatistics& add(const ParametricPartStatistics& other);
};

struct ParametricPart {
  double omega = 0;
  int order = 0;           ///< Taylor order in p
  Eigen::Index columns = 0;  ///< multi-indices of order <= order
  std::vector<ParametricResponse> responses;  ///< one per forcing, in order
  ParametricPartStatistics statistics;
  std::vector<ShiftReport> worst_solves;
};

/// The eps-part of a periodic load to Taylor order `order` in p (MechanicalSsmBuilder::forced with
/// the autonomous SSM; docs/ARCHITECTURE.md, Non-autonomous part): for each load harmonic k the
/// response to c_k e^{i k Omega t},
///   x = W0(p) + eps sum_k (X_k(p) e^{i k Omega t} + c.c.),   p' = R0(p) + eps sum_k (S_k(p) e^{i k Omega t} + c.c.),
/// X_k = sum_m w_m p^m over the first `columns` multi-indices of MechanicalSsm::index_set(). On real
/// points (conjugate p) the c.c. term is conj(X_k(p)) e^{-i k Omega t}: its coefficient at the swapped
/// multi-index conj(m) is conj(w_m), and its row conj(j) is conj(S_k(j, m)) (for k = 0, c_0 real, the
/// response is already real on real points and is not doubled). The (m, k, j) with
/// |Lambda_m + i k Omega_ref - lambda_j| <= tol |lambda_j| are kept in S (the near-resonant terms of R1).
/// At order 0 it is forced(load, Omega, Omega_ref).
struct ForcedExpansion {
  double omega = 0, eps = 1;
  int order = 0;                              ///< Taylor order in p
  Eigen::Index columns = 0;                   ///< multi-indices of order <= order
  std::vector<int> harmonics;                 ///< the load's, in its order
  std::vector<ParametricResponse> responses;  ///< one per harmonic: X_k (w, u) and S_k (R)
  ParametricPartStatistics statistics;        ///< shifts, factorisations and seconds of this Omega
  std::vector<ShiftReport> worst_solves;
};

/// The O(eps) part of one load at several frequencies, solved in one recursion (MechanicalSsmBuilder::forced
/// over Omega nodes): at[i] is the ForcedExpansion at omegas[i] (its statistics empty), `statistics` those of
/// the whole call.
struct ForcedExpansions {
  std::vector<ForcedExpansion> at;
  ParametricPartStatistics statistics;
  std::vector<ShiftReport> worst_solves;
};

/// The SSM over the master coordinates p and the load's phase variables u = eps e^{i Omega t}, conj(u)
/// (MechanicalSsmBuilder::phase_expansion; docs/ARCHITECTURE.md, "Beyond O(eps): the load as phase variables"):
///   x = W(p, u, conj u) = sum_n w_n p^m u^a conj(u)^b,   x' = V(p, u, conj u),   p' = R(p, u, conj u),   u' = i Omega u,
/// n = (m, a, b) over `set` (variables p_1..p_d, u, conj u; total degree <= the SSM's order, a + b <= eps_order).
/// The a = b = 0 columns are the autonomous SSM's; the others solve the shifts Lambda_m + i (a - b) Omega, and
/// (n, j) with |Lambda_m + i (a - b) Omega_ref - lambda_j| <= tol |lambda_j| are kept in R: at Omega ~ omega_j / k
/// the eps^k term u^k (and e.g. q u conj(u), q^2 conj(u)^3) are near-resonant and make the superharmonic
/// resonance. On real points (conjugate p, u = eps e^{i Omega t}) W and V are real. The load's harmonic 1 is the
/// only one (c u + conj(c) conj(u) = eps (c e^{i Omega t} + c.c.)).
struct PhaseExpansion {
  double omega = 0, eps = 1;
  int order = 0;                               ///< total degree in (p, u, conj u): the autonomous SSM's order
  int eps_order = 0;                           ///< a + b <= eps_order
  std::shared_ptr<const MultiIndexSet> set;    ///< d + 2 variables
  Eigen::MatrixXcd w, u;                       ///< N x |set|
  Eigen::MatrixXcd R;                          ///< d x |set|
  ParametricPartStatistics statistics;         ///< shifts, factorisations and seconds of this Omega
  std::vector<ShiftReport> worst_solves;
  /// p^m u^a conj(u)^b for every index at (p, u = eps e^{i Omega t}).
  [[nodiscard]] Eigen::VectorXcd monomials(const Eigen::VectorXcd& p, double t) const;
};

}  // namespace ssmkit::ssm
