# evaluation: metrics against truth (hand-computed cases).
if(TARGET evaluation)
  wheelins_test(test_evaluation SOURCES test_evaluation.cc DEPS evaluation)
endif()
