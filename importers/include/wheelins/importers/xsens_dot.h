// Reader for Xsens DOT CSV exports (the WID dataset's CAR.csv, IMUk.csv,
// IMUk_radial.csv; docs/wid.md).
//
// File layout: an optional first line "sep=,", a header line naming the
// columns, then one row per sample; rows may end in a trailing comma. Columns
// are found by NAME: PacketCounter (optional), SampleTimeFine, Acc_X/Y/Z,
// Gyr_X/Y/Z (required), Status (optional; Euler_*, Mag_* are ignored).
//
// Units and time (conventions.h, "Units" and "IMU samples"):
//   SampleTimeFine is the sensor clock in microseconds, an unsigned 32-bit
//   counter that wraps around at 2^32: the elapsed time between two rows is
//   (t_k - t_{k-1}) mod 2^32 microseconds. Sample times are seconds from the
//   FIRST data row of the file (row 0, even when that row is dropped), the
//   time origin of the WID README's offset table.
//   Acc_* is specific force f = a - g in m/s^2 (gravity included, sensor
//   axes): kept as is. Gyr_* is in deg/s: converted to rad/s (kDegToRad).
//   A DOT sample is the average over the preceding interval, as the toolkit
//   expects.
//
// Rows that are dropped, counted per reason and logged with file and line
// (never an exception, never silently kept):
//   malformed     wrong number of fields or a field that is not a number
//   non_finite    NaN or inf in a time, accel or gyro field
//   impossible    a gyro or accel value beyond any IMU's range
//                 (kMaxPlausibleGyro, kMaxPlausibleAccel of
//                 wheelins/core/imu_checks.h, after the unit conversion)
//   bad_status    a non-zero Status (the DOT flags the row as corrupted even
//                 when its numbers are finite)
//   dummy_zero    all six accel and gyro values exactly zero (row 0 of every
//                 DOT file is such a dummy; a real IMU never reads this)
//   time_order    a time that does not advance (equal, or a step of more
//                 than half the counter range, i.e. backwards)
// Intervals longer than nominal are kept: ImuSample::dt carries them and the
// caller treats them as gaps like any other gap.
// A missing file, an empty file or a missing required column throws
// InputError naming the file, the line and the column.
#pragma once

#include <cstdint>
#include <map>
#include <string>
#include <vector>

#include "wheelins/core/types.h"

namespace wheelins {
namespace importers {

// Counts of dropped rows, per reason (see the header comment).
struct DotDropCounts {
  int malformed = 0;
  int non_finite = 0;
  int bad_status = 0;
  int dummy_zero = 0;
  int time_order = 0;
  int impossible = 0;
  int Total() const {
    return malformed + non_finite + bad_status + dummy_zero + time_order + impossible;
  }
};

// One dropped row, for the log and for tests.
struct DroppedRow {
  int line = 0;          // 1-based line number in the file
  std::string reason;    // one of the reason names above
};

struct DotRecording {
  std::string path;
  ImuSeries samples;          // kept rows, t from the first data row [s]
  std::vector<std::size_t> lines;  // 1-based file line of each kept row
  int rows_read = 0;          // data rows in the file (after the header)
  DotDropCounts drops;
  std::vector<DroppedRow> dropped;  // every dropped row, in file order
  bool has_status = false;    // the file has a Status column
  std::uint32_t first_sample_time_fine = 0;  // raw clock of the first row [us]
  int wraps = 0;              // times the uint32 clock wrapped around
};

// Reads one DOT CSV file (see the header comment). Throws InputError on a
// missing/empty file or a missing required column.
DotRecording ReadXsensDotCsv(const std::string& path);

// A human-readable one-line summary: rows read, kept, dropped per reason.
std::string Summary(const DotRecording& rec);

}  // namespace importers
}  // namespace wheelins
