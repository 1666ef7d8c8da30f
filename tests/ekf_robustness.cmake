# Area "ekf", robustness (issue 12): gaps while driving (re-acquisition of the
# wheel angle from gravity), the divergence monitor, original-layout configs.
wheelins_test(test_ekf_reacquisition SOURCES test_ekf_reacquisition.cc DEPS ekf simulator)
wheelins_test(test_ekf_gaps SOURCES test_ekf_gaps.cc DEPS ekf simulator importers)
# The WID rear hubs (skipped when ../shared/data/wid is absent).
wheelins_test(test_ekf_gaps_wid SOURCES test_ekf_gaps_wid.cc DEPS ekf importers simulator)
wheelins_test(test_ekf_original_layout SOURCES test_ekf_original_layout.cc DEPS ekf simulator evaluation)
# A gap in a file read through an original Wheel-INS config costs what the
# native run pays (issue 21 item 3; the WID part skipped without the data).
wheelins_test(test_ekf_original_layout_gaps SOURCES test_ekf_original_layout_gaps.cc
  DEPS ekf importers simulator)
