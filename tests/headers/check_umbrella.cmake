# cmake -DINCLUDE_DIR=<repo>/include -P check_umbrella.cmake
#
# Passes when powdem/powdem.hpp reaches every public header outside detail/ folders (but the two
# of tools/ that need toml++ or CLI11) through
# #include "powdem/..." (or <powdem/...>) lines, following included powdem headers
# transitively. Preprocessor conditionals are not evaluated: a line counts wherever it is.
# Prints POWDEM_UMBRELLA_MISSING (CTest reports the test as skipped) if there is no umbrella yet.

cmake_minimum_required(VERSION 3.25)

set(_umbrella "powdem/powdem.hpp")
if(NOT EXISTS "${INCLUDE_DIR}/${_umbrella}")
  message("POWDEM_UMBRELLA_MISSING: ${INCLUDE_DIR}/${_umbrella} does not exist yet")
  return()
endif()

set(_seen "")
set(_queue "${_umbrella}")
while(_queue)
  list(POP_FRONT _queue _header)
  if(_header IN_LIST _seen)
    continue()
  endif()
  list(APPEND _seen "${_header}")
  if(NOT EXISTS "${INCLUDE_DIR}/${_header}")
    message(SEND_ERROR "${_header} is included but does not exist")
    continue()
  endif()
  file(STRINGS "${INCLUDE_DIR}/${_header}" _lines REGEX "^[ \t]*#[ \t]*include[ \t]*[\"<]powdem/")
  foreach(_line IN LISTS _lines)
    if(_line MATCHES "[\"<](powdem/[^\">]+)[\">]")
      list(APPEND _queue "${CMAKE_MATCH_1}")
    endif()
  endforeach()
endwhile()

file(GLOB_RECURSE _public RELATIVE "${INCLUDE_DIR}" "${INCLUDE_DIR}/powdem/*.hpp")
list(SORT _public)
set(_missing "")
# The headers that need a library outside powdem's core dependencies (toml++, CLI11): a user
# includes them directly, so that powdem.hpp needs only Eigen and Boost (docs/architecture.md).
set(_optional_dependency_headers "powdem/tools/scene_file.hpp" "powdem/tools/command_line.hpp")
foreach(_header IN LISTS _public)
  if(_header MATCHES "(^|/)detail/" OR _header STREQUAL _umbrella OR _header IN_LIST _optional_dependency_headers)
    continue()
  endif()
  if(NOT _header IN_LIST _seen)
    list(APPEND _missing "${_header}")
  endif()
endforeach()

if(_missing)
  list(JOIN _missing "\n  " _text)
  message(FATAL_ERROR "${_umbrella} does not include these public headers:\n  ${_text}")
endif()
list(LENGTH _seen _n)
message(STATUS "${_umbrella} reaches all public headers (${_n} powdem headers in its closure)")
