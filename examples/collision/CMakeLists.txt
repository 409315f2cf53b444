# examples/collision: the head-on collision of two spheres under powdem's laws (see collision.cpp).
#
# In the powdem tree examples/CMakeLists.txt adds this folder. Standalone, against an installed powdem:
#   cmake -S examples/collision -B build-collision -DCMAKE_PREFIX_PATH=<powdem prefix>
cmake_minimum_required(VERSION 3.25)
project(collision LANGUAGES CXX)

if(NOT TARGET powdem::powdem)
  find_package(powdem CONFIG REQUIRED)
endif()
find_package(CLI11 CONFIG REQUIRED)

# Debian's /usr/bin/python3 sees python3-matplotlib; --python overrides it at run time.
if(EXISTS "/usr/bin/python3")
  set(_collision_python "/usr/bin/python3")
else()
  find_program(_collision_python NAMES python3 python)
endif()
set(COLLISION_PYTHON "${_collision_python}" CACHE FILEPATH "python3 with matplotlib that collision runs for its plot")

add_executable(collision collision.cpp)
target_link_libraries(collision PRIVATE powdem::powdem CLI11::CLI11)
target_compile_features(collision PRIVATE cxx_std_20)
target_compile_definitions(collision PRIVATE
  "COLLISION_PLOT_SCRIPT=\"${CMAKE_CURRENT_SOURCE_DIR}/plot_collision.py\""
  "COLLISION_PYTHON=\"${COLLISION_PYTHON}\"")
if(DEFINED CMAKE_RUNTIME_OUTPUT_DIRECTORY AND NOT CMAKE_RUNTIME_OUTPUT_DIRECTORY STREQUAL "")
  set(_collision_bin_dir "${CMAKE_RUNTIME_OUTPUT_DIRECTORY}")
else()
  set(_collision_bin_dir "${CMAKE_CURRENT_BINARY_DIR}")
endif()
configure_file(plot_collision.py "${_collision_bin_dir}/plot_collision.py" COPYONLY)

if(NOT TARGET powdem)
  include(GNUInstallDirs)
  install(TARGETS collision RUNTIME DESTINATION "${CMAKE_INSTALL_BINDIR}")
  install(PROGRAMS plot_collision.py DESTINATION "${CMAKE_INSTALL_BINDIR}")
endif()

# ---------------------------------------------------------------------------------------------
# Integration tests (label `example`): the program's CSV against the closed forms and the set
# restitution, and bad arguments refused with nothing written (tests/examples/check_collision.py).
set(_collision_checker "${CMAKE_CURRENT_SOURCE_DIR}/../../tests/examples/check_collision.py")
if((POWDEM_BUILD_TESTS OR BUILD_TESTING) AND EXISTS "${_collision_checker}")
  set(_scratch "${CMAKE_CURRENT_BINARY_DIR}/test-output")
  foreach(_case hertz dashpot elastic-plastic bad-arguments)
    add_test(NAME collision_${_case}
             COMMAND "${COLLISION_PYTHON}" "${_collision_checker}" ${_case} --exe "$<TARGET_FILE:collision>"
                     --dir "${_scratch}/${_case}")
    set_tests_properties(collision_${_case} PROPERTIES LABELS example TIMEOUT 300)
  endforeach()
endif()
