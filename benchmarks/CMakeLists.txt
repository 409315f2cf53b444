# powdem benchmarks (Google Benchmark, Debian libbenchmark-dev).
#
#   benchmarks/<name>/CMakeLists.txt   added with add_subdirectory() (whole-scene runs, own main)
#   benchmarks/<name>/*.cpp, no CMakeLists.txt
#                                      one executable powdem_<name>_bench from all its .cpp,
#                                      linked to benchmark::benchmark_main
# No benchmark sources yet is fine. Executables land in <build>/bin/. Not registered with CTest.
# Like examples/, this folder also configures standalone against an installed powdem.
cmake_minimum_required(VERSION 3.25)
project(powdem_benchmarks LANGUAGES CXX)

if(NOT TARGET powdem::powdem)
  find_package(powdem CONFIG REQUIRED)
endif()
find_package(benchmark REQUIRED)

if(COMMAND powdem_enable_dev_options)
  powdem_enable_dev_options()
endif()
if(NOT DEFINED CMAKE_RUNTIME_OUTPUT_DIRECTORY)
  set(CMAKE_RUNTIME_OUTPUT_DIRECTORY "${CMAKE_BINARY_DIR}/bin")
endif()

set(_targets "")
file(GLOB _entries LIST_DIRECTORIES true CONFIGURE_DEPENDS
     RELATIVE "${CMAKE_CURRENT_SOURCE_DIR}" "${CMAKE_CURRENT_SOURCE_DIR}/*")
list(SORT _entries)
foreach(_name IN LISTS _entries)
  set(_dir "${CMAKE_CURRENT_SOURCE_DIR}/${_name}")
  if(NOT IS_DIRECTORY "${_dir}")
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
  add_executable(powdem_${_name}_bench ${_sources})
  target_link_libraries(powdem_${_name}_bench PRIVATE powdem::powdem benchmark::benchmark_main)
  list(APPEND _targets powdem_${_name}_bench)
endforeach()

# `cmake --build . --target powdem_benchmarks` builds the folder-convention benchmarks.
add_custom_target(powdem_benchmarks)
if(_targets)
  add_dependencies(powdem_benchmarks ${_targets})
endif()
