# examples/contact_curve: one contact driven through a path of overlaps (see contact_curve.cpp).
#
# In the powdem tree examples/CMakeLists.txt adds this folder. Standalone, against an installed powdem:
#   cmake -S examples/contact_curve -B build-cc -DCMAKE_PREFIX_PATH=<powdem prefix>
#   cmake --build build-cc && (cd /some/dir && <build-cc>/contact_curve)
cmake_minimum_required(VERSION 3.25)
project(contact_curve LANGUAGES CXX)

if(NOT TARGET powdem::powdem)
  find_package(powdem CONFIG REQUIRED)
endif()
find_package(CLI11 CONFIG REQUIRED)

# The interpreter for the plot (and the test checker): Debian's /usr/bin/python3, which sees the
# python3-matplotlib package, rather than whichever python3 comes first on PATH.
if(EXISTS "/usr/bin/python3")
  set(_contact_curve_python "/usr/bin/python3")
else()
  find_program(_contact_curve_python_found NAMES python3 python)
  set(_contact_curve_python "${_contact_curve_python_found}")
  if(NOT _contact_curve_python)
    set(_contact_curve_python "python3")
  endif()
endif()
set(CONTACT_CURVE_PYTHON "${_contact_curve_python}" CACHE FILEPATH
    "python3 with matplotlib that contact_curve runs for its plots (--python overrides it)")

add_executable(contact_curve contact_curve.cpp)
target_link_libraries(contact_curve PRIVATE powdem::powdem CLI11::CLI11)
target_compile_features(contact_curve PRIVATE cxx_std_20)
# The program looks for plot_contact_curve.py beside itself first (the copy below, or an installed
# pair), then at the source path compiled in here.
target_compile_definitions(contact_curve PRIVATE
  "CONTACT_CURVE_PLOT_SCRIPT=\"${CMAKE_CURRENT_SOURCE_DIR}/plot_contact_curve.py\""
  "CONTACT_CURVE_PYTHON=\"${CONTACT_CURVE_PYTHON}\"")

if(DEFINED CMAKE_RUNTIME_OUTPUT_DIRECTORY AND NOT CMAKE_RUNTIME_OUTPUT_DIRECTORY STREQUAL "")
  set(_contact_curve_bin_dir "${CMAKE_RUNTIME_OUTPUT_DIRECTORY}")
else()
  set(_contact_curve_bin_dir "${CMAKE_CURRENT_BINARY_DIR}")
endif()
# configure_file re-copies whenever the script changes (it is a configure dependency).
configure_file(plot_contact_curve.py "${_contact_curve_bin_dir}/plot_contact_curve.py" COPYONLY)

# Standalone builds can install the program with its script beside it (off in the powdem tree,
# whose install is the library package only).
if(NOT TARGET powdem)
  include(GNUInstallDirs)
  install(TARGETS contact_curve RUNTIME DESTINATION "${CMAKE_INSTALL_BINDIR}")
  install(PROGRAMS plot_contact_curve.py DESTINATION "${CMAKE_INSTALL_BINDIR}")
endif()

# ---------------------------------------------------------------------------------------------
# Integration tests (label `example`): run the program in fresh scratch folders of the build tree,
# then check its output against docs/theory.md with tests/examples/check_contact_curve.py.
set(_contact_curve_test_dir "${CMAKE_CURRENT_SOURCE_DIR}/../../tests/examples")
if((POWDEM_BUILD_TESTS OR BUILD_TESTING) AND EXISTS "${_contact_curve_test_dir}/check_contact_curve.py")
  set(_checker "${_contact_curve_test_dir}/check_contact_curve.py")
  set(_runner "${_contact_curve_test_dir}/run_in_clean_dir.cmake")
  set(_scratch "${CMAKE_CURRENT_BINARY_DIR}/test-output")
  set(_partial_path "0,1,0.95,1,1.05,sep,0.97,sep")

  # The paper's Fig. 3 contact: no arguments at all.
  add_test(NAME contact_curve_default
           COMMAND "${CMAKE_COMMAND}" "-DEXE=$<TARGET_FILE:contact_curve>" "-DWORK_DIR=${_scratch}/default"
                   -P "${_runner}")
  set_tests_properties(contact_curve_default PROPERTIES FIXTURES_SETUP contact_curve_default_output)
  add_test(NAME contact_curve_default_check
           COMMAND "${CONTACT_CURVE_PYTHON}" "${_checker}" default --dir "${_scratch}/default")
  set_tests_properties(contact_curve_default_check PROPERTIES FIXTURES_REQUIRED contact_curve_default_output)

  # Partial unload-reload, plastic reloading past h0, snap, re-contact and a second separation.
  add_test(NAME contact_curve_partial
           COMMAND "${CMAKE_COMMAND}" "-DEXE=$<TARGET_FILE:contact_curve>" "-DWORK_DIR=${_scratch}/partial"
                   "-DARGS=--path|${_partial_path}" -P "${_runner}")
  set_tests_properties(contact_curve_partial PROPERTIES FIXTURES_SETUP contact_curve_partial_output)
  add_test(NAME contact_curve_partial_check
           COMMAND "${CONTACT_CURVE_PYTHON}" "${_checker}" partial --dir "${_scratch}/partial"
                   --path "${_partial_path}"
                   --expect-states "elastic,plastic,unloading,plastic,unloading,detached,reformed,detached")
  set_tests_properties(contact_curve_partial_check PROPERTIES FIXTURES_REQUIRED contact_curve_partial_output)

  # Bad arguments exit with 2, name the option and its range, and write nothing; other laws and
  # materials run and are right.
  add_test(NAME contact_curve_bad_arguments
           COMMAND "${CONTACT_CURVE_PYTHON}" "${_checker}" bad-arguments --exe "$<TARGET_FILE:contact_curve>"
                   --dir "${_scratch}/bad-arguments")
  # Both ends of every option's documented range run and give finite curves.
  add_test(NAME contact_curve_range_ends
           COMMAND "${CONTACT_CURVE_PYTHON}" "${_checker}" range-ends --exe "$<TARGET_FILE:contact_curve>"
                   --dir "${_scratch}/range-ends")
  add_test(NAME contact_curve_variants
           COMMAND "${CONTACT_CURVE_PYTHON}" "${_checker}" variants --exe "$<TARGET_FILE:contact_curve>"
                   --dir "${_scratch}/variants")

  set_tests_properties(contact_curve_default contact_curve_default_check contact_curve_partial
                       contact_curve_partial_check contact_curve_bad_arguments contact_curve_range_ends contact_curve_variants
                       PROPERTIES LABELS example TIMEOUT 300)
endif()
