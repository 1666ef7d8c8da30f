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
