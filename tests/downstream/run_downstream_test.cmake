# Installs the built ssmkit into a scratch prefix, runs the installed command-line tool, then
# configures, builds and runs a small separate project that uses the four libraries only
# through find_package(ssmkit) and checks the tool's output.
include("${CMAKE_CURRENT_LIST_DIR}/../scratch_install.cmake")  # run(), ${prefix}: the installed ssmkit
# The installed tool (found through its RPATH, not the build tree) on the installed config.
set(config "${prefix}/share/ssmkit/configs/ssmtool-vonkarman-beam.yaml")
run("${prefix}/bin/ssmkit" modes "${config}" --count 2 --out "${WORK_DIR}/cli")
# A sanitized ssmkit needs the sanitizer runtime first in the user's program too, and the
# program compiled as the library is: with the sanitizer and with EIGEN_MALLOC_ALREADY_ALIGNED=1
# (cmake/SsmkitTarget.cmake: under AddressSanitizer Eigen would otherwise use its own offset
# allocation), so that a matrix allocated in the library and freed in the program is freed by the
# same scheme (seen otherwise: a bad free in SymmetricEigenResult's destructor).
set(extra)
if(SSMKIT_SANITIZE)
  set(extra "-DCMAKE_EXE_LINKER_FLAGS=-fsanitize=address,undefined"
            "-DCMAKE_CXX_FLAGS=-fsanitize=address,undefined -DEIGEN_MALLOC_ALREADY_ALIGNED=1")
endif()
run(${CMAKE_COMMAND} -S "${DOWNSTREAM_SOURCE_DIR}" -B "${WORK_DIR}/build"
    -DCMAKE_PREFIX_PATH=${prefix} -DCMAKE_BUILD_TYPE=${CMAKE_BUILD_TYPE} -DSSMKIT_EXAMPLES_DIR=${SSMKIT_EXAMPLES_DIR} ${extra})
run(${CMAKE_COMMAND} --build "${WORK_DIR}/build")
run("${WORK_DIR}/build/downstream" "${config}" "${WORK_DIR}/cli/results.json")
# The example, built against the installed package, on the installed config.
run("${WORK_DIR}/build/ssm_study" "${config}")
