# The Python package `ssmkit` (pybind11 from Debian): build/python/ssmkit/ holds the extension
# module _ssmkit and the pure-Python files; put build/python on PYTHONPATH, or `cmake --install`
# it into the interpreter's site-packages (SSMKIT_PYTHON_INSTALL_DIR).
# Debian's interpreter first (its python3-dev, numpy, scipy, pytest), as the tool's plots do; set
# Python3_EXECUTABLE to build for another.
if(NOT DEFINED Python3_EXECUTABLE AND EXISTS /usr/bin/python3)
  set(Python3_EXECUTABLE /usr/bin/python3 CACHE FILEPATH "The Python the package is built for")
endif()
find_package(Python3 REQUIRED COMPONENTS Interpreter Development.Module)
find_package(pybind11 2.10 REQUIRED CONFIG)

set(package_dir ${PROJECT_BINARY_DIR}/python/ssmkit)
pybind11_add_module(ssmkit_python MODULE module.cpp study_run.cpp control_run.cpp)
set_target_properties(ssmkit_python PROPERTIES OUTPUT_NAME _ssmkit LIBRARY_OUTPUT_DIRECTORY ${package_dir})
target_compile_options(ssmkit_python PRIVATE $<$<CXX_COMPILER_ID:GNU,Clang>:-Wall -Wextra>)
ssmkit_sanitize(ssmkit_python)
target_link_libraries(ssmkit_python PRIVATE ssmkit_jobs)

# The pure-Python part beside the module, copied whenever a source changes (no re-configure needed).
file(GLOB python_files CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/ssmkit/*.py ${CMAKE_CURRENT_SOURCE_DIR}/ssmkit/*.pyi)
set(copied)
foreach(file IN LISTS python_files)
  get_filename_component(name ${file} NAME)
  add_custom_command(OUTPUT ${package_dir}/${name} DEPENDS ${file}
    COMMAND ${CMAKE_COMMAND} -E copy_if_different ${file} ${package_dir}/${name} VERBATIM)
  list(APPEND copied ${package_dir}/${name})
endforeach()
add_custom_target(ssmkit_python_files ALL DEPENDS ${copied})
add_dependencies(ssmkit_python ssmkit_python_files)

# Under the install prefix, where Debian's python3 looks (/usr/local/lib/python3.X/dist-packages
# for the default prefix); an absolute path (e.g. a virtual environment's site-packages) also works.
set(SSMKIT_PYTHON_INSTALL_DIR lib/python${Python3_VERSION_MAJOR}.${Python3_VERSION_MINOR}/dist-packages
    CACHE PATH "Where cmake --install puts the Python package ssmkit (relative: under the prefix)")
# The installed module finds the installed libraries relative to itself (any --prefix given to
# cmake --install), or by absolute path when the package goes outside the prefix.
if(IS_ABSOLUTE "${SSMKIT_PYTHON_INSTALL_DIR}")
  set(python_rpath "${CMAKE_INSTALL_FULL_LIBDIR}")
else()
  file(RELATIVE_PATH to_libdir "/prefix/${SSMKIT_PYTHON_INSTALL_DIR}/ssmkit" "/prefix/${CMAKE_INSTALL_LIBDIR}")
  set(python_rpath "$ORIGIN/${to_libdir}")
endif()
set_target_properties(ssmkit_python PROPERTIES INSTALL_RPATH "${python_rpath}")
install(TARGETS ssmkit_python LIBRARY DESTINATION ${SSMKIT_PYTHON_INSTALL_DIR}/ssmkit)
install(FILES ${python_files} DESTINATION ${SSMKIT_PYTHON_INSTALL_DIR}/ssmkit)
