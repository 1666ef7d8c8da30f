# GNSS position aiding (issue 19; gnss/gnss_source.h, docs/gnss.md): the
# registration and its keys, and the EKF, the batch and the window on the
# simulated smoke route with its receiver (fixes used, an outage withheld
# and written, an outlier gated and down-weighted). gnss_registration: the
# kind registered at static initialisation, as in wheelins_run, so that a
# test run alone (ctest: one process per test) finds it in the registry.
wheelins_test(test_gnss_aiding SOURCES test_gnss_aiding.cc
  DEPS gnss gnss_registration ekf smoother simulator)
