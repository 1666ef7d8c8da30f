// The datasets of the gap tests (tests/test_ekf_gaps*.cc,
// tests/test_smoother_gaps*.cc): the simulated smoke route in memory with
// its generated config, and a WID hub imported as wheelins_import_wid does
// (config written by the importer, nothing tuned).
#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include "support/wid_dir.h"
#include "wheelins/core/config.h"
#include "wheelins/ekf/ekf_options.h"
#include "wheelins/importers/wid_dataset.h"
#include "wheelins/importers/wid_trial.h"
#include "wheelins/simulator/dataset_writer.h"
#include "wheelins/simulator/simulation.h"
#include "wheelins/simulator/simulation_config.h"

namespace wheelins {
namespace test {

struct SimulatedRun {
  simulator::Dataset data;
  RunConfig config;  // the generated wheel_imu.yaml
};

// data/smoke/simulation.yaml simulated, its files written into the temporary
// folder `dir_name`.
inline SimulatedRun SimulateSmoke(const std::string& dir_name) {
  SimulatedRun r;
  const simulator::SimulationConfig sim = simulator::LoadSimulationConfig(
      std::string(WHEELINS_SOURCE_DIR) + "/data/smoke/simulation.yaml");
  const std::string dir = (std::filesystem::temp_directory_path() / dir_name).string();
  r.data = simulator::Simulate(sim);
  simulator::WriteDataset(sim, r.data, dir);
  r.config = LoadRunConfig(dir + "/wheel_imu.yaml");
  return r;
}

struct WidHub {
  ConfigReader root;  // the importer's config
  RunConfig config;
  ekf::EkfOptions ekf;  // its ekf section, Wheel-IMU mode
};

// `imu_name` of WID `trial` imported into the temporary folder
// `<dir_prefix><trial><imu_name>`; `sections` as LoadRunConfig's (the
// importer's gnss: section, the GNSS measurement's, is added to them).
inline WidHub ImportWidHub(const std::string& trial, const std::string& imu_name,
                           const std::string& dir_prefix,
                           const std::vector<std::string>& sections) {
  const std::string dir =
      (std::filesystem::temp_directory_path() / (dir_prefix + trial + imu_name)).string();
  const importers::WidImuImport imp =
      importers::ImportWidImu(test_support::WidDir() + "/" + trial, imu_name);
  const importers::WidDatasetFiles files =
      importers::WriteWidDataset(imp, importers::WidDatasetOptions(), dir);
  WidHub hub{ConfigReader::Load(files.config), RunConfig(), ekf::EkfOptions()};
  std::vector<std::string> with_gnss = sections;
  with_gnss.push_back("gnss");
  hub.config = LoadRunConfig(hub.root, with_gnss);
  hub.ekf = ekf::ReadEkfOptions(hub.root.Child("ekf"));
  hub.ekf.mode = estimation::Mode::kWheelImu;
  hub.ekf.mode_auto = false;
  return hub;
}

}  // namespace test
}  // namespace wheelins
