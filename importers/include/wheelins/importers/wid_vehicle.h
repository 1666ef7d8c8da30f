// Several WID IMUs of one trial imported as one vehicle (issue 20; docs/wid.md
// "Import", several hubs): each IMU exactly as the single import does it
// (wid_trial.h, wid_dataset.h), plus the vehicle.yaml that lists them
// (wheelins/core/vehicle_config.h: v origin at the rear axle centre, x
// forward, y right, z down; conventions.h).
//
// Which wheel each hub is (WidDefaultWheel): the WID README says IMU1/IMU3
// behave as the steered front wheels, IMU2/IMU4 as the rear ones, and IMU1/2
// turn one way, IMU3/4 the other (opposite sides). With the DOTs facing
// outward (hubs_face_outward), the measured axle direction gives the side:
// IMU1/2 "right" -> right wheels, IMU3/4 "left" -> left wheels. So IMU1
// front_right, IMU2 rear_right, IMU3 front_left, IMU4 rear_left (IMUk_radial
// as IMUk), CAR body. The yaw-rate fit below confirms the sides.
//
// Time: every file is aligned to the reference (GNSS.csv) as today (its own
// L, imu.time_offset = -L in its config). The hubs are then aligned to each
// other by cross-correlating their wheel speeds |omega_axle| r in the
// reference clock against the first listed wheel hub's (time_alignment.h,
// +-kHubMaxLag): the residual R (t_first = t_hub - R) is written as the
// entry's time_offset = -R (the vehicle clock is the first hub's reference
// clock). The body IMU keeps time_offset 0 (aligned by the MRU-P gyro).
//
// Geometry (WID documents neither the track width T nor the wheelbase B):
// over consecutive windows [t0, t1] of kGeometryWindow s, with d_i the
// distance of hub i over the window (its odometer, WheelOdometer) and dpsi
// the change of the reference track's heading, taken as the direction of
// its chord over kGeometryChord s centred at t0 and at t1 (both chords
// longer than kGeometryMinSpeed x kGeometryChord; the course over ground of
// single 5 Hz epochs is too noisy: trial02 gives T = 1.37 m from it and
// 1.41 m from chords, trial04 nothing usable from either), a rigid vehicle turning at w = dpsi/dt has, for a wheel centre at
// (x, y) in v and the rear axle centre moving at v:
//   speed = |(v - w y, w x)|.
//   Track width, two hubs of one axle (left l, right r):
//     d_l - d_r = a (d_l + d_r)/2 + T dpsi        (a: their radius mismatch),
//   least squares for a and T (exact for the rear axle; for the steered
//   front axle to first order in (w B / v)^2).
//   Wheelbase, a front hub f and a rear hub r (v_i = d_i/dt, y from T):
//     v_f^2 - (v_r + w (y_r - y_f))^2 = c v_r^2 + B^2 w^2,
//   least squares for c and B^2 (a same-side pair needs no T).
// An estimate is used when its std (from the residuals) is below
// kGeometryMaxRelativeStd of its value. Given values (--track_width,
// --wheelbase) are written; the estimates are reported beside them.
//
// Checks, each an InputError naming the file: a hub given twice or two IMUs
// given as the same wheel; a wheel hub whose measured axle direction points
// to the other side than its wheel (hubs_face_outward); an axle pair whose
// fitted T is negative by more than kSideSigma of its std (the "left" hub is
// the slower one in left turns: the sides are swapped); hub files that do
// not overlap in time (reference clock, after the alignment); a hub pair
// whose wheel speeds do not correlate (peak below min_peak_correlation); a
// dimension that is needed but neither given nor estimable.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "wheelins/core/vehicle_config.h"
#include "wheelins/importers/wid_dataset.h"
#include "wheelins/importers/wid_trial.h"

