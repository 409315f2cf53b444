# Runs one libFuzzer target for CTest (fuzz/CMakeLists.txt).
#
#   cmake -DMODE=fuzz|replay|restore -DFUZZER=<exe> -DSEEDS=<dir> -DREGRESSIONS=<dir> -DWORK_DIR=<dir>
#         [-DDICT=<file>] -DTIMEOUT=<s> -DRSS_LIMIT_MB=<MB> [-DSECONDS=<s>] -P run_fuzzer.cmake
#
# MODE=fuzz:   copies SEEDS into a fresh WORK_DIR/corpus (new inputs are written there, never into
#              the repository) and fuzzes for SECONDS; artifacts (crash-*, leak-*, timeout-*,
#              oom-*) go to WORK_DIR/artifacts/ and are kept across runs.
# MODE=replay: runs every file of SEEDS and REGRESSIONS once, one process each (libFuzzer given
#              a file, not a folder, executes it and writes nothing), and names every one that fails.
# MODE=restore (fuzz_checkpoint): runs every whole checkpoint of SEEDS (*.ckpt) once with
#              POWDEM_FUZZ_VERBOSE=1 and fails unless each is restored as given: a seed the target
#              refuses starts the fuzzer at a refusal, so the target no longer does what the tool does.
# Each fails on a non-zero exit of the fuzzer.
cmake_minimum_required(VERSION 3.25)

foreach(_var IN ITEMS MODE FUZZER SEEDS WORK_DIR TIMEOUT RSS_LIMIT_MB)
  if(NOT DEFINED ${_var} OR "${${_var}}" STREQUAL "")
    message(FATAL_ERROR "run_fuzzer.cmake: ${_var} not set")
  endif()
endforeach()

set(_limits -timeout=${TIMEOUT} -rss_limit_mb=${RSS_LIMIT_MB})
set(_dict "")
if(DEFINED DICT AND NOT DICT STREQUAL "")
  set(_dict -dict=${DICT})
endif()
get_filename_component(_name "${FUZZER}" NAME)

if(MODE STREQUAL "fuzz")
  if(NOT DEFINED SECONDS)
    message(FATAL_ERROR "run_fuzzer.cmake: SECONDS not set")
  endif()
  set(_corpus "${WORK_DIR}/corpus")
  set(_artifacts "${WORK_DIR}/artifacts/")
  file(REMOVE_RECURSE "${_corpus}")  # artifacts of earlier runs are kept: a finding may not recur
  file(MAKE_DIRECTORY "${_corpus}" "${_artifacts}")
  file(GLOB _before "${_artifacts}*")
  file(GLOB _seeds LIST_DIRECTORIES false "${SEEDS}/*")
  file(COPY ${_seeds} DESTINATION "${_corpus}")
  set(_command "${FUZZER}" -max_total_time=${SECONDS} ${_limits} ${_dict} -print_final_stats=1
                           -artifact_prefix=${_artifacts} "${_corpus}")
  list(JOIN _command " " _shown)
  message(STATUS "${_shown}")
  execute_process(COMMAND ${_command} WORKING_DIRECTORY "${WORK_DIR}" RESULT_VARIABLE _rc)
  file(GLOB _found "${_artifacts}*")
  if(_before)
    list(REMOVE_ITEM _found ${_before})
  endif()
  file(GLOB _grown LIST_DIRECTORIES false "${_corpus}/*")
  list(LENGTH _grown _grown_count)
  message(STATUS "${_name}: exit ${_rc}, corpus ${_grown_count} files in ${_corpus}")
  if(NOT _rc EQUAL 0)
    list(JOIN _found "\n  " _found_text)
    message(FATAL_ERROR "${_name} found a problem (exit ${_rc}); reproducer(s):\n  ${_found_text}\n"
                        "Rerun one with: ${FUZZER} <file>; minimise with: ${FUZZER} -minimize_crash=1 -runs=100000 <file>")
  endif()
elseif(MODE STREQUAL "replay")
  file(GLOB _inputs LIST_DIRECTORIES false "${SEEDS}/*" "${REGRESSIONS}/*")
  list(LENGTH _inputs _count)
  if(_count EQUAL 0)
    message(FATAL_ERROR "run_fuzzer.cmake: no input in ${SEEDS} or ${REGRESSIONS}")
  endif()
  file(MAKE_DIRECTORY "${WORK_DIR}")
  message(STATUS "${_name}: replaying ${_count} inputs")
  # One process per input, so that every failing input is named, not only the first.
  set(_failed "")
  foreach(_input IN LISTS _inputs)
    execute_process(COMMAND "${FUZZER}" ${_limits} "${_input}" WORKING_DIRECTORY "${WORK_DIR}" RESULT_VARIABLE _rc)
    if(NOT _rc EQUAL 0)
      list(APPEND _failed "${_input} (exit ${_rc})")
    endif()
  endforeach()
  list(LENGTH _failed _failed_count)
  if(_failed_count GREATER 0)
    list(JOIN _failed "\n  " _failed_text)
    message(FATAL_ERROR "${_name}: ${_failed_count} of ${_count} inputs fail:\n  ${_failed_text}")
  endif()
elseif(MODE STREQUAL "restore")
  file(GLOB _inputs LIST_DIRECTORIES false "${SEEDS}/*.ckpt")
  list(LENGTH _inputs _count)
  if(_count EQUAL 0)
    message(FATAL_ERROR "run_fuzzer.cmake: no *.ckpt in ${SEEDS}")
  endif()
  file(MAKE_DIRECTORY "${WORK_DIR}")
  set(_failed "")
  foreach(_input IN LISTS _inputs)
    execute_process(COMMAND "${CMAKE_COMMAND}" -E env POWDEM_FUZZ_VERBOSE=1 "${FUZZER}" ${_limits} "${_input}"
                    WORKING_DIRECTORY "${WORK_DIR}" RESULT_VARIABLE _rc ERROR_VARIABLE _err)
    if(NOT _rc EQUAL 0 OR NOT _err MATCHES "as given: restored")
      string(REGEX MATCH "as given: [^\n]*" _said "${_err}")
      list(APPEND _failed "${_input} (exit ${_rc}, ${_said})")
    endif()
  endforeach()
  list(LENGTH _failed _failed_count)
  if(_failed_count GREATER 0)
    list(JOIN _failed "\n  " _failed_text)
    message(FATAL_ERROR "${_name}: ${_failed_count} of ${_count} seed checkpoints are not restored:\n  ${_failed_text}")
  endif()
  message(STATUS "${_name}: all ${_count} seed checkpoints restored")
else()
  message(FATAL_ERROR "run_fuzzer.cmake: MODE = '${MODE}', expected fuzz, replay or restore")
endif()
