// EKF throughput in IMU samples per second (items/s), on one core.
//
//   bench_ekf [--benchmark_filter=...]
//
// BM_Predict            ErrorStateEkf::Predict alone (mechanization + the
//                       block-wise covariance propagation), 21 states.
// BM_Filter/<dim>       WheelInsFilter over in-memory samples with the
//                       wheel-speed/NHC updates every 0.5 s: I/O excluded
//                       (23: the 21 states + the gyro axle coupling,
//                       ekf.estimate_gyro_axle_coupling).
// BM_FilterWithOutputs/<ms>  the same writing to the six output files
//                       (RunOutputs, into a temporary folder) every epoch (0)
//                       or every 10 ms (100 Hz): output I/O included.
// BM_RunFromFile/<route>  file to files as wheelins_run: the IMU of
//                       data/generated/<route>/wheel_imu.bin streamed
//                       (ImuStream), the filter with the config's ekf section
//                       and the six output files with the default outputs:
//                       all I/O included (robot_track1, car_track3; skipped
//                       when not generated, scripts/generate_datasets.sh).
//                       Wall time (UseRealTime: the output writer thread
//                       works beside the filter), so items_per_second is the
//                       user's samples per second of wall time.
// The synthetic motion is a wheel of radius 0.3 m rolling straight at 5 m/s
// (spin 16.7 rad/s) at 200 Hz, samples at the interval midpoint.
#include <benchmark/benchmark.h>
#include <glog/logging.h>

#include <filesystem>

#include "wheelins/core/imu_stream.h"
#include "wheelins/core/io.h"
#include "wheelins/ekf/ekf_options.h"
#include "wheelins/estimation/outputs.h"
#include "wheelins/ekf/wheel_ins_filter.h"

