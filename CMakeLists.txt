# The library and its package need 3.21 (PROJECT_IS_TOP_LEVEL); powdem's own tests, examples and
# benchmarks need 3.25 and are off with an older CMake (tests/package/check_cmake_minimum.py checks
# that no file of the package uses a command newer than the version it declares).
cmake_minimum_required(VERSION 3.21)

# The version has one home, include/powdem/core/version.hpp, so that code and package agree.
set(_powdem_version_header "${CMAKE_CURRENT_SOURCE_DIR}/include/powdem/core/version.hpp")
file(STRINGS "${_powdem_version_header}" _powdem_version_lines
     REGEX "^#define[ \t]+POWDEM_VERSION_(MAJOR|MINOR|PATCH)[ \t]+[0-9]+")
foreach(_part IN ITEMS MAJOR MINOR PATCH)
  set(_powdem_version_${_part} "")
  foreach(_line IN LISTS _powdem_version_lines)
    if(_line MATCHES "^#define[ \t]+POWDEM_VERSION_${_part}[ \t]+([0-9]+)")
      set(_powdem_version_${_part} "${CMAKE_MATCH_1}")
    endif()
  endforeach()
  if(_powdem_version_${_part} STREQUAL "")
    message(FATAL_ERROR "powdem: no '#define POWDEM_VERSION_${_part} <n>' in ${_powdem_version_header}")
  endif()
endforeach()
# Re-run the configure step when the version changes.
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS "${_powdem_version_header}")

project(powdem
  VERSION ${_powdem_version_MAJOR}.${_powdem_version_MINOR}.${_powdem_version_PATCH}
  DESCRIPTION "Header-only contact mechanics and DEM of powder compacts"
  LANGUAGES CXX)

include(GNUInstallDirs)
include(CMakePackageConfigHelpers)

# ---------------------------------------------------------------------------------------------
# Options. Development parts are on for a top-level build and off under add_subdirectory (and
# with a CMake older than 3.25, which they need: block(), ctest --test-dir, cmake --fresh).
set(_powdem_dev_default ${PROJECT_IS_TOP_LEVEL})
if(PROJECT_IS_TOP_LEVEL AND CMAKE_VERSION VERSION_LESS 3.25)
  set(_powdem_dev_default OFF)
  message(STATUS "powdem: CMake ${CMAKE_VERSION} < 3.25: the library and its install rules only (tests, examples and benchmarks need 3.25)")
endif()
option(POWDEM_BUILD_TESTS "Build the powdem tests" ${_powdem_dev_default})
option(POWDEM_BUILD_EXAMPLES "Build the powdem examples" ${_powdem_dev_default})
option(POWDEM_BUILD_BENCHMARKS "Build the powdem benchmarks (needs Google Benchmark)" ${_powdem_dev_default})
option(POWDEM_OPENMP "Run the force and integration loops on several threads with OpenMP, if found (results do not depend on the thread count)" ON)
# On under add_subdirectory/FetchContent too: a consumer that installs and exports a target of its
# own linking powdem::powdem needs powdem's target in an export set (and its headers installed).
option(POWDEM_INSTALL "Generate powdem's install rules and package files" ON)
option(POWDEM_SANITIZE "Build tests/examples/benchmarks with ASan+UBSan (never the installed target)" OFF)
option(POWDEM_WERROR "Treat warnings as errors in powdem's own tests/examples/benchmarks" OFF)
# powdem is header-only: the instruction set is its user's choice, never set by the installed
# target. Its own tests, examples and benchmarks are built for this machine (they run where they
# are built): the contact lanes need SIMD selects (SSE4.2, AVX2, AVX-512; contact_lanes.hpp).
set(POWDEM_ARCH "native" CACHE STRING
    "-march value (with -ffp-contract=off) for powdem's own tests/examples/benchmarks (empty: the compiler's default, baseline x86-64)")
