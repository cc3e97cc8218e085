ssmkit_add_library(control)
if(NOT TARGET ssmkit_control)
  return()
endif()
target_link_libraries(ssmkit_control PUBLIC ssmkit::ssm PRIVATE Ceres::ceres fmt::fmt)
# Until ssm::controlled_model (ssm/mechanical_control.hpp) is implemented, control/ and the CLI
# compile their ssm::MechanicalControlledModel paths only with this ON; OFF, `ssmkit control`
# designs its SSM slot on the linear modal ROM and says so (issue 9). Remove when it lands.
option(SSMKIT_MECHANICAL_CONTROLLED_MODEL "ssm::controlled_model is implemented: instantiate control/ for it" OFF)
target_compile_definitions(ssmkit_control PUBLIC SSMKIT_MECHANICAL_CONTROLLED_MODEL=$<BOOL:${SSMKIT_MECHANICAL_CONTROLLED_MODEL}>)
