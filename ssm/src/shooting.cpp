// Shooting for periodic orbits of the full model (shooting.hpp). The orbit and its 2N variational
// directions are one MechanicalOde of N (1 + 2N) DOF: block-diagonal M, C, K (and strain operator B),
// the force [f(x); Df(x) d_1; ...; Df(x) d_2N] with the block-diagonal tangent Df(x) (the second
// derivative's coupling d -> D^2 f(x)[d] x is left out of CVODE's Newton matrix: an approximate Jacobian
// costs Newton iterations, never accuracy), the load on the first block only.
#include <ssmkit/ssm/shooting.hpp>

#include <ssmkit/core/error.hpp>
#include <ssmkit/core/ode.hpp>
#include <ssmkit/core/timing.hpp>

#include <fmt/format.h>

#include <Eigen/Eigenvalues>
#include <Eigen/LU>
#include <Eigen/QR>
#include <Eigen/SparseCholesky>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <complex>
#include <limits>
#include <cstdio>
#include <cstdlib>
#include <numbers>
#include <optional>
#include <vector>

namespace ssmkit::ssm {

namespace {

using Sparse = Eigen::SparseMatrix<double>;
using cd = std::complex<double>;

Sparse block_diagonal(const Sparse& a, Eigen::Index copies) {
  if (a.size() == 0) return a;
  std::vector<Eigen::Triplet<double>> t;
  t.reserve(static_cast<std::size_t>(a.nonZeros() * copies));
  for (Eigen::Index c = 0; c < copies; ++c)
    for (int k = 0; k < a.outerSize(); ++k)
      for (Sparse::InnerIterator it(a, k); it; ++it) t.emplace_back(c * a.rows() + it.row(), c * a.cols() + it.col(), it.value());
  Sparse out(a.rows() * copies, a.cols() * copies);
  out.setFromTriplets(t.begin(), t.end());
  return out;
}

}  // namespace

void ShootingOptions::validate() const {
  Violations v;
  v.require(relative_tolerance > 0 && relative_tolerance <= 1e-3, "ShootingOptions.relative_tolerance", relative_tolerance, "in (0, 1e-3]");
  v.require(defect_tolerance > 0 && defect_tolerance < 1, "ShootingOptions.defect_tolerance", defect_tolerance, "in (0, 1)");
  v.require(max_iterations >= 1, "ShootingOptions.max_iterations", max_iterations, ">= 1");
  v.require(samples >= 16, "ShootingOptions.samples", samples, ">= 16");
  v.require(max_dof >= 1, "ShootingOptions.max_dof", max_dof, ">= 1");
  v.require(monodromy_tolerance >= relative_tolerance && monodromy_tolerance <= 1e-2, "ShootingOptions.monodromy_tolerance",
            monodromy_tolerance, "in [relative_tolerance, 1e-2]");
  v.require(krylov_max_iterations >= 1, "ShootingOptions.krylov_max_iterations", krylov_max_iterations, ">= 1");
  v.require(krylov_tolerance > 0 && krylov_tolerance < 1, "ShootingOptions.krylov_tolerance", krylov_tolerance, "in (0, 1)");
  v.throw_if_any("ShootingOptions");
}

struct FullModelShooting::Impl {
  const MechanicalSystem& system;
  PeriodicLoad load;
  ShootingOptions options;
  MechanicalOde base;  // the orbit alone
  mutable std::atomic<long> runs{0};

  double static_scale = 0;  // max |K^{-1} eps sum_k |c_k||: the displacement scale of a start at rest

  std::optional<PeriodicStiffness> stiffness;  // eps cos(k Omega t) K_p x on the left-hand side (parametric excitation)

  Impl(const MechanicalSystem& s, PeriodicLoad l, ShootingOptions o) : system(s), load(std::move(l)), options(o), base(MechanicalOde::of(s)) {
    Eigen::VectorXd b = Eigen::VectorXd::Zero(s.dof());
    for (Eigen::Index h = 0; h < load.coefficients.cols(); ++h) b += std::abs(load.eps) * load.coefficients.col(h).cwiseAbs();
    Eigen::SimplicialLDLT<Sparse> K(s.K);
    if (K.info() == Eigen::Success) static_scale = K.solve(b).cwiseAbs().maxCoeff();
    if (!(static_scale > 0) || !std::isfinite(static_scale)) static_scale = b.cwiseAbs().maxCoeff() > 0 ? 1.0 : 1e-300;
  }

