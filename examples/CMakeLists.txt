# powdem examples: every subfolder examples/<name>/ with a CMakeLists.txt is added.
#
# Works two ways:
#   in the tree:  the top-level CMakeLists.txt adds this folder (POWDEM_BUILD_EXAMPLES=ON);
#                 powdem::powdem is the in-tree target and executables land in <build>/bin/.
#   standalone:   cmake -S examples -B <dir> -DCMAKE_PREFIX_PATH=<powdem install prefix>
#                 finds the installed package (the CTest test powdem.package.examples.* does this).
# Each examples/<name>/CMakeLists.txt starts with
#   if(NOT TARGET powdem::powdem) find_package(powdem CONFIG REQUIRED) endif()
# so it can also be configured on its own.
cmake_minimum_required(VERSION 3.25)
project(powdem_examples LANGUAGES CXX)

if(NOT TARGET powdem::powdem)
  find_package(powdem CONFIG REQUIRED)
endif()

if(COMMAND powdem_enable_dev_options)  # in the tree: warnings (and sanitizers if asked)
  powdem_enable_dev_options()
endif()
if(NOT DEFINED CMAKE_RUNTIME_OUTPUT_DIRECTORY)
  # One well-known place for the example programs (scripts/demo runs them from there).
  set(CMAKE_RUNTIME_OUTPUT_DIRECTORY "${CMAKE_BINARY_DIR}/bin")
endif()

file(GLOB _lists CONFIGURE_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/*/CMakeLists.txt")
list(SORT _lists)
foreach(_list IN LISTS _lists)
  get_filename_component(_dir "${_list}" DIRECTORY)
  add_subdirectory("${_dir}")
endforeach()
