// The simulated smoke route (data/smoke/simulation.yaml, seed 1) written to a
// temporary folder and its run config, for the smoother tests
// (test_smoother_window.cc, test_smoother_window_nees.cc). The simulated
// gyros sense the Earth rate, so the config models it.
// Frames, signs, units: wheelins/core/conventions.h.
#pragma once

#include <filesystem>
#include <string>

#include "wheelins/core/config.h"
#include "wheelins/simulator/dataset_writer.h"
#include "wheelins/simulator/simulation.h"
#include "wheelins/simulator/simulation_config.h"

namespace wheelins {
namespace testsupport {

struct SmokeDataset {
  simulator::SimulationConfig sim;
  RunConfig config;
};

inline SmokeDataset WriteSmokeDataset(const char* dir_name) {
  SmokeDataset s;
  s.sim = simulator::LoadSimulationConfig(std::string(WHEELINS_SOURCE_DIR) +
                                          "/data/smoke/simulation.yaml");
  const std::string dir = (std::filesystem::temp_directory_path() / dir_name).string();
  s.sim.seed = 1;
  simulator::WriteDataset(s.sim, simulator::Simulate(s.sim), dir);
  s.config = LoadRunConfig(dir + "/wheel_imu.yaml");
  s.config.mechanization.earth_rotation = true;  // sensed by the simulated gyros
  return s;
}

}  // namespace testsupport
}  // namespace wheelins
