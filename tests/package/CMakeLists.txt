# A consumer of the installed powdem package, configured, built and run by CTest
# (tests powdem.package.*) against <build>/package-prefix. Standalone use:
#   cmake -S tests/package -B /tmp/consumer -DCMAKE_PREFIX_PATH=<powdem install prefix>
cmake_minimum_required(VERSION 3.25)
project(powdem_package_consumer LANGUAGES CXX)

find_package(powdem CONFIG REQUIRED)
message(STATUS "powdem_package_consumer: found powdem ${powdem_VERSION} in ${powdem_DIR}")
# Set by the CTest test so that a stale install elsewhere on the search path cannot pass for ours.
if(DEFINED POWDEM_EXPECTED_VERSION AND NOT powdem_VERSION VERSION_EQUAL POWDEM_EXPECTED_VERSION)
  message(FATAL_ERROR "found powdem ${powdem_VERSION}, expected ${POWDEM_EXPECTED_VERSION}")
endif()

add_executable(powdem_package_consumer main.cpp)
target_link_libraries(powdem_package_consumer PRIVATE powdem::powdem)