namespace wheelins {
namespace importers {

constexpr double kHubMaxLag = 2.0;         // [s] hub-to-hub search range after the GNSS alignment
constexpr double kGeometryWindow = 1.0;    // [s] window of the geometry fits
constexpr double kGeometryChord = 1.0;     // [s] chord of the reference track giving its heading
constexpr double kGeometryMinSpeed = 3.0;  // [m/s] chord length / kGeometryChord (heading usable)
constexpr int kGeometryMinWindows = 20;    // fewer windows: no estimate
// An estimate whose std exceeds this fraction of its value is not used
// (too few turns, a noisy reference: give the dimension).
constexpr double kGeometryMaxRelativeStd = 0.1;
constexpr double kSideSigma = 3.0;

// IMU1 front_right, IMU2 rear_right, IMU3 front_left, IMU4 rear_left,
// IMUk_radial as IMUk, CAR body (header comment). Throws InputError for
// another name.
VehicleWheel WidDefaultWheel(const std::string& imu_name);

// The hub a body IMU's odometer comes from, imported as the single import
// does it (options with kind wheel and the axle overrides dropped).
WidImuImport ImportWidOdometerHub(const std::string& trial_dir, const std::string& imu_name,
                                  const WidImportOptions& options);

struct WidVehicleOptions {
  std::vector<std::string> imus;     // e.g. {"IMU2", "IMU4", "CAR"}; order = vehicle.yaml order
  std::vector<VehicleWheel> wheels;  // empty: WidDefaultWheel of each; else one per IMU
  std::optional<double> track_width; // [m] given (else estimated)
  std::optional<double> wheelbase;   // [m] given (else estimated when a front hub is imported)
  std::string odometer_imu = "IMU2"; // a body IMU's odometer hub (as --odometer_imu)
  bool hubs_face_outward = true;     // the axle-side check (header comment)
};

// A least-squares dimension estimate.
struct GeometryEstimate {
  bool valid = false;
  double value = 0.0;     // [m]
  double std = 0.0;       // [m] from the residuals
  double nuisance = 0.0;  // a (track width) or c (wheelbase): the radius mismatch term
  int windows = 0;
  std::string from;       // "IMU4 - IMU2", ...
};

struct HubOffset {
  std::string imu, anchor;
  double gnss_difference = 0.0;  // [s] L_imu - L_anchor (each file against GNSS.csv)
  AlignmentResult hubs;          // residual R of the hub-to-hub correlation
};

struct WidVehicleImport {
  std::string trial_dir;
  std::vector<WidImuImport> imus;      // as WidVehicleOptions::imus
  std::vector<VehicleWheel> wheels;
  std::vector<double> time_offset;     // [s] written to vehicle.yaml, per IMU
  std::optional<WidImuImport> odometer;  // the body IMU's odometer hub, if a body IMU is imported
  GeometryEstimate track_width, wheelbase;
  VehicleGeometry geometry;            // what vehicle.yaml gets (given, else estimated)
  bool track_width_given = false, wheelbase_given = false;
  std::vector<HubOffset> offsets;      // each wheel hub but the first against the first
  double overlap_begin = 0.0, overlap_end = 0.0;  // [s] reference clock
};

// Imports every IMU (ImportWidImu with `options`), aligns the hubs to each
// other, estimates the geometry and runs the checks of the header comment.
WidVehicleImport ImportWidVehicle(const std::string& trial_dir, const WidVehicleOptions& vehicle,
                                  const WidImportOptions& options = {});

// The vehicle part of the summary (wheels, offsets, geometry, overlap).
std::string VehicleSummary(const WidVehicleImport& v);

struct WidVehicleFiles {
  std::vector<WidDatasetFiles> imus;  // <output>/<IMU name>/ as the single import writes it
  std::string config, truth, gnss, summary;  // vehicle.yaml, vehicle_truth.txt, gnss.txt, vehicle_summary.txt
};

// Writes <output_dir>/<name>/ for every IMU (WriteWidDataset with `options`,
// trial_label options.trial_label + " " + name) and at the top vehicle.yaml
// (the geometry, one entry per IMU: name = the IMU's name, config
// <name>/config.yaml, time_offset; truth vehicle_truth.txt; gnss: when
// options.gnss_section; updates: and mechanization: as the IMUs' configs),
// vehicle_truth.txt (the GNSS antenna, as each truth.txt: WID gives no
// truth of the rear axle centre), gnss.txt and vehicle_summary.txt.
WidVehicleFiles WriteWidVehicleDataset(const WidVehicleImport& v, const WidDatasetOptions& options,
                                       const std::string& output_dir);

}  // namespace importers
}  // namespace wheelins
