// wheelins_import_wid: one WID trial IMU -> a toolkit dataset, or several ->
// a vehicle dataset (docs/wid.md).
//
//   wheelins_import_wid --trial DIR --imu IMU2 --output DATASET [--radius 0.29]
//   wheelins_import_wid --trial DIR --imu IMU2,IMU4[,CAR] --output DATASET [--track_width 1.45]
//   wheelins_import_wid --trial DIR --imu CAR --odometer_imu IMU2 --output DATASET
//   wheelins_import_wid --trial DIR --imu IMU3 --align_only
//   wheelins_import_wid ... --gnss_std 0.01,0.01,0.03 --gnss_section=false
//
// Reads DIR/<imu>.csv (Xsens DOT) and DIR/GNSS.csv, estimates the time
// offset, axle, radius, heading and lever arm (importers/wid_trial.h), writes
// the dataset (importers/wid_dataset.h: with gnss.txt, the GNSS update epochs
// in the KF-GINS format, and the config's gnss: section) and prints the
// summary. With several IMUs (importers/wid_vehicle.h): one such dataset per
// IMU in DATASET/<IMU>/, and DATASET/vehicle.yaml (wheelins/core/vehicle_config.h).
#include <gflags/gflags.h>
#include <glog/logging.h>

#include "app_flags.h"

#include <iostream>
#include <optional>
#include <sstream>
#include <stdexcept>
#include <vector>

#include "wheelins/core/error.h"
#include "wheelins/importers/wid_dataset.h"
#include "wheelins/importers/wid_trial.h"
#include "wheelins/importers/wid_vehicle.h"

DEFINE_string(trial, "", "WID trial folder (holds GNSS.csv and the DOT files)");
DEFINE_string(imu, "", "DOT file name without .csv: IMU1..IMU4, IMUk_radial, CAR; several "
              "comma-separated (IMU2,IMU4,CAR): a vehicle dataset");
DEFINE_string(wheels, "", "several IMUs: their wheels, comma-separated (rear_left, rear_right, "
              "front_left, front_right, body; default IMU1 front_right, IMU2 rear_right, IMU3 "
              "front_left, IMU4 rear_left, CAR body)");
DEFINE_double(track_width, 0.0, "several IMUs: track width [m] (0: estimated from the hubs)");
DEFINE_double(wheelbase, 0.0, "several IMUs: wheelbase [m] (0: estimated from the hubs)");
DEFINE_string(output, "", "dataset folder to write (not needed with --align_only)");
DEFINE_double(radius, 0.29, "rolling radius written to the config [m]");
DEFINE_string(kind, "auto", "auto | wheel | body (auto: a wheel spins >= 10 turns)");
DEFINE_string(axle_axis, "auto", "auto | x | y | z: IMU axis along the axle");
DEFINE_string(axle_direction, "auto", "auto | right | left: where +axle points");
DEFINE_string(odometer_imu, "IMU2", "body IMU: hub IMU whose wheel speed is the odometer");
DEFINE_string(lever_arm, "", "override the lever arm 'x,y,z' [m] (IMU centre -> wheel centre, in b)");
DEFINE_double(max_gap, 0.1, "an IMU interval longer than this is a gap [s]");
DEFINE_double(heading_distance, 5.0, "initial heading: first metres of the reference track [m]");
DEFINE_double(max_lag, 30.0, "time alignment search range [s]");
DEFINE_bool(estimate_mount, true, "wheel IMU: mounting angles from the measured spin axis (false: 0)");
DEFINE_bool(align_only, false, "only print the import summary (alignment), write nothing");
DEFINE_string(gnss_std, "", "std 'n,e,d' [m] written to gnss.txt (default: RTK fixed, "
              "importers/wid_dataset.h kWidRtkStd*: 0.02,0.02,0.04)");
DEFINE_bool(gnss_section, true, "write the gnss: section (path, lever_arm, origin) into config.yaml");

