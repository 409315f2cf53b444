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

# The python3 of the script-driven tests (tests/docs, tests/readers, tests/package): Debian's, which
# sees the python3-* packages, before any other on the PATH.
find_program(POWDEM_PYTHON3 NAMES python3 PATHS /usr/bin NO_DEFAULT_PATH)
if(NOT POWDEM_PYTHON3)
  find_program(POWDEM_PYTHON3 NAMES python3)
endif()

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
# The package as users meet it (tests/package/CMakeLists.txt): installed, then found by a consumer
# built with -Wconversion -Wsign-conversion -Werror; the same consumer with OpenMP disabled, under
# add_subdirectory and under FetchContent (exporting and installing a target of its own); the
# -march advice of the README; and the CMake version the package declares.
if(POWDEM_INSTALL)
  set(_prefix "${PROJECT_BINARY_DIR}/package-prefix")
  set(_consumer_build "${PROJECT_BINARY_DIR}/package-build")
  set(_no_openmp_build "${PROJECT_BINARY_DIR}/package-no-openmp-build")
  set(_subdirectory_build "${PROJECT_BINARY_DIR}/package-subdirectory-build")
  set(_fetchcontent_build "${PROJECT_BINARY_DIR}/package-fetchcontent-build")
  set(_fetchcontent_prefix "${PROJECT_BINARY_DIR}/package-fetchcontent-prefix")
  set(_examples_build "${PROJECT_BINARY_DIR}/package-examples-build")
  include(ProcessorCount)
  ProcessorCount(_ncpu)
  if(_ncpu LESS 1)
    set(_ncpu 1)
  endif()

  # Arguments every nested configure needs to use the same toolchain and build type.
  set(_nested_configure_args
    -G "${CMAKE_GENERATOR}"
    "-DCMAKE_CXX_COMPILER=${CMAKE_CXX_COMPILER}"
    "-DCMAKE_PREFIX_PATH=${_prefix}"
    "-DCMAKE_BUILD_TYPE=$<CONFIG>")
  if(CMAKE_MAKE_PROGRAM)
    list(APPEND _nested_configure_args "-DCMAKE_MAKE_PROGRAM=${CMAKE_MAKE_PROGRAM}")
  endif()
  set(_consumer_source "${CMAKE_CURRENT_SOURCE_DIR}/package")
  if(POWDEM_USES_OPENMP)
    set(_expect_openmp yes)
  else()
    set(_expect_openmp no)
  endif()
  # The -march comparison needs a compiler that takes -march=native (GCC, Clang on x86-64).
  set(_arch_variants OFF)
  if(POWDEM_PYTHON3 AND CMAKE_CXX_COMPILER_ID MATCHES "GNU|Clang" AND CMAKE_SYSTEM_PROCESSOR MATCHES "x86_64|AMD64")
    set(_arch_variants ON)
  endif()

  # Start from empty folders so that a header deleted from the tree cannot linger in a prefix.
  add_test(NAME powdem.package.clean
           COMMAND "${CMAKE_COMMAND}" -E rm -rf "${_prefix}" "${_consumer_build}" "${_examples_build}"
                   "${_no_openmp_build}" "${_subdirectory_build}" "${_fetchcontent_build}" "${_fetchcontent_prefix}")
  set_tests_properties(powdem.package.clean PROPERTIES FIXTURES_SETUP powdem_pkg_clean)

  add_test(NAME powdem.package.install
           COMMAND "${CMAKE_COMMAND}" --install "${PROJECT_BINARY_DIR}" --prefix "${_prefix}"
                   --config $<CONFIG>)
  set_tests_properties(powdem.package.install PROPERTIES
    FIXTURES_REQUIRED powdem_pkg_clean FIXTURES_SETUP powdem_pkg_installed)

  # powdem_package_add_consumer(<name> <build dir> <fixture needed> <configure args...>): tests
  # powdem.package.<name>.configure and .build (fixture powdem_pkg_<name>_built).
  function(powdem_package_add_consumer name build_dir needs)
    add_test(NAME powdem.package.${name}.configure
             COMMAND "${CMAKE_COMMAND}" -S "${_consumer_source}" -B "${build_dir}" ${_nested_configure_args} ${ARGN})
    set_tests_properties(powdem.package.${name}.configure PROPERTIES
      FIXTURES_REQUIRED ${needs} FIXTURES_SETUP powdem_pkg_${name}_configured)
    add_test(NAME powdem.package.${name}.build
             COMMAND "${CMAKE_COMMAND}" --build "${build_dir}" --config $<CONFIG> --parallel ${_ncpu})
    set_tests_properties(powdem.package.${name}.build PROPERTIES
      FIXTURES_REQUIRED powdem_pkg_${name}_configured FIXTURES_SETUP powdem_pkg_${name}_built PROCESSORS ${_ncpu})
  endfunction()

  # The installed package, found by find_package; with OpenMP if powdem's build had it.
  powdem_package_add_consumer(installed "${_consumer_build}" powdem_pkg_installed
    "-DPOWDEM_EXPECTED_VERSION=${PROJECT_VERSION}" "-DPOWDEM_CONSUMER_ARCH_VARIANTS=${_arch_variants}")
  add_test(NAME powdem.package.installed.run
           COMMAND "${_consumer_build}/powdem_package_consumer" --expect-openmp ${_expect_openmp})
  set_tests_properties(powdem.package.installed.run PROPERTIES FIXTURES_REQUIRED powdem_pkg_installed_built)
  set(_package_tests powdem.package.clean powdem.package.install powdem.package.installed.configure
                     powdem.package.installed.build powdem.package.installed.run)
  if(_arch_variants)
    add_test(NAME powdem.package.march
             COMMAND "${POWDEM_PYTHON3}" "${_consumer_source}/check_march.py"
                     "${_consumer_build}/powdem_package_consumer_baseline"
                     "${_consumer_build}/powdem_package_consumer_native_strict"
                     "${_consumer_build}/powdem_package_consumer_native")
    set_tests_properties(powdem.package.march PROPERTIES FIXTURES_REQUIRED powdem_pkg_installed_built)
    list(APPEND _package_tests powdem.package.march)
  endif()

  # The same installed package with OpenMP disabled in the consumer: builds, runs on one thread.
  powdem_package_add_consumer(no_openmp "${_no_openmp_build}" powdem_pkg_installed
    "-DCMAKE_DISABLE_FIND_PACKAGE_OpenMP=ON")
  add_test(NAME powdem.package.no_openmp.run
           COMMAND "${_no_openmp_build}/powdem_package_consumer" --expect-openmp no)
  set_tests_properties(powdem.package.no_openmp.run PROPERTIES FIXTURES_REQUIRED powdem_pkg_no_openmp_built)

  # add_subdirectory(<source>) and FetchContent: the headers must arrive as SYSTEM includes.
  powdem_package_add_consumer(subdirectory "${_subdirectory_build}" powdem_pkg_clean
    "-DPOWDEM_CONSUMER_USE=subdirectory" "-DPOWDEM_SOURCE_DIR=${PROJECT_SOURCE_DIR}")
  add_test(NAME powdem.package.subdirectory.run
           COMMAND "${_subdirectory_build}/powdem_package_consumer" --expect-openmp ${_expect_openmp})
  set_tests_properties(powdem.package.subdirectory.run PROPERTIES FIXTURES_REQUIRED powdem_pkg_subdirectory_built)

  powdem_package_add_consumer(fetchcontent "${_fetchcontent_build}" powdem_pkg_clean
    "-DPOWDEM_CONSUMER_USE=fetchcontent" "-DFETCHCONTENT_SOURCE_DIR_POWDEM=${PROJECT_SOURCE_DIR}")
  # The consumer installs its exported target (which links powdem::powdem) with no extra option;
  # the installed program runs from the prefix.
  add_test(NAME powdem.package.fetchcontent.install
           COMMAND "${CMAKE_COMMAND}" --install "${_fetchcontent_build}" --prefix "${_fetchcontent_prefix}"
                   --config $<CONFIG>)
  set_tests_properties(powdem.package.fetchcontent.install PROPERTIES
    FIXTURES_REQUIRED powdem_pkg_fetchcontent_built FIXTURES_SETUP powdem_pkg_fetchcontent_installed)
  add_test(NAME powdem.package.fetchcontent.run
           COMMAND "${_fetchcontent_prefix}/bin/powdem_package_consumer" --expect-openmp ${_expect_openmp})
  set_tests_properties(powdem.package.fetchcontent.run PROPERTIES FIXTURES_REQUIRED powdem_pkg_fetchcontent_installed)

  list(APPEND _package_tests
    powdem.package.no_openmp.configure powdem.package.no_openmp.build powdem.package.no_openmp.run
    powdem.package.subdirectory.configure powdem.package.subdirectory.build powdem.package.subdirectory.run
    powdem.package.fetchcontent.configure powdem.package.fetchcontent.build powdem.package.fetchcontent.install
    powdem.package.fetchcontent.run)

  # No file of the package uses a CMake command newer than the version it declares.
  if(POWDEM_PYTHON3)
    add_test(NAME powdem.package.cmake_minimum
             COMMAND "${POWDEM_PYTHON3}" "${_consumer_source}/check_cmake_minimum.py" "${PROJECT_SOURCE_DIR}")
    list(APPEND _package_tests powdem.package.cmake_minimum)
  endif()

  # The examples, configured as a standalone project against the installed package.
  file(GLOB _example_lists CONFIGURE_DEPENDS "${PROJECT_SOURCE_DIR}/examples/*/CMakeLists.txt")
  if(POWDEM_BUILD_EXAMPLES AND POWDEM_TEST_STANDALONE_EXAMPLES AND _example_lists)
    add_test(NAME powdem.package.examples.configure
             COMMAND "${CMAKE_COMMAND}" -S "${PROJECT_SOURCE_DIR}/examples" -B "${_examples_build}"
                     ${_nested_configure_args})
    set_tests_properties(powdem.package.examples.configure PROPERTIES
      FIXTURES_REQUIRED powdem_pkg_installed FIXTURES_SETUP powdem_pkg_examples_configured)
    add_test(NAME powdem.package.examples.build
             COMMAND "${CMAKE_COMMAND}" --build "${_examples_build}" --config $<CONFIG>
                     --parallel ${_ncpu})
    set_tests_properties(powdem.package.examples.build PROPERTIES
      FIXTURES_REQUIRED powdem_pkg_examples_configured PROCESSORS ${_ncpu})
    list(APPEND _package_tests powdem.package.examples.configure powdem.package.examples.build)
  endif()

  set_tests_properties(${_package_tests} PROPERTIES LABELS package)
endif()
