// Reader for the WID reference file GNSS.csv (Inertial Labs MRU-P with RTK;
// docs/wid.md) and its conversion to reference points in the local NED frame.
//
// Layout: a header line naming the columns, then one row per 10 ms. Columns
// are found by NAME: Lat_GNSS [deg], Long_GNSS [deg], Height_GNSS [m] are
// required; Gyro_X/Y/Z [deg/s] (the MRU-P's own gyro) are read if present
// (to align a body IMU by its angular rate); Timestamp, Acc_*, Magn_* are not
// used.
//
// Row clock: the rows are written at 100 Hz but the Timestamp column grows by
// 0.1 per row, so it is NOT used. Row k (0-based, counting every data row of
// the file, dropped or not, so that a bad row does not shift later rows) is
// at t_k = k * row_period, row_period = 0.01 s by default.
//
// Held positions: the receiver updates its position at 5 Hz (every 20 rows)
// and repeats it in between. Only update epochs are reference points:
//  1. every row whose (lat, lon, h) differs from the previous kept row is an
//     update epoch (a change cannot happen between updates). The first kept
//     row repeats an update made before the file began (time unknown): it is
//     an epoch only if no change follows within 1.5 update periods (a
//     standstill, where the time does not matter);
//  2. a change can only be seen if the position moved: while the vehicle
//     stands still the RTK solution may repeat the same value. A stretch
//     without a change that is longer than 1.5 update periods is filled with
//     epochs every `update_rows` rows (the stationary reference, phase-locked
//     to the change that started it) -- but only if the position at the end
//     of the stretch is within `hold_jump_tolerance` of the held one, i.e.
//     the vehicle did stand still. A stretch that ends in a larger jump is an
//     outage: no epochs are invented in it (counted as held_outages).
// The phase of the update epochs drifts slowly against the row clock (the
// receiver's and the logger's clocks differ), which is why change detection,
// not "every 20th row from row 0", decides.
//
// Bad rows (wrong field count, a field that is not a number, NaN/inf, a
// latitude outside [-90, 90] or longitude outside [-180, 180] deg, an
// ellipsoidal height beyond +-10 km) are
// dropped, counted and logged with file and line. A missing file or a
// missing required column throws InputError naming file, line and column.
#pragma once

#include <string>
#include <vector>

#include "wheelins/core/geodesy.h"
#include "wheelins/core/gnss_io.h"
#include "wheelins/core/types.h"

namespace wheelins {
namespace importers {

struct GnssReadOptions {
  double row_period = 0.01;          // [s] real time between rows
  int update_rows = 20;              // rows between position updates (5 Hz)
  double hold_jump_tolerance = 0.05; // [m] largest jump after a stationary hold
};

// One update epoch of the reference.
struct GnssEpoch {
  int row = 0;            // 0-based data row
  double t = 0.0;         // row * row_period [s]
  Geodetic position;      // rad, rad, m
  bool filled = false;    // a stationary-hold epoch (rule 2), not a change
};

struct WidGnss {
  std::string path;
  int rows_read = 0;      // data rows in the file
  int rows_kept = 0;
  int malformed = 0;      // wrong field count / not a number
  int non_finite = 0;
  int out_of_range = 0;
  int change_epochs = 0;  // epochs from rule 1
  int filled_epochs = 0;  // epochs from rule 2
  int held_outages = 0;   // holds that ended in a jump (no epochs filled)
  double last_row_time = 0.0;  // t of the last data row [s]
  std::vector<GnssEpoch> epochs;  // the reference points, in time order
  // |omega| of the MRU-P gyro per kept row [rad/s] at the row clock; empty if
  // the file has no Gyro_X/Y/Z columns.
  std::vector<double> gyro_t;
  std::vector<double> gyro_rate;
};

WidGnss ReadWidGnssCsv(const std::string& path, const GnssReadOptions& options = {});

// Reference points in the local NED frame about the first epoch (geodesy.h,
// WGS-84). The record describes the GNSS antenna (the only point the file
// gives): p_wheel_n holds its position, v_wheel_n the central-difference
// velocity between neighbouring epochs, distance the accumulated horizontal
// path length. The file has no attitude: rpy_vehicle is the COURSE over
// ground (roll 0, pitch = atan2(-v_d, |v_h|), yaw = atan2(v_e, v_n)) while
// |v_h| > 0.5 m/s, held through slower stretches and back-filled before the
// first motion -- a derived stand-in, not a measured attitude (heading is not
// scored on WID). rpy_imu and p_imu_n are not available and are NaN.
TruthSeries ToLocalNed(const WidGnss& gnss, Geodetic* origin = nullptr);

// The update epochs (change and stationary-hold epochs alike: the receiver
// updated then; the held rows are not epochs) as GNSS fixes of the KF-GINS
// file (wheelins/core/gnss_io.h), at the row clock, each with `std_ned`
// [m]: GNSS.csv has no accuracy columns.
std::vector<GnssFix> ToGnssFixes(const WidGnss& gnss, const Vec3& std_ned);

std::string Summary(const WidGnss& gnss);

}  // namespace importers
}  // namespace wheelins