namespace {

using wheelins::AxleDirection;
using wheelins::Vec3;
namespace imp = wheelins::importers;

imp::WidImportOptions OptionsFromFlags() {
  imp::WidImportOptions o;
  o.radius = FLAGS_radius;
  o.max_gap = FLAGS_max_gap;
  o.heading_distance = FLAGS_heading_distance;
  o.alignment.max_lag = FLAGS_max_lag;
  if (FLAGS_kind == "wheel") o.kind = imp::ImuKind::kWheel;
  else if (FLAGS_kind == "body") o.kind = imp::ImuKind::kBody;
  else if (FLAGS_kind != "auto") throw std::invalid_argument("--kind: auto, wheel or body");
  if (FLAGS_axle_axis == "x" || FLAGS_axle_axis == "y" || FLAGS_axle_axis == "z")
    o.axle_axis = FLAGS_axle_axis[0] - 'x';
  else if (FLAGS_axle_axis != "auto") throw std::invalid_argument("--axle_axis: auto, x, y or z");
  o.estimate_mount = FLAGS_estimate_mount;
  if (FLAGS_axle_direction == "right") o.axle_direction = AxleDirection::kRight;
  else if (FLAGS_axle_direction == "left") o.axle_direction = AxleDirection::kLeft;
  else if (FLAGS_axle_direction != "auto")
    throw std::invalid_argument("--axle_direction: auto, right or left");
  return o;
}

std::vector<std::string> SplitList(const std::string& s) {
  std::vector<std::string> out;
  std::istringstream is(s);
  for (std::string item; std::getline(is, item, ',');) out.push_back(item);
  return out;
}

imp::WidDatasetOptions DatasetOptionsFromFlags(const std::string& label) {
  imp::WidDatasetOptions out;
  out.radius = FLAGS_radius;
  out.trial_label = FLAGS_trial + " " + FLAGS_imu;
  if (!FLAGS_lever_arm.empty()) out.lever_arm_b = wheelins::apps::ParseVec3(FLAGS_lever_arm, "lever_arm");
  if (!FLAGS_gnss_std.empty()) {
    out.gnss_std = wheelins::apps::ParseVec3(FLAGS_gnss_std, "gnss_std");
    if (!(out.gnss_std.array() > 0.0).all() || !out.gnss_std.allFinite())
      throw std::invalid_argument("--gnss_std: every std must be > 0 [m], got '" + FLAGS_gnss_std + "'");
  }
  out.gnss_section = FLAGS_gnss_section;
  return out;
}

// Several IMUs: the vehicle dataset.
int RunVehicle(const std::vector<std::string>& names, const imp::WidImportOptions& options) {
  imp::WidVehicleOptions vo;
  vo.imus = names;
  for (const std::string& w : SplitList(FLAGS_wheels)) {
    const std::optional<wheelins::VehicleWheel> wheel = wheelins::ParseVehicleWheel(w);
    if (!wheel) throw std::invalid_argument("--wheels: '" + w + "' is not a wheel (rear_left, "
                                            "rear_right, front_left, front_right, body)");
    vo.wheels.push_back(*wheel);
  }
  if (FLAGS_track_width < 0.0 || FLAGS_wheelbase < 0.0)
    throw std::invalid_argument("--track_width, --wheelbase: > 0 [m], or 0 to estimate");
  if (FLAGS_track_width > 0.0) vo.track_width = FLAGS_track_width;
  if (FLAGS_wheelbase > 0.0) vo.wheelbase = FLAGS_wheelbase;
  vo.odometer_imu = FLAGS_odometer_imu;
  const imp::WidVehicleImport v = imp::ImportWidVehicle(FLAGS_trial, vo, options);
  for (const imp::WidImuImport& i : v.imus) std::cout << i.imu_path << ":\n" << imp::Summary(i);
  std::cout << imp::VehicleSummary(v);
  if (FLAGS_align_only) return 0;
  const imp::WidVehicleFiles files =
      imp::WriteWidVehicleDataset(v, DatasetOptionsFromFlags(FLAGS_trial), FLAGS_output);
  std::cout << "wrote " << files.imus.size() << " IMU datasets and " << files.config << ", "
            << files.truth << ", " << files.gnss << ", " << files.summary << "\n";
  return 0;
}

// The program (after flag parsing); its exit status.
int Run() {
  if (FLAGS_trial.empty() || FLAGS_imu.empty())
    throw std::invalid_argument("--trial and --imu are required");
  if (!FLAGS_align_only && FLAGS_output.empty())
    throw std::invalid_argument("--output is required (or --align_only)");
  const imp::WidImportOptions options = OptionsFromFlags();
  const std::vector<std::string> names = SplitList(FLAGS_imu);
  if (names.size() > 1) return RunVehicle(names, options);
  if (!FLAGS_wheels.empty() || FLAGS_track_width != 0.0 || FLAGS_wheelbase != 0.0)
    throw std::invalid_argument("--wheels, --track_width, --wheelbase: only with several --imu");
  const imp::WidImuImport data = imp::ImportWidImu(FLAGS_trial, FLAGS_imu, options);
  std::cout << imp::Summary(data);
  if (FLAGS_align_only) return 0;

  imp::WidDatasetOptions out = DatasetOptionsFromFlags(FLAGS_trial + " " + FLAGS_imu);
  imp::WidImuImport wheel;
  if (data.kind == imp::ImuKind::kBody) {
    wheel = imp::ImportWidOdometerHub(FLAGS_trial, FLAGS_odometer_imu, options);
    std::cout << "odometer from " << FLAGS_odometer_imu << ":\n" << imp::Summary(wheel);
    out.odometer = &wheel;
  }
  const imp::WidDatasetFiles files = imp::WriteWidDataset(data, out, FLAGS_output);
  std::cout << "wrote " << files.imu << ", " << files.truth
            << (files.odometer.empty() ? "" : ", " + files.odometer) << ", " << files.gnss << ", "
            << files.config
            << ", " << files.summary << "\n";
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  return wheelins::apps::RunMain("wheelins_import_wid",
                                 "wheelins_import_wid --trial DIR --imu IMU2 --output DATASET",
                                 argc, argv, Run);
}
