# examples/powdem_compact: the powdem-compact tool (docs/theory.md section 8: isostatic and closed-die
# compaction, unloading, tension, composites), its plot script and the sweep runner (sweep.py).
#
# Standalone, against an installed powdem:
#   cmake -S examples/powdem_compact -B build-compact -DCMAKE_PREFIX_PATH=<powdem prefix>
#   cmake --build build-compact && build-compact/powdem-compact --help
cmake_minimum_required(VERSION 3.25)
project(powdem_compact LANGUAGES CXX)

if(NOT TARGET powdem::powdem)
  find_package(powdem CONFIG REQUIRED)
endif()
find_package(CLI11 CONFIG REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
find_package(tomlplusplus REQUIRED)  # scene files (Debian: libtomlplusplus-dev)
find_package(OpenMP COMPONENTS CXX)

if(EXISTS "/usr/bin/python3")
  set(_compact_python "/usr/bin/python3")
else()
  find_program(_compact_python NAMES python3 python REQUIRED)
endif()

add_executable(powdem-compact powdem_compact.cpp)
target_link_libraries(powdem-compact PRIVATE powdem::powdem CLI11::CLI11 nlohmann_json::nlohmann_json tomlplusplus::tomlplusplus)
if(OpenMP_CXX_FOUND)
  target_link_libraries(powdem-compact PRIVATE OpenMP::OpenMP_CXX)
endif()
target_compile_features(powdem-compact PRIVATE cxx_std_20)
target_compile_definitions(powdem-compact PRIVATE
  "POWDEM_COMPACT_PLOT_SCRIPT=\"${CMAKE_CURRENT_SOURCE_DIR}/plot_compact.py\"")

if(DEFINED CMAKE_RUNTIME_OUTPUT_DIRECTORY AND NOT CMAKE_RUNTIME_OUTPUT_DIRECTORY STREQUAL "")
  set(_compact_bin_dir "${CMAKE_RUNTIME_OUTPUT_DIRECTORY}")
else()
  set(_compact_bin_dir "${CMAKE_CURRENT_BINARY_DIR}")
endif()
configure_file(plot_compact.py "${_compact_bin_dir}/plot_compact.py" COPYONLY)
# powdem-sweep is run as a program from the build tree, as when installed: it keeps the run bit.
configure_file(sweep.py "${_compact_bin_dir}/powdem-sweep" COPYONLY
               FILE_PERMISSIONS OWNER_READ OWNER_WRITE OWNER_EXECUTE GROUP_READ GROUP_EXECUTE WORLD_READ WORLD_EXECUTE)

if(NOT TARGET powdem)
  include(GNUInstallDirs)
  install(TARGETS powdem-compact RUNTIME DESTINATION "${CMAKE_INSTALL_BINDIR}")
  install(PROGRAMS plot_compact.py DESTINATION "${CMAKE_INSTALL_BINDIR}")
  install(PROGRAMS sweep.py DESTINATION "${CMAKE_INSTALL_BINDIR}" RENAME powdem-sweep)
endif()

# ---------------------------------------------------------------------------------------------
# Integration tests (label `example`; small sizes, a few minutes in all): check_compact.py runs
# the tool in a scratch folder and checks the files and the physics of each summary.
if(POWDEM_BUILD_TESTS OR BUILD_TESTING)
  set(_checker "${CMAKE_CURRENT_SOURCE_DIR}/check_compact.py")
  set(_scratch "${CMAKE_CURRENT_BINARY_DIR}/test-output")
  set(_exe "$<TARGET_FILE:powdem-compact>")
  foreach(_case IN ITEMS isostatic closed_die_proportional closed_die_non_proportional composite pair_friction polydisperse cohesionless
                         elastic resume compacted_reuse threads bad_input sweep float)
    add_test(NAME powdem_compact_${_case}
             COMMAND "${_compact_python}" "${_checker}" ${_case} --exe "${_exe}"
                     --sweep "${CMAKE_CURRENT_SOURCE_DIR}/sweep.py" --dir "${_scratch}/${_case}")
    set_tests_properties(powdem_compact_${_case} PROPERTIES LABELS example TIMEOUT 900)
  endforeach()
endif()

# powdem-sweep without a simulation (label `example`, seconds): check_sweep.py writes a fake
# powdem-compact into its scratch folder and checks bad plans, broken summaries, failed jobs and the
# run bit of the built powdem-sweep. The real quick sweep is powdem_compact_sweep above.
if(POWDEM_BUILD_TESTS OR BUILD_TESTING)
  foreach(_case IN ITEMS bad_plan bad_folder run_bit broken_summary failed_job lost_compaction other_inputs)
    add_test(NAME powdem_sweep_${_case}
             COMMAND "${_compact_python}" "${CMAKE_CURRENT_SOURCE_DIR}/check_sweep.py" ${_case}
                     --sweep "${CMAKE_CURRENT_SOURCE_DIR}/sweep.py" --built "${_compact_bin_dir}/powdem-sweep"
                     --dir "${_scratch}/sweep_${_case}")
    set_tests_properties(powdem_sweep_${_case} PROPERTIES LABELS example TIMEOUT 120)
  endforeach()
endif()

# The reliability review's findings, one check each (label example; seconds): values, scene
# files and output folders (check_reliability.py).
if(POWDEM_BUILD_TESTS OR BUILD_TESTING)
  foreach(_case IN ITEMS values scene_file folder)
    add_test(NAME powdem_compact_reliability_${_case}
             COMMAND "${_compact_python}" "${CMAKE_CURRENT_SOURCE_DIR}/check_reliability.py" ${_case} --exe "${_exe}"
                     --dir "${_scratch}/reliability_${_case}")
    set_tests_properties(powdem_compact_reliability_${_case} PROPERTIES LABELS example TIMEOUT 900)
  endforeach()
endif()

# The convergence study of docs/validation.md at a small size (label validation): the script, its
# GNU parallel path and its tables; the full study is `convergence.py` without --quick.
if(POWDEM_BUILD_TESTS OR BUILD_TESTING)
  add_test(NAME powdem_compact_convergence_quick
           COMMAND "${_compact_python}" "${CMAKE_CURRENT_SOURCE_DIR}/convergence.py" --quick --exe "${_exe}"
                   --out "${_scratch}/convergence_quick")
  set_tests_properties(powdem_compact_convergence_quick PROPERTIES LABELS "example;validation" TIMEOUT 900)
endif()

# docs/validation.md's comparison of 4000 against 400 particles: size_effect.py run again on the
# committed seed-scatter tables must give the committed record (label docs; seconds).
if(POWDEM_BUILD_TESTS OR BUILD_TESTING)
  set(_data "${CMAKE_CURRENT_SOURCE_DIR}/../../docs/validation/data")
  add_test(NAME powdem_compact_size_effect_record
           COMMAND sh -c "\"$0\" \"$1\" --small \"$2/scatter400.csv\" --large \"$2/scatter4000.csv\" --out \"$3\" && cmp \"$3\" \"$2/size_effect_400_4000.md\""
                   "${_compact_python}" "${CMAKE_CURRENT_SOURCE_DIR}/size_effect.py" "${_data}" "${_scratch}/size_effect.md")
  set_tests_properties(powdem_compact_size_effect_record PROPERTIES LABELS docs TIMEOUT 60)
endif()

# The onset study (quasi-static compaction through jamming, converged in its approach rate) and the
# closed-die study of docs/validation.md (label validation). onset.py --quick is the suite's
# 400-particle convergence case: the frictional onset at 30 and 10 1/s must agree; closed_die.py
# --quick checks at 150 particles that the non-proportional ratio is above the proportional one.
if(POWDEM_BUILD_TESTS OR BUILD_TESTING)
  add_test(NAME powdem_compact_onset_quick
           COMMAND "${_compact_python}" "${CMAKE_CURRENT_SOURCE_DIR}/onset.py" --quick --jobs 2 --exe "${_exe}"
                   --out "${_scratch}/onset_quick")
  set_tests_properties(powdem_compact_onset_quick PROPERTIES LABELS "example;validation" TIMEOUT 900 PROCESSORS 2)
  add_test(NAME powdem_compact_closed_die_quick
           COMMAND "${_compact_python}" "${CMAKE_CURRENT_SOURCE_DIR}/closed_die.py" --quick --jobs 2 --exe "${_exe}"
                   --out "${_scratch}/closed_die_quick")
  set_tests_properties(powdem_compact_closed_die_quick PROPERTIES LABELS "example;validation" TIMEOUT 900 PROCESSORS 2)
endif()

# The speed-accuracy study of benchmarks/speed_accuracy (issue 5) at tiny sizes (label validation):
# its GNU parallel path, the CSV and PNGs, the reference's zero error against itself, the error
# growing with the strain rate and a quasi-static cell in the stability map. Registered here
# because benchmarks/ is not part of CTest; absent in a standalone build of this folder.
set(_speed_accuracy "${CMAKE_CURRENT_SOURCE_DIR}/../../benchmarks/speed_accuracy/speed_accuracy.py")
if((POWDEM_BUILD_TESTS OR BUILD_TESTING) AND EXISTS "${_speed_accuracy}")
  add_test(NAME speed_accuracy_quick
           COMMAND "${_compact_python}" "${_speed_accuracy}" --quick --fresh --jobs 1 --exe "${_exe}"
                   --out "${_scratch}/speed_accuracy_quick")
  set_tests_properties(speed_accuracy_quick PROPERTIES LABELS validation TIMEOUT 900)
endif()
