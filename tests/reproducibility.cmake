# Issue 21 item 4: every estimator's output files byte-identical run to run
# and with 1 or 2 solver threads (the programs as a user runs them, on the
# smoke route of the calibration_smoke fixture, tests/calibration.cmake).
if(TARGET wheelins_run AND TARGET wheelins_calibrate)
  wheelins_test(test_reproducibility SOURCES test_reproducibility.cc DEPS wheelins_core
    PROPERTIES FIXTURES_REQUIRED calibration_smoke)
  target_compile_definitions(test_reproducibility PRIVATE
    WHEELINS_REPRO_SMOKE_DIR="${PROJECT_BINARY_DIR}/test_data/smoke"
    WHEELINS_RUN_BIN="$<TARGET_FILE:wheelins_run>"
    WHEELINS_CALIBRATE_BIN="$<TARGET_FILE:wheelins_calibrate>")
  add_dependencies(test_reproducibility wheelins_run wheelins_calibrate)
endif()
