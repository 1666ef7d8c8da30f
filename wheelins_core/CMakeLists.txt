# wheelins_core: conventions, rotations, types, mechanization, config, I/O.
file(GLOB WHEELINS_CORE_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cc)
wheelins_library(wheelins_core
  SOURCES ${WHEELINS_CORE_SOURCES}
  PUBLIC_DEPS Eigen3::Eigen
  PRIVATE_DEPS yaml-cpp glog::glog ${GeographicLib_LIBRARIES})