option(POWDEM_BUILD_DOCS "Define the `docs` target (Doxygen HTML reference), if Doxygen is found" ${PROJECT_IS_TOP_LEVEL})
option(POWDEM_BUILD_FUZZERS "Build the libFuzzer targets of fuzz/ (clang only; their tests have the label fuzz)" OFF)
foreach(_powdem_dev_option IN ITEMS POWDEM_BUILD_TESTS POWDEM_BUILD_EXAMPLES POWDEM_BUILD_BENCHMARKS POWDEM_BUILD_FUZZERS)
  if(${_powdem_dev_option} AND CMAKE_VERSION VERSION_LESS 3.25)
    message(FATAL_ERROR "powdem: ${_powdem_dev_option}=ON needs CMake 3.25 or newer (this is ${CMAKE_VERSION}); "
                        "the library alone needs 3.21: set ${_powdem_dev_option}=OFF")
  endif()
endforeach()
option(POWDEM_TEST_STANDALONE_EXAMPLES
       "CTest also builds examples/ standalone against the installed package (label package)" ON)

if(PROJECT_IS_TOP_LEVEL)
  if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
    # Numerical tests at -O0 are needlessly slow; pick an optimised default.
    set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
    message(STATUS "powdem: no CMAKE_BUILD_TYPE given, using Release")
  endif()
  if(NOT DEFINED CMAKE_CXX_EXTENSIONS)
    set(CMAKE_CXX_EXTENSIONS OFF)  # -std=c++20, not gnu++20, for our own targets
  endif()
endif()

# ---------------------------------------------------------------------------------------------
# Dependencies (Debian 12: libeigen3-dev 3.4.0, libboost-dev 1.74).
if(POLICY CMP0167)  # CMake >= 3.30: use Boost's own BoostConfig.cmake, not FindBoost
  cmake_policy(SET CMP0167 NEW)
endif()
find_package(Eigen3 3.4 CONFIG REQUIRED)
find_package(Boost 1.74 REQUIRED)

# ---------------------------------------------------------------------------------------------
# The library: an INTERFACE target, exported as powdem::powdem.
add_library(powdem INTERFACE)
add_library(powdem::powdem ALIAS powdem)
set_target_properties(powdem PROPERTIES EXPORT_NAME powdem)
# SYSTEM for a consumer under add_subdirectory/FetchContent (as for an installed, imported target):
# its own -Wconversion -Werror must not fire inside powdem. Not for powdem's own builds, whose
# warnings are meant to cover its headers.
if(PROJECT_IS_TOP_LEVEL)
  set(_powdem_include_kind "")
else()
  set(_powdem_include_kind SYSTEM)
