# Area "smoother", sliding window (issue 9): marginalization and the window.
wheelins_test(test_smoother_marginalization SOURCES test_smoother_marginalization.cc DEPS smoother)
wheelins_test(test_smoother_window SOURCES test_smoother_window.cc DEPS smoother ekf simulator)
# Monte-Carlo NEES (20 simulated smoke runs per case, in memory): label long.
add_executable(test_smoother_window_nees test_smoother_window_nees.cc)
target_link_libraries(test_smoother_window_nees PRIVATE smoother ekf simulator GTest::gtest GTest::gtest_main)
target_compile_options(test_smoother_window_nees PRIVATE ${WHEELINS_WARNINGS})
target_include_directories(test_smoother_window_nees PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
target_compile_definitions(test_smoother_window_nees PRIVATE WHEELINS_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
add_test(NAME test_smoother_window_nees COMMAND test_smoother_window_nees)
set_tests_properties(test_smoother_window_nees PROPERTIES LABELS long)
