# powdem tests.
#
# Every folder tests/<name>/ with .cpp files (searched recursively) becomes ONE executable
# powdem_<name>_tests; each Catch TEST_CASE in it becomes a CTest test "<name>/<test case>".
# Labels come from Catch tags (see cmake/PowdemCatchTests.cmake):
#   [validation-long] -> validation-long, [validation] -> validation, otherwise -> unit;
#   hidden tests ([.]) are not registered.
# A folder with its own CMakeLists.txt is added with add_subdirectory() instead; it can call
# powdem_add_catch_tests(<target> SOURCES ... PREFIX "<name>/").
# tests/headers/ (each public header compiles alone) and tests/package/ (consumer of the
# installed package) are special and handled below.

include("${PROJECT_SOURCE_DIR}/cmake/PowdemCatchTests.cmake")
powdem_enable_dev_options()

# ---------------------------------------------------------------------------------------------
# Catch2 v2 and its main(). Debian's catch2 2.13.10 ships Catch2::Catch2WithMain
# (/usr/lib/libCatch2WithMain.a, built as C++17, which links fine into C++20 tests); without it
# we compile the main TU once ourselves.
find_package(Catch2 2 REQUIRED)
add_library(powdem_catch_main INTERFACE)
if(TARGET Catch2::Catch2WithMain)
  target_link_libraries(powdem_catch_main INTERFACE Catch2::Catch2WithMain)
  set(_powdem_catch_main_kind "Catch2::Catch2WithMain")
else()
  set(_main "${CMAKE_CURRENT_BINARY_DIR}/powdem_catch_main.cpp")
  file(CONFIGURE OUTPUT "${_main}" CONTENT "#define CATCH_CONFIG_MAIN\n#include <catch2/catch.hpp>\n")
  add_library(powdem_catch_main_impl STATIC "${_main}")
  target_link_libraries(powdem_catch_main_impl PUBLIC Catch2::Catch2)
  target_compile_features(powdem_catch_main_impl PUBLIC cxx_std_20)
  target_link_libraries(powdem_catch_main INTERFACE powdem_catch_main_impl)
  set(_powdem_catch_main_kind "own CATCH_CONFIG_MAIN library")
endif()
message(STATUS "powdem: Catch2 ${Catch2_VERSION}, main from ${_powdem_catch_main_kind}")

# ---------------------------------------------------------------------------------------------
# One executable per test folder.
set(_powdem_special_test_dirs headers package)
file(GLOB _entries LIST_DIRECTORIES true CONFIGURE_DEPENDS
     RELATIVE "${CMAKE_CURRENT_SOURCE_DIR}" "${CMAKE_CURRENT_SOURCE_DIR}/*")
list(SORT _entries)
set(_powdem_test_targets "")
foreach(_name IN LISTS _entries)
  set(_dir "${CMAKE_CURRENT_SOURCE_DIR}/${_name}")
  if(NOT IS_DIRECTORY "${_dir}")
    if(_name MATCHES "\\.cpp$")
      message(WARNING "powdem: tests/${_name} is ignored; put test sources in a folder tests/<name>/")
    endif()
    continue()
  endif()
  if(_name IN_LIST _powdem_special_test_dirs)
    continue()
  endif()
  if(EXISTS "${_dir}/CMakeLists.txt")
    add_subdirectory("${_name}")
    continue()
  endif()
  file(GLOB_RECURSE _sources CONFIGURE_DEPENDS "${_dir}/*.cpp")
  if(NOT _sources)
    continue()
  endif()
  list(SORT _sources)
  powdem_add_catch_tests(powdem_${_name}_tests SOURCES ${_sources} PREFIX "${_name}/")
  list(APPEND _powdem_test_targets powdem_${_name}_tests)
endforeach()

# `cmake --build . --target powdem_tests` builds every test executable.
add_custom_target(powdem_tests)
if(_powdem_test_targets)
  add_dependencies(powdem_tests ${_powdem_test_targets})
endif()
list(LENGTH _powdem_test_targets _n)
message(STATUS "powdem: ${_n} test executable(s): ${_powdem_test_targets}")

# ---------------------------------------------------------------------------------------------
# Each public header compiles on its own; the umbrella header includes every public header.
add_subdirectory(headers)

