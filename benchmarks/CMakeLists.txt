# Google Benchmark programs (speed is benchmarked, never a timed test).
find_package(benchmark REQUIRED)
# bench_ekf: EKF throughput in IMU samples per second (docs/ekf.md).
add_executable(bench_ekf bench_ekf.cc)
target_link_libraries(bench_ekf PRIVATE ekf wheelins_core benchmark::benchmark glog::glog)
target_compile_options(bench_ekf PRIVATE ${WHEELINS_WARNINGS})
target_compile_definitions(bench_ekf PRIVATE WHEELINS_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
# bench_smoother: IMU preintegration, IMU factor (and the batch solve) speed
# (docs/smoother.md).
add_executable(bench_smoother bench_smoother_preint.cc bench_smoother_window.cc bench_smoother_batch.cc)
target_link_libraries(bench_smoother PRIVATE smoother ekf wheelins_core benchmark::benchmark glog::glog)
target_compile_options(bench_smoother PRIVATE ${WHEELINS_WARNINGS})
target_compile_definitions(bench_smoother PRIVATE WHEELINS_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
# bench_calibrate: wheelins_calibrate's module on the whole car route, file in,
# files out (docs/calibration.md "Speed").
add_executable(bench_calibrate bench_calibrate.cc)
target_link_libraries(bench_calibrate PRIVATE smoother_calibration smoother ekf wheelins_core
                      benchmark::benchmark glog::glog)
target_compile_options(bench_calibrate PRIVATE ${WHEELINS_WARNINGS})
target_compile_definitions(bench_calibrate PRIVATE WHEELINS_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
