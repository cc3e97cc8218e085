// Private: the model types the model-generic templates of control/ are compiled for.
#pragma once

#include <ssmkit/control/linear_modal_model.hpp>
#include <ssmkit/control/pendulum_plant.hpp>

#include <ssmkit/ssm/controlled_rom.hpp>
#include <ssmkit/ssm/mechanical_control.hpp>

#define SSMKIT_CONTROL_FOR_EACH_MODEL(X)                                                                                  \
  X(::ssmkit::control::FullPendulumModel) X(::ssmkit::ssm::ControlledReducedModel) X(::ssmkit::control::LinearModalModel) \
  X(::ssmkit::ssm::MechanicalControlledModel)
