# estimation: what every estimator (the EKF, the batch and the window
# smoother, the calibration) writes or starts from: the output epoch, the
# vehicle point and the run's output files, the static alignment with its
# stationary detector, and the closed-form wheel-geometry estimates (axle,
# mount, radius, heading, lever arm, IMU standstill). Below ekf/, smoother/
# and importers/; depends on no estimator and no importer.
# Conventions: wheelins_core/include/wheelins/core/conventions.h.
file(GLOB WHEELINS_ESTIMATION_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cc)
wheelins_library(estimation
  SOURCES ${WHEELINS_ESTIMATION_SOURCES}
  PUBLIC_DEPS wheelins_core factors Eigen3::Eigen
  PRIVATE_DEPS glog::glog)
