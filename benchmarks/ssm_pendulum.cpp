// Pendulum SSM: build time of the time-periodic SSM and the real ROM per (Taylor order, eps
// order), number of coefficients, ROM evaluation cost and invariance residual at a paper-scale
// control. Prints JSON. Run: build/benchmarks/bench_ssm_pendulum
#include <ssmkit/core/timing.hpp>
#include <ssmkit/ssm/controlled_rom.hpp>
#include <ssmkit/ssm/pendulum.hpp>

#include <nlohmann/json.hpp>

#include <chrono>
#include <cstdio>

int main() {
  using namespace ssmkit::ssm;
  using ssmkit::Clock;
  using ssmkit::seconds_since;
  const auto system = pendulum_system({}, 15);
  const Spectrum sp = dense_spectrum(system);
  const MasterSubspace master = select_master(sp);
  const auto law = PeriodicFeedbackLaw::paper_pendulum();
  Eigen::VectorXd D(6);
  D << 5.0, 115.0, -1.4, -4.0, 3.0, -2.0;
  nlohmann::json out;
  out["eigenvalues"] = {sp.eigenvalues(0).real(), sp.eigenvalues(1).real()};
  out["spectral_quotient"] = master.spectral_quotient;
  for (int order : {5, 9, 11, 15})
    for (int M : {1, 2, 3, 4}) {
      const auto t0 = Clock::now();
      const auto ssm = periodic_ssm(system, sp, master, law, {.order = order, .eps_order = M});
      const ControlledReducedModel rom(ssm, system);
      const double build = seconds_since(t0);
      const int calls = 20000;
      double sink = 0, dp = 0;
      const auto t1 = Clock::now();
      for (int k = 0; k < calls; ++k) {
        const double p = 0.5 + 1e-6 * k;
        rom.reduced_rhs(&p, 0.3 * k, D.data(), &dp);
        sink += dp;
      }
      const double us = std::chrono::duration<double, std::micro>(Clock::now() - t1).count() / calls;
      double residual = 0;
      for (double phi : {0.0, 1.0, 2.0, 3.0, 4.0, 5.0})
        residual = std::max(residual, ssm.invariance_residual(system, Eigen::VectorXcd::Constant(1, 0.5), phi, D).norm());
      out["runs"].push_back({{"order", order}, {"eps_order", M}, {"monomials", ssm.monomial_count()},
                             {"coefficients", ssm.summary().coefficients}, {"factorizations", ssm.summary().factorizations},
                             {"build_seconds", build}, {"reduced_rhs_us", us}, {"residual_at_p0.5", residual},
                             {"checksum", sink}});
    }
  std::printf("%s\n", out.dump(2).c_str());
}
