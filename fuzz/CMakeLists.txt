# libFuzzer targets (POWDEM_BUILD_FUZZERS=ON, clang only): the inputs a user hands the tools.
#
#   fuzz_checkpoint    bytes -> read_checkpoint, powdem-compact's sections, Simulation + restore_state
#   fuzz_scene         bytes -> read_scene_text with powdem-compact's table, validate_scene, round trip
#   fuzz_command_line  NUL-separated bytes -> powdem_compact::parse_command_line, round trip
#
# Each target is built with -fsanitize=fuzzer,address,undefined -g -O1 and registered as CTest
# tests with the label `fuzz`:
#   fuzz/<target>         runs the fuzzer for POWDEM_FUZZ_SECONDS on a fresh copy of
#                         fuzz/corpus/<target>/ in the build tree (the repository's corpus is never
#                         written); libFuzzer's non-zero exit (crash, leak, timeout, out-of-memory)
#                         fails the test, and the reproducer lands in <build>/fuzz/<target>.run/artifacts/
#   fuzz/<target>/replay  runs every seed and every fuzz/regressions/<target>/ input once
#
#   CC=clang CXX=clang++ cmake -S . -B build-fuzz -DPOWDEM_BUILD_FUZZERS=ON \
#     -DPOWDEM_BUILD_TESTS=OFF -DPOWDEM_BUILD_EXAMPLES=OFF -DPOWDEM_BUILD_BENCHMARKS=OFF
#   cmake --build build-fuzz && ctest --test-dir build-fuzz -L fuzz --output-on-failure
# fuzz/README.md: running one fuzzer by hand, longer runs, minimising a finding.

if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
  message(FATAL_ERROR
    "powdem: POWDEM_BUILD_FUZZERS=ON needs clang (libFuzzer, -fsanitize=fuzzer); CMAKE_CXX_COMPILER is "
    "${CMAKE_CXX_COMPILER} (${CMAKE_CXX_COMPILER_ID} ${CMAKE_CXX_COMPILER_VERSION}). Configure a fresh build "
    "directory with CC=clang CXX=clang++ (Debian: apt-get install clang libclang-rt-14-dev libfuzzer-14-dev).")
endif()

set(POWDEM_FUZZ_SECONDS 60 CACHE STRING "Seconds each fuzz/<target> CTest test fuzzes (-max_total_time)")
set(POWDEM_FUZZ_TIMEOUT 10 CACHE STRING "Seconds one input may take before libFuzzer reports a timeout (-timeout)")
set(POWDEM_FUZZ_RSS_LIMIT_MB 2048 CACHE STRING "Memory a fuzzer may use before it reports out-of-memory (-rss_limit_mb)")
if(NOT POWDEM_FUZZ_SECONDS MATCHES "^[1-9][0-9]*$")
  message(FATAL_ERROR "powdem: POWDEM_FUZZ_SECONDS = '${POWDEM_FUZZ_SECONDS}' is not a whole number of seconds >= 1")
endif()

# The runtime behind -fsanitize=fuzzer is compiler-rt's libclang_rt.fuzzer (Debian:
# libclang-rt-14-dev, only a Recommends of clang): say so here rather than at the first link.
set(_powdem_fuzz_flags -fsanitize=fuzzer,address,undefined -fno-sanitize-recover=all -fno-omit-frame-pointer -g -O1)
include(CheckCXXSourceCompiles)
set(CMAKE_REQUIRED_FLAGS "-fsanitize=fuzzer,address,undefined")
set(CMAKE_REQUIRED_LINK_OPTIONS "-fsanitize=fuzzer,address,undefined")
check_cxx_source_compiles([[
#include <cstddef>
#include <cstdint>
extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t*, std::size_t) { return 0; }
]] POWDEM_HAVE_LIBFUZZER)
unset(CMAKE_REQUIRED_FLAGS)
unset(CMAKE_REQUIRED_LINK_OPTIONS)
if(NOT POWDEM_HAVE_LIBFUZZER)
  message(FATAL_ERROR
    "powdem: ${CMAKE_CXX_COMPILER} cannot link -fsanitize=fuzzer,address,undefined: the compiler-rt runtime is "
    "missing (Debian 12: apt-get install libclang-rt-14-dev)")
endif()

