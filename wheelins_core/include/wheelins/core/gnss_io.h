// The GNSS position file of KF-GINS and OB_GINS (i2Nav, Wuhan University),
// read as those programs read it (docs/formats.md "GNSS positions"):
//
//   time lat[deg] lon[deg] height[m] std_north std_east std_down [m]
//
// one epoch a line, fields separated by any run of spaces, tabs or commas
// (KF-GINS/OB_GINS split on ", \t" and skip empty fields; ';' is accepted
// too, as by every text reader of wheelins/core/io.h). Their 13-column
// variant (with velocity) is read too:
//
//   time lat lon height vel_north vel_east vel_down std_north std_east
//   std_down std_vel_north std_vel_east std_vel_down
//
// (the position std in columns 8-10, as KF-GINS takes it); the velocity and
// its std are parsed, must be finite and are NOT used. Any other field count
// is an error (KF-GINS would read garbage). Extensions to their reader: '#'
// starts a comment to the end of the line and blank lines are skipped
// (KF-GINS stops at the first empty line). No header line.
//
// Units and frames: time [s] on the IMU file's clock (KF-GINS: GPS seconds
// of week); latitude and longitude in degrees on WGS-84 (converted to rad in
// memory, wheelins/core/geodesy.h), height [m] above the ellipsoid; the std
// of the position along north, east and down of the local NED frame
// (wheelins/core/conventions.h) [m]. The position is the ANTENNA's; its lever
// arm belongs to the configuration (gnss.lever_arm), not to this file.
//
// Bad input is an InputError naming the file, the line and the column by
// name (e.g. "line 7: column 5 (std_north): must be > 0, got 0"): a field
// that is not a number, NaN or inf in any column, a wrong field count, time
// not strictly increasing, a std that is zero or negative, latitude outside
// [-90, 90] or longitude outside [-180, 180] deg, a file without epochs.
#pragma once

#include <string>
#include <vector>

#include "wheelins/core/geodesy.h"
#include "wheelins/core/types.h"

namespace wheelins {

// One GNSS position epoch.
struct GnssFix {
  double t = 0.0;              // [s]
  Geodetic position;           // the antenna: rad, rad, m
  Vec3 std_ned = Vec3::Zero(); // [m] std along north, east, down
};

// Reads a KF-GINS / OB_GINS GNSS file (7 or 13 columns, see above).
std::vector<GnssFix> ReadGnssFile(const std::string& path);

// Writes the 7-column layout with a '#' comment line naming the columns:
// time with 9 decimals (1 ns), latitude and longitude with 12 decimals
// (1e-12 deg, 0.1 um on the ground), height with 6 (1 um), the stds with 9
// significant digits. The fixes must satisfy the reader's rules (checked,
// InputError naming "epoch k" (1-based)); an unwritable file is an
// InputError.
void WriteGnssFile(const std::string& path, const std::vector<GnssFix>& fixes);

// InputError naming `path` unless at least one epoch is inside the IMU's span
// [t_begin, t_end] (both ends included); the message gives both spans.
void CheckGnssSpan(const std::vector<GnssFix>& fixes, double t_begin, double t_end,
                   const std::string& path);

}  // namespace wheelins