  [[nodiscard]] Eigen::Index n() const { return system.dof(); }

  MechanicalOde base_with_load(double omega) const {
    MechanicalOde ode = base;
    ode.external = [this, omega](double t, const Eigen::Ref<const Eigen::VectorXd>& x, const Eigen::Ref<const Eigen::VectorXd>&,
                                 Eigen::Ref<Eigen::VectorXd> g) { add_load(omega, t, x, g); };
    add_stiffness_tangent(ode, omega, 1);
    return ode;
  }

  /// The periodic stiffness's term -eps cos(k Omega t) K_p in CVODE's Newton matrix, on every copy.
  void add_stiffness_tangent(MechanicalOde& ode, double omega, Eigen::Index copies) const {
    if (!stiffness) return;
    const Sparse Kp = block_diagonal(stiffness->matrix, copies);
    const double eps = stiffness->eps;
    const int k = stiffness->harmonic;
    ode.external_tangent = [Kp, eps, k, omega](double t, const Eigen::Ref<const Eigen::VectorXd>&, const Eigen::Ref<const Eigen::VectorXd>&) {
      return std::pair<Sparse, Sparse>(Sparse(-eps * std::cos(k * omega * t) * Kp), Sparse());
    };
  }

  /// The orbit and copies - 1 variational directions about it as one system of N copies DOF (block-diagonal
  /// M, C, K, B; the force [f(x); Df(x) d_1; ...]; the load on the first block).
  MechanicalOde variational_ode(Eigen::Index copies, double omega) const {
    const Eigen::Index N = n();
    MechanicalOde ode;
    ode.M = block_diagonal(base.M, copies);
    ode.C = block_diagonal(base.C, copies);
    ode.K = block_diagonal(base.K, copies);
    if (base.strain.enabled()) ode.strain = {block_diagonal(base.strain.B, copies), base.strain.alpha, base.strain.beta};
    if (const auto force = system.force) {
      ode.force = [force, N, copies](const Eigen::Ref<const Eigen::VectorXd>& x, Eigen::Ref<Eigen::VectorXd> f) {
        Eigen::VectorXd fx = Eigen::VectorXd::Zero(N);
        force->evaluate(x.head(N), fx);
        f.head(N) = fx;
        const Sparse J = force->tangent(x.head(N));
        for (Eigen::Index c = 1; c < copies; ++c) f.segment(c * N, N) = J * x.segment(c * N, N);
      };
      ode.force_tangent = [force, N, copies](const Eigen::Ref<const Eigen::VectorXd>& x) {
        return block_diagonal(force->tangent(x.head(N)), copies);
      };
    }
    ode.external = [this, omega](double t, const Eigen::Ref<const Eigen::VectorXd>& x, const Eigen::Ref<const Eigen::VectorXd>&,
                                 Eigen::Ref<Eigen::VectorXd> g) { add_load(omega, t, x, g); };
    add_stiffness_tangent(ode, omega, copies);
    return ode;
  }

  /// Phi d: the monodromy at z applied to the direction d = (dx, dv) (one run of the orbit and d, 2N DOF, at
  /// the monodromy's tolerance; d scaled to max(|dx|, |dv| / Omega) = 1 for the run's absolute tolerances).
  Eigen::VectorXd monodromy_times(const Eigen::VectorXd& z, double omega, const Eigen::VectorXd& d) const {
    const Eigen::Index N = n();
    const double size = std::max(d.head(N).cwiseAbs().maxCoeff(), d.tail(N).cwiseAbs().maxCoeff() / omega);
    if (!(size > 0)) return Eigen::VectorXd::Zero(2 * N);
    const MechanicalOde ode = variational_ode(2, omega);
    Eigen::VectorXd x0(2 * N), v0(2 * N);
    x0 << z.head(N), d.head(N) / size;
    v0 << z.tail(N), d.tail(N) / size;
    const double T = 2 * std::numbers::pi / omega;
    const Trajectory tr = integrate(ode, x0, v0, Eigen::VectorXd(Eigen::Vector2d(0.0, T)), ode_options(z, omega, 2, options.monodromy_tolerance));
    ++runs;
    if (!tr.summary.success)
      throw Error("FullModelShooting: variational integration at Omega", fmt::format("{:.9g} rad/s", omega),
                  fmt::format("a run over the period (stopped at t = {:.6g} s of {:.6g}: {})", tr.summary.reached_time, T, tr.summary.message));
    const Eigen::VectorXd end = tr.states.col(tr.states.cols() - 1);
    Eigen::VectorXd out(2 * N);
    out << end.segment(N, N), end.segment(3 * N, N);
    return size * out;
  }

