# A consumer of powdem as users meet it, configured, built and run by CTest (tests powdem.package.*,
# tests/CMakeLists.txt). It gets powdem one of three ways (POWDEM_CONSUMER_USE):
#   find_package   the installed package (<build>/package-prefix)            [default]
#   subdirectory   add_subdirectory(<powdem source>) with POWDEM_SOURCE_DIR
#   fetchcontent   FetchContent, as a user's project declares it; the test points
#                  FETCHCONTENT_SOURCE_DIR_POWDEM at the source tree, so nothing is downloaded
# and builds with -Wall -Wextra -Wconversion -Wsign-conversion -Werror: powdem's headers must reach
# it as SYSTEM includes in every case. It exports a target of its own that links powdem::powdem
# (what a library built on powdem does), which must install without any option.
# Standalone use:
#   cmake -S tests/package -B /tmp/consumer -DCMAKE_PREFIX_PATH=<powdem install prefix>
cmake_minimum_required(VERSION 3.21)
project(powdem_package_consumer LANGUAGES CXX)

set(POWDEM_CONSUMER_USE "find_package" CACHE STRING "How the consumer gets powdem: find_package, subdirectory or fetchcontent")
option(POWDEM_CONSUMER_ARCH_VARIANTS "Also build the consumer for baseline x86-64, -march=native -ffp-contract=off and -march=native" OFF)

if(POWDEM_CONSUMER_USE STREQUAL "find_package")
  find_package(powdem CONFIG REQUIRED)
  message(STATUS "powdem_package_consumer: found powdem ${powdem_VERSION} in ${powdem_DIR}")
  # Set by the CTest test so that a stale install elsewhere on the search path cannot pass for ours.
  if(DEFINED POWDEM_EXPECTED_VERSION AND NOT powdem_VERSION VERSION_EQUAL POWDEM_EXPECTED_VERSION)
    message(FATAL_ERROR "found powdem ${powdem_VERSION}, expected ${POWDEM_EXPECTED_VERSION}")
  endif()
elseif(POWDEM_CONSUMER_USE STREQUAL "subdirectory")
  if(NOT IS_DIRECTORY "${POWDEM_SOURCE_DIR}")
    message(FATAL_ERROR "POWDEM_CONSUMER_USE=subdirectory needs POWDEM_SOURCE_DIR (the powdem source tree)")
  endif()
  add_subdirectory("${POWDEM_SOURCE_DIR}" powdem)
elseif(POWDEM_CONSUMER_USE STREQUAL "fetchcontent")
  include(FetchContent)
  # What a user writes; -DFETCHCONTENT_SOURCE_DIR_POWDEM=<dir> makes CMake use <dir> instead.
  FetchContent_Declare(powdem GIT_REPOSITORY https://example.invalid/powdem.git GIT_TAG main)
  FetchContent_MakeAvailable(powdem)
else()
  message(FATAL_ERROR "POWDEM_CONSUMER_USE is '${POWDEM_CONSUMER_USE}'; allowed: find_package, subdirectory, fetchcontent")
endif()
if(NOT TARGET powdem::powdem)
  message(FATAL_ERROR "powdem::powdem is not defined after ${POWDEM_CONSUMER_USE}")
endif()

# A library of the consumer's own built on powdem, exported with its install rules.
include(GNUInstallDirs)
add_library(consumer_laws INTERFACE)
add_library(consumer::consumer_laws ALIAS consumer_laws)
target_link_libraries(consumer_laws INTERFACE powdem::powdem)
if(CMAKE_CXX_COMPILER_ID MATCHES "GNU|Clang")
  target_compile_options(consumer_laws INTERFACE -Wall -Wextra -Wpedantic -Wconversion -Wsign-conversion -Werror)
endif()
install(TARGETS consumer_laws EXPORT consumerTargets)
install(EXPORT consumerTargets NAMESPACE consumer:: DESTINATION "${CMAKE_INSTALL_DATADIR}/cmake/consumer")

add_executable(powdem_package_consumer main.cpp)
target_link_libraries(powdem_package_consumer PRIVATE consumer::consumer_laws)
install(TARGETS powdem_package_consumer)

# The README's advice on -march: the same bits as a baseline build with -ffp-contract=off;
# without it the compiler may fuse a*b+c into an FMA and the trajectory differs in its last bits.
if(POWDEM_CONSUMER_ARCH_VARIANTS)
  foreach(_variant IN ITEMS baseline native_strict native)
    add_executable(powdem_package_consumer_${_variant} main.cpp)
    target_link_libraries(powdem_package_consumer_${_variant} PRIVATE consumer::consumer_laws)
  endforeach()
  target_compile_options(powdem_package_consumer_native_strict PRIVATE -march=native -ffp-contract=off)
  target_compile_options(powdem_package_consumer_native PRIVATE -march=native)
endif()
