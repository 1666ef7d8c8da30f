# ekf: the Wheel-INS error-state EKF (docs/ekf.md).
file(GLOB WHEELINS_EKF_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cc)
wheelins_library(ekf
  SOURCES ${WHEELINS_EKF_SOURCES}
  PUBLIC_DEPS wheelins_core factors estimation frontend Eigen3::Eigen
  PRIVATE_DEPS glog::glog)
