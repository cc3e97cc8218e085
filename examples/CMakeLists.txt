# Examples: small user programs of the library, each a smoke test registered with CTest
# (tests/CMakeLists.txt runs them and compares them with the command-line tool).
add_executable(example_ssm_study ssm_study.cpp)
target_link_libraries(example_ssm_study PRIVATE ssmkit::fem ssmkit::ssm)
ssmkit_sanitize(example_ssm_study)
