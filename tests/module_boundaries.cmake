# The module boundaries (issue 18): smoother/ neither includes nor links
# ekf/, no estimator depends on an importer, frontend/ and estimation/
# depend on no estimator. The link interfaces are written at generate time
# (one line per library: name, then its LINK_LIBRARIES and
# INTERFACE_LINK_LIBRARIES) for the test to read.
set(WHEELINS_LINKS_FILE ${CMAKE_CURRENT_BINARY_DIR}/module_links.txt)
set(WHEELINS_LINKS_TEXT "")
foreach(lib wheelins_core factors estimation frontend ekf smoother smoother_calibration)
  string(APPEND WHEELINS_LINKS_TEXT
         "${lib} $<JOIN:$<TARGET_PROPERTY:${lib},LINK_LIBRARIES>, > $<JOIN:$<TARGET_PROPERTY:${lib},INTERFACE_LINK_LIBRARIES>, >\n")
endforeach()
file(GENERATE OUTPUT ${WHEELINS_LINKS_FILE} CONTENT "${WHEELINS_LINKS_TEXT}")
wheelins_test(test_module_boundaries SOURCES test_module_boundaries.cc DEPS wheelins_core)
target_compile_definitions(test_module_boundaries PRIVATE
  WHEELINS_LINKS_FILE="${WHEELINS_LINKS_FILE}")
