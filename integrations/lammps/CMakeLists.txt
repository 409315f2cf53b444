# powdemplugin.so: pair_style powdem for LAMMPS (README.md). Built standalone,
#   cmake -S integrations/lammps -B build-plugin -DLAMMPS_PREFIX=<prefix of build-lammps>
# (powdem from find_package(powdem CONFIG), e.g. -DCMAKE_PREFIX_PATH=<powdem's install prefix>),
# or from powdem's own tree with -DPOWDEM_LAMMPS_PREFIX=<prefix>, which also adds the tests.
cmake_minimum_required(VERSION 3.21)
project(powdem_lammps_plugin LANGUAGES CXX)

set(LAMMPS_PREFIX "${POWDEM_LAMMPS_PREFIX}" CACHE PATH
    "Install prefix of the LAMMPS build (integrations/lammps/build-lammps --print-prefix)")
if(NOT LAMMPS_PREFIX OR NOT EXISTS "${LAMMPS_PREFIX}/lib/cmake/LAMMPS/LAMMPSConfig.cmake")
  message(FATAL_ERROR "powdem plugin: LAMMPS_PREFIX = '${LAMMPS_PREFIX}' holds no LAMMPS build "
                      "(lib/cmake/LAMMPS/LAMMPSConfig.cmake); run integrations/lammps/build-lammps --print-prefix")
endif()
# LAMMPS's exported target carries the definitions its headers need (LAMMPS_SMALLBIG,
# LAMMPS_EXCEPTIONS) and MPI. A plugin needs more headers than LAMMPS installs (the neighbour
# history fix, the plugin API, the bundled fmt): build-lammps keeps the source tree beside it.
find_package(MPI REQUIRED COMPONENTS CXX)
find_package(LAMMPS CONFIG REQUIRED PATHS "${LAMMPS_PREFIX}" NO_DEFAULT_PATH)
set(LAMMPS_SOURCE_DIR "${LAMMPS_PREFIX}/lammps-src")
if(NOT EXISTS "${LAMMPS_SOURCE_DIR}/fix_neigh_history.h")
  message(FATAL_ERROR "powdem plugin: no LAMMPS source headers in ${LAMMPS_SOURCE_DIR}")
endif()
if(NOT TARGET powdem::powdem)
  find_package(powdem CONFIG REQUIRED)
endif()

add_library(powdemplugin MODULE src/powdem_plugin.cpp src/pair_powdem.cpp src/fix_powdem_nve.cpp
            src/compute_powdem_contacts.cpp)
target_compile_features(powdemplugin PRIVATE cxx_std_20)
target_include_directories(powdemplugin PRIVATE src "${LAMMPS_SOURCE_DIR}")
# The headers only: the symbols come from the lmp or liblammps that loads the plugin.
target_compile_definitions(powdemplugin PRIVATE $<TARGET_PROPERTY:LAMMPS::lammps,INTERFACE_COMPILE_DEFINITIONS>)
target_link_libraries(powdemplugin PRIVATE powdem::powdem MPI::MPI_CXX)
# As powdem's own builds: for this machine, and no fused multiply-add may change a rounding
# (docs/architecture.md), so that the plugin's forces are the engine's to the bit.
set(POWDEM_PLUGIN_ARCH "native" CACHE STRING "-march value of the plugin (empty: the compiler's default)")
target_compile_options(powdemplugin PRIVATE -ffp-contract=off $<$<BOOL:${POWDEM_PLUGIN_ARCH}>:-march=${POWDEM_PLUGIN_ARCH}>)
set_target_properties(powdemplugin PROPERTIES PREFIX "")

if(POWDEM_BUILD_TESTS AND TARGET powdem::powdem AND NOT PROJECT_IS_TOP_LEVEL)
  add_subdirectory(tests)
endif()
