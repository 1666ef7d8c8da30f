# The command-line programs as a user runs them: --help and the error line
# (apps/app_flags.h).
if(TARGET wheelins_score AND TARGET wheelins_run AND TARGET wheelins_import_wid AND
   TARGET wheelins_simulate AND TARGET wheelins_calibrate)
  wheelins_test(test_app_help SOURCES test_app_help.cc DEPS)
  target_compile_definitions(test_app_help PRIVATE
    WHEELINS_SCORE_BIN="$<TARGET_FILE:wheelins_score>"
    WHEELINS_RUN_BIN="$<TARGET_FILE:wheelins_run>"
    WHEELINS_IMPORT_WID_BIN="$<TARGET_FILE:wheelins_import_wid>"
    WHEELINS_SIMULATE_BIN="$<TARGET_FILE:wheelins_simulate>"
    WHEELINS_CALIBRATE_BIN="$<TARGET_FILE:wheelins_calibrate>")
  add_dependencies(test_app_help wheelins_score wheelins_run wheelins_import_wid wheelins_simulate
                   wheelins_calibrate)
endif()
if(TARGET wheelins_score)
  wheelins_test(test_score_labels SOURCES test_score_labels.cc DEPS evaluation wheelins_core)
  target_compile_definitions(test_score_labels PRIVATE
    WHEELINS_SCORE_BIN="$<TARGET_FILE:wheelins_score>")
  add_dependencies(test_score_labels wheelins_score)
endif()
