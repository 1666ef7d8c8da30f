// Sliding-window smoother speed (docs/smoother.md, "Sliding-window
// smoother", Speed): a whole run of a generated dataset (default
// data/generated/car-track3/wheel_imu.yaml; WHEELINS_BENCH_CONFIG overrides)
// through RunWindow-equivalent code, outputs written to a temporary folder,
// with 1 and 2 Ceres threads. Counters:
//   realtime_x          data seconds per wall second (>= 100 is the target)
//   solve_{mean,p99,max}_ms, marg_{...}_ms, cov_{...}_ms: per window solve,
//   per marginalised node, per newest-node covariance.
// Part of bench_smoother: build/<you>/benchmarks/bench_smoother
// --benchmark_filter=SlidingWindow (Release).
#include <benchmark/benchmark.h>

#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <string>

#include "wheelins/ekf/navigator.h"
#include "wheelins/core/config.h"
#include "wheelins/core/io.h"
#include "wheelins/estimation/outputs.h"
#include "wheelins/smoother/sliding_window.h"

namespace {

using namespace wheelins;

std::string BenchConfig() {
  const char* env = std::getenv("WHEELINS_BENCH_CONFIG");
  return env != nullptr ? std::string(env)
                        : std::string(WHEELINS_SOURCE_DIR) +
                              "/data/generated/car-track3/wheel_imu.yaml";
}

void SetTimings(benchmark::State& state, const char* name, const std::vector<double>& v) {
  const smoother::TimingSummary t = smoother::SummarizeTimings(v);
  state.counters[std::string(name) + "_mean_ms"] = t.mean * 1e3;
  state.counters[std::string(name) + "_p99_ms"] = t.p99 * 1e3;
  state.counters[std::string(name) + "_max_ms"] = t.max * 1e3;
}

void BM_SlidingWindowRun(benchmark::State& state) {
  const std::string path = BenchConfig();
  if (!std::filesystem::exists(path)) {
    state.SkipWithError(("no dataset at " + path + " (scripts/generate_datasets.sh)").c_str());
    return;
  }
  const ConfigReader root = ConfigReader::Load(path);
  const RunConfig run = LoadRunConfig(root, {"ekf", "smoother"});
  const ekf::EkfOptions ekf_options = ekf::ReadEkfOptions(root.Child("ekf"));
  smoother::SmootherOptions options = smoother::ReadSmootherOptions(root.Child("smoother"));
  smoother::WindowOptions window = smoother::ReadWindowOptions(root.Child("smoother"));
  options.threads = static_cast<int>(state.range(0));
  window.covariance = state.range(1) != 0;
  const ImuData imu = ReadImu(run.imu);
  const std::string out =
      (std::filesystem::temp_directory_path() / "wheelins_bench_smoother_window").string();
  for (auto _ : state) {
    smoother::SlidingWindowSmoother s(run, ekf_options, options, window);
    estimation::RunOutputs outputs(out);
    TrajectoryWriter smoothed(out + "/traj_smoothed.txt", TrajectoryFormat::kWheelInsTraj);
    s.SetCausalSink([&](const estimation::OutputEpoch& e) { outputs.Write(e); });
    s.SetSmoothedSink([&](const estimation::OutputEpoch& e) { smoothed.Write(e.nav); });
    for (std::size_t i = 0; i < imu.samples.size(); ++i) s.AddImu(imu.samples[i], imu.AfterGap(i));
    s.Finish();
    outputs.Close();
    smoothed.Close();
    const smoother::WindowStats& st = s.stats();
    SetTimings(state, "solve", st.solve_seconds);
    SetTimings(state, "marg", st.marginalization_seconds);
    SetTimings(state, "cov", st.covariance_seconds);
    state.counters["nodes"] = static_cast<double>(st.nodes);
    state.counters["max_window_nodes"] = static_cast<double>(st.max_window_nodes);
    state.counters["failures"] = static_cast<double>(st.failures.size());
  }
  const double span = imu.samples.back().t - imu.samples.front().t;
  state.counters["data_s"] = span;
  state.counters["realtime_x"] =
      benchmark::Counter(span * static_cast<double>(state.iterations()), benchmark::Counter::kIsRate);
}
// Args: threads, covariance (std.txt) on/off.
BENCHMARK(BM_SlidingWindowRun)
    ->Args({1, 1})
    ->Args({1, 0})
    ->Args({2, 1})
    ->Unit(benchmark::kSecond)
    ->Iterations(1)
    ->UseRealTime();

}  // namespace
