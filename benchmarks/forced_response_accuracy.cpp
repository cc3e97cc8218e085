// The forced response of a 2-D normal-form SSM against converged full-model periodic orbits (shooting):
// per SSM order and per order K of the non-autonomous part in p (0 and order - 1), the ROM's upper fold
// (continuation of ForcedDynamics, folds located) and its amplitude at points on both sides of the peak,
// against the full model's orbits (Newton on x(T) - x(0), monodromy from the variational equations,
// periodicity defect reported) and the full model's fold (its Floquet multiplier's approach to +1 on the
// upper branch, (1 - mu)^2 ~ Omega_fold - Omega extrapolated to 0). Prints JSON.
// Run: build/benchmarks/bench_forced_response_accuracy [config (default data/configs/ssmtool-vonkarman-beam.yaml)]
//        [eps (default 5e-4)] [orders (default 3,5,7)] [--range LO,HI] [--points W1,W2,...] [--fold 0|1]
//   --range   the ROMs' Omega range, times w_1 (default 0.97,1.03)
//   --nodes   the Chebyshev nodes on it where the O(eps) part is solved (default 9)
//   --points  the comparison points, times w_1; "fold-D" is the top ROM's upper fold minus D w_1 (default
//             0.985,0.995,fold-0.002,1.02); below the top ROM's fold the upper branch, above it the lower
//   --fold    1 (default): also the full model's upper fold (dense monodromies: small models only); 0: skip it
//   --full    1 (default): the full model's orbits at the points; 0: the ROMs alone (interpolated against solved at Omega)
//   --defect  the shooting's periodicity-defect tolerance (default: ShootingOptions' 1e-9)
//   --fold-orbits  the fold search's orbits at most (default 16)
#include <ssmkit/fem/model_config.hpp>
#include <ssmkit/fem/model.hpp>
#include <ssmkit/ssm/forced_dynamics.hpp>
#include <ssmkit/ssm/shooting.hpp>
#include <ssmkit/ssm/study.hpp>

#include <ssmkit/core/timing.hpp>

#include <nlohmann/json.hpp>

#include <Eigen/LU>

#include <algorithm>
#include <cmath>
#include <complex>
#include <cstdio>
#include <ctime>
#include <iostream>
#include <limits>
#include <sstream>
#include <string>

using namespace ssmkit;
using namespace ssmkit::ssm;

