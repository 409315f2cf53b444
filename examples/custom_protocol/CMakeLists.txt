# examples/custom_protocol: a user's own loading path assembled from powdem's stages
# (custom_protocol.cpp: compaction, a hold and a tapered unloading run by powdem::run_stages).
#
# In the powdem tree examples/CMakeLists.txt adds this folder. Standalone, against an installed powdem:
#   cmake -S examples/custom_protocol -B build-protocol -DCMAKE_PREFIX_PATH=<powdem prefix>
#   cmake --build build-protocol && build-protocol/custom_protocol
cmake_minimum_required(VERSION 3.25)
project(custom_protocol LANGUAGES CXX)

if(NOT TARGET powdem::powdem)
  find_package(powdem CONFIG REQUIRED)
endif()

add_executable(custom_protocol custom_protocol.cpp)
target_link_libraries(custom_protocol PRIVATE powdem::powdem)
target_compile_features(custom_protocol PRIVATE cxx_std_20)

if(NOT TARGET powdem)
  include(GNUInstallDirs)
  install(TARGETS custom_protocol RUNTIME DESTINATION "${CMAKE_INSTALL_BINDIR}")
endif()

# Test (label `example`): 100 particles through the three stages; passes only if the program
# printed a positive springback (a negative one starts with '-' and does not match).
if(POWDEM_BUILD_TESTS OR BUILD_TESTING)
  add_test(NAME custom_protocol COMMAND custom_protocol)
  set_tests_properties(custom_protocol PROPERTIES LABELS example TIMEOUT 300
    PASS_REGULAR_EXPRESSION "springback e_u = [0-9][0-9.e-]* after unloading from P0 = [0-9]")
endif()
