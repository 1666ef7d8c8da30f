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
// Needs the generated dataset (scripts/generate_datasets.sh car-track3);
// without it the benchmark reports an error and is skipped.
// Conventions: wheelins/core/conventions.h.
#include <benchmark/benchmark.h>
#include <glog/logging.h>

#include <filesystem>
#include <string>

#include "wheelins/ekf/navigator.h"
#include "wheelins/core/config.h"
#include "wheelins/smoother/batch_smoother.h"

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

}  // namespace
}  // namespace smoother
}  // namespace wheelins
