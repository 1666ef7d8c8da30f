# wheelins: dead reckoning with a wheel-mounted MEMS IMU.
# Conventions (frames, signs, units): wheelins_core/include/wheelins/core/conventions.h
cmake_minimum_required(VERSION 3.16)
project(wheelins VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(WHEELINS_BUILD_TESTS "Build the unit and end-to-end tests" ON)
option(WHEELINS_BUILD_APPS "Build the command-line programs" ON)
option(WHEELINS_BUILD_BENCHMARKS "Build the Google Benchmark programs" ON)

# Sanitizer build (docs/fuzzing.md, scripts/run_sanitized_tests.sh):
# -DWHEELINS_SANITIZE=address,undefined instruments every target of the
# project; any report aborts (-fno-sanitize-recover=all).
set(WHEELINS_SANITIZE "" CACHE STRING "Sanitizers for all targets, e.g. address,undefined (empty: none)")
# -DWHEELINS_FUZZ=ON (clang only) builds the libFuzzer targets of fuzz/ and
# their short ctest runs; everything is then instrumented for coverage and
# built with address,undefined unless WHEELINS_SANITIZE says otherwise.
option(WHEELINS_FUZZ "Build the libFuzzer targets in fuzz/ (clang)" OFF)
if(WHEELINS_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
    message(FATAL_ERROR "WHEELINS_FUZZ needs clang: -DCMAKE_CXX_COMPILER=clang++")
  endif()
  if(NOT WHEELINS_SANITIZE)
    set(WHEELINS_SANITIZE address,undefined)
  endif()
  add_compile_options(-fsanitize=fuzzer-no-link)
endif()
if(WHEELINS_SANITIZE)
  add_compile_options(-fsanitize=${WHEELINS_SANITIZE} -fno-sanitize-recover=all -fno-omit-frame-pointer)
  # Eigen stops trusting malloc's 16-byte alignment under AddressSanitizer
  # (__SANITIZE_ADDRESS__) and switches to its own aligned allocation, which
  # stores the block's start in front of it. Ceres is Debian's build without
  # ASan and allocates plainly, so an Eigen object it creates and our code
  # frees (ceres::GradientChecker::ProbeResults) read 8 bytes in front of
  # the block: a heap-buffer-overflow report that is an ABI mismatch, not a
  # bug. glibc's and ASan's malloc both align to 16 bytes, so telling Eigen
  # so keeps both sides on plain malloc.
  add_compile_definitions(EIGEN_MALLOC_ALREADY_ALIGNED=1)
  add_link_options(-fsanitize=${WHEELINS_SANITIZE})
endif()

# Dependencies: Debian packages only (see README.md), nothing downloaded.
find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(yaml-cpp REQUIRED)
find_package(glog REQUIRED)
find_package(gflags REQUIRED)
find_package(Ceres 2.1 REQUIRED)
# GeographicLib (wheelins_core/include/wheelins/core/geodesy.h): Debian's
# libgeographiclib-dev ships a find module only (no config package), outside
# CMake's default module path. It gives the library as a full path, linked
# PRIVATE by wheelins_core: the installed package's wheelins_core then names
# that path itself (cmake/wheelinsConfig.cmake.in needs no find_dependency).
list(APPEND CMAKE_MODULE_PATH /usr/share/cmake/geographiclib)
find_package(GeographicLib REQUIRED)

# Warnings for the project's own code only.
set(WHEELINS_WARNINGS -Wall -Wextra)

function(wheelins_library name)
  cmake_parse_arguments(ARG "" "" "SOURCES;PUBLIC_DEPS;PRIVATE_DEPS" ${ARGN})
  add_library(${name} ${ARG_SOURCES})
  add_library(wheelins::${name} ALIAS ${name})
  target_include_directories(${name} PUBLIC
    $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
    $<INSTALL_INTERFACE:include>)
  target_link_libraries(${name} PUBLIC ${ARG_PUBLIC_DEPS} PRIVATE ${ARG_PRIVATE_DEPS})
  target_compile_options(${name} PRIVATE ${WHEELINS_WARNINGS})
  # Every library is installed and exported once, here (the package:
  # cmake/wheelinsConfig.cmake.in, find_package(wheelins) -> wheelins::<name>).
  install(TARGETS ${name} EXPORT wheelinsTargets COMPONENT wheelins_dev
    ARCHIVE DESTINATION lib LIBRARY DESTINATION lib RUNTIME DESTINATION bin)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/include)
    install(DIRECTORY include/ DESTINATION include COMPONENT wheelins_dev)
  endif()
endfunction()

# Modules, in dependency order. Each is a library target wheelins::<name>.
foreach(module wheelins_core factors estimation frontend gnss ekf smoother simulator evaluation calibration importers apps benchmarks)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${module}/CMakeLists.txt)
    if(module STREQUAL "apps" AND NOT WHEELINS_BUILD_APPS)
      continue()
    endif()
    if(module STREQUAL "benchmarks" AND NOT WHEELINS_BUILD_BENCHMARKS)
      continue()
    endif()
    add_subdirectory(${module})
  endif()
endforeach()

if(WHEELINS_FUZZ)
  enable_testing()
  add_subdirectory(fuzz)
endif()

if(WHEELINS_BUILD_TESTS)
  enable_testing()
  find_package(GTest REQUIRED)
  include(GoogleTest)
  add_subdirectory(tests)
endif()

# The installable package (component wheelins_dev: libraries, headers and
# the CMake config; the programs are in the default component).
include(CMakePackageConfigHelpers)
set(WHEELINS_CMAKE_DIR lib/cmake/wheelins)
install(EXPORT wheelinsTargets NAMESPACE wheelins:: DESTINATION ${WHEELINS_CMAKE_DIR}
  COMPONENT wheelins_dev)
configure_package_config_file(cmake/wheelinsConfig.cmake.in
  ${CMAKE_CURRENT_BINARY_DIR}/wheelinsConfig.cmake INSTALL_DESTINATION ${WHEELINS_CMAKE_DIR})
write_basic_package_version_file(${CMAKE_CURRENT_BINARY_DIR}/wheelinsConfigVersion.cmake
  VERSION ${PROJECT_VERSION} COMPATIBILITY SameMinorVersion)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/wheelinsConfig.cmake
  ${CMAKE_CURRENT_BINARY_DIR}/wheelinsConfigVersion.cmake
  DESTINATION ${WHEELINS_CMAKE_DIR} COMPONENT wheelins_dev)
