# gnss: GNSS position aiding through the measurement registry (gnss_source.h,
# docs/gnss.md): the `gnss:` config section, the fixes' source and the kind
# the EKF gates and the smoothers down-weight. Depends on no estimator.
# gnss_registration: the object file that registers the kind at static
# initialisation (linked into the programs; a static-library member would
# be dropped by the linker). Conventions: wheelins/core/conventions.h.
file(GLOB WHEELINS_GNSS_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cc)
wheelins_library(gnss
  SOURCES ${WHEELINS_GNSS_SOURCES}
  PUBLIC_DEPS frontend wheelins_core
  PRIVATE_DEPS factors)
add_library(gnss_registration OBJECT registration/gnss_registration.cc)
target_link_libraries(gnss_registration PUBLIC gnss)
target_compile_options(gnss_registration PRIVATE ${WHEELINS_WARNINGS})
