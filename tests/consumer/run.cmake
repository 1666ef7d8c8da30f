# ctest PackageConsumer (tests/package.cmake), run with cmake -P:
#   1. installs the already built tree (component wheelins_dev: libraries,
#      headers, wheelinsConfig.cmake, wheelinsConfigVersion.cmake) into a
#      fresh temporary prefix;
#   2. configures tests/consumer (find_package(wheelins 0.1)) against that
#      prefix only, and checks the package was found there;
#   3. builds it and runs it (it checks its own result).
# Variables: BUILD_DIR, SOURCE_DIR, WORK_DIR, CXX, BUILD_TYPE, GENERATOR,
# LAUNCHER (may be empty), SANITIZE (may be empty: the sanitizers of the
# installed libraries, which the consumer must link too).
cmake_minimum_required(VERSION 3.16)
set(prefix ${WORK_DIR}/prefix)
set(build ${WORK_DIR}/build)
file(REMOVE_RECURSE ${WORK_DIR})

function(run_step what)
  execute_process(COMMAND ${ARGN} RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
  if(NOT rc EQUAL 0)
    message(FATAL_ERROR "PackageConsumer: ${what} failed (${rc}):\n${out}\n${err}")
  endif()
  message(STATUS "PackageConsumer: ${what}: ok\n${out}")
endfunction()

run_step("install into ${prefix}"
  ${CMAKE_COMMAND} --install ${BUILD_DIR} --prefix ${prefix} --component wheelins_dev)
foreach(f wheelinsConfig.cmake wheelinsConfigVersion.cmake wheelinsTargets.cmake)
  if(NOT EXISTS ${prefix}/lib/cmake/wheelins/${f})
    message(FATAL_ERROR "PackageConsumer: ${f} was not installed")
  endif()
endforeach()

set(args -S ${SOURCE_DIR}/tests/consumer -B ${build} -G ${GENERATOR}
  -DCMAKE_PREFIX_PATH=${prefix} -DCMAKE_FIND_USE_PACKAGE_REGISTRY=OFF
  -DCMAKE_CXX_COMPILER=${CXX} -DCMAKE_BUILD_TYPE=${BUILD_TYPE})
if(LAUNCHER)
  list(APPEND args -DCMAKE_CXX_COMPILER_LAUNCHER=${LAUNCHER})
endif()
if(SANITIZE)
  list(APPEND args "-DCMAKE_CXX_FLAGS=-fsanitize=${SANITIZE} -fno-sanitize-recover=all"
       "-DCMAKE_EXE_LINKER_FLAGS=-fsanitize=${SANITIZE}")
endif()
run_step("configure the consumer" ${CMAKE_COMMAND} ${args})
file(STRINGS ${build}/CMakeCache.txt found REGEX "^wheelins_DIR:")
if(NOT found STREQUAL "wheelins_DIR:PATH=${prefix}/lib/cmake/wheelins")
  message(FATAL_ERROR "PackageConsumer: wheelins found elsewhere: '${found}'")
endif()
run_step("build the consumer" ${CMAKE_COMMAND} --build ${build})
run_step("run the consumer" ${build}/consumer)
