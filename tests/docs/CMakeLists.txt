# The documentation stays whole:
#   powdem.docs.citations  every "Eq. N" and "docs/theory.md section N" cited in include/,
#                          examples/, tests/, benchmarks/ and docs/ exists in docs/theory.md
#                          (check_citations.py; needs only Python 3);
#   powdem.docs            the `docs` target (Doxygen) builds and writes the main page, the
#                          theory, architecture and concept pages and the pages of known public
#                          types (check_docs.cmake), so a broken Doxyfile, a lost page or a type
#                          Doxygen can no longer parse cannot pass silently. Registered only where
#                          the target exists (Doxygen found, POWDEM_BUILD_DOCS).

if(POWDEM_PYTHON3)
  add_test(NAME powdem.docs.citations
           COMMAND "${POWDEM_PYTHON3}" "${CMAKE_CURRENT_SOURCE_DIR}/check_citations.py" "${PROJECT_SOURCE_DIR}")
  set_tests_properties(powdem.docs.citations PROPERTIES LABELS "docs;unit")
else()
  message(STATUS "powdem: no python3, the test powdem.docs.citations is not registered")
endif()

if(NOT TARGET docs)
  return()
endif()

add_test(NAME powdem.docs
         COMMAND "${CMAKE_COMMAND}" "-DBUILD_DIR=${PROJECT_BINARY_DIR}" "-DHTML_DIR=${POWDEM_DOCS_HTML_DIR}"
                 "-DVERSION=${PROJECT_VERSION}" -P "${CMAKE_CURRENT_SOURCE_DIR}/check_docs.cmake")
# RUN_SERIAL: the test builds in the build tree (as powdem.headers.compile does) and Doxygen
# rewrites the whole HTML tree; nothing else may run meanwhile.
set_tests_properties(powdem.docs PROPERTIES LABELS docs RUN_SERIAL TRUE)
