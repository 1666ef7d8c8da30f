# evaluation: scoring of trajectories against truth (paper drift rate, RMS,
# heading, KITTI segment drift, alignment). Depends only on the core types
# (Trajectory, TruthSeries), not on file formats.
file(GLOB WHEELINS_EVALUATION_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cc)
wheelins_library(evaluation
  SOURCES ${WHEELINS_EVALUATION_SOURCES}
  PUBLIC_DEPS wheelins_core Eigen3::Eigen
  PRIVATE_DEPS glog::glog)
