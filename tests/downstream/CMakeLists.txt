# A user's project: it knows ssmkit only through the installed package, and links all four
# libraries.
cmake_minimum_required(VERSION 3.25)
project(ssmkit_downstream LANGUAGES CXX)
find_package(ssmkit REQUIRED)
add_executable(downstream main.cpp)
target_link_libraries(downstream PRIVATE ssmkit::core ssmkit::fem ssmkit::ssm ssmkit::control)
