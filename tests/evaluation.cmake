# evaluation: metrics against truth (hand-computed cases) and the
# wheelins_score program end to end.
if(TARGET evaluation)
  wheelins_test(test_evaluation SOURCES test_evaluation.cc DEPS evaluation)
  # GNSS-outage statistics (issue 19 item 4) on a constructed case.
  wheelins_test(test_evaluation_outages SOURCES test_evaluation_outages.cc DEPS evaluation)
endif()
if(TARGET wheelins_score)
  wheelins_test(test_score_app SOURCES test_score_app.cc DEPS wheelins_core)
  target_compile_definitions(test_score_app PRIVATE
    WHEELINS_SCORE_BIN="$<TARGET_FILE:wheelins_score>")
  add_dependencies(test_score_app wheelins_score)
endif()
