# smoother: IMU preintegration and the Ceres smoother (docs/smoother.md).
# Conventions: wheelins_core/include/wheelins/core/conventions.h.
wheelins_library(smoother
  SOURCES
    ${CMAKE_CURRENT_SOURCE_DIR}/src/preintegration.cc
    ${CMAKE_CURRENT_SOURCE_DIR}/src/imu_factor.cc
    ${CMAKE_CURRENT_SOURCE_DIR}/src/imu_error_factor.cc
    ${CMAKE_CURRENT_SOURCE_DIR}/src/graph_factors.cc
    ${CMAKE_CURRENT_SOURCE_DIR}/src/marginalization.cc
    ${CMAKE_CURRENT_SOURCE_DIR}/src/sliding_window.cc
    ${CMAKE_CURRENT_SOURCE_DIR}/src/window_marginals.cc
    ${CMAKE_CURRENT_SOURCE_DIR}/src/window_solve.cc
    ${CMAKE_CURRENT_SOURCE_DIR}/src/window_run.cc
    ${CMAKE_CURRENT_SOURCE_DIR}/src/window_diagnostics.cc
    ${CMAKE_CURRENT_SOURCE_DIR}/src/smoother_options.cc
    ${CMAKE_CURRENT_SOURCE_DIR}/src/batch_smoother.cc
    ${CMAKE_CURRENT_SOURCE_DIR}/src/batch_outputs.cc
    ${CMAKE_CURRENT_SOURCE_DIR}/src/solve_passes.cc
    ${CMAKE_CURRENT_SOURCE_DIR}/src/vehicle_batch.cc
    ${CMAKE_CURRENT_SOURCE_DIR}/src/vehicle_ties.cc
    ${CMAKE_CURRENT_SOURCE_DIR}/src/vehicle_window.cc
    ${CMAKE_CURRENT_SOURCE_DIR}/src/vehicle_window_run.cc
    ${CMAKE_CURRENT_SOURCE_DIR}/src/vehicle_run.cc
    ${CMAKE_CURRENT_SOURCE_DIR}/src/replay_navigator.cc
  PUBLIC_DEPS wheelins::wheelins_core wheelins::factors wheelins::estimation wheelins::frontend Ceres::ceres Eigen3::Eigen
  PRIVATE_DEPS glog::glog)

# The installation calibration (calibration.h, docs/calibration.md, issue 10):
# its own library (the closed-form guesses come from
# estimation/wheel_geometry.h; no importer).
wheelins_library(smoother_calibration
  SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/src/calibration.cc
          ${CMAKE_CURRENT_SOURCE_DIR}/src/calibration_io.cc
          ${CMAKE_CURRENT_SOURCE_DIR}/src/calibration_reference.cc
          ${CMAKE_CURRENT_SOURCE_DIR}/src/calibration_gnss.cc
          ${CMAKE_CURRENT_SOURCE_DIR}/src/hac_covariance.cc
  PUBLIC_DEPS smoother
  PRIVATE_DEPS yaml-cpp glog::glog)
