# Area "calibration": wheelins_calibrate's module (issue 10), on the smoke route.
# The smoke dataset is generated into the build folder by a ctest fixture (the
# same definition and seed as scripts/generate_datasets.sh, so the same
# files), so that the tests run on a fresh clone.
set(WHEELINS_CALIBRATION_SMOKE_DIR ${PROJECT_BINARY_DIR}/test_data/smoke)
add_test(NAME calibration_smoke_dataset
         COMMAND wheelins_simulate --config ${PROJECT_SOURCE_DIR}/data/smoke/simulation.yaml
                 --output ${WHEELINS_CALIBRATION_SMOKE_DIR} --minloglevel=1)
set_tests_properties(calibration_smoke_dataset PROPERTIES FIXTURES_SETUP calibration_smoke)
wheelins_test(test_smoother_calibration SOURCES test_smoother_calibration.cc
  DEPS smoother_calibration smoother ekf wheelins_core
  PROPERTIES FIXTURES_REQUIRED calibration_smoke)
target_compile_definitions(test_smoother_calibration PRIVATE
  WHEELINS_CALIBRATION_SMOKE_DIR="${WHEELINS_CALIBRATION_SMOKE_DIR}")
# The program itself: its outputs written checked (a full disk is an error).
if(TARGET wheelins_calibrate)
  wheelins_test(test_calibrate_app SOURCES test_calibrate_app.cc DEPS
    PROPERTIES FIXTURES_REQUIRED calibration_smoke)
  target_compile_definitions(test_calibrate_app PRIVATE
    WHEELINS_CALIBRATION_SMOKE_DIR="${WHEELINS_CALIBRATION_SMOKE_DIR}"
    WHEELINS_CALIBRATE_BIN="$<TARGET_FILE:wheelins_calibrate>")
  add_dependencies(test_calibrate_app wheelins_calibrate)
endif()
# The HAC covariance of the calibration (smoother/hac_covariance.h).
wheelins_test(test_smoother_hac_covariance SOURCES test_smoother_hac_covariance.cc
  DEPS smoother_calibration smoother ekf)
# Against a GNSS reference (calibration.h step 3g; issue 19 item 8).
wheelins_test(test_calibration_gnss SOURCES test_calibration_gnss.cc
  DEPS smoother_calibration smoother ekf gnss wheelins_core
  PROPERTIES FIXTURES_REQUIRED calibration_smoke)
target_compile_definitions(test_calibration_gnss PRIVATE
  WHEELINS_CALIBRATION_SMOKE_DIR="${WHEELINS_CALIBRATION_SMOKE_DIR}")
