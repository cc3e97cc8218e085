// Pseudo-arclength continuation of F(u, mu) = 0 for small dense systems (u in R^n, n up to a few
// tens; one parameter mu, e.g. the forcing frequency or amplitude), with stability and bifurcations:
//  - the curve is followed in y = (u, w mu), w = parameter_weight, arclength ds^2 = |du|^2 + w^2 dmu^2;
//  - tangent predictor y + h t, Newton corrector on [F(y); t^T (y - y_prev) - h] = 0 (full Newton,
//    dense LU); a step is accepted when the corrector converges (||F||_inf <= residual_tolerance and
//    either the last update |dy| <= step_tolerance (1 + |y|) or F at rounding level, 100 eps ||F_y|| (1 + |y|):
//    near a branch point rounding amplified by the nearly singular corrector keeps |dy| from shrinking),
//    lands within h of the predictor and turns the tangent by at most max_turn_angle; otherwise h is
//    halved, down to min_step;
//  - each point carries the eigenvalues of F_u: stable when every real part is < 0 (the fixed point
//    of the autonomous system u' = F(u, mu) is asymptotically stable);
//  - test functions between consecutive points, each zero bisected along the curve until the
//    bracket is shorter than event_tolerance (in arclength): fold (the mu-component of the tangent
//    changes sign), branch point (det [F_y; t^T] changes sign, t oriented continuously), Hopf (the
//    bialternate product det(2 F_u (.) I) = prod_{i<j} (lambda_i + lambda_j) changes sign and a complex
//    pair, not a real pair summing to zero (a neutral saddle), sits on the imaginary axis). A branch
//    point is bisected likewise but F is quadratic across the two branches meeting there, so its position
//    is good only to ~sqrt(eps) (1 + |y|) whatever event_tolerance (unless symmetry keeps the corrector
//    exact, as on the symmetric branch of a pitchfork); a fold found within 1e-6 (1 + |y|) of a branch
//    point (the symmetry-breaking branch of a pitchfork has dmu/ds = 0 there) is reported as the branch
//    point alone, at the fold's better-conditioned position;
//  - both directions from a start point, each leg ending at a parameter bound (the last point exactly
//    on it), at max_points, when the step falls below min_step, or when the curve closes (an isola, or
//    a loop through branch points);
//  - seed_branches finds branches no start point reached (isolas) by Newton from a grid of guesses at
//    several mu, dropping solutions on branches already known.
// Numerical outcomes come back in ContinuationSummary (never thrown, never a silent NaN); bad options
// and callbacks of the wrong size throw ssmkit::Error.
#pragma once

#include <Eigen/Core>

#include <functional>
#include <string>
#include <vector>

namespace ssmkit::ssm {

/// F(u, mu) = 0 and its Jacobian. The residual returns n values; the Jacobian the n x (n+1) matrix
/// [dF/du | dF/dmu] at the same point (analytic, or at least accurate to the residual's precision:
/// Newton's quadratic convergence and the tangent rest on it).
struct ContinuationProblem {
  std::function<Eigen::VectorXd(const Eigen::VectorXd& u, double mu)> residual;
  std::function<Eigen::MatrixXd(const Eigen::VectorXd& u, double mu)> jacobian;
};

enum class ContinuationDirection {
  both,      ///< the leg of increasing mu from the start, then the other
  forward,   ///< increasing mu at the start (at a fold of the start, the direction the tangent picks)
  backward,  ///< decreasing mu at the start
};

struct ContinuationOptions {
  double mu_min = 0;                ///< finite, < mu_max: each leg stops on the bound it reaches (a point exactly there)
  double mu_max = 1;                ///< finite
  double parameter_weight = 1;      ///< w > 0, finite: the arclength is ds^2 = |du|^2 + w^2 dmu^2 (scale mu like u)
  double initial_step = 1e-2;       ///< arclength of the first step, in [min_step, max_step]
  double min_step = 1e-8;           ///< > 0: a leg ends when a step this short fails
  double max_step = 1e-1;           ///< finite, >= min_step: steps never grow beyond it
  double step_growth = 1.5;         ///< > 1: factor after a step whose corrector took <= easy_iterations
  int easy_iterations = 3;          ///< >= 1: corrector iterations that count as easy
  int max_newton_iterations = 8;    ///< >= 1: corrector iterations before the step is rejected and halved
  double residual_tolerance = 1e-10;  ///< > 0, in F's units: convergence needs ||F||_inf below it ...
  double step_tolerance = 1e-10;      ///< > 0: ... and the last Newton update |dy| <= step_tolerance (1 + |y|)
                                      ///< (or F at rounding level, above)
  double max_turn_angle = 0.5;      ///< in (0, pi/2] rad: a step turning the tangent more is rejected and halved
  int max_points = 2000;            ///< >= 1: points per leg (the start point not counted)
  double event_tolerance = 1e-10;   ///< > 0: arclength bracket to which folds, Hopf and branch points are bisected;
                                    ///< the event lies within it of the reported point, so |mu error| <= it / w
  bool detect_folds = true;          ///< locate sign changes of dmu/ds
  bool detect_hopf = true;           ///< locate complex pairs crossing the imaginary axis
  bool detect_branch_points = true;  ///< locate sign changes of det [F_u F_mu; t^T]
  ContinuationDirection direction = ContinuationDirection::both;  ///< which legs continue_branch runs