  /// One inexact Newton step by GMRES on (Phi - I) dz = z - z(T), in the variables y = (x, v / Omega) (balanced
  /// displacements and velocities), from dz = 0, without restarts: Arnoldi with modified Gram-Schmidt (twice), the
  /// small least-squares problem by QR each iteration. Stops when the residual has fallen by krylov_tolerance or
  /// after krylov_max_iterations. The Ritz values of the Hessenberg matrix, + 1, estimate the multipliers of the
  /// directions the Krylov space holds (the slow ones: the fast modes' multipliers are ~0, eigenvalues -1 of Phi - I).
  struct KrylovStepResult {
    Eigen::VectorXd dz;
    int iterations = 0;
    Eigen::VectorXcd ritz_multipliers;
  };
  KrylovStepResult krylov_step(const Eigen::VectorXd& z, const Eigen::VectorXd& zT, double omega) const {
    const Eigen::Index N = n(), n2 = 2 * N;
    Eigen::VectorXd w(n2);  // y = w .* z
    w.head(N).setOnes();
    w.tail(N).setConstant(1 / omega);
    const Eigen::VectorXd b = w.cwiseProduct(z - zT);
    const double beta = b.norm();
    KrylovStepResult out;
    out.dz = Eigen::VectorXd::Zero(n2);
    if (!(beta > 0)) return out;
    const int m = options.krylov_max_iterations;
    std::vector<Eigen::VectorXd> V{b / beta};
    Eigen::MatrixXd H = Eigen::MatrixXd::Zero(m + 1, m);
    Eigen::VectorXd y;
    int k = 0;
    for (; k < m; ++k) {
      const Eigen::VectorXd q = V.back();
      Eigen::VectorXd a = w.cwiseProduct(monodromy_times(z, omega, q.cwiseQuotient(w))) - q;  // (Phi - I) in y
      for (int pass = 0; pass < 2; ++pass)
        for (int i = 0; i <= k; ++i) {
          const double h = V[static_cast<std::size_t>(i)].dot(a);
          H(i, k) += h;
          a -= h * V[static_cast<std::size_t>(i)];
        }
      H(k + 1, k) = a.norm();
      // min || beta e_1 - H y || over the k + 1 columns so far.
      Eigen::VectorXd rhs = Eigen::VectorXd::Zero(k + 2);
      rhs(0) = beta;
      const Eigen::MatrixXd Hk = H.topLeftCorner(k + 2, k + 1);
      const Eigen::HouseholderQR<Eigen::MatrixXd> qr(Hk);
      y = qr.solve(rhs);
      const double residual = (rhs - Hk * y).norm();
      const bool breakdown = H(k + 1, k) <= 1e-14 * beta;
      if (residual <= options.krylov_tolerance * beta || breakdown || k + 1 == m) {
        ++k;
        break;
      }
      V.push_back(a / H(k + 1, k));
    }
    out.iterations = k;
    if (std::getenv("SSMKIT_SHOOTING_TRACE")) {
      Eigen::VectorXd rhs = Eigen::VectorXd::Zero(k + 1);
      rhs(0) = beta;
      std::fprintf(stderr, "shooting: GMRES %d iterations, relative residual %.2e\n", k,
                   (rhs - H.topLeftCorner(k + 1, k) * y).norm() / beta);
    }
    for (int i = 0; i < k; ++i) out.dz += y(i) * V[static_cast<std::size_t>(i)];
    out.dz = out.dz.cwiseQuotient(w);
    out.ritz_multipliers = Eigen::EigenSolver<Eigen::MatrixXd>(H.topLeftCorner(k, k), false).eigenvalues().array() + 1.0;
    return out;
  }

  /// eps g(Omega t) into the first N entries of g.
  /// The load on the first block; the periodic stiffness -eps cos(k Omega t) K_p on every block (the orbit's and,
  /// being linear, each variational direction's).
  void add_load(double omega, double t, const Eigen::Ref<const Eigen::VectorXd>& x, Eigen::Ref<Eigen::VectorXd> g) const {
    load.add_at(omega, t, g.head(n()));
    if (stiffness) {
      const double a = -stiffness->eps * std::cos(stiffness->harmonic * omega * t);
      for (Eigen::Index c = 0; c < x.size() / n(); ++c) g.segment(c * n(), n()) += a * (stiffness->matrix * x.segment(c * n(), n()));
    }
  }

