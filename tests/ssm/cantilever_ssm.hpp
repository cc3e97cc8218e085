// The fixture of the tests of a cantilever's O(eps) parts (forced_expansion, forced_dynamics_nonautonomous,
// parametric_dynamics, mechanical_control): a model (tests/cantilever.hpp), its 8 slowest modes, the
// builder of its first mode's 2-D SSM (order 5, one thread, options tuned by the test) and that SSM.
// The builder refers to the model and the spectrum: the fixture stays where it was made.
#pragma once

#include "../cantilever.hpp"

#include <ssmkit/ssm/mechanical_spectrum.hpp>
#include <ssmkit/ssm/mechanical_ssm.hpp>
#include <ssmkit/ssm/mechanical_ssm_builder.hpp>

#include <functional>
#include <utility>

namespace ssmkit::ssm::test {

inline MechanicalSsmOptions first_mode_options(const std::function<void(MechanicalSsmOptions&)>& tune) {
  MechanicalSsmOptions o;
  o.order = 5;
  o.threads = 1;
  if (tune) tune(o);
  return o;
}

inline MechanicalSpectrum slowest_modes(const fem::FemModel& model) {
  MechanicalSpectrumOptions o;
  o.count = 8;
  return mechanical_spectrum(model.system, o);
}

struct CantileverSsm {
  explicit CantileverSsm(fem::FemModel m, const std::function<void(MechanicalSsmOptions&)>& tune = {})
      : model(std::move(m)), spectrum(slowest_modes(model)), builder(model.system, spectrum, {0, 1}, first_mode_options(tune)) {}
  CantileverSsm(const CantileverSsm&) = delete;
  CantileverSsm& operator=(const CantileverSsm&) = delete;

  fem::FemModel model;
  MechanicalSpectrum spectrum;
  MechanicalSsmBuilder builder;
  MechanicalSsm ssm = builder.compute();
};

}  // namespace ssmkit::ssm::test