endif()
target_include_directories(powdem ${_powdem_include_kind} INTERFACE
  $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_compile_features(powdem INTERFACE cxx_std_20)
target_link_libraries(powdem INTERFACE Eigen3::Eigen Boost::headers)

# OpenMP is optional: without it (or with POWDEM_OPENMP=OFF) the same loops run serially and give
# the same results. Only the build tree links it here; the installed config looks for OpenMP in the
# consumer's own configuration (QUIET, optional: -DCMAKE_DISABLE_FIND_PACKAGE_OpenMP=ON or
# POWDEM_OPENMP=OFF there gives a single-threaded build) when this build used it.
set(POWDEM_USES_OPENMP OFF)
if(POWDEM_OPENMP)
  find_package(OpenMP COMPONENTS CXX)
  if(OpenMP_CXX_FOUND)
    target_link_libraries(powdem INTERFACE $<BUILD_INTERFACE:OpenMP::OpenMP_CXX>)
    set(POWDEM_USES_OPENMP ON)
  else()
    message(STATUS "powdem: OpenMP not found, the engine runs on one thread")
  endif()
endif()

# ---------------------------------------------------------------------------------------------
# Install + package files. Header-only, so the package lives under share/ (ARCH_INDEPENDENT).
if(POWDEM_INSTALL)
  set(POWDEM_INSTALL_CMAKEDIR "${CMAKE_INSTALL_DATADIR}/cmake/powdem"
      CACHE STRING "Where powdemConfig.cmake is installed, relative to the prefix")
  mark_as_advanced(POWDEM_INSTALL_CMAKEDIR)

  install(DIRECTORY "${PROJECT_SOURCE_DIR}/include/"
          DESTINATION "${CMAKE_INSTALL_INCLUDEDIR}"
          FILES_MATCHING PATTERN "*.hpp")
  install(TARGETS powdem EXPORT powdemTargets)
  install(EXPORT powdemTargets
          NAMESPACE powdem::
          FILE powdemTargets.cmake
          DESTINATION "${POWDEM_INSTALL_CMAKEDIR}")

  configure_package_config_file(
    "${PROJECT_SOURCE_DIR}/cmake/powdemConfig.cmake.in"
    "${PROJECT_BINARY_DIR}/powdemConfig.cmake"
    INSTALL_DESTINATION "${POWDEM_INSTALL_CMAKEDIR}")
  write_basic_package_version_file(
    "${PROJECT_BINARY_DIR}/powdemConfigVersion.cmake"
    VERSION "${PROJECT_VERSION}"
    COMPATIBILITY SameMajorVersion
    ARCH_INDEPENDENT)
  install(FILES
            "${PROJECT_BINARY_DIR}/powdemConfig.cmake"
            "${PROJECT_BINARY_DIR}/powdemConfigVersion.cmake"
          DESTINATION "${POWDEM_INSTALL_CMAKEDIR}")
  install(FILES LICENSE README.md CHANGELOG.md CITATION.cff DESTINATION "${CMAKE_INSTALL_DOCDIR}")
endif()

# ---------------------------------------------------------------------------------------------
# Development targets: tests, examples, benchmarks. Warnings/sanitizers apply to these only.
if(POWDEM_BUILD_TESTS OR POWDEM_BUILD_EXAMPLES OR POWDEM_BUILD_BENCHMARKS)
  include("${PROJECT_SOURCE_DIR}/cmake/PowdemDevOptions.cmake")
endif()

# The HTML reference (Doxygen): before the tests, which check that it builds.
if(POWDEM_BUILD_DOCS)
  include("${PROJECT_SOURCE_DIR}/cmake/PowdemDocs.cmake")
endif()

if(POWDEM_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(POWDEM_BUILD_EXAMPLES)
  add_subdirectory(examples)
endif()
if(POWDEM_BUILD_BENCHMARKS)
  add_subdirectory(benchmarks)
endif()
if(POWDEM_BUILD_FUZZERS)
  enable_testing()
  add_subdirectory(fuzz)
endif()
# pair_style powdem for LAMMPS (integrations/lammps): the plugin, and with the tests its checks
# (label lammps), when given a LAMMPS build. Needs MPI.
set(POWDEM_LAMMPS_PREFIX "" CACHE PATH
    "Install prefix of a LAMMPS build (integrations/lammps/build-lammps --print-prefix); empty: no LAMMPS plugin")
if(POWDEM_LAMMPS_PREFIX)
  add_subdirectory(integrations/lammps)
endif()

if(PROJECT_IS_TOP_LEVEL)
  set(_powdem_docs OFF)
  if(TARGET docs)
    set(_powdem_docs ON)
  endif()
  message(STATUS "powdem ${PROJECT_VERSION}: tests=${POWDEM_BUILD_TESTS} examples=${POWDEM_BUILD_EXAMPLES} "
                 "benchmarks=${POWDEM_BUILD_BENCHMARKS} fuzzers=${POWDEM_BUILD_FUZZERS} docs=${_powdem_docs} lammps=${POWDEM_LAMMPS_PREFIX} openmp=${POWDEM_USES_OPENMP} sanitize=${POWDEM_SANITIZE} werror=${POWDEM_WERROR} "
                 "build type=${CMAKE_BUILD_TYPE}")
endif()
