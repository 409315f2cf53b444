# tests/readers: the LAMMPS dump and the VTK snapshot of a small run read back by real readers,
# ASE (Debian's python3-ase, the reader of `lammps-dump-text`) and meshio (python3-meshio, the
# legacy VTK reader), against what the writer recorded (write_snapshots.cpp, check_readers.py).
# Label unit: it takes a second. Registered only where python3 has both modules.
find_package(nlohmann_json 3 REQUIRED)
add_executable(powdem_snapshot_writer write_snapshots.cpp)
target_link_libraries(powdem_snapshot_writer PRIVATE powdem::powdem nlohmann_json::nlohmann_json)
if(COMMAND powdem_target_dev_options)
  powdem_target_dev_options(powdem_snapshot_writer)
endif()

set(_readers_ok FALSE)
if(POWDEM_PYTHON3)
  execute_process(COMMAND "${POWDEM_PYTHON3}" -c "import ase.io, meshio" RESULT_VARIABLE _rc OUTPUT_QUIET ERROR_QUIET)
  if(_rc EQUAL 0)
    set(_readers_ok TRUE)
  endif()
endif()
if(_readers_ok)
  set(_dir "${CMAKE_CURRENT_BINARY_DIR}/test-output")
  add_test(NAME readers/lammps_dump_and_vtk
           COMMAND "${POWDEM_PYTHON3}" "${CMAKE_CURRENT_SOURCE_DIR}/check_readers.py"
                   --writer "$<TARGET_FILE:powdem_snapshot_writer>" --dir "${_dir}")
  set_tests_properties(readers/lammps_dump_and_vtk PROPERTIES LABELS unit TIMEOUT 300)
else()
  message(STATUS "powdem: no python3 with ase and meshio (python3-ase, python3-meshio): readers/lammps_dump_and_vtk not registered")
endif()
