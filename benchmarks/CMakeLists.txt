ssmkit_built_libraries(ssmkit_libraries)
# Each benchmarks/<name>.cpp is one executable bench_<name>; they print JSON and are never
# timed inside tests. Run them by hand: build/benchmarks/bench_<name> [options].
file(GLOB bench_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
foreach(source IN LISTS bench_sources)
  get_filename_component(name ${source} NAME_WE)
  add_executable(bench_${name} ${source})
  target_link_libraries(bench_${name} PRIVATE ${ssmkit_libraries}
    nlohmann_json::nlohmann_json fmt::fmt)
  ssmkit_sanitize(bench_${name})
  target_compile_definitions(bench_${name} PRIVATE SSMKIT_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
endforeach()
