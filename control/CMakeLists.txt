ssmkit_add_library(control)
if(NOT TARGET ssmkit_control)
  return()
endif()
target_link_libraries(ssmkit_control PUBLIC ssmkit::ssm PRIVATE Ceres::ceres fmt::fmt)
# Until ssm::controlled_model (ssm/mechanical_control.hpp) is implemented, control/ and the CLI
# compile their ssm::MechanicalControlledModel paths only with this ON; OFF, `ssmkit control`
# designs its SSM slot on the linear modal ROM and says so (issue 9). Remove when it lands.
# A generated header, not a compile definition: the command lines (and ccache) stay as they are.
option(SSMKIT_MECHANICAL_CONTROLLED_MODEL "ssm::controlled_model is implemented: instantiate control/ for it" OFF)
if(SSMKIT_MECHANICAL_CONTROLLED_MODEL)
  set(SSMKIT_MECHANICAL_CONTROLLED_MODEL_VALUE 1)
else()
  set(SSMKIT_MECHANICAL_CONTROLLED_MODEL_VALUE 0)
endif()
configure_file(${CMAKE_CURRENT_SOURCE_DIR}/control_features.hpp.in
               ${CMAKE_CURRENT_BINARY_DIR}/include/ssmkit/control/control_features.hpp @ONLY)
target_include_directories(ssmkit_control PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_BINARY_DIR}/include>)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/include/ssmkit/control/control_features.hpp DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/ssmkit/control)
