# A user's project: it knows ssmkit only through the installed package, and links all four
# libraries.
cmake_minimum_required(VERSION 3.25)
project(ssmkit_downstream LANGUAGES CXX)
find_package(ssmkit REQUIRED)
add_executable(downstream main.cpp)
target_link_libraries(downstream PRIVATE ssmkit::core ssmkit::fem ssmkit::ssm ssmkit::control)
# The library's example program (examples/ssm_study.cpp), built the way a user builds it.
if(SSMKIT_EXAMPLES_DIR)
  add_executable(ssm_study ${SSMKIT_EXAMPLES_DIR}/ssm_study.cpp)
  target_compile_features(ssm_study PRIVATE cxx_std_20)
  target_link_libraries(ssm_study PRIVATE ssmkit::fem ssmkit::ssm)
endif()
