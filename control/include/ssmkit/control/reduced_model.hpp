// What control/ needs from a controlled reduced model (docs/ARCHITECTURE.md, Control fit):
// p' = R(p, phi; D), z = W(p, phi; D), p0 = reduce(z0), with reduce() in double only. The SSM
// ROMs (ssm::MechanicalControlledModel, ssm::ControlledReducedModel), the linear modal ROM
// (LinearModalModel) and the full pendulum (FullPendulumModel, the identity as reduction) meet it.
//
// The model-generic algorithms of control/ (periodic_orbit, the tracking fits, simulate_model)
// are templates over this concept, compiled once per model type in control/src (so Ceres stays
// private): control/src/model_types.hpp lists the types.
#pragma once

#include <Eigen/Core>

#include <concepts>

namespace ssmkit::control {

template <class M>
concept ReducedModel = requires(const M& m, const double* p, double phi, const double* D, double* out,
                                const Eigen::VectorXd& v) {
  { m.dimension() } -> std::convertible_to<int>;
  { m.parameter_count() } -> std::convertible_to<int>;
  { m.omega() } -> std::convertible_to<double>;
  m.reduced_rhs(p, phi, D, out);
  m.full_state(p, phi, D, out);
  { m.reduce(v, phi, v) } -> std::convertible_to<Eigen::VectorXd>;
};

/// Length N of z = W(p, phi; D): the model's full_dimension() or state_dimension()
/// (ssm::ControlledReducedModel).
template <ReducedModel M>
  requires requires(const M& m) { m.full_dimension(); } || requires(const M& m) { m.state_dimension(); }
int full_dimension_of(const M& m) {
  if constexpr (requires { m.full_dimension(); })
    return m.full_dimension();
  else
    return m.state_dimension();
}

}  // namespace ssmkit::control