find_package(CLI11 CONFIG REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
# toml++: by default compiled header-only into the targets (TOML_HEADER_ONLY=1), instrumented like
# our code (coverage, ASan, UBSan, its assertions on), so that the fuzzers also check that
# read_scene_text's scan keeps from toml++ 3.3.0 what it mishandles (fuzz/README.md,
# fuzz/regressions/fuzz_scene/toml_*). POWDEM_FUZZ_TOML_FROM_SOURCE=OFF links Debian's shared
# library instead, as the tools do (built by GCC without sanitizers or coverage).
option(POWDEM_FUZZ_TOML_FROM_SOURCE "Compile toml++ into the fuzz targets, instrumented (OFF: link Debian's shared library, as the tools do)" ON)
find_package(tomlplusplus REQUIRED)
add_library(powdem_fuzz_toml INTERFACE)
if(POWDEM_FUZZ_TOML_FROM_SOURCE)
  get_target_property(_powdem_toml_include tomlplusplus::tomlplusplus INTERFACE_INCLUDE_DIRECTORIES)
  target_include_directories(powdem_fuzz_toml SYSTEM INTERFACE ${_powdem_toml_include})
  target_compile_definitions(powdem_fuzz_toml INTERFACE TOML_HEADER_ONLY=1)
else()
  target_link_libraries(powdem_fuzz_toml INTERFACE tomlplusplus::tomlplusplus)
endif()
include("${PROJECT_SOURCE_DIR}/cmake/PowdemDevOptions.cmake")  # warnings and -march, as for the tests

set(_powdem_fuzz_runner "${CMAKE_CURRENT_SOURCE_DIR}/run_fuzzer.cmake")
# halt_on_error/abort_on_error: a sanitizer report is a crash libFuzzer saves and exits on.
set(_powdem_fuzz_env "ASAN_OPTIONS=detect_leaks=1:abort_on_error=1:allocator_may_return_null=0"
                     "UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1")

# powdem_add_fuzzer(<target> SOURCES <cpp>... [DICT <file>] [LIBRARIES <lib>...])
function(powdem_add_fuzzer target)
  cmake_parse_arguments(PARSE_ARGV 1 _fz "" "DICT" "SOURCES;LIBRARIES")
  add_executable(${target} ${_fz_SOURCES})
  target_link_libraries(${target} PRIVATE powdem::powdem ${_fz_LIBRARIES})
  target_include_directories(${target} PRIVATE "${PROJECT_SOURCE_DIR}/examples/powdem_compact")
  target_compile_features(${target} PRIVATE cxx_std_20)
  powdem_target_dev_options(${target})
  # -D_GLIBCXX_ASSERTIONS: bounds-checked operator[] of the standard containers, as in the
  # sanitizer build (cmake/PowdemDevOptions.cmake); -UNDEBUG: Eigen's and the JSON library's
  # assertions stay on whatever the build type.
  target_compile_options(${target} PRIVATE ${_powdem_fuzz_flags} -D_GLIBCXX_ASSERTIONS -UNDEBUG)
  target_link_options(${target} PRIVATE -fsanitize=fuzzer,address,undefined -fno-sanitize-recover=all)

  set(_corpus "${CMAKE_CURRENT_SOURCE_DIR}/corpus/${target}")
  set(_regressions "${CMAKE_CURRENT_SOURCE_DIR}/regressions/${target}")
  if(NOT IS_DIRECTORY "${_corpus}")
    message(FATAL_ERROR "powdem: fuzz target ${target} has no seed corpus ${_corpus}")
  endif()
  set(_dict "")
  if(_fz_DICT)
    set(_dict "${CMAKE_CURRENT_SOURCE_DIR}/${_fz_DICT}")
  endif()
  set(_work "${CMAKE_CURRENT_BINARY_DIR}/${target}.run")  # beside the executable ${target}
  set(_common -DFUZZER=$<TARGET_FILE:${target}> -DSEEDS=${_corpus} -DREGRESSIONS=${_regressions}
              -DWORK_DIR=${_work} -DDICT=${_dict} -DTIMEOUT=${POWDEM_FUZZ_TIMEOUT}
              -DRSS_LIMIT_MB=${POWDEM_FUZZ_RSS_LIMIT_MB})

  add_test(NAME fuzz/${target} COMMAND "${CMAKE_COMMAND}" ${_common} -DMODE=fuzz -DSECONDS=${POWDEM_FUZZ_SECONDS}
                                       -P "${_powdem_fuzz_runner}")
  # The margin covers loading the corpus and libFuzzer's own shutdown after -max_total_time.
  math(EXPR _limit "${POWDEM_FUZZ_SECONDS} + 120")
  set_tests_properties(fuzz/${target} PROPERTIES LABELS fuzz TIMEOUT ${_limit} ENVIRONMENT "${_powdem_fuzz_env}")

  add_test(NAME fuzz/${target}/replay COMMAND "${CMAKE_COMMAND}" ${_common} -DMODE=replay -P "${_powdem_fuzz_runner}")
  set_tests_properties(fuzz/${target}/replay PROPERTIES LABELS fuzz TIMEOUT 300 ENVIRONMENT "${_powdem_fuzz_env}")
endfunction()

powdem_add_fuzzer(fuzz_checkpoint SOURCES fuzz_checkpoint.cpp DICT dict/checkpoint.dict
                  LIBRARIES CLI11::CLI11 nlohmann_json::nlohmann_json)
# The whole seed checkpoints must restore as given (run_fuzzer.cmake, MODE=restore): the target
# mirrors powdem-compact's restore, and a section the tool changed would otherwise leave the
# fuzzer starting from refusals.
add_test(NAME fuzz/fuzz_checkpoint/seeds_restore
         COMMAND "${CMAKE_COMMAND}" -DMODE=restore -DFUZZER=$<TARGET_FILE:fuzz_checkpoint>
                 -DSEEDS=${CMAKE_CURRENT_SOURCE_DIR}/corpus/fuzz_checkpoint
                 -DWORK_DIR=${CMAKE_CURRENT_BINARY_DIR}/fuzz_checkpoint.run -DTIMEOUT=${POWDEM_FUZZ_TIMEOUT}
                 -DRSS_LIMIT_MB=${POWDEM_FUZZ_RSS_LIMIT_MB} -P "${_powdem_fuzz_runner}")
set_tests_properties(fuzz/fuzz_checkpoint/seeds_restore PROPERTIES LABELS fuzz TIMEOUT 300 ENVIRONMENT "${_powdem_fuzz_env}")
powdem_add_fuzzer(fuzz_scene SOURCES fuzz_scene.cpp DICT dict/toml.dict LIBRARIES powdem_fuzz_toml nlohmann_json::nlohmann_json)
powdem_add_fuzzer(fuzz_command_line SOURCES fuzz_command_line.cpp DICT dict/command_line.dict
                  LIBRARIES powdem_fuzz_toml CLI11::CLI11 nlohmann_json::nlohmann_json)
