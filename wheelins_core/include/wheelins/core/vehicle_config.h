// The several-IMU ("vehicle") run configuration, vehicle.yaml (issue 20;
// docs/config.md "Vehicle runs"). Frames and signs: wheelins/core/conventions.h.
//
// Schema:
//   vehicle:
//     track_width: 1.60   # m, between the wheel centres of one axle
//     wheelbase: 2.80     # m, rear axle -> front axle
//     mirrored_hubs: true # optional, the axle-side check below
//   imus:                 # 1..kMaxVehicleImus entries; order = output order
//     - name: rear_left   # unique, [A-Za-z0-9_]+
//       wheel: rear_left  # rear_left | rear_right | front_left | front_right | body
//       config: rear_left/wheel_imu.yaml   # single-IMU run config, relative to this file
//       time_offset: 0.0  # s, optional: IMU time + time_offset = vehicle clock
//       position: [x, y, z]   # m, optional: the wheel centre (body: IMU centre) in v
//   truth: {path: vehicle_truth.txt}   # optional, the v origin's truth (io.h)
//   output: {dir: ...}                 # optional
//   mechanization: ..., updates: ...   # optional, as in a single run (config.h)
//   gnss: ..., ekf: ..., smoother: ... # module sections, read by their modules
//
// Vehicle frame v: origin at the REAR AXLE CENTRE (the midpoint of the rear
// wheel centres), x forward, y right, z down. The wheel centres before
// steering, with T the track width and B the wheelbase:
//   rear_left (0, -T/2, 0)   rear_right (0, +T/2, 0)
//   front_left (B, -T/2, 0)  front_right (B, +T/2, 0)
// unless the entry gives `position:`. A body IMU's point is its centre,
//   p_v = -C_v_b l_b   (body.lever_arm l_b: IMU centre -> v origin, in b).
// "IMU time" is the clock of the IMU's own run config (its samples after
// imu.time_offset, in which its start_time/end_time are given); adding the
// entry's time_offset gives the vehicle clock.
//
// Each IMU keeps its own single-IMU run config (config.h LoadRunConfig):
// imu, imu_noise, installation or body, initial (and its own truth, of its
// wheel centre). The sections the IMUs share come from vehicle.yaml:
// mechanization, updates, truth, gnss (VehicleImuRun applies them).
//
// Checks (each an InputError naming vehicle.yaml, the line and the key):
//  - wheel not one of the five words; name not [A-Za-z0-9_]+; a name or a
//    wheel given twice; no entry or more than kMaxVehicleImus;
//  - config file missing; a wheel entry whose config has no installation:
//    section (or is not a wheel config), a body entry without body:;
//  - vehicle.track_width missing while two wheels share an axle or a left /
//    right wheel has no position:; vehicle.wheelbase missing with a front
//    wheel that has no position:;
//  - the axle sides (vehicle.mirrored_hubs, default true): the wheel IMUs
//    of one axle are mounted mirror-wise (both outward, as WID's hubs and
//    the simulated car, or both inward, as the simulated robot), so their
//    axles (the IMU's axle axis in v: installation.axle_direction, turned
//    around by a mount_heading beyond +-90 deg) point opposite ways; two
//    hubs of one axle whose axles point the same way (e.g. both right) mean
//    a wheel given on the wrong side or a wrong axle_direction. Which side a
//    single hub is on cannot be told from its config (the importer checks
//    it against the reference's yaw rate, importers/wid_vehicle.h);
//  - the IMU files must overlap in time: the spans [first, last sample]
//    (after imu.time_offset, cut to start_time/end_time, plus time_offset)
//    of all IMUs need a common instant (read from the first and last
//    records of a binary file; a text file is read whole).
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "wheelins/core/config.h"
#include "wheelins/core/types.h"

