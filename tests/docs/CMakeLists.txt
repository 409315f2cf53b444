# The HTML reference builds: powdem.docs runs the `docs` target (Doxygen) and checks that the
# main page, the theory page and the pages of known public types were written, so that a broken
# Doxyfile, a missing page or a type Doxygen can no longer parse cannot pass silently.
# Registered only where the `docs` target exists (Doxygen found, POWDEM_BUILD_DOCS).

if(NOT TARGET docs)
  return()
endif()

add_test(NAME powdem.docs
         COMMAND "${CMAKE_COMMAND}" "-DBUILD_DIR=${PROJECT_BINARY_DIR}" "-DHTML_DIR=${POWDEM_DOCS_HTML_DIR}"
                 "-DVERSION=${PROJECT_VERSION}" -P "${CMAKE_CURRENT_SOURCE_DIR}/check_docs.cmake")
# RUN_SERIAL: Doxygen rewrites the whole tree; nothing else may read it meanwhile.
set_tests_properties(powdem.docs PROPERTIES LABELS docs RUN_SERIAL TRUE)
