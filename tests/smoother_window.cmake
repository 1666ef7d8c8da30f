# Area "smoother" (sliding window, issue 9): marginalization and the window.
wheelins_test(test_smoother_marginalization
  SOURCES test_smoother_marginalization.cc ${PROJECT_SOURCE_DIR}/smoother/src/marginalization.cc
  DEPS Ceres::ceres Eigen3::Eigen)
target_include_directories(test_smoother_marginalization PRIVATE ${PROJECT_SOURCE_DIR}/smoother/include)
