# examples/custom_solver: a user's own solver around a contact law they write themselves
# (custom_solver.cpp: a linear spring with cohesion, checked by powdem::harness, run in
# powdem::Simulation with powdem's packing, controller and run()).
#
# In the powdem tree examples/CMakeLists.txt adds this folder. Standalone, against an installed powdem:
#   cmake -S examples/custom_solver -B build-custom -DCMAKE_PREFIX_PATH=<powdem prefix>
#   cmake --build build-custom && build-custom/custom_solver
cmake_minimum_required(VERSION 3.25)
project(custom_solver LANGUAGES CXX)

if(NOT TARGET powdem::powdem)
  find_package(powdem CONFIG REQUIRED)
endif()

add_executable(custom_solver custom_solver.cpp)
target_link_libraries(custom_solver PRIVATE powdem::powdem)
target_compile_features(custom_solver PRIVATE cxx_std_20)

if(NOT TARGET powdem)
  include(GNUInstallDirs)
  install(TARGETS custom_solver RUNTIME DESTINATION "${CMAKE_INSTALL_BINDIR}")
endif()

# Test (label `example`): the program exits with 0 only if the harness accepts the law and the
# run passes through a tensile failure pressure.
if(POWDEM_BUILD_TESTS OR BUILD_TESTING)
  add_test(NAME custom_solver COMMAND custom_solver)
  set_tests_properties(custom_solver PROPERTIES LABELS example TIMEOUT 300)
endif()
