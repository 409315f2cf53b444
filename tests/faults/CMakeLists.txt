# tests/faults: the tools under faults (labels `faults` and `unit`, so that the Release stage of
# scripts/test runs them; each takes seconds to a minute):
#   kill_resume.py  SIGKILLs a small run 8 times at random moments, restarts it each time, and
#                   checks the result equals the uninterrupted run's and no file is ever cut
#   disk_full.py    makes each output file in turn fail to be written (RLIMIT_FSIZE; a small
#                   tmpfs too where mounting one is allowed) and checks the run fails cleanly
#
# tests/ is configured before examples/, so the powdem-compact target does not exist yet when
# this file is read: the tests are registered when the examples are built (the option that
# creates the target), and $<TARGET_FILE:powdem-compact> is resolved at generate time.
# contact_curve's check for a non-finite curve, with the fault injected into the rows (C++, Catch;
# needs only the example's header, so it runs in the sanitizer build too).
powdem_add_catch_tests(powdem_faults_tests SOURCES test_contact_curve_non_finite.cpp PREFIX "faults/")

if(NOT POWDEM_BUILD_EXAMPLES)
  message(STATUS "powdem: tests/faults skipped (they need powdem-compact: POWDEM_BUILD_EXAMPLES=ON)")
  return()
endif()

if(EXISTS "/usr/bin/python3")
  set(_faults_python "/usr/bin/python3")
else()
  find_program(_faults_python NAMES python3 REQUIRED)
endif()

set(_scratch "${CMAKE_CURRENT_BINARY_DIR}/test-output")
foreach(_test IN ITEMS kill_resume disk_full)
  add_test(NAME faults/${_test}
           COMMAND "${_faults_python}" "${CMAKE_CURRENT_SOURCE_DIR}/${_test}.py"
                   --exe "$<TARGET_FILE:powdem-compact>" --dir "${_scratch}/${_test}")
  set_tests_properties(faults/${_test} PROPERTIES LABELS "faults;unit" TIMEOUT 300)
endforeach()
