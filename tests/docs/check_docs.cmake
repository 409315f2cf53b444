# Builds the `docs` target and checks what it wrote.
#
#   cmake -DBUILD_DIR=<build tree> -DHTML_DIR=<html dir> -DVERSION=<x.y.z> -P check_docs.cmake
cmake_minimum_required(VERSION 3.25)

foreach(_var IN ITEMS BUILD_DIR HTML_DIR VERSION)
  if(NOT DEFINED ${_var})
    message(FATAL_ERROR "check_docs.cmake: ${_var} not set")
  endif()
endforeach()

get_filename_component(HTML_DIR "${HTML_DIR}" ABSOLUTE)

execute_process(COMMAND "${CMAKE_COMMAND}" --build "${BUILD_DIR}" --target docs
                RESULT_VARIABLE _rc OUTPUT_VARIABLE _out ERROR_VARIABLE _err)
if(NOT _rc EQUAL 0)
  message(NOTICE "${_out}\n${_err}")
  message(FATAL_ERROR "the docs target failed (exit ${_rc})")
endif()

# Each page, and a text it must contain (the page is about what its name says).
set(_pages
  "index.html|powdem"                                  # main page (README.md)
  "classpowdem_1_1_simulation.html|Simulation"         # the engine's class
  "classpowdem_1_1_contact_model.html|ContactModel"    # a normal and a tangential law composed
  "classpowdem_1_1_elastic_plastic_adhesive.html|ElasticPlasticAdhesive"
  "md_docs_theory.html|Eq. 11"                         # the theory the code cites
  "md_docs_architecture.html|Layers"
  "md_docs_concepts_index.html|NormalLaw")
set(_missing "")
foreach(_entry IN LISTS _pages)
  string(REPLACE "|" ";" _entry "${_entry}")
  list(GET _entry 0 _file)
  list(GET _entry 1 _needle)
  if(NOT EXISTS "${HTML_DIR}/${_file}")
    string(APPEND _missing "  ${_file}: not written\n")
    continue()
  endif()
  file(READ "${HTML_DIR}/${_file}" _html)
  string(FIND "${_html}" "${_needle}" _at)
  if(_at EQUAL -1)
    string(APPEND _missing "  ${_file}: does not contain '${_needle}'\n")
  endif()
endforeach()
# The project number is configured from the CMake project version.
file(READ "${HTML_DIR}/index.html" _index)
string(FIND "${_index}" "${VERSION}" _at)
if(_at EQUAL -1)
  string(APPEND _missing "  index.html: does not show the version ${VERSION}\n")
endif()
if(NOT _missing STREQUAL "")
  file(GLOB _written RELATIVE "${HTML_DIR}" "${HTML_DIR}/md_*.html" "${HTML_DIR}/class*.html")
  list(LENGTH _written _n)
  message(FATAL_ERROR "the HTML reference in ${HTML_DIR} is incomplete:\n${_missing}"
                      "(${_n} md_*/class* pages were written)")
endif()
file(GLOB _classes "${HTML_DIR}/class*.html")
list(LENGTH _classes _n)
message(STATUS "HTML reference ${VERSION}: index, theory, architecture, concepts and ${_n} class pages in ${HTML_DIR}")
