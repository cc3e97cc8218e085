# `cmake --install` into a scratch prefix gives an importable Python package: the installed
# check (installed_check.py) runs with PYTHONPATH on the prefix's package folder only, and
# asserts that the package and the ssmkit libraries it loads are the installed ones.
include("${CMAKE_CURRENT_LIST_DIR}/../../scratch_install.cmake")  # run(), ${prefix}: the installed ssmkit
if(IS_ABSOLUTE "${PYTHON_INSTALL_DIR}")
  message(FATAL_ERROR "SSMKIT_PYTHON_INSTALL_DIR = ${PYTHON_INSTALL_DIR} is absolute: the package would not go under the scratch prefix")
endif()
set(ENV{PYTHONPATH} "${prefix}/${PYTHON_INSTALL_DIR}")
set(ENV{SSMKIT_INSTALL_PREFIX} "${prefix}")
run("${PYTHON}" "${CMAKE_CURRENT_LIST_DIR}/installed_check.py" "${prefix}/share/ssmkit/configs/ssmtool-vonkarman-beam.yaml"
    "${WORK_DIR}/out")
