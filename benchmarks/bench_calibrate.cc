// Google Benchmark of wheelins_calibrate's module (smoother/calibration.h,
// docs/calibration.md "Speed"):
// BM_CalibrateFromFile/car_track3  file in, files out, as the app: the config
//     and the reference (truth file) read, the IMU file read, the
//     installation made wrong as in scripts/calibration_experiments.py
//     (mount 0, lever arm 0, radius +3 %), the calibration of the whole
//     route (closed-form guess, EKF front end, batch solve, HAC covariance)
//     and calibration.json and calibrated.yaml written; smoother.threads as
//     in the config (1). Skipped when the dataset is not generated
//     (scripts/generate_datasets.sh car-track3). One iteration is tens of
//     seconds: Iterations(1), wall time.
// Frames, units: wheelins/core/conventions.h.
#include <benchmark/benchmark.h>
#include <glog/logging.h>

#include <filesystem>
#include <fstream>

#include "wheelins/ekf/navigator.h"
#include "wheelins/core/config.h"
#include "wheelins/core/io.h"
#include "wheelins/ekf/ekf_options.h"
#include "wheelins/smoother/calibration.h"
#include "wheelins/smoother/smoother_options.h"

namespace wheelins {
namespace smoother {
namespace {

constexpr double kWrongRadiusFactor = 1.03;

void BM_CalibrateFromFile(benchmark::State& state, const std::string& dataset) {
  const std::string data = std::string(WHEELINS_SOURCE_DIR) + "/data/generated/" + dataset;
  const std::string config_path = data + "/wheel_imu.yaml";
  if (!std::filesystem::exists(config_path)) {
    state.SkipWithError((dataset + " not generated (scripts/generate_datasets.sh " + dataset + ")").c_str());
    return;
  }
  const std::string dir =
      (std::filesystem::temp_directory_path() / ("wheelins_bench_calibrate_" + dataset)).string();
  std::filesystem::create_directories(dir);
  int64_t samples = 0;
  for (auto _ : state) {
    const ConfigReader root = ConfigReader::Load(config_path);
    RunConfig run = LoadRunConfig(root, {"ekf", "smoother", "calibration"});
    const ekf::EkfOptions ekf_options = ekf::ReadEkfOptions(root.Child("ekf"));
    const SmootherOptions smoother_options = ReadSmootherOptions(root.Child("smoother"));
    const CalibrationOptions options = ReadCalibrationOptions(root.Child("calibration"));
    run.installation.mount_pitch = 0.0;
    run.installation.mount_heading = 0.0;
    run.installation.lever_arm_b.setZero();
    run.installation.wheel_radius *= kWrongRadiusFactor;
    const TruthSeries reference = ReadWheelCentreReference(data + "/truth.txt");
    const ImuData imu = ReadImu(run.imu);
    const CalibrationResult r =
        Calibrate(run, ekf_options, smoother_options, options, imu, &reference, "truth.txt");
    std::ofstream(dir + "/calibration.json") << CalibrationJson(r);
    WriteCalibratedConfig(run, r, dir + "/calibrated.yaml");
    samples += static_cast<int64_t>(imu.samples.size());
    benchmark::DoNotOptimize(r.value.data());
  }
  state.SetItemsProcessed(samples);
}
BENCHMARK_CAPTURE(BM_CalibrateFromFile, car_track3, std::string("car-track3"))
    ->Unit(benchmark::kSecond)
    ->Iterations(1)
    ->UseRealTime();

}  // namespace
}  // namespace smoother
}  // namespace wheelins

int main(int argc, char** argv) {
  google::InitGoogleLogging(argv[0]);
  FLAGS_minloglevel = 1;
  benchmark::Initialize(&argc, argv);
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
