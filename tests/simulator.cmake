# Simulator tests (issue 3): unit tests of the modules (profiles, random
# numbers, route, motion and IMU kinematics against numeric differentiation,
# sensor model, definitions) and the end-to-end acceptance checks
# (mechanization over error-free data, wheel speed, noise statistics,
# determinism).
wheelins_test(test_simulator_units SOURCES test_simulator_units.cc DEPS simulator wheelins_core)
wheelins_test(test_simulator_end_to_end SOURCES test_simulator_end_to_end.cc DEPS simulator wheelins_core)
# The GNSS receiver (issue 19 item 1): class statistics, files, run config
# sections, outages, outliers, determinism, bad keys.
wheelins_test(test_simulator_gnss SOURCES test_simulator_gnss.cc DEPS simulator wheelins_core)
# Several wheel IMUs on one vehicle (issue 20 item 1): rigid truth, yaw rate
# from the rear wheel speeds, mechanization of every (steered) wheel,
# determinism, vehicle.yaml, bad keys, and wheelins_run on each wheel's config.
if(TARGET wheelins_run)
  wheelins_test(test_simulator_vehicle SOURCES test_simulator_vehicle.cc DEPS simulator wheelins_core yaml-cpp)
  target_compile_definitions(test_simulator_vehicle PRIVATE WHEELINS_RUN_BIN="$<TARGET_FILE:wheelins_run>")
  add_dependencies(test_simulator_vehicle wheelins_run)
endif()
