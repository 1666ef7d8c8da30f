# GNSS position aiding (issue 19; gnss/gnss_source.h, docs/gnss.md): the
# registration and its keys, and the EKF, the batch and the window on the
# simulated smoke route with its receiver (fixes used, an outage withheld
# and written, an outlier gated and down-weighted).
wheelins_test(test_gnss_aiding SOURCES test_gnss_aiding.cc
  DEPS gnss ekf smoother simulator)
