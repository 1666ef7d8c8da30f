# Tests of the measurement-model layer (factors/).
wheelins_test(test_factors_error_state SOURCES test_factors_error_state.cc DEPS factors)
wheelins_test(test_factors_models SOURCES test_factors_models.cc DEPS factors)
wheelins_test(test_factors_kinematics SOURCES test_factors_kinematics.cc DEPS factors)
wheelins_test(test_factors_pair SOURCES test_factors_pair.cc DEPS factors)
