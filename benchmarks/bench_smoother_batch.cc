// The whole full-batch smoother run on car-track3 (docs/smoother.md,
// "Full-batch smoother"; issue 8: 2630 s, about 5300 nodes, under 60 s wall
// on one core, outputs included):
//
//   bench_smoother --benchmark_filter=Batch
//
// BM_BatchCarTrack3  smoother::RunBatch on data/generated/car-track3 (the
//                    paper protocol: mechanization.earth_rotation true, as
//                    scripts/smoother_experiments.py): IMU read, EKF front
//                    end, graph, solve, marginal std, all output files
//                    written (into the system temp folder). One thread.
// BM_VehicleBatchCarTrack3 / BM_SingleWheelBatchCar2wTrack3
//                    issue 20 item 7 (docs/vehicle.md "Speed"): on a
//                    generated car2w-track3 (data/generated/car2w-track3:
//                    wheelins_simulate --config
//                    data/car2w-track3/simulation.yaml --seed 20203
//                    --output data/generated/car2w-track3), the fused batch
//                    of both rear wheels (smoother::RunVehicleBatch on
//                    vehicle.yaml: the IMU files read, both front ends,
//                    the one graph, solve, std, both chains' output
//                    files) beside the single-wheel batch of rear_left
//                    (RunBatch on rear_left/wheel_imu.yaml), as wheelins_run
//                    --estimator batch runs them (its truth scoring left
//                    out).
// Needs the generated datasets (scripts/generate_datasets.sh car-track3;
// car2w-track3 as above); without them each benchmark reports an error and
// is skipped.
// Conventions: wheelins/core/conventions.h.
#include <benchmark/benchmark.h>
#include <glog/logging.h>

#include <filesystem>
#include <string>

#include "wheelins/ekf/navigator.h"
#include "wheelins/core/config.h"
#include "wheelins/core/vehicle_config.h"
#include "wheelins/smoother/batch_smoother.h"
#include "wheelins/smoother/vehicle_batch.h"

namespace wheelins {
namespace smoother {
namespace {

void BM_BatchCarTrack3(benchmark::State& state) {
  const std::string config =
      std::string(WHEELINS_SOURCE_DIR) + "/data/generated/car-track3/wheel_imu.yaml";
  if (!std::filesystem::exists(config)) {
    state.SkipWithError("no data/generated/car-track3 (scripts/generate_datasets.sh car-track3)");
    return;
  }
  FLAGS_minloglevel = 1;
  const ConfigReader root = ConfigReader::Load(config);
  RunConfig run = LoadRunConfig(root, {"ekf", "smoother"});
  run.mechanization.earth_rotation = true;  // the paper protocol
  const ekf::EkfOptions eo = ekf::ReadEkfOptions(root.Child("ekf"));
  SmootherOptions so = ReadSmootherOptions(root.Child("smoother"));
  so.threads = 1;
  const std::string out =
      (std::filesystem::temp_directory_path() / "wheelins_bench_smoother_batch").string();
  std::size_t epochs = 0;
  for (auto _ : state) {
    const BatchRunResult r = RunBatch(run, eo, so, out);
    epochs = r.vehicle.size();
    benchmark::DoNotOptimize(epochs);
  }
  state.counters["epochs"] = static_cast<double>(epochs);
}
BENCHMARK(BM_BatchCarTrack3)->Unit(benchmark::kSecond)->Iterations(1)->UseRealTime();

const std::string kCar2w = std::string(WHEELINS_SOURCE_DIR) + "/data/generated/car2w-track3";
const char* const kNoCar2w =
    "no data/generated/car2w-track3 (wheelins_simulate --config data/car2w-track3/simulation.yaml "
    "--seed 20203 --output data/generated/car2w-track3)";

// False (the benchmark skipped with kNoCar2w) when `config` is missing.
bool HaveCar2w(benchmark::State& state, const std::string& config) {
  if (!std::filesystem::exists(config)) {
    state.SkipWithError(kNoCar2w);
    return false;
  }
  FLAGS_minloglevel = 1;
  return true;
}

void BM_SingleWheelBatchCar2wTrack3(benchmark::State& state) {
  const std::string config = kCar2w + "/rear_left/wheel_imu.yaml";
  if (!HaveCar2w(state, config)) return;
  const ConfigReader root = ConfigReader::Load(config);
  const RunConfig run = LoadRunConfig(root, {"ekf", "smoother"});
  ekf::EkfOptions eo = ekf::ReadEkfOptions(root.Child("ekf"));
  eo.mode = ekf::ResolveMode(eo, run);  // as wheelins_run
  eo.mode_auto = false;
  const SmootherOptions so = ReadSmootherOptions(root.Child("smoother"));
  const std::string out =
      (std::filesystem::temp_directory_path() / "wheelins_bench_single_wheel_batch").string();
  for (auto _ : state) {
    const BatchRunResult r = RunBatch(run, eo, so, out);
    benchmark::DoNotOptimize(r.vehicle.size());
  }
}
BENCHMARK(BM_SingleWheelBatchCar2wTrack3)->Unit(benchmark::kSecond)->Iterations(1)->UseRealTime();

void BM_VehicleBatchCarTrack3(benchmark::State& state) {
  const std::string config = kCar2w + "/vehicle.yaml";
  if (!HaveCar2w(state, config)) return;
  const ConfigReader root = ConfigReader::Load(config);
  // gnss: the simulator's receiver section, not used by the vehicle runs
  // (docs/vehicle.md), left to its module as wheelins_run does.
  const VehicleRunConfig vehicle =
      LoadVehicleRunConfig(root, {"ekf", "smoother", "ties", "gnss"});
  const ekf::EkfOptions eo = ekf::ReadEkfOptions(root.Child("ekf"));
  const SmootherOptions so = ReadSmootherOptions(root.Child("smoother"));
  const RigidTieOptions ties = ReadRigidTieOptions(root.Child("ties"));
  // The rear wheels, as wheelins_run builds them (apps/wheelins_run.cc).
  std::vector<VehicleChainSpec> chains;
  for (std::size_t i = 0; i < vehicle.imus.size(); ++i) {
    const VehicleWheel wheel = vehicle.imus[i].wheel;
    if (wheel == VehicleWheel::kBody || IsFrontWheel(wheel)) continue;
    VehicleChainSpec c;
    c.name = vehicle.imus[i].name;
    c.run = VehicleImuRun(vehicle, i);
    ekf::EkfOptions resolved = eo;
    resolved.mode = ekf::ResolveMode(eo, c.run);
    resolved.mode_auto = false;
    c.navigator = frontend::NavigatorFactory(resolved);
    c.p_v_wheel = vehicle.imus[i].p_v_wheel;
    chains.push_back(std::move(c));
  }
  const std::string out =
      (std::filesystem::temp_directory_path() / "wheelins_bench_vehicle_batch").string();
  for (auto _ : state) {
    const VehicleRunResult r = RunVehicleBatch(chains, so, ties, out);
    benchmark::DoNotOptimize(r.chains.size());
  }
  state.counters["chains"] = static_cast<double>(chains.size());
}
BENCHMARK(BM_VehicleBatchCarTrack3)->Unit(benchmark::kSecond)->Iterations(1)->UseRealTime();

}  // namespace
}  // namespace smoother
}  // namespace wheelins
