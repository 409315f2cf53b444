# The HTML reference: `cmake --build <build> --target docs` runs Doxygen on include/ and the
# Markdown pages (README.md as the main page, docs/*.md, docs/concepts/*.md) and writes
# <build>/docs/html/index.html. The target exists only when Doxygen is found (Debian: doxygen).
#
# docs/Doxyfile.in is configured here with the project's version and paths. Graphviz is not
# needed (HAVE_DOT = NO).

include_guard(GLOBAL)

find_package(Doxygen QUIET)
if(NOT DOXYGEN_FOUND)
  message(STATUS "powdem: Doxygen not found, no `docs` target (install doxygen for the HTML reference)")
  return()
endif()

set(POWDEM_DOCS_OUTPUT_DIR "${PROJECT_BINARY_DIR}/docs")
set(POWDEM_DOCS_HTML_DIR "${POWDEM_DOCS_OUTPUT_DIR}/html")
configure_file("${PROJECT_SOURCE_DIR}/docs/Doxyfile.in" "${POWDEM_DOCS_OUTPUT_DIR}/Doxyfile" @ONLY)

# Always re-run (Doxygen has no dependency scan); it takes a few seconds. The old tree is removed
# first, so that a page of a type that no longer exists cannot linger and pass the docs test.
add_custom_target(docs
  COMMAND "${CMAKE_COMMAND}" -E rm -rf "${POWDEM_DOCS_HTML_DIR}"
  COMMAND Doxygen::doxygen "${POWDEM_DOCS_OUTPUT_DIR}/Doxyfile"
  COMMAND "${CMAKE_COMMAND}" -E echo "powdem: HTML reference in ${POWDEM_DOCS_HTML_DIR}/index.html"
  WORKING_DIRECTORY "${PROJECT_SOURCE_DIR}"
  COMMENT "Doxygen ${DOXYGEN_VERSION}: powdem ${PROJECT_VERSION} reference"
  VERBATIM)
message(STATUS "powdem: Doxygen ${DOXYGEN_VERSION} found, `docs` target writes ${POWDEM_DOCS_HTML_DIR}")
