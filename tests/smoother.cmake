# Area "smoother": IMU preintegration and its factors (issue 8).
wheelins_test(test_smoother_preintegration SOURCES test_smoother_preintegration.cc
  DEPS smoother simulator wheelins_testsupport)
# Issue 8 part B: the full-batch smoother (node factors, end to end, bad input).
wheelins_test(test_smoother_batch SOURCES test_smoother_batch.cc DEPS smoother simulator evaluation)
