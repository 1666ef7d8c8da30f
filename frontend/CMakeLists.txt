# frontend: below every estimator (docs/adding_a_factor.md): the update
# clock, the gyro windows, the stationary detector and the measurement
# builders (front_end.h); the type-erased measurement every estimator takes
# (measurement.h); the open registry of measurement kinds (registry.h); and
# the navigator interface the smoothers run on (navigator.h). Depends on no
# estimator. Conventions: wheelins_core/include/wheelins/core/conventions.h.
file(GLOB WHEELINS_FRONTEND_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cc)
wheelins_library(frontend
  SOURCES ${WHEELINS_FRONTEND_SOURCES}
  PUBLIC_DEPS wheelins_core factors estimation Ceres::ceres Eigen3::Eigen
  PRIVATE_DEPS glog::glog)
