# Area "ekf": the Wheel-INS error-state EKF (ekf/).
wheelins_test(test_ekf_core SOURCES test_ekf_core.cc DEPS ekf wheelins_testsupport)
wheelins_test(test_ekf_parts SOURCES test_ekf_parts.cc DEPS ekf wheelins_testsupport)
wheelins_test(test_ekf_smoke SOURCES test_ekf_smoke.cc DEPS ekf wheelins_testsupport)
# Monte-Carlo NEES (20 simulated runs of the smoke route, in memory).
wheelins_test(test_ekf_nees SOURCES test_ekf_nees.cc DEPS ekf simulator)
# Issue 12: the stationary detector on bias-corrected rates (a MEMS bias, vibration at rest).
wheelins_test(test_ekf_stationary SOURCES test_ekf_stationary.cc DEPS ekf)
# Issue 12 item 7: the gyro axle-coupling states, end to end on a simulated worst case.
wheelins_test(test_ekf_coupling SOURCES test_ekf_coupling.cc DEPS ekf simulator)
# The first-estimate transition (EkfOptions::first_estimate_jacobians).
wheelins_test(test_ekf_first_estimate SOURCES test_ekf_first_estimate.cc DEPS ekf simulator wheelins_testsupport)
wheelins_test(test_ekf_vehicle SOURCES test_ekf_vehicle.cc DEPS ekf simulator evaluation)
