# Runs a program in a fresh, empty working directory (so that no stale output can pass a check).
#
#   cmake -DEXE=<program> -DWORK_DIR=<dir> [-DARGS=<arg>|<arg>|...] -P run_in_clean_dir.cmake
#
# ARGS is '|'-separated: a ';' would be split by add_test() before it reaches this script.
# Fails unless the program exits with 0.
cmake_minimum_required(VERSION 3.25)

foreach(_var IN ITEMS EXE WORK_DIR)
  if(NOT DEFINED ${_var})
    message(FATAL_ERROR "run_in_clean_dir.cmake: ${_var} not set")
  endif()
endforeach()
set(_args "")
if(DEFINED ARGS AND NOT ARGS STREQUAL "")
  string(REPLACE "|" ";" _args "${ARGS}")
endif()

file(REMOVE_RECURSE "${WORK_DIR}")
file(MAKE_DIRECTORY "${WORK_DIR}")
list(JOIN _args " " _shown)
message(STATUS "running in ${WORK_DIR}: ${EXE} ${_shown}")
execute_process(COMMAND "${EXE}" ${_args} WORKING_DIRECTORY "${WORK_DIR}" RESULT_VARIABLE _rc)
if(NOT _rc EQUAL 0)
  message(FATAL_ERROR "${EXE} ${_shown} exited with ${_rc}")
endif()
