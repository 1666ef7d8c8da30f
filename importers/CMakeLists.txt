# importers: readers for recorded datasets (Xsens DOT CSV, WID GNSS.csv), time
# alignment against a reference, and the wheel geometry read from the data
# (axle axis, implied radius, initial heading, lever arm). docs/wid.md.
file(GLOB WHEELINS_IMPORTERS_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cc)
wheelins_library(importers
  SOURCES ${WHEELINS_IMPORTERS_SOURCES}
  PUBLIC_DEPS wheelins_core Eigen3::Eigen
  PRIVATE_DEPS glog::glog)
