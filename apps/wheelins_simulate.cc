// wheelins_simulate: generates a dataset (Wheel-IMU, body IMU, odometer,
// truth, configs) from a simulation definition (data/<name>/simulation.yaml).
// The physics and the file list: wheelins/simulator/simulation.h and
// dataset_writer.h; the definition keys: docs/datasets.md.
//
//   wheelins_simulate --config data/robot-track1/simulation.yaml
//                     --output data/generated/robot-track1
#include <gflags/gflags.h>
#include <glog/logging.h>

#include "app_flags.h"

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <exception>

#include "wheelins/simulator/dataset_writer.h"
#include "wheelins/simulator/simulation.h"

DEFINE_string(config, "", "simulation definition (YAML, docs/datasets.md)");
DEFINE_string(output, "", "output folder (created)");
DEFINE_int64(seed, -1, "override the definition's seed (>= 0)");
DEFINE_bool(no_errors, false, "switch every sensor error off (exact data)");
DEFINE_double(duration, -1.0, "override the run duration [s] (> 0)");

namespace {

int Run() {
  if (FLAGS_config.empty() || FLAGS_output.empty()) {
    std::fprintf(stderr, "usage: wheelins_simulate --config <simulation.yaml> --output <folder>\n");
    return 2;
  }
  const auto start = std::chrono::steady_clock::now();
  wheelins::simulator::SimulationConfig config =
      wheelins::simulator::LoadSimulationConfig(FLAGS_config);
  if (FLAGS_seed >= 0) config.seed = static_cast<std::uint64_t>(FLAGS_seed);
  if (FLAGS_no_errors) config.DisableErrors();
  if (FLAGS_duration > 0.0) config.speed.duration = FLAGS_duration;
  const wheelins::simulator::Dataset d = wheelins::simulator::Simulate(config);
  const double t_sim = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  const wheelins::simulator::WrittenFiles files =
      wheelins::simulator::WriteDataset(config, d, FLAGS_output);
  const double t_all = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  const std::size_t samples = d.wheels.empty() ? d.wheel.samples.size() : d.wheels.front().samples.size();
  std::printf("%s: %zu samples at %g Hz (%zu wheel IMUs), %.1f s, %.1f m; simulated in %.2f s, "
              "written in %.2f s\n",
              config.name.c_str(), samples, config.imu_rate, std::max<std::size_t>(d.wheels.size(), 1), d.duration,
              d.distance, t_sim, t_all - t_sim);
  std::printf("%zu files, %.1f MB in %s\n", files.paths.size(), files.bytes / 1e6,
              FLAGS_output.c_str());
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  return wheelins::apps::RunMain("wheelins_simulate",
                                 "Generates a simulated Wheel-INS dataset with exact truth.", argc,
                                 argv, Run);
}
