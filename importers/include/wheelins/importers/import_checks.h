// Quality checks of an imported WID recording and its reference
// (docs/wid.md "Checks"). Each check compares one measured figure with a
// threshold; a failed check is logged (glog WARNING naming the check) by
// ImportWidImu and listed in the summary (import_summary.txt) either way.
// Nothing is changed or dropped because of a check: they tell the user which
// estimates not to trust. Frames and signs: wheelins/core/conventions.h.
//
//   standstill         the IMU rests at the start (ImuStandstillAtStart,
//                      wheel_geometry.h), and the reference agrees: it does
//                      not move more than kStandstillAgreement seconds
//                      before the IMU's standstill ends (a reference that
//                      creeps first), nor stand more than that after it.
//   reference_at_rest  (wheel IMU) the reference does not move while the
//                      wheel stands: over the reference intervals in which
//                      the wheel turns less than kWheelAtRestDistance, the
//                      net displacement of each stretch of such intervals
//                      stays below kMaxReferenceDisplacementAtRest and every
//                      single step below kMaxReferenceStepAtRest (RTK noise
//                      is about 1 cm).
//   radius             (wheel IMU) the implied radius (reference distance /
//                      wheel angle) is within kMaxRadiusMismatch of the
//                      configured one.
//   alignment_halves   the offsets fitted on the two halves of the overlap
//                      differ by less than kMaxAlignmentHalfDifference.
//   body_mount_fit     (body IMU) the forward-axis fit of C_v_b correlates
//                      at least kMinBodyMountCorrelation.
#pragma once

#include <string>
#include <vector>

#include "wheelins/core/types.h"

namespace wheelins {
namespace importers {

constexpr double kStandstillAgreement = 1.0;              // [s]
constexpr double kWheelAtRestDistance = 0.01;             // [m] per reference interval
constexpr double kMaxReferenceDisplacementAtRest = 1.0;   // [m]
constexpr double kMaxReferenceStepAtRest = 0.3;           // [m]
constexpr double kMaxRadiusMismatch = 0.05;               // fraction of the configured radius
constexpr double kMaxAlignmentHalfDifference = 0.2;       // [s]
constexpr double kMinBodyMountCorrelation = 0.7;

struct ImportCheck {
  std::string name;    // one of the names above
  bool ok = true;
  std::string detail;  // the measured figure, its threshold, what it means
};

// What the reference does while the wheel stands (reference clock).
struct ReferenceAtRest {
  bool measured = false;
  double time = 0.0;          // [s] total time the wheel stands
  double displacement = 0.0;  // [m] largest net displacement of one stretch
  double displacement_t = 0.0;    // [s] start of that stretch
  double largest_step = 0.0;  // [m] largest single interval displacement
  double largest_step_dt = 0.0;   // [s] its interval
  double largest_step_t = 0.0;    // [s] its end
};

// The wheel angle over each reference interval is sum (axle_b . omega -
// spin_bias) dt over the samples mapped into it (t_ref = t_sensor - offset).
ReferenceAtRest MeasureReferenceAtRest(const ImuSeries& imu, const Vec3& axle_b, double spin_bias,
                                       double radius, double offset, const TruthSeries& reference);

struct WidImuImport;
// Every check that applies to `imp` (configured rolling radius `radius`).
std::vector<ImportCheck> CheckImport(const WidImuImport& imp, double radius);

// The "checks" section of the summary: one line per check, "ok" or "FAIL".
std::string FormatChecks(const std::vector<ImportCheck>& checks);

}  // namespace importers
}  // namespace wheelins
