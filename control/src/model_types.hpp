// Private: the model types the model-generic templates of control/ are compiled for.
// ssm::MechanicalControlledModel joins when its implementation (ssm::controlled_model) is linked:
// configure with -DSSMKIT_MECHANICAL_CONTROLLED_MODEL=ON (control/CMakeLists.txt, control_features.hpp) until then.
#pragma once

#include <ssmkit/control/control_features.hpp>
#include <ssmkit/control/linear_modal_model.hpp>
#include <ssmkit/control/pendulum_plant.hpp>

#include <ssmkit/ssm/controlled_rom.hpp>
#include <ssmkit/ssm/mechanical_control.hpp>

#if SSMKIT_MECHANICAL_CONTROLLED_MODEL
#define SSMKIT_CONTROL_FOR_EACH_MODEL(X)                                                                     \
  X(::ssmkit::control::FullPendulumModel) X(::ssmkit::ssm::ControlledReducedModel) X(::ssmkit::control::LinearModalModel) \
  X(::ssmkit::ssm::MechanicalControlledModel)
#else
#define SSMKIT_CONTROL_FOR_EACH_MODEL(X) \
  X(::ssmkit::control::FullPendulumModel) X(::ssmkit::ssm::ControlledReducedModel) X(::ssmkit::control::LinearModalModel)
#endif
