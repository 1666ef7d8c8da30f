# Area "smoother": IMU preintegration and its factors (issue 8).
wheelins_test(test_smoother_preintegration SOURCES test_smoother_preintegration.cc
  DEPS smoother ekf simulator wheelins_testsupport)
# Issue 8 part B: the full-batch smoother (node factors, end to end, bad input).
wheelins_test(test_smoother_batch SOURCES test_smoother_batch.cc DEPS smoother ekf simulator evaluation)
# The front end's gyro axle coupling held by the batch (issue 20).
wheelins_test(test_smoother_coupling SOURCES test_smoother_coupling.cc DEPS smoother ekf simulator)
# The noise-free robot-track1 batch (1968 nodes) takes longer than a unit
# test: DISABLED_ in the discovered list, run here with the label long.
add_test(NAME test_smoother_batch_long COMMAND test_smoother_batch
  --gtest_also_run_disabled_tests --gtest_filter=SmootherBatchLong.*)
set_tests_properties(test_smoother_batch_long PROPERTIES LABELS long)
# Issue 21, item 1: both smoothers across gaps while driving (simulated route;
# the gap factor's Jacobian); the WID version in test_smoother_gaps_wid.
wheelins_test(test_smoother_gaps SOURCES test_smoother_gaps.cc DEPS smoother ekf simulator importers)
# 36 smoother runs over real trials: too slow for the sanitizer stage (long).
wheelins_test(test_smoother_gaps_wid SOURCES test_smoother_gaps_wid.cc DEPS smoother ekf importers simulator
  PROPERTIES LABELS long)
wheelins_test(test_smoother_decisions SOURCES test_smoother_decisions.cc DEPS smoother ekf simulator)
# The several-IMU batch through wheelins_run (docs/vehicle.md).
wheelins_test(test_vehicle_batch SOURCES test_vehicle_batch.cc DEPS simulator wheelins_core)
target_compile_definitions(test_vehicle_batch PRIVATE WHEELINS_RUN_BIN="$<TARGET_FILE:wheelins_run>")
add_dependencies(test_vehicle_batch wheelins_run)
# Gaps and faults of a several-IMU run (issue 20 item 6): a gap in one hub
# bridged by the other, a hub ending early; both estimators through wheelins_run.
wheelins_test(test_vehicle_gaps SOURCES test_vehicle_gaps.cc DEPS simulator estimation wheelins_core)
target_compile_definitions(test_vehicle_gaps PRIVATE WHEELINS_RUN_BIN="$<TARGET_FILE:wheelins_run>")
add_dependencies(test_vehicle_gaps wheelins_run)
# The several-IMU sliding window (docs/vehicle.md "The sliding window").
wheelins_test(test_vehicle_window SOURCES test_vehicle_window.cc DEPS smoother ekf simulator evaluation)
