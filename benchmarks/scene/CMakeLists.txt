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
