# Runs one README snippet and compares its standard output with the expected text, exactly.
#
#   cmake -DEXE=<program> -DEXPECTED=<file> -DWHERE=<README location> -P compare_output.cmake
cmake_minimum_required(VERSION 3.25)

foreach(_var IN ITEMS EXE EXPECTED WHERE)
  if(NOT DEFINED ${_var})
    message(FATAL_ERROR "compare_output.cmake: ${_var} not set")
  endif()
endforeach()

execute_process(COMMAND "${EXE}" RESULT_VARIABLE _rc OUTPUT_VARIABLE _actual ERROR_VARIABLE _stderr)
if(NOT _rc EQUAL 0)
  message(NOTICE "stdout:\n${_actual}\nstderr:\n${_stderr}")
  message(FATAL_ERROR "${WHERE}: the snippet exited with ${_rc}")
endif()
file(READ "${EXPECTED}" _expected)
if(NOT _actual STREQUAL _expected)
  # NOTICE prints verbatim (FATAL_ERROR would re-flow the columns of the output).
  message(NOTICE "--- the README shows:\n${_expected}--- the snippet printed:\n${_actual}---")
  message(FATAL_ERROR "${WHERE}: the snippet's output differs from the README (above). If the change "
                      "is intended, paste what the snippet printed into the README's ```text block.")
endif()
string(REGEX MATCHALL "\n" _lines "${_actual}")
list(LENGTH _lines _n)
message(STATUS "${WHERE}: the snippet printed the ${_n} line(s) the README shows")
