# Area "mech": analytic motions and their exact averaged IMU samples (the
# reusable test-support library, also the smoke dataset until the simulator
# lands) and the mechanization tests on them.
add_library(wheelins_testsupport
  ${CMAKE_CURRENT_SOURCE_DIR}/analytic_motion.cc
  ${CMAKE_CURRENT_SOURCE_DIR}/support/smoke_motion.cc)
add_library(wheelins::wheelins_testsupport ALIAS wheelins_testsupport)
target_include_directories(wheelins_testsupport PUBLIC
  ${CMAKE_CURRENT_SOURCE_DIR}
  ${CMAKE_CURRENT_SOURCE_DIR}/support)
target_link_libraries(wheelins_testsupport PUBLIC wheelins_core)
target_compile_options(wheelins_testsupport PRIVATE ${WHEELINS_WARNINGS})

wheelins_test(test_mechanization SOURCES test_mechanization.cc DEPS wheelins_testsupport)
