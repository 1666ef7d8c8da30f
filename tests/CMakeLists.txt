# Tests: one GoogleTest executable per module, run by ctest.
# wheelins_test(name SOURCES ... DEPS ...)
function(wheelins_test name)
  cmake_parse_arguments(ARG "" "" "SOURCES;DEPS;PROPERTIES" ${ARGN})
  add_executable(${name} ${ARG_SOURCES})
  target_link_libraries(${name} PRIVATE ${ARG_DEPS} GTest::gtest GTest::gtest_main)
  target_include_directories(${name} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
  target_compile_options(${name} PRIVATE ${WHEELINS_WARNINGS})
  target_compile_definitions(${name} PRIVATE
    WHEELINS_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
    WHEELINS_TEST_DATA_DIR="${CMAKE_CURRENT_SOURCE_DIR}/data")
  if(ARG_PROPERTIES)
    gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES ${ARG_PROPERTIES})
  else()
    gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60)
  endif()
endfunction()

wheelins_test(test_rotation SOURCES test_rotation.cc DEPS wheelins_core)

# Each area of the toolkit registers its tests in a fragment tests/<area>.cmake.
file(GLOB WHEELINS_TEST_FRAGMENTS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cmake)
foreach(fragment ${WHEELINS_TEST_FRAGMENTS})
  include(${fragment})
endforeach()
