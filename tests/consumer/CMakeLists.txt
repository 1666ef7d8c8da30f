# A project outside the wheelins tree that uses the installed package, as
# README.md ("Using the libraries") tells users to. Built by the ctest
# PackageConsumer (tests/package.cmake, tests/consumer/run.cmake) against a
# tree installed into a temporary prefix.
cmake_minimum_required(VERSION 3.16)
project(wheelins_consumer LANGUAGES CXX)
set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)

find_package(wheelins 0.1 REQUIRED)

add_executable(consumer main.cc)
target_link_libraries(consumer PRIVATE wheelins::ekf)
