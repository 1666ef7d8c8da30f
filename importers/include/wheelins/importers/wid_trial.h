// One WID trial folder turned into what a toolkit dataset needs (docs/wid.md):
// the IMU recording (xsens_dot.h), the reference (wid_gnss.h) in local NED,
// the time offset (time_alignment.h), and the installation read from the
// data (wheel_geometry.h).
//
// Kind of IMU: a WHEEL IMU spins about one axis for many revolutions
// (|net wheel angle| >= kMinWheelRevolutions turns); anything else is a BODY
// (chassis) IMU. The kind can be forced.
// Standstill at the start: from the IMU (ImuStandstillAtStart), never from
// the reference, which may creep before the IMU starts; the reference's
// motion start is compared with it in the checks (import_checks.h).
// Alignment: a wheel IMU by its wheel speed |omega_axle| r against the
// reference horizontal speed; a body IMU by its angular-rate magnitude
// |omega| against the MRU-P gyro in GNSS.csv (axes need not agree).
// Offset convention: t_ref = t_sensor - L (time_alignment.h).
#pragma once

#include <optional>
#include <string>

#include "wheelins/core/imu_checks.h"
#include "wheelins/importers/import_checks.h"
#include "wheelins/importers/time_alignment.h"
#include "wheelins/estimation/wheel_geometry.h"
#include "wheelins/importers/wid_gnss.h"
#include "wheelins/importers/xsens_dot.h"

namespace wheelins {
namespace importers {

constexpr double kMinWheelRevolutions = 10.0;

enum class ImuKind { kAuto, kWheel, kBody };

struct WidImportOptions {
  double radius = 0.29;                 // rolling radius written to the config [m]
  ImuKind kind = ImuKind::kAuto;
  std::optional<AxleDirection> axle_direction;  // override the detected one
  std::optional<int> axle_axis;                 // 0, 1, 2: override the detected axis
  bool estimate_mount = true;           // mounting angles from the spin axis (else 0)
  double max_gap = 0.1;                 // [s] an interval longer than this is a gap
  double heading_distance = 5.0;        // [m] "first metres" of the track
  double motion_distance = 0.2;         // [m] reference moved farther = motion has begun
  double lever_arm_min_rate = 5.0;      // [rad/s] spin rate used by the lever-arm fit
  GnssReadOptions gnss;
  AlignmentOptions alignment;
};

struct WidImuImport {
  std::string imu_path, gnss_path;
  DotRecording recording;
  ImuData imu;                    // validated (gaps found), sensor clock
  double max_gap = 0.1;           // [s] the gap limit used
  WidGnss gnss;
  TruthSeries reference;          // update epochs, local NED, reference clock
  Geodetic origin;                // of n (first epoch)
  ImuKind kind = ImuKind::kWheel;
  estimation::AxleEstimate axle;              // detected (overrides applied)
  AlignmentResult alignment;      // L
  double first_motion_ref = 0.0;  // [s] reference clock (compared in the checks)
  estimation::ImuStandstill imu_standstill;   // the standstill at the start, from the IMU
  double static_end_sensor = 0.0; // [s] sensor clock: standstill before it
                                  // (imu_standstill.end; the first sample if none)
  ReferenceAtRest reference_at_rest;  // wheel IMU only
  std::vector<ImportCheck> checks;    // import_checks.h; failed ones logged
  estimation::RadiusEstimate implied_radius;  // wheel IMU only
  estimation::LeverArmEstimate lever_arm;     // wheel IMU only
  estimation::MountEstimate mount;            // wheel IMU only: spin axis -> mounting angles
  estimation::BodyMountEstimate body_mount;   // body IMU only
  estimation::HeadingEstimate heading;
  // Convenience: time_offset for ImuSource (added to sensor times) = -L.
  double TimeOffset() const { return -alignment.offset; }
};

// Reads <trial_dir>/<imu_name>.csv and <trial_dir>/GNSS.csv, estimates
// everything above and runs the checks (a failed one is a glog WARNING).
// Throws InputError on unreadable input.
WidImuImport ImportWidImu(const std::string& trial_dir, const std::string& imu_name,
                          const WidImportOptions& options = {});

// Forward wheel speed of a wheel IMU in the REFERENCE clock,
// v = AxleSign * r * (omega_spin - b_spin) (conventions.h), at every sample:
// the odometer of the ODO/INS baseline.
OdoSeries WheelOdometer(const WidImuImport& wheel, double radius);

// A multi-line human-readable summary (rows, drops per reason, gaps, offset
// and its confidence, implied radius, initial heading, lever arm, mount) and
// the checks (FormatChecks).
std::string Summary(const WidImuImport& imp);

}  // namespace importers
}  // namespace wheelins
