// Parametric excitation of a normal-form SSM and its principal resonance (docs/ARCHITECTURE.md,
// "Parametric excitation"): the full model
//     M x'' + C x' + K x + f(x) + eps cos(Omega t) K_p x = 0
// with a time-periodic stiffness K_p (a point stiffness, the geometric stiffness of a static load such as
// a beam's axial end load, any symmetric matrix), near Omega = 2 omega of a master pair. The O(eps) part of
// the SSM is the response to the forcing -K_p W0(p) cos(Omega t) along the autonomous SSM
// (MechanicalSsmBuilder::parametric with a stiffness forcing), to Taylor order K >= 1 in p (the forcing has
// no p^0 term: W0(0) = 0). Its kept terms are resonant at the response frequency nu = Omega / 2: in the
// frame w = q e^{-i nu t} of a 2-D SSM
//     w' = (lambda - i nu) w + sum_k gamma_k |w|^{2k} w + eps (c(nu) conj(w) + c_3(nu) w |w|^2 ... + d(nu) w^3 ...),
// the forcing at harmonic 2 of nu. The model is a ForcedDynamics in the frequency nu (its omega_low/high,
// Omega_ref, coordinates and amplitudes are nu's; the stiffness turns as cos(2 nu t)), so frequency_sweep
// continues its branches and full_state starts the full model on them.
// The trivial response w = 0 is a fixed point for every (nu, eps); its Jacobian is affine in eps, and it
// loses stability where a real exponent crosses 0 (a pitchfork: the non-trivial branches start there):
//     eps_b(nu) = |lambda - i nu| / |c(nu)|         (a 2-D SSM),
// the instability tongue in the (Omega, eps) plane. At leading order c = -phi^T K_p phi / (2 (lambda - conj lambda))
// (phi the real M-normalised mode), so eps_b(Omega) = 4 omega_d |lambda - i Omega / 2| / |phi^T K_p phi|:
// half-width eps |phi^T K_p phi| / (2 omega) in Omega undamped (the Mathieu equation's first tongue), its tip
// eps_min = 4 omega_d |Re lambda| / |phi^T K_p phi| at Omega = 2 omega_d.
#pragma once

#include <ssmkit/ssm/forced_dynamics.hpp>

#include <Eigen/Core>
#include <Eigen/SparseCore>

#include <complex>
#include <string>
#include <vector>

namespace ssmkit::ssm {

/// k e_dof e_dof^T, N x N. Throws ssmkit::Error naming `where` for a DOF outside 0..N-1 or a non-finite or
/// zero stiffness.
Eigen::SparseMatrix<double> point_stiffness(Eigen::Index n, Eigen::Index dof, double stiffness, const std::string& where);

/// The geometric stiffness of the static load b: the part of the nonlinear force's tangent Df(x_s) linear in the
/// load, x_s = K^{-1} b the linear static state, (Df(x_s) - Df(-x_s)) / 2 (exact for f = f2 + f3: Df2 is linear and
/// Df3 even in x), symmetrised. For a beam's axial end load b (von Karman elements) it is P int N'^T N' dx on the
/// transverse DOF: tension stiffens, compression softens. Throws ssmkit::Error naming `where` for a load of the
/// wrong size or zero, a system without a nonlinear force, a K that does not factorise, or a zero stiffness.
Eigen::SparseMatrix<double> geometric_stiffness(const MechanicalSystem& system, const Eigen::VectorXd& load, const std::string& where);

/// The principal parametric resonance model of `ssm` under stiffness (stiffness.harmonic must be 2: cos(2 nu t),
/// nu the model's frequency, Omega / 2), over nu in [options.omega_low, omega_high] (rad/s), the O(eps) part to
/// options.nonautonomous_order >= 1 solved at options.nodes Chebyshev nodes of the range. Keeps pointers to `ssm`
/// (must outlive it). Throws ssmkit::Error for an invalid stiffness, K = 0, invalid options or an SSM that is not a
/// normal form of complex pairs resonant with nu (as forced_dynamics).
ForcedDynamics parametric_dynamics(const MechanicalSsm& ssm, MechanicalSsmBuilder& builder, const PeriodicStiffness& stiffness,
                                   const ForcedDynamicsOptions& options);

/// The trivial response's exponents at (nu, eps): the eigenvalues of the rotated Jacobian at w = 0 (the full model's
/// Floquet multipliers over 2 pi / nu are their exponentials: growth when one has Re > 0).
Eigen::VectorXcd trivial_exponents(const ForcedDynamics& model, double nu, double eps);

/// The branches of a parametric_dynamics model over its range at its eps, continued in nu (continuation.hpp) on
/// x / scale and F / (Omega_ref scale): the trivial branch from w = 0 at the low end, its branch points (the tongue's
/// boundaries at this eps, located by bisection; exact on the symmetric branch), and from each the non-trivial branch
/// (continue_from_branch_point), unless a non-trivial branch found already passes through it (the two boundaries'
/// branches joined through a fold). Stability, folds, branch and Hopf points on every branch; u = x (|w| units),
/// mu = nu. Numerical outcomes are warnings. Throws ssmkit::Error for scale <= 0 or max_step <= 0.
FrequencySweep parametric_sweep(const ForcedDynamics& model, double scale, double max_step = 0.02);

/// A point of the instability tongue's boundary: the excitation frequency Omega = 2 nu (rad/s) and the eps where the
/// trivial response's largest real exponent crosses 0.
struct TonguePoint {
  double omega = 0;   ///< rad/s, the excitation's (2 nu)
  double eps = 0;     ///< > 0 (inf: no real crossing at this Omega)
};

/// The boundary over `points` >= 2 evenly spaced nu in the model's range: per nu the smallest eps > 0 with
/// det J(0, nu, eps) = 0 (J affine in eps: the real eigenvalues 1/eps of -J(0, nu, 0)^{-1} dJ/deps). Throws
/// ssmkit::Error for points < 2.
std::vector<TonguePoint> instability_tongue(const ForcedDynamics& model, int points);

/// The leading-order boundary 4 omega_d |lambda - i Omega / 2| / |modal_stiffness| (modal_stiffness = phi^T K_p phi,
/// phi the real M-normalised mode of lambda = Re lambda + i omega_d).
double leading_order_tongue(std::complex<double> lambda, double modal_stiffness, double omega);

}  // namespace ssmkit::ssm