# ---------------------------------------------------------------------------------------------
# The installed package works for a consumer: install -> configure -> build -> run, in order.
if(POWDEM_INSTALL)
  set(_prefix "${PROJECT_BINARY_DIR}/package-prefix")
  set(_consumer_build "${PROJECT_BINARY_DIR}/package-build")
  set(_examples_build "${PROJECT_BINARY_DIR}/package-examples-build")

  # Arguments every nested configure needs to use the same toolchain and build type.
  set(_nested_configure_args
    -G "${CMAKE_GENERATOR}"
    "-DCMAKE_CXX_COMPILER=${CMAKE_CXX_COMPILER}"
    "-DCMAKE_PREFIX_PATH=${_prefix}"
    "-DCMAKE_BUILD_TYPE=$<CONFIG>")
  if(CMAKE_MAKE_PROGRAM)
    list(APPEND _nested_configure_args "-DCMAKE_MAKE_PROGRAM=${CMAKE_MAKE_PROGRAM}")
  endif()

  # Start from an empty prefix so that a header deleted from the tree cannot linger in it.
  add_test(NAME powdem.package.clean
           COMMAND "${CMAKE_COMMAND}" -E rm -rf "${_prefix}" "${_consumer_build}" "${_examples_build}")
  set_tests_properties(powdem.package.clean PROPERTIES FIXTURES_SETUP powdem_pkg_clean)

  add_test(NAME powdem.package.install
           COMMAND "${CMAKE_COMMAND}" --install "${PROJECT_BINARY_DIR}" --prefix "${_prefix}"
                   --config $<CONFIG>)
  set_tests_properties(powdem.package.install PROPERTIES
    FIXTURES_REQUIRED powdem_pkg_clean FIXTURES_SETUP powdem_pkg_installed)

  add_test(NAME powdem.package.configure
           COMMAND "${CMAKE_COMMAND}" -S "${CMAKE_CURRENT_SOURCE_DIR}/package" -B "${_consumer_build}"
                   ${_nested_configure_args} "-DPOWDEM_EXPECTED_VERSION=${PROJECT_VERSION}")
  set_tests_properties(powdem.package.configure PROPERTIES
    FIXTURES_REQUIRED powdem_pkg_installed FIXTURES_SETUP powdem_pkg_configured)

  add_test(NAME powdem.package.build
           COMMAND "${CMAKE_COMMAND}" --build "${_consumer_build}" --config $<CONFIG>)
  set_tests_properties(powdem.package.build PROPERTIES
    FIXTURES_REQUIRED powdem_pkg_configured FIXTURES_SETUP powdem_pkg_built)

  add_test(NAME powdem.package.run COMMAND "${_consumer_build}/powdem_package_consumer")
  set_tests_properties(powdem.package.run PROPERTIES FIXTURES_REQUIRED powdem_pkg_built)

  set(_package_tests powdem.package.clean powdem.package.install powdem.package.configure
                     powdem.package.build powdem.package.run)

  # The examples, configured as a standalone project against the installed package.
  file(GLOB _example_lists CONFIGURE_DEPENDS "${PROJECT_SOURCE_DIR}/examples/*/CMakeLists.txt")
  if(POWDEM_BUILD_EXAMPLES AND POWDEM_TEST_STANDALONE_EXAMPLES AND _example_lists)
    add_test(NAME powdem.package.examples.configure
             COMMAND "${CMAKE_COMMAND}" -S "${PROJECT_SOURCE_DIR}/examples" -B "${_examples_build}"
                     ${_nested_configure_args})
    set_tests_properties(powdem.package.examples.configure PROPERTIES
      FIXTURES_REQUIRED powdem_pkg_installed FIXTURES_SETUP powdem_pkg_examples_configured)
    include(ProcessorCount)
    ProcessorCount(_ncpu)
    if(_ncpu LESS 1)
      set(_ncpu 1)
    endif()
    add_test(NAME powdem.package.examples.build
             COMMAND "${CMAKE_COMMAND}" --build "${_examples_build}" --config $<CONFIG>
                     --parallel ${_ncpu})
    set_tests_properties(powdem.package.examples.build PROPERTIES
      FIXTURES_REQUIRED powdem_pkg_examples_configured PROCESSORS ${_ncpu})
    list(APPEND _package_tests powdem.package.examples.configure powdem.package.examples.build)
  endif()

  set_tests_properties(${_package_tests} PROPERTIES LABELS package)
endif()