namespace {

/// Newton on the rotated field at fixed Omega from x.
Eigen::VectorXd fixed_point(const RotatingDynamics& f, Eigen::VectorXd x, double omega, double eps) {
  for (int it = 0; it < 60; ++it) {
    const Eigen::VectorXd r = f.vector_field(x, omega, eps);
    if (r.norm() < 1e-14 * (1 + x.norm()) * omega) break;
    x -= f.jacobian(x, omega, eps).partialPivLu().solve(r);
  }
  return x;
}

struct RomCurve {
  ContinuationBranch branch;
  double fold = 0;  // the largest-Omega fold
  double seconds = 0;
};

RomCurve rom_curve(const ForcedDynamics& fd, double eps, double lo, double hi) {
  const auto t0 = Clock::now();
  // Scaled: u = x / U, F / (Omega_ref U).
  const RotatingDynamics& f = fd.dynamics();
  const double U = fd.statistics().response_scale, W = fd.omega_reference();
  ContinuationProblem p;
  p.residual = [&f, eps, U, W](const Eigen::VectorXd& u, double mu) { return Eigen::VectorXd(f.vector_field(U * u, mu, eps) / (W * U)); };
  p.jacobian = [&f, eps, U, W](const Eigen::VectorXd& u, double mu) {
    Eigen::MatrixXd J(u.size(), u.size() + 1);
    J.leftCols(u.size()) = f.jacobian(U * u, mu, eps) / W;
    J.col(u.size()) = f.d_omega(U * u, mu, eps) / (W * U);
    return J;
  };
  ContinuationOptions o;
  o.mu_min = lo;
  o.mu_max = hi;
  o.parameter_weight = 1.0 / (5e-3 * W);  // the range (0.06 W) is ~12 units of arclength, the peak ~1
  o.max_step = 0.05;
  o.max_points = 4000;
  o.initial_step = 1e-3;
  o.direction = ContinuationDirection::forward;
  o.event_tolerance = 1e-12;
  const Eigen::VectorXd x0 = fixed_point(f, Eigen::VectorXd::Zero(2), lo, eps);
  RomCurve c;
  c.branch = continue_branch(p, x0 / U, lo, o);
  for (auto& pt : c.branch.points) pt.u *= U;
  for (auto& b : c.branch.bifurcations) {
    b.u *= U;
    if (b.type == BifurcationType::fold) c.fold = std::max(c.fold, b.mu);
  }
  c.seconds = seconds_since(t0);
  std::fprintf(stderr, "ROM order %d K %d: %zu points, Omega %.6f..%.6f, %zu bifurcations, fold %.9f: %s\n", fd.order(),
               fd.nonautonomous_order(), c.branch.points.size(), c.branch.points.empty() ? 0.0 : c.branch.points.front().mu,
               c.branch.points.empty() ? 0.0 : c.branch.points.back().mu, c.branch.bifurcations.size(), c.fold,
               c.branch.summary.message.c_str());
  return c;
}

/// The ROM's fixed point at Omega on the branch: the largest-amplitude stable one (the upper branch below the
/// fold), by Newton from every branch point bracketing Omega.
bool rom_point(const ForcedDynamics& fd, const RomCurve& c, double omega, double eps, bool upper, Eigen::VectorXd& x) {
  double best = upper ? -1 : 1e300;
  bool found = false;
  const auto& pts = c.branch.points;
  for (std::size_t k = 0; k + 1 < pts.size(); ++k) {
    if ((pts[k].mu - omega) * (pts[k + 1].mu - omega) > 0) continue;
    const Eigen::VectorXd y = fixed_point(fd.dynamics(), pts[k].u, omega, eps);
    if (fd.dynamics().vector_field(y, omega, eps).norm() > 1e-10 * omega * y.norm()) continue;
    const double a = y.norm();
    if (upper ? a > best : a < best) best = a, x = y, found = true;
  }
  return found;
}

}  // namespace