namespace wheelins {
namespace ekf {
namespace {

constexpr double kRate = 200.0;         // [Hz]
constexpr double kSpeed = 5.0;          // [m/s]
constexpr double kRadius = 0.3;         // [m]
constexpr double kStatic = 2.0;         // [s] static start
constexpr double kDuration = 60.0;      // [s]

RunConfig SyntheticConfig() {
  RunConfig c;
  c.config_path = "<bench>";
  c.installation.wheel_radius = kRadius;
  c.installation.axle = AxleDirection::kRight;
  c.imu_noise.arw = 0.24 * kDegPerSqrtHourToRadPerSqrtSec;
  c.imu_noise.vrw = 3.0 * kMPerSecPerSqrtHourToMPerSecPerSqrtSec;
  c.imu_noise.gb_std = 200.0 * kDegPerHourToRadPerSec;
  c.imu_noise.ab_std = 1000.0 * kMilliGalToMPerSec2;
  c.imu_noise.gs_std = 1000.0 * kPpm;
  c.imu_noise.as_std = 1000.0 * kPpm;
  c.initial.static_duration = kStatic - 0.5;
  c.initial.vehicle_heading = 0.0;
  return c;
}

// A wheel (right axle, IMU x along it) at rest for kStatic s, then rolling
// forward at kSpeed: C_n_b = Rz(90 deg) Rx(alpha), alpha = -s / r.
ImuSeries SyntheticSamples() {
  ImuSeries out;
  const double dt = 1.0 / kRate;
  const auto n = static_cast<int>(kDuration * kRate);
  const Vec3 g_n(0.0, 0.0, kDefaultGravity);
  for (int k = 0; k <= n; ++k) {
    ImuSample s;
    s.t = k * dt;
    s.dt = k == 0 ? 0.0 : dt;
    const double t_mid = s.t - 0.5 * s.dt;
    const double moving = t_mid > kStatic ? t_mid - kStatic : 0.0;
    const double alpha = -kSpeed * moving / kRadius;
    const Mat3 C_n_b = Rz(kPi / 2.0) * Rx(alpha);
    s.gyro = Vec3(t_mid > kStatic ? -kSpeed / kRadius : 0.0, 0.0, 0.0);
    s.accel = -C_n_b.transpose() * g_n;
    out.push_back(s);
  }
  return out;
}

const ImuSeries& Samples() {
  static const ImuSeries samples = SyntheticSamples();
  return samples;
}

void BM_Predict(benchmark::State& state) {
  const RunConfig c = SyntheticConfig();
  const ImuSeries& samples = Samples();
  for (auto _ : state) {
    ErrorStateEkf ekf(c.mechanization, c.imu_noise, factors::ErrorStateLayout::Full());
    NavState x0;
    ekf.Initialize(x0, ImuErrors(), InitialStd());
    for (std::size_t i = 1; i < samples.size(); ++i) ekf.Predict(samples[i]);
    benchmark::DoNotOptimize(ekf.P()(0, 0));
  }
  state.SetItemsProcessed(state.iterations() * static_cast<int64_t>(samples.size() - 1));
}
BENCHMARK(BM_Predict)->Unit(benchmark::kMillisecond);

void BM_Filter(benchmark::State& state) {
  const RunConfig c = SyntheticConfig();
  EkfOptions o;
  const int dim = static_cast<int>(state.range(0));
  o.estimate_gyro_axle_coupling = dim == factors::kDimAxleCoupling;
  o.state_dim = o.estimate_gyro_axle_coupling ? factors::kFull : dim;
  const ImuSeries& samples = Samples();
  int64_t wheel_updates = 0;
  for (auto _ : state) {
    WheelInsFilter f(c, o);
    for (const ImuSample& s : samples) f.AddImu(s);
    f.Finish();
    wheel_updates = f.stats().wheel.accepted;
    benchmark::DoNotOptimize(f.ekf().nav().p_n.x());
  }
  state.counters["wheel_updates"] = static_cast<double>(wheel_updates);
  state.SetItemsProcessed(state.iterations() * static_cast<int64_t>(samples.size()));
}
BENCHMARK(BM_Filter)->Arg(23)->Arg(21)->Arg(15)->Arg(9)->Unit(benchmark::kMillisecond);

// Arg: output interval in ms (0 = every IMU sample, 10 = 100 Hz).
void BM_FilterWithOutputs(benchmark::State& state) {
  const RunConfig c = SyntheticConfig();
  EkfOptions o;
  o.output_interval = 1e-3 * static_cast<double>(state.range(0));
  const ImuSeries& samples = Samples();
  const std::string dir = (std::filesystem::temp_directory_path() / "wheelins_bench_ekf").string();
  for (auto _ : state) {
    WheelInsFilter f(c, o);
    estimation::RunOutputs out(dir);
    f.SetEpochCallback([&out](const WheelInsFilter& w) { out.Write(FilterEpoch(w)); });
    for (const ImuSample& s : samples) f.AddImu(s);
    f.Finish();
    out.Close();
  }
  std::filesystem::remove_all(dir);
  state.SetItemsProcessed(state.iterations() * static_cast<int64_t>(samples.size()));
}
BENCHMARK(BM_FilterWithOutputs)->Arg(0)->Arg(10)->Unit(benchmark::kMillisecond);

// File to files as wheelins_run does it: the IMU streamed (ImuStream), the
// config's ekf section, the six output files with the default outputs.
void BM_RunFromFile(benchmark::State& state, const std::string& dataset) {
  const std::string data = std::string(WHEELINS_SOURCE_DIR) + "/data/generated/" + dataset;
  const std::string config_path = data + "/wheel_imu.yaml";
  if (!std::filesystem::exists(config_path)) {
    state.SkipWithError((dataset + " not generated (scripts/generate_datasets.sh " + dataset + ")").c_str());
    return;
  }
  const ConfigReader root = ConfigReader::Load(config_path);
  const RunConfig run = LoadRunConfig(root, {"ekf"});
  const EkfOptions options = ReadEkfOptions(root.Child("ekf"));
  const std::string dir =
      (std::filesystem::temp_directory_path() / ("wheelins_bench_ekf_" + dataset)).string();
  int64_t samples = 0;
  for (auto _ : state) {
    ImuStream imu(run.imu);
    WheelInsFilter f(run, options);
    estimation::RunOutputs out(dir);
    f.SetEpochCallback([&out](const WheelInsFilter& w) { out.Write(FilterEpoch(w)); });
    ImuSample s;
    bool after_gap = false;
    while (imu.Next(&s, &after_gap)) f.AddImu(s, after_gap);
    f.Finish();
    out.Close();
    samples = static_cast<int64_t>(imu.samples());
  }
  std::filesystem::remove_all(dir);
  state.SetItemsProcessed(state.iterations() * samples);
}
BENCHMARK_CAPTURE(BM_RunFromFile, robot_track1, std::string("robot-track1"))
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime()
    ->Iterations(3);
BENCHMARK_CAPTURE(BM_RunFromFile, car_track3, std::string("car-track3"))
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime()
    ->Iterations(3);

}  // namespace
}  // namespace ekf
}  // namespace wheelins

int main(int argc, char** argv) {
  google::InitGoogleLogging(argv[0]);
  FLAGS_minloglevel = google::GLOG_WARNING;
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
