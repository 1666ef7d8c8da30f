# Command-line programs: thin gflags/glog front ends over the libraries.
# wheelins_app(name SOURCES ... DEPS ...)
# Debian's gflags config defines the target "gflags" (no namespace unless
# GFLAGS_USE_TARGET_NAMESPACE); use whichever exists.
if(TARGET gflags::gflags)
  set(WHEELINS_GFLAGS_TARGET gflags::gflags)
else()
  set(WHEELINS_GFLAGS_TARGET gflags)
endif()
# app_flags: the shared main() (flags, --help, glog, errors; app_flags.h),
# linked into every app.
add_library(wheelins_app_flags STATIC app_flags.cc)
target_link_libraries(wheelins_app_flags PRIVATE ${WHEELINS_GFLAGS_TARGET} glog::glog wheelins_core)
target_compile_options(wheelins_app_flags PRIVATE ${WHEELINS_WARNINGS})
function(wheelins_app name)
  cmake_parse_arguments(ARG "" "" "SOURCES;DEPS" ${ARGN})
  add_executable(${name} ${ARG_SOURCES})
  target_link_libraries(${name} PRIVATE ${ARG_DEPS} wheelins_app_flags ${WHEELINS_GFLAGS_TARGET}
                        glog::glog)
  target_compile_options(${name} PRIVATE ${WHEELINS_WARNINGS})
  install(TARGETS ${name} RUNTIME DESTINATION bin)
endfunction()

wheelins_app(wheelins_score SOURCES wheelins_score.cc DEPS evaluation wheelins_core)
wheelins_app(wheelins_import_wid SOURCES wheelins_import_wid.cc DEPS importers wheelins_core)
wheelins_app(wheelins_simulate SOURCES wheelins_simulate.cc DEPS simulator wheelins_core)
wheelins_app(wheelins_run SOURCES wheelins_run.cc DEPS ekf smoother evaluation gnss_registration wheelins_core)
wheelins_app(wheelins_calibrate SOURCES wheelins_calibrate.cc DEPS smoother_calibration smoother ekf gnss wheelins_core)