int main(int argc, char** argv) {
  const std::string path = argc > 1 ? argv[1] : std::string(SSMKIT_SOURCE_DIR) + "/data/configs/ssmtool-vonkarman-beam.yaml";
  const fem::FemModel model = fem::build_model(fem::load_model_config(path));
  const MechanicalSystem& sys = model.system;
  double eps = 5e-4;
  if (argc > 2) eps = std::atof(argv[2]);
  std::vector<int> orders = {3, 5, 7};
  if (argc > 3) {
    orders.clear();
    std::stringstream s(argv[3]);
    for (std::string t; std::getline(s, t, ',');) orders.push_back(std::stoi(t));
  }
  double range_lo = 0.97, range_hi = 1.03;
  std::string point_list = "0.985,0.995,fold-0.002,1.02";
  bool full_fold = true, full_orbits = true;
  int nodes = 9;
  double defect_tolerance = ShootingOptions{}.defect_tolerance;
  int fold_orbits = 16;
  for (int a = 4; a + 1 < argc; a += 2) {
    const std::string key = argv[a], value = argv[a + 1];
    if (key == "--range") {
      std::sscanf(value.c_str(), "%lf,%lf", &range_lo, &range_hi);
    } else if (key == "--nodes") {
      nodes = std::stoi(value);
    } else if (key == "--points") {
      point_list = value;
    } else if (key == "--fold") {
      full_fold = value != "0";
    } else if (key == "--full") {
      full_orbits = value != "0";
    } else if (key == "--defect") {
      defect_tolerance = std::stod(value);
    } else if (key == "--fold-orbits") {
      fold_orbits = std::stoi(value);
    } else {
      std::fprintf(stderr, "unknown option %s (--range, --nodes, --points, --fold, --full, --defect, --fold-orbits)\n", key.c_str());
      return 2;
    }
  }
  const int P = *std::max_element(orders.begin(), orders.end());
  nlohmann::json out;
  out["config"] = path;
  out["eps"] = eps;
  out["dof"] = sys.dof();

  SpectrumForOrderOptions so;
  so.order = P;
  const StudySpectrum spectrum = spectrum_for_order(sys, so);
  MechanicalSsmOptions mo;
  mo.order = P;
  mo.threads = 1;
  const auto t_ssm = Clock::now();
  const SsmStudy study = study_ssm(sys, spectrum, mo);
  out["autonomous_ssm_seconds"] = seconds_since(t_ssm);
  const double w1 = std::abs(spectrum.spectrum.eigenvalues(spectrum.master[0]).imag());
  out["omega_1"] = w1;
  const PeriodicLoad load = PeriodicLoad::cosine(sys.actuators.col(0), eps);
  const double lo = range_lo * w1, hi = range_hi * w1;

  // The ROMs: every order, K = 0 and K = order - 1.
  struct Rom {
    int order, K;
    ForcedDynamics fd;
    RomCurve curve;
  };
  std::vector<Rom> roms;
  for (int order : orders)
    for (int K : {0, order - 1}) {
      ForcedDynamicsOptions fo;
      fo.omega_low = lo;
      fo.omega_high = hi;
      fo.nodes = nodes;
      fo.order = order;
      fo.nonautonomous_order = K;
      fo.omega_reference = w1;
      ForcedDynamics fd = forced_dynamics(study.ssm, *study.builder, load, fo);
      RomCurve c = rom_curve(fd, eps, lo, hi);
      roms.push_back({order, K, std::move(fd), std::move(c)});
    }
  // The top ROM's fold places the comparison points: two below the resonance, one on the upper branch near
  // the peak, one above the fold (single-valued on both sides except the upper-branch point).
  const Rom& top = roms.back();
  const double fold_rom = top.curve.fold;
  std::vector<std::pair<double, bool>> points;
  {
    std::stringstream s(point_list);
    for (std::string t; std::getline(s, t, ',');) {
      const double omega = t.rfind("fold-", 0) == 0 ? fold_rom - std::stod(t.substr(5)) * w1 : std::stod(t) * w1;
      points.emplace_back(omega, fold_rom <= 0 || omega < fold_rom);
    }
  }

  // The full model at those points, from the top ROM's orbit.
  ShootingOptions sh;
  // The comparison needs the orbit's amplitude to ~1e-6 relative; its error is about defect / |1 - mu| (mu the
  // multiplier nearest 1, |1 - mu| ~ 1e-2 on the plate's upper branch 0.003 w_1 below its fold), so a defect of
  // 1e-8 is enough there, and it saves the second Newton step (a whole GMRES solve) that 1e-9 costs when the
  // first step lands at 2e-9.
  sh.defect_tolerance = defect_tolerance;
  out["defect_tolerance"] = defect_tolerance;
  const FullModelShooting shooting(sys, load, sh);
  nlohmann::json full = nlohmann::json::array();
  std::vector<double> full_amplitude;
  std::vector<FullModelOrbit> orbits;
  for (const auto& [omega, upper] : points) {
    Eigen::VectorXd x;
    if (!full_orbits || !rom_point(top.fd, top.curve, omega, eps, upper, x)) {
      std::fprintf(stderr, "no ROM point at Omega = %g\n", omega);
      full_amplitude.push_back(NAN);
      continue;
    }
    Eigen::VectorXd x0, v0;
    top.fd.full_state(*study.builder, x, omega, x0, v0);
    // The process's CPU time alongside the orbit's wall time: on a shared machine the two differ by the load.
    const std::clock_t cpu0 = std::clock();
    const FullModelOrbit o = shooting.orbit(x0, v0, omega, 0);
    const double cpu = static_cast<double>(std::clock() - cpu0) / CLOCKS_PER_SEC;
    std::fprintf(stderr, "full model at %.6f: %s, amplitude %.9g, %d GMRES iterations, %.1f s wall, %.1f s CPU\n", omega,
                 o.message.c_str(), o.amplitude, o.krylov_iterations, o.seconds, cpu);
    full.push_back({{"omega", omega}, {"amplitude", o.amplitude}, {"defect", o.defect}, {"newton_steps", o.iterations},
                    {"krylov", o.krylov}, {"gmres_iterations", o.krylov_iterations}, {"converged", o.converged},
                    {"stable", o.stable}, {"seconds", o.seconds}, {"cpu_seconds", cpu}, {"runs", o.integrations}});
    full_amplitude.push_back(o.amplitude);
    orbits.push_back(o);
  }
  out["full_model_points"] = full;

  // The full model's upper fold: march up the upper branch from the point near the peak towards the ROM's
  // fold; near a fold 1 - mu ~ sqrt(Omega_f - Omega) for the real multiplier mu nearest +1, so (1 - mu)^2 is
  // linear in Omega there: a quadratic fit through the last points, extrapolated to 0.
  nlohmann::json fold_json;
  {
    std::vector<double> om, g;
    // From the converged upper-branch orbit nearest below the top ROM's fold.
    FullModelOrbit o;
    for (const FullModelOrbit& q : orbits)
      if (q.converged && q.omega < fold_rom && q.omega > o.omega) o = q;
    // d = (1 - mu_1)(1 - mu_2) over the two multipliers nearest +1 (a complex pair away from the fold, two
    // real ones near it, one of them reaching 1 there): real, and d^2 ~ Omega_f - Omega near the fold.
    const auto gap = [](const FullModelOrbit& orbit) {
      std::vector<std::complex<double>> m(orbit.floquet_multipliers.data(), orbit.floquet_multipliers.data() + orbit.floquet_multipliers.size());
      if (m.size() < 2) return std::numeric_limits<double>::quiet_NaN();  // a start already periodic: no Newton step, no Ritz values
      std::sort(m.begin(), m.end(), [](auto a, auto b) { return std::abs(1.0 - a) < std::abs(1.0 - b); });
      return ((1.0 - m[0]) * (1.0 - m[1])).real();
    };
    double omega = o.omega, step = 0.5 * (fold_rom - omega);
    if (full_fold && o.converged) om.push_back(omega), g.push_back(std::pow(gap(o), 2));
    for (int k = 0; k < fold_orbits && full_fold && o.converged && step > 1e-8 * w1; ++k) {
      std::fprintf(stderr, "fold search: Omega %.9f gap %.6e amplitude %.9g\n", omega, std::sqrt(g.back()), o.amplitude);
      double target = omega + step;
      const std::size_t n = om.size();
      if (n >= 2) {
        const double slope = (g[n - 1] - g[n - 2]) / (om[n - 1] - om[n - 2]);
        if (slope < 0) target = omega + std::min(step, 0.7 * (om[n - 1] - g[n - 1] / slope - omega));
      }
      // The start: the previous orbit (at another Omega) or the top ROM's orbit at the target, whichever is
      // nearer periodic there (one run each): below the ROM's fold the ROM's orbit is a few 1e-6 from periodic
      // (one Newton step), the previous orbit ~1e-3 (two or three, each a GMRES solve).
      Eigen::VectorXd sx0 = o.x0, sv0 = o.v0;
      {
        const auto defect = [&](const Eigen::VectorXd& x, const Eigen::VectorXd& v) {
          Eigen::VectorXd z(x.size() + v.size());
          z << x, v;
          const Eigen::VectorXd zT = shooting.flow(z, target);
          return std::max((zT.head(x.size()) - x).norm() / x.norm(), (zT.tail(v.size()) - v).norm() / v.norm());
        };
        Eigen::VectorXd xr, rx0, rv0;
        if (rom_point(top.fd, top.curve, target, eps, true, xr)) {
          top.fd.full_state(*study.builder, xr, target, rx0, rv0);
          const double d_prev = defect(sx0, sv0), d_rom = defect(rx0, rv0);
          std::fprintf(stderr, "fold search: start defects at %.9f: previous orbit %.3e, ROM %.3e\n", target, d_prev, d_rom);
          if (d_rom < d_prev) sx0 = rx0, sv0 = rv0;
        }
      }
      const FullModelOrbit q = shooting.orbit(sx0, sv0, target, 0);
      std::fprintf(stderr, "fold search: orbit at %.9f: %s, amplitude %.9g, %d GMRES iterations, %.1f s\n", target,
                   q.message.c_str(), q.amplitude, q.krylov_iterations, q.seconds);
      if (!q.converged || q.amplitude < 0.9 * o.amplitude) {  // fell off the branch: a shorter step
        step = 0.3 * (target - omega);
        continue;
      }
      step = target - omega;
      o = q;
      omega = target;
      fold_json["search"].push_back({{"omega", omega}, {"gap", gap(o)}, {"amplitude", o.amplitude}, {"defect", o.defect},
                                     {"newton_steps", o.iterations}, {"gmres_iterations", o.krylov_iterations}, {"seconds", o.seconds}});
      if (std::isnan(gap(o))) continue;
      om.push_back(omega);
      g.push_back(std::pow(gap(o), 2));
      if (std::sqrt(g.back()) < 2e-5) break;  // within ~1e-6 rad/s of the fold: the fit extrapolates the rest
    }
    // Quadratic fit of g(Omega) through the last three points, its root next to them.
    double fold_full = NAN;
    const std::size_t n = om.size();
    if (n >= 3) {
      Eigen::Matrix3d A;
      Eigen::Vector3d b;
      for (int i = 0; i < 3; ++i) {
        const double x = om[n - 3 + i] - om[n - 1];
        A.row(i) << 1, x, x * x;
        b(i) = g[n - 3 + i];
      }
      const Eigen::Vector3d c = A.partialPivLu().solve(b);
      const double disc = c(1) * c(1) - 4 * c(2) * c(0);
      const double r1 = (-c(1) + std::sqrt(std::max(0.0, disc))) / (2 * c(2)), r2 = (-c(1) - std::sqrt(std::max(0.0, disc))) / (2 * c(2));
      const double r = std::abs(c(2)) < 1e-300 ? -c(0) / c(1) : (std::abs(r1) < std::abs(r2) ? r1 : r2);
      fold_full = om[n - 1] + r;
      fold_json["last_omega"] = om[n - 1];
      fold_json["last_gap"] = std::sqrt(g[n - 1]);
    }
    fold_json["omega"] = fold_full;
    fold_json["points"] = n;
    out["full_model_fold"] = fold_json;
    // The ROMs against it.
    nlohmann::json table = nlohmann::json::array();
    for (const Rom& r : roms) {
      nlohmann::json row;
      row["order"] = r.order;
      row["nonautonomous_order"] = r.K;
      row["fold"] = r.curve.fold;
      row["fold_relative_error"] = std::abs(r.curve.fold - fold_full) / fold_full;
      row["fold_error_rad_s"] = r.curve.fold - fold_full;
      row["continuation_seconds"] = r.curve.seconds;
      row["nonautonomous_seconds"] = r.fd.statistics().seconds;
      row["nonautonomous_seconds_per_node"] = r.fd.statistics().seconds_per_node;
      row["nonautonomous_factorizations"] = r.fd.statistics().factorizations;
      row["interpolation_forcing_tail"] = r.fd.statistics().forcing_tail;
      row["interpolation_output_tail"] = r.fd.statistics().output_tail;
      nlohmann::json errs = nlohmann::json::array();
      for (std::size_t k = 0; k < points.size(); ++k) {
        Eigen::VectorXd x;
        if (!rom_point(r.fd, r.curve, points[k].first, eps, points[k].second, x)) {
          errs.push_back(nullptr);
          continue;
        }
        const double omega = points[k].first, a = r.fd.amplitudes(x, omega)(0);
        // The same ROM with its O(eps) part solved at Omega itself (3 nodes on Omega (1 +- 1e-7)): the interpolation's
        // share of the error is a - exact.
        ForcedDynamicsOptions fo;
        fo.omega_low = omega * (1 - 1e-7);
        fo.omega_high = omega * (1 + 1e-7);
        fo.nodes = 3;
        fo.order = r.order;
        fo.nonautonomous_order = r.K;
        fo.omega_reference = w1;
        const ForcedDynamics at = forced_dynamics(study.ssm, *study.builder, load, fo);
        const Eigen::VectorXd xe = fixed_point(at.dynamics(), x, omega, eps);
        const double exact = at.amplitudes(xe, omega)(0);
        nlohmann::json e = {{"omega", omega}, {"amplitude", a}, {"amplitude_solved_at_omega", exact},
                            {"interpolation_relative_error", std::abs(a - exact) / exact}};
        if (!std::isnan(full_amplitude[k])) {
          e["relative_error"] = std::abs(a - full_amplitude[k]) / full_amplitude[k];
          e["error"] = a - full_amplitude[k];
          e["relative_error_solved_at_omega"] = std::abs(exact - full_amplitude[k]) / full_amplitude[k];
        }
        errs.push_back(e);
      }
      row["amplitudes"] = errs;
      table.push_back(row);
    }
    out["roms"] = table;
  }
  std::cout << out.dump(2) << std::endl;
  return 0;
}
