// Writes a simulated dataset with the foundation's I/O (wheelins/core/io.h,
// layouts in docs/formats.md) and configs in the native layout
// (docs/config.md, read by wheelins::LoadRunConfig) and in the original
// Wheel-INS YAML layout. Files in the output folder:
//   wheel_imu.bin        Wheel-IMU samples (Wheel-INS binary, 7 x float64)
//   truth.txt            truth of the Wheel-IMU run (wheelins-truth v1, at
//                        truth_rate):
//                        wheel centre, vehicle and IMU attitude, IMU position
//   wheel_imu.yaml       native run config with the true installation
//   wheelins_original.yaml  the same in the original layout (written only if
//                        the installation is representable there: IMU x
//                        along the axle, axle direction right)
//   body_imu.bin, body_truth.txt, body_imu.yaml   body IMU (if enabled);
//                        body_truth's p_wheel_n / v_wheel_n hold the
//                        odometer point (the v origin of the ODO/INS run)
//   odometer.bin         odometer (float64 pairs t, forward speed)
//   sensor_truth.yaml    the realised sensor errors and the class parameters
//   gnss.txt, gnss_truth.txt  GNSS fixes (KF-GINS text format) and the true
//                        antenna per fix (gnss_model.h), if the definition
//                        has a gnss block; the run configs then gain a gnss
//                        section (path, lever_arm, origin, loss, loss_scale)
// With wheel_imus (several wheel IMUs, docs/datasets.md): per wheel a folder
// <wheel>/ with wheel_imu.bin, truth.txt, wheel_imu.yaml (a single-wheel run
// config), wheelins_original.yaml (if representable) and sensor_truth.yaml;
// at the top vehicle.yaml (the vehicle run config of issue 20: vehicle,
// imus, truth, mechanization, updates, gnss), vehicle_truth.txt (the v
// origin), the body IMU, odometer and GNSS files as above (lever arms from
// the v origin) and sensor_truth.yaml (body IMU, odometer).
// Every file is a function of the definition and the seed only (no time
// stamps, no absolute paths), so equal seeds give byte-identical folders.
#pragma once

#include <string>

#include "wheelins/simulator/simulation.h"

namespace wheelins::simulator {

struct WrittenFiles {
  std::vector<std::string> paths;
  std::size_t bytes = 0;
};

WrittenFiles WriteDataset(const SimulationConfig& config, const Dataset& dataset,
                          const std::string& output_dir);

}  // namespace wheelins::simulator
