# importers: Xsens DOT / WID GNSS readers, time alignment, wheel geometry,
# and the import of the real WID trials (skipped when ../shared/data/wid is
# absent; WHEELINS_WID_DIR overrides the location).
wheelins_test(test_importers SOURCES test_importers.cc DEPS importers wheelins_core)
wheelins_test(test_importers_wid SOURCES test_importers_wid.cc DEPS importers wheelins_core)
