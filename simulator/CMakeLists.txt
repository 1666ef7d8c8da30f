# simulator: wheel-mounted and body IMU simulator with exact truth (issue 3).
# Conventions (frames, signs, units): wheelins/core/conventions.h.
wheelins_library(simulator
  SOURCES
    src/random.cc
    src/profile.cc
    src/route.cc
    src/motion.cc
    src/imu_kinematics.cc
    src/wheel_track.cc
    src/sensor_model.cc
    src/gnss_model.cc
    src/gnss_config.cc
    src/simulation_config.cc
    src/simulation.cc
    src/dataset_writer.cc
    src/vehicle_writer.cc
  PUBLIC_DEPS wheelins::wheelins_core Eigen3::Eigen
  PRIVATE_DEPS yaml-cpp glog::glog)