namespace wheelins {

constexpr int kMaxVehicleImus = 5;

enum class VehicleWheel { kRearLeft, kRearRight, kFrontLeft, kFrontRight, kBody };

// "rear_left", ..., "body".
std::string VehicleWheelName(VehicleWheel wheel);
// The wheel of a word; nullopt for anything else.
std::optional<VehicleWheel> ParseVehicleWheel(const std::string& word);
// Side of the vehicle (left: y < 0); body has none.
bool IsLeftWheel(VehicleWheel wheel);
bool IsRightWheel(VehicleWheel wheel);
bool IsFrontWheel(VehicleWheel wheel);

struct VehicleGeometry {
  std::optional<double> track_width;  // T [m]
  std::optional<double> wheelbase;    // B [m]
};

// The nominal wheel centre in v (header comment); a missing dimension is
// taken as 0. Not for body.
Vec3 NominalWheelCentre(VehicleWheel wheel, const VehicleGeometry& geometry);

struct VehicleImu {
  std::string name;
  VehicleWheel wheel = VehicleWheel::kRearLeft;
  std::string config_path;  // resolved
  RunConfig run;            // its own single-IMU run config, as LoadRunConfig reads it
  double time_offset = 0.0; // [s] IMU time + time_offset = vehicle clock
  Vec3 p_v_wheel = Vec3::Zero();  // wheel centre (body: IMU centre) in v [m]
  bool position_given = false;    // p_v_wheel from `position:` (else the geometry)
  // Span of its samples in the vehicle clock [s] (the overlap check).
  double first_time = 0.0, last_time = 0.0;
};

struct VehicleRunConfig {
  std::string config_path;
  VehicleGeometry geometry;
  std::vector<VehicleImu> imus;  // in file order
  // The shared sections: truth_path, output_dir, mechanization and the
  // updates fields (wheel_speed_std, update_interval, speed_window,
  // wheel_speed_gyro_compensation, wheel_speed_in_wheel_plane). Its other
  // fields (imu, installation, ...) are unused defaults.
  RunConfig shared;
  // The common span of all IMUs in the vehicle clock [s].
  double overlap_begin = 0.0, overlap_end = 0.0;
};

// True if the mapping is a vehicle config (has `imus:`).
bool IsVehicleConfig(const ConfigReader& root);
// Same for a file (loads it; InputError if it cannot be read).
bool IsVehicleConfig(const std::string& path);

// Reads vehicle.yaml and every IMU's config (module_sections as for
// LoadRunConfig: left to their modules, in vehicle.yaml and in each IMU's
// config) and runs the checks of the header comment.
VehicleRunConfig LoadVehicleRunConfig(const ConfigReader& root,
                                      const std::vector<std::string>& module_sections = {});
VehicleRunConfig LoadVehicleRunConfig(const std::string& path,
                                      const std::vector<std::string>& module_sections = {});

// The run config of IMU i inside the vehicle: its own, in the vehicle clock
// (imu.time_offset, start_time and end_time moved by time_offset), with the
// vehicle's mechanization and updates. Its truth stays its own wheel's.
RunConfig VehicleImuRun(const VehicleRunConfig& vehicle, std::size_t i);

// What FormatVehicleConfig writes (the importer's vehicle.yaml).
struct VehicleConfigEntry {
  std::string name;
  VehicleWheel wheel = VehicleWheel::kRearLeft;
  std::string config;            // path as written (relative to vehicle.yaml)
  double time_offset = 0.0;      // [s]
  std::optional<Vec3> position;  // [m] in v
  std::string comment;           // one line, written after the entry (may be empty)
};
struct VehicleConfigText {
  std::string header_comment;    // lines written first, each prefixed "# "
  VehicleGeometry geometry;
  std::string geometry_comment;  // one line after the vehicle: key
  std::vector<VehicleConfigEntry> imus;
  std::string truth_path;        // empty: no truth section
  std::string extra_sections;    // YAML written verbatim at the end (gnss:, mechanization:, ...)
};
// vehicle.yaml text of the schema above (LoadVehicleRunConfig reads it back).
std::string FormatVehicleConfig(const VehicleConfigText& text);

}  // namespace wheelins
