# examples/compaction: isostatic compaction of a random packing of the paper's Fig. 3 material to D0,
# unloading to zero mean pressure and isostatic tension to failure (compaction_demo.cpp).
#
# In the powdem tree examples/CMakeLists.txt adds this folder. Standalone, against an installed powdem:
#   cmake -S examples/compaction -B build-compaction -DCMAKE_PREFIX_PATH=<powdem prefix>
#   cmake --build build-compaction && (cd /some/dir && <build-compaction>/compaction_demo)
cmake_minimum_required(VERSION 3.25)
project(compaction_demo LANGUAGES CXX)

if(NOT TARGET powdem::powdem)
  find_package(powdem CONFIG REQUIRED)
endif()
find_package(CLI11 CONFIG REQUIRED)
find_package(nlohmann_json 3 REQUIRED)

# The interpreter for the plot (and the test checker): Debian's /usr/bin/python3, which sees the
# python3-matplotlib package, rather than whichever python3 comes first on PATH.
if(EXISTS "/usr/bin/python3")
  set(_compaction_python "/usr/bin/python3")
else()
  find_program(_compaction_python_found NAMES python3 python)
  set(_compaction_python "${_compaction_python_found}")
  if(NOT _compaction_python)
    set(_compaction_python "python3")
  endif()
endif()
set(COMPACTION_PYTHON "${_compaction_python}" CACHE FILEPATH
    "python3 with matplotlib that compaction_demo runs for its plot (--python overrides it)")

add_executable(compaction_demo compaction_demo.cpp)
target_link_libraries(compaction_demo PRIVATE powdem::powdem CLI11::CLI11 nlohmann_json::nlohmann_json)
target_compile_features(compaction_demo PRIVATE cxx_std_20)
# The program looks for plot_compaction.py beside itself first (the copy below, or an installed
# pair), then at the source path compiled in here.
target_compile_definitions(compaction_demo PRIVATE
  "COMPACTION_PLOT_SCRIPT=\"${CMAKE_CURRENT_SOURCE_DIR}/plot_compaction.py\""
  "COMPACTION_PYTHON=\"${COMPACTION_PYTHON}\"")

if(DEFINED CMAKE_RUNTIME_OUTPUT_DIRECTORY AND NOT CMAKE_RUNTIME_OUTPUT_DIRECTORY STREQUAL "")
  set(_compaction_bin_dir "${CMAKE_RUNTIME_OUTPUT_DIRECTORY}")
else()
  set(_compaction_bin_dir "${CMAKE_CURRENT_BINARY_DIR}")
endif()
configure_file(plot_compaction.py "${_compaction_bin_dir}/plot_compaction.py" COPYONLY)

# Standalone builds can install the program with its script beside it (off in the powdem tree,
# whose install is the library package only).
if(NOT TARGET powdem)
  include(GNUInstallDirs)
  install(TARGETS compaction_demo RUNTIME DESTINATION "${CMAKE_INSTALL_BINDIR}")
  install(PROGRAMS plot_compaction.py DESTINATION "${CMAKE_INSTALL_BINDIR}")
endif()

# ---------------------------------------------------------------------------------------------
# Tests (label `example`): check_compaction.py runs the program in a fresh scratch folder of the
# build tree and checks its exit code, its files and the physics of its summary.
if(POWDEM_BUILD_TESTS OR BUILD_TESTING)
  set(_checker "${CMAKE_CURRENT_SOURCE_DIR}/check_compaction.py")
  set(_scratch "${CMAKE_CURRENT_BINARY_DIR}/test-output")
  # The full default demo (400 particles to D0 = 0.80): well under a minute on one core.
  add_test(NAME compaction_demo_default
           COMMAND "${COMPACTION_PYTHON}" "${_checker}" run --exe "$<TARGET_FILE:compaction_demo>"
                   --dir "${_scratch}/default")
  # Cohesionless (w = 0): unloading keeps no adhesive neck, so the springback is Eq. 18's and the
  # tension has no strength to speak of; a smaller, looser-target packing keeps it short.
  add_test(NAME compaction_demo_cohesionless
           COMMAND "${COMPACTION_PYTHON}" "${_checker}" run --exe "$<TARGET_FILE:compaction_demo>"
                   --dir "${_scratch}/cohesionless" --cohesionless
                   -- --particles 200 --relative-density 0.75 --work-of-adhesion 0 --seed 7 --no-plot)
  # Bad arguments exit with 2 and name the option; --help documents the rate and the mass scaling.
  add_test(NAME compaction_demo_arguments
           COMMAND "${COMPACTION_PYTHON}" "${_checker}" arguments --exe "$<TARGET_FILE:compaction_demo>"
                   --dir "${_scratch}/arguments")
  set_tests_properties(compaction_demo_default compaction_demo_cohesionless compaction_demo_arguments
                       PROPERTIES LABELS example TIMEOUT 600)
endif()