  OdeOptions ode_options(const Eigen::VectorXd& z, double omega, Eigen::Index copies, double rtol) const {
    // Absolute tolerances: the orbit's displacement and velocity scales; the variational directions start
    // as unit vectors of x and of v / Omega.
    const Eigen::Index N = n();
    const double X = std::max({z.head(N).cwiseAbs().maxCoeff(), z.tail(N).cwiseAbs().maxCoeff() / omega, static_scale});
    OdeOptions o;
    o.relative_tolerance = rtol;
    o.absolute_tolerances.resize(2 * N * copies);
    for (Eigen::Index c = 0; c < copies; ++c) {
      const double scale = c == 0 ? X : 1.0;
      o.absolute_tolerances.segment(c * N, N).setConstant(1e-3 * rtol * scale);
      o.absolute_tolerances.segment(N * copies + c * N, N).setConstant(1e-3 * rtol * scale * omega);
    }
    return o;
  }

  Eigen::VectorXd flow(const Eigen::VectorXd& z, double omega, Eigen::MatrixXd* monodromy, const Eigen::VectorXd& times,
                       Eigen::MatrixXd* states) const {
    const Eigen::Index N = n();
    require(z.size() == 2 * N && z.allFinite(), "FullModelShooting: state", z.size(), "2N = " + std::to_string(2 * N) + " finite entries");
    require(std::isfinite(omega) && omega > 0, "FullModelShooting: Omega", omega, "> 0 rad/s");
    const Eigen::Index copies = monodromy ? 1 + 2 * N : 1;
    if (copies > 1)
      require(N * copies <= options.max_dof, "ShootingOptions.max_dof", options.max_dof,
              fmt::format(">= N (1 + 2N) = {} for the dense monodromy of N = {}", N * copies, N));
    const MechanicalOde ode = copies == 1 ? base_with_load(omega) : variational_ode(copies, omega);
    Eigen::VectorXd x0 = Eigen::VectorXd::Zero(N * copies), v0 = Eigen::VectorXd::Zero(N * copies);
    x0.head(N) = z.head(N);
    v0.head(N) = z.tail(N);
    for (Eigen::Index j = 0; j < N && copies > 1; ++j) {
      x0(N * (1 + j) + j) = 1.0;                // d/dx0_j
      v0(N * (1 + N + j) + j) = omega;          // d/dv0_j, scaled by Omega
    }
    const double T = 2 * std::numbers::pi / omega;
    const Eigen::VectorXd out_times = times.size() ? times : Eigen::VectorXd(Eigen::Vector2d(0.0, T));
    const auto run = [&](const MechanicalOde& o, const Eigen::VectorXd& a, const Eigen::VectorXd& b, Eigen::Index c, double rtol,
                         const Eigen::VectorXd& at) {
      Trajectory tr = integrate(o, a, b, at, ode_options(z, omega, c, rtol));
      ++runs;
      if (!tr.summary.success)
        throw Error("FullModelShooting: integration at Omega", fmt::format("{:.9g} rad/s", omega),
                    fmt::format("a run over the period (stopped at t = {:.6g} s of {:.6g}: {})", tr.summary.reached_time, T,
                                tr.summary.message));
      return tr;
    };
    // The orbit at the options' tolerance; the variational directions (with a copy of the orbit they
    // linearise about) at the monodromy's, looser one: Newton needs the monodromy to a few digits only.
    const Trajectory tr = run(copies == 1 ? ode : base_with_load(omega), x0.head(N), v0.head(N), 1, options.relative_tolerance, out_times);
    const Eigen::VectorXd last = tr.states.col(tr.states.cols() - 1);
    Eigen::VectorXd zT(2 * N);
    zT.head(N) = last.head(N);
    zT.tail(N) = last.tail(N);
    if (monodromy) {
      const Trajectory var = run(ode, x0, v0, copies, options.monodromy_tolerance, Eigen::VectorXd(Eigen::Vector2d(0.0, T)));
      const Eigen::VectorXd end = var.states.col(var.states.cols() - 1);
      monodromy->resize(2 * N, 2 * N);
      for (Eigen::Index j = 0; j < 2 * N; ++j) {
        const double unit = j < N ? 1.0 : omega;  // the direction's initial size
        monodromy->col(j).head(N) = end.segment(N * (1 + j), N) / unit;
        monodromy->col(j).tail(N) = end.segment(N * copies + N * (1 + j), N) / unit;
      }
    }
    if (states) *states = tr.states.topRows(N);
    return zT;
  }
};

FullModelShooting::FullModelShooting(const MechanicalSystem& system, PeriodicLoad load, ShootingOptions options) {
  options.validate();
  load.validate(system.dof());
  impl_ = std::make_unique<Impl>(system, std::move(load), options);
}
FullModelShooting::FullModelShooting(const MechanicalSystem& system, PeriodicLoad load, PeriodicStiffness stiffness,
                                     ShootingOptions options)
    : FullModelShooting(system, std::move(load), options) {
  stiffness.validate(system.dof(), "FullModelShooting: periodic stiffness");
  impl_->stiffness = std::move(stiffness);
  // Without a load the rest state is a solution (the trivial orbit of parametric excitation): the displacement scale of
  // the absolute tolerances is then the structure's (a start at rest has no other).
  if (impl_->static_scale < 1e-200) impl_->static_scale = system.amplitude_scale > 0 ? system.amplitude_scale : 1e-3;
}
FullModelShooting::~FullModelShooting() = default;
FullModelShooting::FullModelShooting(FullModelShooting&&) noexcept = default;
FullModelShooting& FullModelShooting::operator=(FullModelShooting&&) noexcept = default;

long FullModelShooting::integrations() const { return impl_->runs; }

Eigen::VectorXd FullModelShooting::flow(const Eigen::VectorXd& z, double omega, Eigen::MatrixXd* monodromy) const {
  return impl_->flow(z, omega, monodromy, {}, nullptr);
}

double FullModelShooting::amplitude(const Eigen::VectorXd& z, double omega, int output_row) const {
  const Eigen::SparseMatrix<double>& H = impl_->system.outputs;
  require(output_row >= 0 && output_row < H.rows(), "FullModelShooting: output row", output_row,
          "0.." + std::to_string(H.rows() - 1));
  const double T = 2 * std::numbers::pi / omega;
  Eigen::MatrixXd states;
  (void)impl_->flow(z, omega, nullptr, Eigen::VectorXd::LinSpaced(impl_->options.samples + 1, 0.0, T), &states);
  const Eigen::RowVectorXd h = Eigen::RowVectorXd(H.row(output_row));
  return (h * states).cwiseAbs().maxCoeff();
}

double FullModelShooting::harmonic_amplitude(const Eigen::VectorXd& z, double omega, int output_row, int h) const {
  const Eigen::SparseMatrix<double>& H = impl_->system.outputs;
  require(output_row >= 0 && output_row < H.rows(), "FullModelShooting: output row", output_row,
          "0.." + std::to_string(H.rows() - 1));
  require(h >= 1, "FullModelShooting: harmonic", h, ">= 1");
  const double T = 2 * std::numbers::pi / omega;
  const int n = impl_->options.samples;
  Eigen::MatrixXd states;
  (void)impl_->flow(z, omega, nullptr, Eigen::VectorXd::LinSpaced(n + 1, 0.0, T), &states);
  const Eigen::RowVectorXd y = Eigen::RowVectorXd(H.row(output_row)) * states;
  std::complex<double> sum = 0;
  for (int k = 0; k < n; ++k) sum += y(k) * std::polar(1.0, -2 * std::numbers::pi * h * k / n);
  return 2 * std::abs(sum) / n;
}

FullModelOrbit FullModelShooting::orbit(const Eigen::VectorXd& x0, const Eigen::VectorXd& v0, double omega, int output_row) const {
  const auto t0 = Clock::now();
  const Eigen::Index N = impl_->n();
  require(x0.size() == N && v0.size() == N, "FullModelShooting: start", x0.size(), "x0 and v0 of N = " + std::to_string(N) + " entries");
  const long runs0 = integrations();
  FullModelOrbit out;
  out.omega = omega;
  Eigen::VectorXd z(2 * N);
  z << x0, v0;
  const auto defect_of = [&](const Eigen::VectorXd& a, const Eigen::VectorXd& b) {
    const double dx = (b.head(N) - a.head(N)).norm() / std::max(a.head(N).norm(), 1e-300);
    const double dv = (b.tail(N) - a.tail(N)).norm() / std::max(a.tail(N).norm(), 1e-300);
    return std::max(dx, dv);
  };
  Eigen::MatrixXd Phi;
  double previous = std::numeric_limits<double>::infinity();
  const ShootingOptions& o = impl_->options;
  out.krylov = o.solver == ShootingSolver::krylov || (o.solver == ShootingSolver::automatic && N * (1 + 2 * N) > o.max_dof);
  out.message = "Newton did not converge in " + std::to_string(impl_->options.max_iterations) + " steps";
  try {
    for (int it = 0;; ++it) {
      const Eigen::VectorXd zT = impl_->flow(z, omega, out.krylov ? nullptr : &Phi, {}, nullptr);
      out.defect = defect_of(z, zT);
      if (!out.krylov) out.floquet_multipliers = Eigen::EigenSolver<Eigen::MatrixXd>(Phi, false).eigenvalues();
      if (std::getenv("SSMKIT_SHOOTING_TRACE")) std::fprintf(stderr, "shooting: Omega %.9g, step %d, defect %.3e\n", omega, it, out.defect);
      if (out.defect <= impl_->options.defect_tolerance) {
        out.converged = true;
        out.message = fmt::format("converged in {} Newton steps, defect {:.2e}", it, out.defect);
        break;
      }
      // Below 100 x the tolerance a step that does not halve the defect has met the runs' own accuracy.
      if (out.defect <= 100 * impl_->options.defect_tolerance && out.defect > 0.5 * previous) {
        out.converged = true;
        out.message = fmt::format("converged to the integration's accuracy in {} Newton steps, defect {:.2e}", it, out.defect);
        break;
      }
      previous = out.defect;
      if (it == impl_->options.max_iterations) break;
      if (out.krylov) {
        const Impl::KrylovStepResult step = impl_->krylov_step(z, zT, omega);
        z += step.dz;
        out.krylov_iterations += step.iterations;
        out.floquet_multipliers = step.ritz_multipliers;
      } else {
        z -= (Phi - Eigen::MatrixXd::Identity(2 * N, 2 * N)).partialPivLu().solve(zT - z);
      }
      out.iterations = it + 1;
    }
    out.amplitude = amplitude(z, omega, output_row);
  } catch (const Error& e) {
    out.message = e.what();
  }
  out.x0 = z.head(N);
  out.v0 = z.tail(N);
  out.stable = out.floquet_multipliers.size() > 0 && out.floquet_multipliers.cwiseAbs().maxCoeff() < 1;
  out.integrations = integrations() - runs0;
  out.seconds = seconds_since(t0);
  return out;
}

ContinuationProblem FullModelShooting::frequency_problem(double x_scale, double v_scale) const {
  require(x_scale > 0 && v_scale > 0, "FullModelShooting::frequency_problem: scales", fmt::format("{:g}, {:g}", x_scale, v_scale), "> 0");
  const Impl* d = impl_.get();
  const Eigen::Index N = d->n();
  Eigen::VectorXd S(2 * N);
  S.head(N).setConstant(x_scale);
  S.tail(N).setConstant(v_scale);
  ContinuationProblem p;
  p.residual = [d, S](const Eigen::VectorXd& u, double omega) {
    const Eigen::VectorXd z = S.cwiseProduct(u);
    return Eigen::VectorXd((d->flow(z, omega, nullptr, {}, nullptr) - z).cwiseQuotient(S));
  };
  p.jacobian = [d, S, N](const Eigen::VectorXd& u, double omega) {
    const Eigen::VectorXd z = S.cwiseProduct(u);
    Eigen::MatrixXd Phi;
    (void)d->flow(z, omega, &Phi, {}, nullptr);
    Eigen::MatrixXd J(2 * N, 2 * N + 1);
    J.leftCols(2 * N) = S.cwiseInverse().asDiagonal() * (Phi - Eigen::MatrixXd::Identity(2 * N, 2 * N)) * S.asDiagonal();
    const double h = 1e-6 * omega;
    J.col(2 * N) = (d->flow(z, omega + h, nullptr, {}, nullptr) - d->flow(z, omega - h, nullptr, {}, nullptr)).cwiseQuotient(S) / (2 * h);
    return J;
  };
  return p;
}

}  // namespace ssmkit::ssm
