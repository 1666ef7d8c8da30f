# Issue 21, item 5: run events (gaps, divergences, re-acquisitions, window
# restarts, graph splits) with their times in summary.txt, events.csv and
# scores.json for every estimator of wheelins_run, and in wheelins_score
# (wheelins/core/run_events.h).
if(TARGET wheelins_run AND TARGET wheelins_score)
  wheelins_test(test_run_events SOURCES test_run_events.cc DEPS ekf simulator wheelins_core)
  target_compile_definitions(test_run_events PRIVATE
    WHEELINS_RUN_BIN="$<TARGET_FILE:wheelins_run>"
    WHEELINS_SCORE_BIN="$<TARGET_FILE:wheelins_score>")
  add_dependencies(test_run_events wheelins_run wheelins_score)
endif()
