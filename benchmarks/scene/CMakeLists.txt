# Whole-scene benchmark against the peers (issue 5): powdem_scene_bench, see scene_bench.cpp.
# Needs CLI11 and nlohmann-json (Debian libcli11-dev, nlohmann-json3-dev); skipped without them
# so that the micro-benchmarks still build.
find_package(CLI11 CONFIG QUIET)
find_package(nlohmann_json 3 CONFIG QUIET)
if(NOT CLI11_FOUND OR NOT nlohmann_json_FOUND)
  message(STATUS "powdem: powdem_scene_bench skipped (needs CLI11 and nlohmann_json: "
                 "apt-get install libcli11-dev nlohmann-json3-dev)")
  return()
endif()

add_executable(powdem_scene_bench scene_bench.cpp)
target_link_libraries(powdem_scene_bench PRIVATE powdem::powdem CLI11::CLI11 nlohmann_json::nlohmann_json)
list(APPEND _targets powdem_scene_bench)
set(_targets "${_targets}" PARENT_SCOPE)

# A small run of --checkpoint-cost (label example): the benchmark itself fails if the restored
# state's checksum differs from the saved one. 200 particles compacted to 0.36 take about a second.
if(POWDEM_BUILD_TESTS OR BUILD_TESTING)
  set(_cost_dir "${CMAKE_CURRENT_BINARY_DIR}/checkpoint-cost")
  file(MAKE_DIRECTORY "${_cost_dir}")
  add_test(NAME powdem_scene_bench_checkpoint_cost
           COMMAND powdem_scene_bench --particles 200 --density 0.36 --law adhesive --steps 20 --warmup 0
                   --cache-dir "" --checkpoint-cost "${_cost_dir}")
  set_tests_properties(powdem_scene_bench_checkpoint_cost PROPERTIES LABELS example TIMEOUT 300
                       PASS_REGULAR_EXPRESSION "# checkpoint: B/particle")
  # The packing cache: a hit gives the bits of a miss, and its key holds the law's hash.
  add_test(NAME powdem_scene_bench_cache_roundtrip
           COMMAND ${CMAKE_COMMAND} -DBENCH=$<TARGET_FILE:powdem_scene_bench>
                   -DDIR=${CMAKE_CURRENT_BINARY_DIR}/cache-roundtrip -P ${CMAKE_CURRENT_SOURCE_DIR}/cache_roundtrip.cmake)
  set_tests_properties(powdem_scene_bench_cache_roundtrip PROPERTIES LABELS example TIMEOUT 300)
endif()
