# libFuzzer targets for every reader (docs/fuzzing.md). Added by the top-level
# CMakeLists.txt only with -DWHEELINS_FUZZ=ON (clang; the libraries are then
# built with -fsanitize=fuzzer-no-link,address,undefined).
#   wheelins_fuzz_target(name [SOURCE file.cc] [DEFINES ...] DEPS ...):
#   fuzz/<name>.cc (or SOURCE) with fuzz_init.cc, its seed corpus in
#   tests/fuzz_corpus/<name>/, and a short ctest run <name>_short (label fuzz)
#   over that corpus. New inputs go to a scratch folder in the build tree, so
#   the committed corpus is never modified.
set(WHEELINS_FUZZ_SHORT_RUNS 2000 CACHE STRING "Inputs of each ctest fuzz run (<target>_short)")
add_custom_target(wheelins_fuzz_all)
function(wheelins_fuzz_target name)
  cmake_parse_arguments(ARG "" "SOURCE" "DEFINES;DEPS" ${ARGN})
  if(NOT ARG_SOURCE)
    set(ARG_SOURCE ${name}.cc)
  endif()
  add_executable(${name} ${ARG_SOURCE} fuzz_init.cc)
  target_compile_definitions(${name} PRIVATE ${ARG_DEFINES})
  target_link_libraries(${name} PRIVATE ${ARG_DEPS} glog::glog)
  target_compile_options(${name} PRIVATE ${WHEELINS_WARNINGS} -fsanitize=fuzzer)
  target_link_options(${name} PRIVATE -fsanitize=fuzzer)
  add_dependencies(wheelins_fuzz_all ${name})
  set(scratch ${CMAKE_CURRENT_BINARY_DIR}/scratch/${name})
  file(MAKE_DIRECTORY ${scratch})
  add_test(NAME ${name}_short
    COMMAND ${name} -runs=${WHEELINS_FUZZ_SHORT_RUNS} -seed=1 -timeout=10
            -artifact_prefix=${CMAKE_CURRENT_BINARY_DIR}/${name}-
            ${scratch} ${PROJECT_SOURCE_DIR}/tests/fuzz_corpus/${name})
  set_tests_properties(${name}_short PROPERTIES LABELS fuzz TIMEOUT 300)
endfunction()

wheelins_fuzz_target(fuzz_imu_binary SOURCE fuzz_imu.cc
  DEFINES WHEELINS_FUZZ_IMU_FORMAT="wheelins_bin" DEPS wheelins_core)
wheelins_fuzz_target(fuzz_imu_text SOURCE fuzz_imu.cc
  DEFINES WHEELINS_FUZZ_IMU_FORMAT="text" DEPS wheelins_core)
wheelins_fuzz_target(fuzz_odometer DEPS wheelins_core)
wheelins_fuzz_target(fuzz_truth DEPS wheelins_core)
wheelins_fuzz_target(fuzz_config DEPS wheelins_core ekf)
wheelins_fuzz_target(fuzz_dot_csv DEPS importers wheelins_core)
wheelins_fuzz_target(fuzz_gnss_csv DEPS importers wheelins_core)
wheelins_fuzz_target(fuzz_gnss_file DEPS wheelins_core)
