// Writer of a several-wheel dataset (wheel_imus); the file list is in
// dataset_writer.h, the vehicle run config's schema in docs/config.md
// ("Vehicle runs").
#include <filesystem>

#include "wheelins/core/error.h"
#include "wheelins/core/io.h"
#include "writer_internal.h"

namespace wheelins::simulator::writer_internal {

namespace {
// The schema's default wheel centre (before steering), docs/config.md.
Vec3 DefaultPosition(const SimulationConfig& c, const WheelImuSpec& w) {
  const bool front = w.name.rfind("front_", 0) == 0;
  const bool left = w.name.find("_left") != std::string::npos;
  return Vec3(front ? c.wheelbase : 0.0, (left ? -0.5 : 0.5) * c.track_width, 0.0);
}

// <dir>/<wheel>/: the wheel's data, truth and single-wheel run configs.
void WriteWheel(const SimulationConfig& c, const Dataset& d, const WheelImuSpec& w,
                const SimulatedImu& imu, const std::string& dir, WrittenFiles* out) {
  CreateFolder(dir);
  auto path = [&dir](const char* f) { return (std::filesystem::path(dir) / f).string(); };
  WriteWheelInsImuBinary(path("wheel_imu.bin"), imu.samples);
  out->paths.push_back(path("wheel_imu.bin"));
  WriteTruth(path("truth.txt"), Decimate(imu.truth, c));
  out->paths.push_back(path("truth.txt"));
  std::ostringstream y;
  y << Header(c, ("Wheel-IMU run config of the " + w.name +
                  " wheel, native layout (docs/config.md); true installation")
                     .c_str());
  y << NativeCommon(c, d, imu, w.errors, w.sensor, "wheel_imu.bin", "truth.txt");
  y << InstallationYaml(w.installation);
  WriteText(path("wheel_imu.yaml"), y.str(), out);
  WriteOriginalConfig(c, d, w.installation, w.errors, path("wheelins_original.yaml"), out);
  std::ostringstream truth;
  truth << Header(c, "Realised sensor errors at the first sample and true parameters");
  truth << ImuTruthYaml("wheel_imu", w.sensor, w.errors, imu);
  truth << "  slip_gain: " << Num(w.slip_gain) << "\n  earth_rotation_sensed: "
        << (c.earth_rotation ? "true" : "false") << "\n  position_v: " << List(w.position_v)
        << "  # wheel centre in v (origin: rear axle centre), before steering [m]\n  steered: "
        << (w.steered ? "true" : "false") << "\n";
  WriteText(path("sensor_truth.yaml"), truth.str(), out);
}
}  // namespace

WrittenFiles WriteVehicleDataset(const SimulationConfig& c, const Dataset& d, const std::string& dir) {
  CreateFolder(dir);
  if (d.vehicle_truth.empty() || d.wheels.size() != c.wheel_imus.size()) {
    throw InputError(dir, "", "several-wheel dataset without truth cannot be written");
  }
  WrittenFiles out;
  auto path = [&dir](const char* f) { return (std::filesystem::path(dir) / f).string(); };
  std::ostringstream v;
  v << "# Several IMUs on one vehicle (docs/config.md \"Vehicle runs\")\n"
    << Header(c, "Vehicle run config: the wheel IMUs (and the body IMU) of one vehicle");
  v << "vehicle:\n  track_width: " << Num(c.track_width)
    << "        # m, between the wheel centres of one axle\n  wheelbase: " << Num(c.wheelbase)
    << "          # m, rear axle -> front axle\nimus:\n";
  for (std::size_t i = 0; i < c.wheel_imus.size(); ++i) {
    const WheelImuSpec& w = c.wheel_imus[i];
    WriteWheel(c, d, w, d.wheels[i], (std::filesystem::path(dir) / w.name).string(), &out);
    v << "  - name: " << w.name << "\n    wheel: " << w.name << "\n    config: " << w.name
      << "/wheel_imu.yaml\n";
    if ((w.position_v - DefaultPosition(c, w)).norm() > 0.0) {
      v << "    position: " << List(w.position_v) << "  # m, in v\n";
    }
  }
  if (d.body) v << "  - name: body\n    wheel: body\n    config: body_imu.yaml\n";
  v << "truth:\n  path: vehicle_truth.txt  # the v origin (rear axle centre), rpy_vehicle = C_n_v\n";
  v << SharedSections(c);
  if (c.gnss.enabled) v << GnssSection(c, c.gnss.lever_arm_v, "  # rear axle centre -> antenna, in v [m]\n");
  WriteText(path("vehicle.yaml"), v.str(), &out);
  WriteTruth(path("vehicle_truth.txt"), Decimate(d.vehicle_truth, c));
  out.paths.push_back(path("vehicle_truth.txt"));

  std::ostringstream truth;
  truth << Header(c, "Realised sensor errors of the body IMU and the odometer (each wheel: "
                     "<wheel>/sensor_truth.yaml)");
  WriteBodyAndOdometer(c, d, dir, &truth, &out);
  WriteText(path("sensor_truth.yaml"), truth.str(), &out);
  WriteGnss(c, d, dir, "rear axle centre", &out);
  CountBytes(&out);
  return out;
}

}  // namespace wheelins::simulator::writer_internal
