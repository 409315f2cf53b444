# Catch2 (v2) test executables with CTest labels taken from Catch tags.
#
#   powdem_add_catch_tests(<target> SOURCES <cpp>... [PREFIX <prefix>] [LIBRARIES <lib>...])
#
# builds <target> from the sources, links powdem::powdem, Catch2 and its main, and registers
# every Catch test case as one CTest test named "<prefix><test case name>". Labels by tag:
#
#   Catch tag            CTest label        run by
#   [validation-long]    validation-long    only on request (ctest -L validation-long)
#   [validation]         validation         scripts/test
#   (anything else)      unit               scripts/test and the sanitizer build
#   hidden ([.], [.x])   not registered     only by running the executable by hand
#
# Discovery runs the executable after each build (--list-test-names-only, once per label), like
# Catch's own catch_discover_tests(), so new TEST_CASEs need no re-configure. We do not use
# catch_discover_tests() itself: it needs one call per label, registers hidden tests under an
# exclusion-only spec, drops a trailing space from TEST_PREFIX, and warns on every build of an
# executable that has no test for one of the labels.

include_guard(GLOBAL)

set(_POWDEM_CATCH_ADD_TESTS_SCRIPT "${CMAKE_CURRENT_LIST_DIR}/PowdemCatchAddTests.cmake")

function(powdem_add_catch_tests target)
  cmake_parse_arguments(PARSE_ARGV 1 arg "" "PREFIX" "SOURCES;LIBRARIES")
  if(NOT arg_SOURCES)
    message(FATAL_ERROR "powdem_add_catch_tests(${target}): no SOURCES")
  endif()
  if(NOT DEFINED arg_PREFIX)
    set(arg_PREFIX "")
  endif()
  if(NOT TARGET powdem_catch_main)
    message(FATAL_ERROR "powdem_add_catch_tests: powdem_catch_main is not defined (include tests/CMakeLists.txt first)")
  endif()

  add_executable(${target} ${arg_SOURCES})
  target_link_libraries(${target} PRIVATE powdem::powdem powdem_catch_main ${arg_LIBRARIES})

  set(ctest_file "${CMAKE_CURRENT_BINARY_DIR}/${target}_ctest.cmake")
  set(include_file "${CMAKE_CURRENT_BINARY_DIR}/${target}_include.cmake")
  add_custom_command(TARGET ${target} POST_BUILD
    COMMAND "${CMAKE_COMMAND}"
            "-DTEST_EXECUTABLE=$<TARGET_FILE:${target}>"
            "-DTEST_WORKING_DIR=${CMAKE_CURRENT_BINARY_DIR}"
            "-DTEST_PREFIX=${arg_PREFIX}"
            "-DCTEST_FILE=${ctest_file}"
            -P "${_POWDEM_CATCH_ADD_TESTS_SCRIPT}"
    BYPRODUCTS "${ctest_file}"
    COMMENT "Discovering Catch tests in ${target}"
    VERBATIM)

  # Read by ctest. If the executable was never built, say so instead of silently running nothing.
  file(WRITE "${include_file}"
    "if(EXISTS \"${ctest_file}\")\n"
    "  include(\"${ctest_file}\")\n"
    "else()\n"
    "  add_test([==[${target}_NOT_BUILT]==] [==[${target}_NOT_BUILT]==])\n"
    "  set_tests_properties([==[${target}_NOT_BUILT]==] PROPERTIES LABELS unit)\n"
    "endif()\n")
  set_property(DIRECTORY APPEND PROPERTY TEST_INCLUDE_FILES "${include_file}")
endfunction()
