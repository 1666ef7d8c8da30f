# factors: the measurement-model layer shared by the EKF and the smoother
# (templated models, error-state linearisation, Ceres cost functors).
# Header-mostly; the .cc holds the non-template parts.
# Conventions: wheelins_core/include/wheelins/core/conventions.h
wheelins_library(factors
  SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/src/factors.cc
  PUBLIC_DEPS wheelins_core Ceres::ceres Eigen3::Eigen)
