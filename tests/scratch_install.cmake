# Included by the install tests' scripts (cmake -P; downstream/run_downstream_test.cmake,
# python/install/run_install_test.cmake): run(COMMAND...) runs a command and fails the test with
# its output when it fails; the built ssmkit is installed into an empty ${WORK_DIR}/prefix.
file(REMOVE_RECURSE "${WORK_DIR}")
set(prefix "${WORK_DIR}/prefix")
function(run)
  execute_process(COMMAND ${ARGN} RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
  if(NOT rc EQUAL 0)
    message(FATAL_ERROR "command failed (${rc}): ${ARGN}\n${out}\n${err}")
  endif()
  message(STATUS "${out}")
endfunction()
run(${CMAKE_COMMAND} --install "${SSMKIT_BINARY_DIR}" --prefix "${prefix}")
