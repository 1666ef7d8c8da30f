# Area "calibration": wheelins_calibrate's module (issue 10), on the smoke route.
wheelins_test(test_smoother_calibration SOURCES test_smoother_calibration.cc
  DEPS smoother_calibration smoother wheelins_core)
