# Area "io-safety" (issue 13): the programs end to end on bad input (huge and
# impossible IMU values, folders as files, a full disk, a locked output
# folder, odd configuration values).
if(TARGET wheelins_run AND TARGET wheelins_score)
  wheelins_test(test_app_safety SOURCES test_app_safety.cc DEPS wheelins_core wheelins_testsupport)
  target_compile_definitions(test_app_safety PRIVATE
    WHEELINS_RUN_BIN="$<TARGET_FILE:wheelins_run>"
    WHEELINS_SCORE_BIN="$<TARGET_FILE:wheelins_score>")
  add_dependencies(test_app_safety wheelins_run wheelins_score)
endif()
# The WID importer on garbage: impossible DOT values, a time alignment that
# does not correlate.
# (Needs the synthetic trial of tests/support/synthetic_wid_trial.h.)
if(TARGET importers AND EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/support/synthetic_wid_trial.h)
  wheelins_test(test_import_safety SOURCES test_import_safety.cc
    DEPS importers wheelins_core wheelins_testsupport)
endif()
