// Parametric excitation (parametric_dynamics.hpp): the stiffness forcing's O(eps) part as a load of the forced
// response model, the trivial response's exponents and the instability tongue.
#include <ssmkit/ssm/parametric_dynamics.hpp>

#include "frequency_continuation.hpp"

#include <ssmkit/core/error.hpp>
#include <ssmkit/core/symmetry.hpp>

#include <fmt/format.h>

#include <Eigen/Eigenvalues>
#include <Eigen/LU>
#include <Eigen/SparseCholesky>

#include <cmath>
#include <limits>
#include <memory>

namespace ssmkit::ssm {

void PeriodicStiffness::validate(Eigen::Index n, const std::string& where) const {
  Violations v;
  v.require(matrix.rows() == n && matrix.cols() == n, where + ".matrix", std::to_string(matrix.rows()) + " x " + std::to_string(matrix.cols()),
            "N x N = " + std::to_string(n) + " x " + std::to_string(n) + " (the model's free DOF)");
  if (matrix.rows() == n && matrix.cols() == n) {
    const Eigen::SparseMatrix<double> a = matrix;
    bool finite = true;
    for (Eigen::Index k = 0; k < a.nonZeros(); ++k) finite = finite && std::isfinite(a.valuePtr()[k]);
    v.require(finite, where + ".matrix", "non-finite entries", "finite entries");
    if (finite) {
      v.require(a.norm() > 0, where + ".matrix", "zero", "a nonzero stiffness");
      const double asym = relative_asymmetry(a);
      v.require(asym <= symmetry_tolerance, where + ".matrix", fmt::format("||K_p - K_p^T|| / ||K_p|| = {:.3g}", asym),
                fmt::format("a symmetric matrix (to {:g}): a stiffness", symmetry_tolerance));
    }
  }
  v.require(std::isfinite(eps), where + ".eps", eps, "finite");
  v.require(harmonic >= 1, where + ".harmonic", harmonic, "k >= 1");
  v.throw_if_any(where);
}

Eigen::SparseMatrix<double> point_stiffness(Eigen::Index n, Eigen::Index dof, double stiffness, const std::string& where) {
  Violations v;
  v.require(dof >= 0 && dof < n, where + ".dof", dof, "a free DOF 0.." + std::to_string(n - 1));
  v.require(std::isfinite(stiffness) && stiffness != 0, where + ".stiffness", stiffness, "a finite nonzero stiffness (N/m)");
  v.throw_if_any(where);
  Eigen::SparseMatrix<double> k(n, n);
  k.insert(dof, dof) = stiffness;
  k.makeCompressed();
  return k;
}

Eigen::SparseMatrix<double> geometric_stiffness(const MechanicalSystem& system, const Eigen::VectorXd& load, const std::string& where) {
  const Eigen::Index n = system.dof();
  require(load.size() == n && load.allFinite() && load.norm() > 0, where + ": load", load.size(),
          "a finite nonzero load of N = " + std::to_string(n) + " entries");
  require(system.force != nullptr, where + ": model", "linear", "a model with a nonlinear force (its tangent at the static state is "
                                                                   "the geometric stiffness)");
  Eigen::SimplicialLDLT<Eigen::SparseMatrix<double>> K(system.K);
  require(K.info() == Eigen::Success, where + ": K", "not factorisable", "a positive definite K (a supported structure)");
  const Eigen::VectorXd xs = K.solve(load);
  const Eigen::SparseMatrix<double> plus = system.force->tangent(xs), minus = system.force->tangent(-xs);
  Eigen::SparseMatrix<double> g = 0.5 * (plus - minus);
  const Eigen::SparseMatrix<double> gt = g.transpose();
  g = 0.5 * (g + gt);
  g.prune(0.0);
  require(g.norm() > 0, where + ": geometric stiffness", "zero", "a load that stresses the structure (the force's tangent changes)");
  return g;
}

ForcedDynamics parametric_dynamics(const MechanicalSsm& ssm, MechanicalSsmBuilder& builder, const PeriodicStiffness& stiffness,
                                   const ForcedDynamicsOptions& options) {
  options.validate();
  const Eigen::Index n = builder.system().dof();
  stiffness.validate(n, options.where + ": stiffness");
  require(stiffness.harmonic == 2, options.where + ": stiffness.harmonic", stiffness.harmonic,
          "2: cos(2 nu t), the principal parametric resonance Omega = 2 nu at the model's frequency nu");
  require(options.nonautonomous_order >= 1, options.where + ".nonautonomous_order", options.nonautonomous_order,
          ">= 1: the parametric forcing -K_p W0(p) starts at p^1 (W0(0) = 0), its resonant term eps c conj(q) e^{i Omega t}");
  // The stiffness as a load of harmonic 2 in nu: eps cos(2 nu t) (-K_p W0) = eps (c_2 e^{2 i nu t} + c.c.) with
  // c_2 = -K_p W0 / 2, whose response is half the response X to -K_p W0 e^{2 i nu t}.
  PeriodicLoad load;
  load.harmonics = {2};
  load.coefficients = Eigen::MatrixXcd::Zero(n, 1);
  load.eps = stiffness.eps;
  auto forcing = std::make_shared<ParametricForcing>();
  forcing->stiffness = stiffness.matrix;
  forcing->harmonic = 2;
  const double eps = stiffness.eps;
  ForcedDynamics::Expansion expansion = [&ssm, forcing, eps](MechanicalSsmBuilder& b, double nu, int order, double reference) {
    ParametricPart part = b.parametric(ssm, {*forcing}, {}, {}, nu, order, reference);
    ForcedExpansion out;
    out.omega = nu;
    out.eps = eps;
    out.order = order;
    out.columns = part.columns;
    out.harmonics = {2};
    ParametricResponse r = std::move(part.responses.front());
    r.w *= 0.5;
    r.u *= 0.5;
    r.R *= 0.5;
    out.responses.push_back(std::move(r));
    out.statistics = part.statistics;
    out.worst_solves = std::move(part.worst_solves);
    return out;
  };
  return ForcedDynamics::make(ssm, builder.system(), &builder, load, options, std::move(expansion));
}

Eigen::VectorXcd trivial_exponents(const ForcedDynamics& model, double nu, double eps) {
  const Eigen::VectorXd zero = Eigen::VectorXd::Zero(2 * model.modes());
  return model.dynamics().jacobian(zero, nu, eps).eigenvalues();
}

std::vector<TonguePoint> instability_tongue(const ForcedDynamics& model, int points) {
  require(points >= 2, "instability_tongue: points", points, ">= 2");
  const Eigen::VectorXd zero = Eigen::VectorXd::Zero(2 * model.modes());
  std::vector<TonguePoint> out;
  for (int k = 0; k < points; ++k) {
    const double nu = model.omega_low() + (model.omega_high() - model.omega_low()) * k / (points - 1);
    const Eigen::MatrixXd J0 = model.dynamics().jacobian(zero, nu, 0.0);
    const Eigen::MatrixXd J1 = model.dynamics().jacobian(zero, nu, 1.0) - J0;
    // det(J0 + eps J1) = 0 <=> 1 / eps is an eigenvalue of -J0^{-1} J1 (J0 = lambda - i nu is regular off the backbone's
    // linear frequency's damped shift, |lambda - i nu| >= |Re lambda| > 0).
    const Eigen::MatrixXd A = -J0.partialPivLu().solve(J1);
    const Eigen::VectorXcd mu = A.eigenvalues();
    double best = std::numeric_limits<double>::infinity();
    for (const auto& m : mu)
      if (m.real() > 0 && std::abs(m.imag()) <= 1e-9 * std::abs(m)) best = std::min(best, 1.0 / m.real());
    out.push_back({2 * nu, best});
  }
  return out;
}

FrequencySweep parametric_sweep(const ForcedDynamics& model, double scale, double max_step) {
  require(std::isfinite(scale) && scale > 0, "parametric_sweep: scale", scale, "> 0 (|w| units)");
  require(std::isfinite(max_step) && max_step > 0, "parametric_sweep: max_step", max_step, "> 0");
  FrequencySweep out;
  out.scale = scale;
  const double lo = model.omega_low(), hi = model.omega_high(), reference = model.omega_reference(), eps = model.eps();
  const RotatingDynamics f = model.dynamics();
  const int n = 2 * model.modes();
  const double U = scale;
  const ContinuationProblem problem = detail::scaled_frequency_problem(f, U, eps, reference);
  ContinuationOptions co = detail::frequency_continuation_options(lo, hi, max_step);
  const auto note = [&](const ContinuationBranch& b, int id) {
    for (const auto& [leg, name] : {std::pair{&b.summary.forward, "forward"}, std::pair{&b.summary.backward, "backward"}})
      if (leg->stop == ContinuationStop::step_too_small || leg->stop == ContinuationStop::max_points)
        out.warnings.push_back(fmt::format("branch {} {} leg stopped early ({}): {}", id, name, to_string(leg->stop), leg->message));
  };
  ContinuationBranch trivial = continue_branch(problem, Eigen::VectorXd::Zero(n), lo, co);
  note(trivial, 0);
  std::vector<ContinuationBranch> branches{trivial};
  for (const Bifurcation& bp : trivial.bifurcations) {
    if (bp.type != BifurcationType::branch_point) continue;
    if (!bp.located) {
      out.warnings.push_back(fmt::format("the trivial branch's branch point near nu = {:.9g} rad/s was not located", bp.mu));
      continue;
    }
    // Known when a non-trivial branch found already has a branch point there (it came back to the trivial branch).
    bool known = false;
    for (std::size_t b = 1; b < branches.size() && !known; ++b)
      for (const Bifurcation& e : branches[b].bifurcations)
        known = known || (e.type == BifurcationType::branch_point && e.u.norm() <= 1e-6 && std::abs(e.mu - bp.mu) <= 1e-6 * (hi - lo));
    if (known) continue;
    ContinuationBranch other = continue_from_branch_point(problem, bp, co);
    if (!other.summary.start_converged) {
      out.warnings.push_back(fmt::format("no branch from the branch point at nu = {:.9g} rad/s: {}", bp.mu, other.summary.message));
      continue;
    }
    note(other, static_cast<int>(branches.size()));
    branches.push_back(std::move(other));
  }
  for (ContinuationBranch& b : branches) detail::unscale(b, U, reference);
  out.branches = std::move(branches);
  return out;
}

double leading_order_tongue(std::complex<double> lambda, double modal_stiffness, double omega) {
  require(modal_stiffness != 0 && std::isfinite(modal_stiffness), "leading_order_tongue: modal stiffness", modal_stiffness,
          "finite and nonzero");
  return 4 * lambda.imag() * std::abs(lambda - std::complex<double>(0, omega / 2)) / std::abs(modal_stiffness);
}

}  // namespace ssmkit::ssm
