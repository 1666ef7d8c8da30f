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

# Dependencies: Debian packages only (see README.md), nothing downloaded.
find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(yaml-cpp REQUIRED)
find_package(glog REQUIRED)
find_package(gflags REQUIRED)
find_package(Ceres 2.1 REQUIRED)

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
  install(TARGETS ${name} EXPORT wheelinsTargets ARCHIVE DESTINATION lib LIBRARY DESTINATION lib)
  install(DIRECTORY include/ DESTINATION include)
endfunction()

# Modules, in dependency order. Each is a library target wheelins::<name>.
foreach(module wheelins_core factors ekf smoother simulator evaluation calibration importers apps benchmarks)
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

if(WHEELINS_BUILD_TESTS)
  enable_testing()
  find_package(GTest REQUIRED)
  include(GoogleTest)
  add_subdirectory(tests)
endif()

install(EXPORT wheelinsTargets NAMESPACE wheelins:: DESTINATION lib/cmake/wheelins)