  /// Throws ssmkit::Error naming every invalid field.
  void validate() const;
};

/// One point of a branch.
struct ContinuationPoint {
  Eigen::VectorXd u;
  double mu = 0;
  Eigen::VectorXd tangent;        ///< (du/ds, dmu/ds), unit in the arclength metric, oriented along the branch's order
  double arclength = 0;           ///< signed arclength from the start point (negative on the backward leg)
  Eigen::VectorXcd eigenvalues;   ///< of F_u, as Eigen's EigenSolver returns them (real ones with Im exactly 0)
  bool stable = false;            ///< every eigenvalue has Re < 0
  int newton_iterations = 0;      ///< corrector iterations that produced it
  double residual_norm = 0;       ///< ||F(u, mu)||_inf
};

enum class BifurcationType { fold, hopf, branch_point };
const char* to_string(BifurcationType type);

/// A located bifurcation. Its true position lies within `bracket` (arclength) of (u, mu).
struct Bifurcation {
  BifurcationType type = BifurcationType::fold;
  Eigen::VectorXd u;
  double mu = 0;
  Eigen::VectorXd tangent;        ///< of the branch through it, as in ContinuationPoint
  Eigen::VectorXcd eigenvalues;   ///< of F_u there
  double frequency = 0;           ///< hopf: Im of the critical eigenvalue (> 0), the frequency of the oscillation born there; else 0
  double arclength = 0;           ///< signed, as in ContinuationPoint
  int segment = 0;                ///< lies between points[segment] and points[segment + 1] of its branch (on a
                                  ///< closed branch segment = points.size() - 1 is the one back to points[0])
  double bracket = 0;             ///< final bisection bracket in arclength (<= event_tolerance when located)
  bool located = false;           ///< false: a corrector inside the bracket failed; the point is the best one found
};

enum class ContinuationStop {
  not_run,           ///< this direction was not asked for, or the branch closed on the other leg
  parameter_bound,   ///< reached mu_min or mu_max (the last point lies on it)
  max_points,        ///< took max_points points
  step_too_small,    ///< a step of min_step failed (corrector diverged, left the predictor's neighbourhood,
                     ///< turned too sharply or the residual was not finite)
  closed_loop,       ///< came back to the start point: the branch is a closed curve
};
const char* to_string(ContinuationStop stop);

struct ContinuationLeg {
  ContinuationStop stop = ContinuationStop::not_run;
  int points = 0;            ///< accepted points of this leg
  int rejected_steps = 0;    ///< steps halved
  std::string message;       ///< what ended the leg, with mu and the step
};

/// Numerical outcome of one branch.
struct ContinuationSummary {
  bool start_converged = false;  ///< Newton at the start's mu converged (otherwise the branch is empty)
  int start_iterations = 0;
  ContinuationLeg forward;       ///< the leg of increasing mu at the start (or of +t2 after a branch point)
  ContinuationLeg backward;
  int unlocated_events = 0;      ///< bifurcations whose bisection stopped short of event_tolerance
  int neutral_saddles = 0;       ///< sign changes of the Hopf test at a real pair summing to zero (not Hopf points)
  std::string message;           ///< one line: both legs' outcome; the start's failure when there is no branch
};

struct ContinuationBranch {
  std::vector<ContinuationPoint> points;   ///< ordered by arclength: the backward leg reversed, the start, the forward leg
  std::vector<Bifurcation> bifurcations;   ///< ordered by arclength
  int start_index = 0;                     ///< index of the start point in points
  bool closed = false;                     ///< a closed curve (an isola, or a loop through branch points): the last point connects back to the first
  ContinuationSummary summary;
};

/// The branch through the solution near (u0, mu0): Newton at fixed mu0 from u0 first (damped by backtracking
/// on ||F||, up to 40 iterations, converged as the corrector; when it fails the branch is empty and the
/// summary says why),
/// then the legs options.direction asks for. Throws ssmkit::Error for invalid options, empty callbacks,
/// mu0 outside [mu_min, mu_max], a non-finite u0 or callbacks returning the wrong sizes.
ContinuationBranch continue_branch(const ContinuationProblem& problem, const Eigen::VectorXd& u0, double mu0,
                                   const ContinuationOptions& options);

/// The other branch through a branch point of `branch` (located by continue_branch): its direction is
/// the null vector of [F_u | F_mu] there orthogonal to the known branch's tangent; the legs start from
/// the branch point along +-that direction (forward: + with dmu/ds >= 0). The start point is the branch
/// point itself (an eigenvalue of F_u is 0 there: its `stable` flag is rounding's), and the segments touching
/// it report no fold or branch point (they would find the start). Throws ssmkit::Error when `point` is not
/// a branch point, like continue_branch otherwise.
ContinuationBranch continue_from_branch_point(const ContinuationProblem& problem, const Bifurcation& point,
                                              const ContinuationOptions& options);

struct SeedOptions {
  std::vector<double> parameters;          ///< mu values to seed at, each in [mu_min, mu_max]; not empty
  std::vector<Eigen::VectorXd> guesses;    ///< starting guesses of u (each of size n, finite), tried at every parameter
  int max_newton_iterations = 40;          ///< >= 1: damped Newton (backtracking on ||F||) per guess at fixed mu
  double duplicate_tolerance = 1e-6;       ///< in (0, 1): a solution within duplicate_tolerance (1 + |y|) of a known
                                           ///< branch's solution at the same mu (scaled metric) is not new
  void validate() const;
};

struct SeedSummary {
  int tried = 0;         ///< guesses x parameters
  int converged = 0;     ///< Newton converged
  int duplicates = 0;    ///< converged onto a branch already known (given or found here)
  int branches = 0;      ///< new branches continued
};

struct SeededBranches {
  std::vector<ContinuationBranch> branches;  ///< the new ones, in the order found
  SeedSummary summary;
};

/// Newton from every guess at every seed parameter; each solution not on a branch of `known` (nor on
/// one found before it) starts a new branch continued with `options` (both directions). Throws like
/// continue_branch and for invalid seed options.
SeededBranches seed_branches(const ContinuationProblem& problem, const ContinuationOptions& options,
                             const SeedOptions& seeds, const std::vector<ContinuationBranch>& known = {});

/// The tensor grid lower + (upper - lower) .* (i_1, ..., i_n) / (counts - 1): prod(counts) points
/// (counts_k >= 1; a count of 1 takes lower_k). Throws ssmkit::Error on mismatched sizes, counts < 1
/// or more than 10^6 points.
std::vector<Eigen::VectorXd> grid_guesses(const Eigen::VectorXd& lower, const Eigen::VectorXd& upper,
                                          const Eigen::VectorXi& counts);

}  // namespace ssmkit::ssm
