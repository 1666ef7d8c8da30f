# importers: Xsens DOT / WID GNSS readers, time alignment, wheel geometry,
# and the import of the real WID trials (skipped when ../shared/data/wid is
# absent; WHEELINS_WID_DIR overrides the location).
wheelins_test(test_importers SOURCES test_importers.cc DEPS importers wheelins_core)
wheelins_test(test_importers_wid SOURCES test_importers_wid.cc DEPS importers wheelins_core)
# Synthetic WID-like trials (tests/support/synthetic_wid_trial.h): standstill,
# reference checks, gap line numbers (issue 12).
wheelins_test(test_importers_trial SOURCES test_importers_trial.cc DEPS importers wheelins_core glog::glog)
# The checks on the real WID recordings and on copies cut from them (skipped without them).
wheelins_test(test_importers_wid_checks SOURCES test_importers_wid_checks.cc DEPS importers wheelins_core)
# Several hubs as one vehicle (issue 20): synthetic two-hub trials, and trial02 (skipped without it).
wheelins_test(test_importers_vehicle SOURCES test_importers_vehicle.cc DEPS importers wheelins_core)
# The import's GNSS file (gnss.txt, KF-GINS format) and gnss: section, on a synthetic trial.
wheelins_test(test_importers_gnss SOURCES test_importers_gnss.cc DEPS importers wheelins_core)
# scripts/wid_outages.py (docs/wid.md "GNSS-aided runs with outages"): its
# antenna lever-arm fit, outlier rejection and outage schedule on hand-built
# inputs (Python unittest with Debian's /usr/bin/python3; no WID file needed).
add_test(NAME scripts_wid_outages
         COMMAND /usr/bin/python3 -m unittest -v test_wid_outages
         WORKING_DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR}/scripts)
set_tests_properties(scripts_wid_outages PROPERTIES
  ENVIRONMENT "WHEELINS_SOURCE_DIR=${PROJECT_SOURCE_DIR}" TIMEOUT 120)
