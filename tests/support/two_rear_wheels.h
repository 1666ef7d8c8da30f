// The smoke route driven by a vehicle with a MEMS wheel IMU in each rear
// wheel (tests/data/vehicle_two_rear_wheels.yaml), simulated with the
// simulator library and written as the dataset writer does into a test
// temporary folder: the data of the several-IMU tests (test_ekf_vehicle.cc,
// test_vehicle_window.cc). Each test keeps one instance (simulated once).
#pragma once

#include <string>

#include "support/test_temp_path.h"
#include "wheelins/simulator/dataset_writer.h"
#include "wheelins/simulator/simulation.h"

namespace wheelins::test {

struct TwoRearWheels {
  simulator::SimulationConfig config;
  simulator::Dataset dataset;
  std::string dir;
  // `name` names the temporary folder (TestTempPath).
  explicit TwoRearWheels(const std::string& name)
      : config(simulator::LoadSimulationConfig(std::string(WHEELINS_TEST_DATA_DIR) +
                                               "/vehicle_two_rear_wheels.yaml")),
        dataset(simulator::Simulate(config)),
        dir(TestTempPath(name)) {
    simulator::WriteDataset(config, dataset, dir);
  }
};

}  // namespace wheelins::test
