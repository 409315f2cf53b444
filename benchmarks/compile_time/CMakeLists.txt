# benchmarks/compile_time: what a translation unit using powdem costs to compile, as a ratio to
# <Eigen/Dense> alone (compile_time.py, RESULTS.md). Not built by default and not a test:
#   cmake --build build --target powdem_compile_time
# runs the script with this build's compiler and Release flags.
find_program(POWDEM_COMPILE_TIME_PYTHON NAMES python3 PATHS /usr/bin NO_DEFAULT_PATH)
if(POWDEM_COMPILE_TIME_PYTHON)
  add_custom_target(powdem_compile_time
    COMMAND "${POWDEM_COMPILE_TIME_PYTHON}" "${CMAKE_CURRENT_SOURCE_DIR}/compile_time.py"
            --compiler "${CMAKE_CXX_COMPILER}"
            --json "${CMAKE_CURRENT_BINARY_DIR}/compile_time.json"
    USES_TERMINAL
    COMMENT "Compile-time ratios to <Eigen/Dense> (benchmarks/compile_time)")
endif()
