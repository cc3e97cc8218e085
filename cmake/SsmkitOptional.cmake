# ssmkit_optional_dependency(<option> <found> DOC <text> MISSING <text> TARGET <name>
#                            INCLUDE_DIRS <dir>... LIBRARIES <lib>... ON <text> OFF <text>)
# An optional third-party library: the cache option <option> defaults to <found>; ON defines the
# imported interface target <name> (its include directories and libraries), and ON without the
# library found stops the configuration saying what is <MISSING> and how to turn it off. The
# ON/OFF texts are the configure log's line.
include_guard(GLOBAL)
function(ssmkit_optional_dependency option found)
  cmake_parse_arguments(PARSE_ARGV 2 arg "" "DOC;MISSING;TARGET;ON;OFF" "INCLUDE_DIRS;LIBRARIES")
  option(${option} "${arg_DOC}" ${found})
  if(NOT ${option})
    message(STATUS "ssmkit: ${arg_OFF}")
    return()
  endif()
  if(NOT found)
    message(FATAL_ERROR "${option}=ON but ${arg_MISSING}, or configure with -D${option}=OFF")
  endif()
  if(NOT TARGET ${arg_TARGET})
    add_library(${arg_TARGET} INTERFACE IMPORTED)
    set_target_properties(${arg_TARGET} PROPERTIES INTERFACE_INCLUDE_DIRECTORIES "${arg_INCLUDE_DIRS}"
      INTERFACE_LINK_LIBRARIES "${arg_LIBRARIES}")
  endif()
  message(STATUS "ssmkit: ${arg_ON}")
endfunction()
