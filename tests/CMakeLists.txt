include(GoogleTest)

# One GoogleTest executable per library folder (tests/<folder>/*.cpp); every TEST is its own
# CTest entry. Tests find data through SSMKIT_SOURCE_DIR and write into their binary dir.
function(ssmkit_add_test_suite folder)
  file(GLOB sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/${folder}/*.cpp)
  if(NOT sources)
    return()
  endif()
  set(target tests_${folder})
  add_executable(${target} ${sources})
  target_compile_definitions(${target} PRIVATE
    SSMKIT_SOURCE_DIR="${PROJECT_SOURCE_DIR}" SSMKIT_TEST_OUTPUT_DIR="${CMAKE_CURRENT_BINARY_DIR}/output")
  target_link_libraries(${target} PRIVATE ${ARGN} GTest::gtest GTest::gtest_main GTest::gmock)
  ssmkit_sanitize(${target})
  gtest_discover_tests(${target} DISCOVERY_MODE PRE_TEST DISCOVERY_TIMEOUT 60
    PROPERTIES LABELS ${folder})
endfunction()

ssmkit_add_test_suite(core ssmkit::core)
ssmkit_add_test_suite(fem ssmkit::fem)
ssmkit_add_test_suite(ssm ssmkit::ssm ssmkit::fem)
ssmkit_add_test_suite(control ssmkit::control ssmkit::ssm ssmkit::fem Ceres::ceres)

# A force plugin (fem/force_plugin.h) the black-box tests load at run time.
add_library(ssmkit_test_chain_force MODULE plugins/chain_force.c)
target_include_directories(ssmkit_test_chain_force PRIVATE ${PROJECT_SOURCE_DIR}/fem/include)
target_link_libraries(ssmkit_test_chain_force PRIVATE m)
if(TARGET tests_ssm)
  add_dependencies(tests_ssm ssmkit_test_chain_force)
  target_compile_definitions(tests_ssm PRIVATE SSMKIT_TEST_FORCE_PLUGIN="$<TARGET_FILE:ssmkit_test_chain_force>")
endif()

# The fuzz corpus replayed through the readers (and, with SSMKIT_FUZZ, the libFuzzer targets).
add_subdirectory(fuzz)

# End-to-end tests of the command-line tool (tests/apps/*.sh) and the downstream package test.
if(SSMKIT_BUILD_APPS)
  file(GLOB app_tests CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/apps/*.sh)
  foreach(script IN LISTS app_tests)
    get_filename_component(name ${script} NAME_WE)
    add_test(NAME apps.${name} COMMAND bash ${script} $<TARGET_FILE:ssmkit_cli> ${CMAKE_CURRENT_BINARY_DIR}/apps-${name})
    set_tests_properties(apps.${name} PROPERTIES LABELS apps)
  endforeach()
  if(SSMKIT_SANITIZE AND TEST apps.mumps_ranks)
    # The one test whose processes mpirun launches: their Open MPI progress thread allocates in
    # components it dlcloses, and cmake/lsan.supp's entry for it matches only whole allocation
    # stacks (slow to record: the rest of the suite keeps the frame-pointer unwinder).
    # Those stacks and the sanitizers make its runs ~30x slower (about 300 s each instead of 10 s): its guard
    # against a hung mpirun (tests/apps/mumps_ranks.sh, 300 s a run) and CTest's limit grow with them.
    set_tests_properties(apps.mumps_ranks PROPERTIES TIMEOUT 3600
      ENVIRONMENT_MODIFICATION "ASAN_OPTIONS=string_append::fast_unwind_on_malloc=0;SSMKIT_TEST_HANG_SECONDS=set:1200")
  endif()
endif()

# The examples against the command-line tool: the same study, the same results.json keys and values.
if(SSMKIT_BUILD_APPS AND SSMKIT_BUILD_EXAMPLES)
  add_test(NAME examples.ssm_study
    COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/examples/ssm_study.sh $<TARGET_FILE:example_ssm_study> $<TARGET_FILE:ssmkit_cli>
            ${CMAKE_CURRENT_BINARY_DIR}/examples-ssm_study)
  set_tests_properties(examples.ssm_study PROPERTIES LABELS examples)
endif()

# The Python package (python/) with pytest from Debian: against the tool and independent references.
if(TARGET ssmkit_python)
  # One CTest entry per test file (python.test_tables, ...), so that ctest -j spreads them.
  file(GLOB python_tests CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/python/test_*.py)
  foreach(script IN LISTS python_tests)
    get_filename_component(name ${script} NAME_WE)
    add_test(NAME python.${name} COMMAND ${Python3_EXECUTABLE} -m pytest -q -p no:cacheprovider ${script})
    set_tests_properties(python.${name} PROPERTIES LABELS python TIMEOUT 600
      ENVIRONMENT "PYTHONPATH=${PROJECT_BINARY_DIR}/python;SSMKIT_CLI=$<TARGET_FILE:ssmkit_cli>;SSMKIT_SOURCE_DIR=${PROJECT_SOURCE_DIR};SSMKIT_TEST_OUTPUT_DIR=${CMAKE_CURRENT_BINARY_DIR}/output;SSMKIT_TEST_FORCE_PLUGIN=$<TARGET_FILE:ssmkit_test_chain_force>")
  endforeach()
  add_dependencies(ssmkit_python ssmkit_test_chain_force)  # the plugin the tests load
  # cmake --install into a scratch prefix: the installed package imports and runs a study.
  add_test(NAME python.install
    COMMAND ${CMAKE_COMMAND} -DSSMKIT_BINARY_DIR=${PROJECT_BINARY_DIR} -DPYTHON=${Python3_EXECUTABLE}
      -DPYTHON_INSTALL_DIR=${SSMKIT_PYTHON_INSTALL_DIR} -DWORK_DIR=${CMAKE_CURRENT_BINARY_DIR}/python-install
      -P ${CMAKE_CURRENT_SOURCE_DIR}/python/install/run_install_test.cmake)
  set_tests_properties(python.install PROPERTIES LABELS "python;install" TIMEOUT 300)
endif()

# Tests of the repository's scripts (tests/scripts/*.sh SCRIPT WORKDIR): the first-run set-up of
# ./ssmkit with stand-in package tools; they install and build nothing.
file(GLOB script_tests CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/scripts/*.sh)
foreach(script IN LISTS script_tests)
  get_filename_component(name ${script} NAME_WE)
  add_test(NAME scripts.${name} COMMAND bash ${script} ${PROJECT_SOURCE_DIR}/ssmkit ${CMAKE_CURRENT_BINARY_DIR}/scripts-${name})
  set_tests_properties(scripts.${name} PROPERTIES LABELS scripts TIMEOUT 300)
endforeach()

add_test(NAME install.downstream_find_package
  COMMAND ${CMAKE_COMMAND}
    -DSSMKIT_BINARY_DIR=${PROJECT_BINARY_DIR}
    -DDOWNSTREAM_SOURCE_DIR=${CMAKE_CURRENT_SOURCE_DIR}/downstream
    -DSSMKIT_EXAMPLES_DIR=${PROJECT_SOURCE_DIR}/examples
    -DWORK_DIR=${CMAKE_CURRENT_BINARY_DIR}/downstream-work
    -DCMAKE_BUILD_TYPE=${CMAKE_BUILD_TYPE}
    -DSSMKIT_SANITIZE=${SSMKIT_SANITIZE}
    -P ${CMAKE_CURRENT_SOURCE_DIR}/downstream/run_downstream_test.cmake)
set_tests_properties(install.downstream_find_package PROPERTIES LABELS install)
