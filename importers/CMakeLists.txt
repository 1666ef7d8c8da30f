# importers: readers for recorded datasets (Xsens DOT CSV, WID GNSS.csv), time
# alignment against a reference, and the import of a trial with the wheel
# geometry read from the data (axle axis, implied radius, initial heading,
# lever arm: the closed-form estimates of estimation/wheel_geometry.h).
# docs/wid.md.
file(GLOB WHEELINS_IMPORTERS_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cc)
wheelins_library(importers
  SOURCES ${WHEELINS_IMPORTERS_SOURCES}
  PUBLIC_DEPS wheelins_core estimation Eigen3::Eigen
  PRIVATE_DEPS glog::glog)
