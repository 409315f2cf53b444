# powdem_tools_tests: the tools' input layer (include/powdem/tools/): strict numbers, the
# parameter table, TOML scene files (toml++) and the CLI11 glue. A folder of its own because it
# links the two libraries the tools use, which the engine tests do not need.
find_package(CLI11 CONFIG REQUIRED)
find_package(tomlplusplus 3.3 CONFIG REQUIRED)

file(GLOB _tools_test_sources CONFIGURE_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/*.cpp")
list(SORT _tools_test_sources)
powdem_add_catch_tests(powdem_tools_tests SOURCES ${_tools_test_sources} PREFIX "tools/"
                       LIBRARIES CLI11::CLI11 tomlplusplus::tomlplusplus)
