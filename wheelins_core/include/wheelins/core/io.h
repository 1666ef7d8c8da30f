// Readers and writers of the toolkit's data files. The layouts are specified
// in docs/formats.md; frames, signs and units follow
// wheelins/core/conventions.h (SI in memory; degrees only where a file
// layout says so, converted here).
//
// Every reader throws wheelins::InputError (wheelins/core/error.h) naming the
// file, the line or record and what is wrong: a missing file, a truncated
// binary record, a text row with the wrong number of columns, a field that is
// not a number, NaN or Inf (unless dropping is asked for), timestamps that go
// backwards or repeat. A gap longer than ImuSource::max_gap is kept and
// reported (imu_checks.h). Writers throw InputError when the file cannot be
// written.
//
// Text files: fields separated by whitespace and/or commas; '#' starts a
// comment (to the end of the line); blank lines are skipped. An IMU or
// odometer text file may start with one header line (its first field is not
// a number).
#pragma once

#include <cstddef>
#include <cstdio>
#include <memory>
#include <string>
#include <vector>

#include "wheelins/core/config.h"
#include "wheelins/core/geodesy.h"
#include "wheelins/core/imu_checks.h"
#include "wheelins/core/output_file.h"
#include "wheelins/core/types.h"

namespace wheelins {

// ---------------------------------------------------------------------------
// IMU
// ---------------------------------------------------------------------------
// Wheel-INS binary IMU record: 7 little-endian float64, no header:
//   t [s], gyro x y z [rad/s], accel x y z [m/s^2].
constexpr std::size_t kWheelInsImuFields = 7;
constexpr std::size_t kWheelInsImuRecordBytes = kWheelInsImuFields * sizeof(double);

enum class ImuFileFormat { kAuto, kWheelInsBinary, kText };
// "auto", "wheelins_bin", "text" (the ImuSource::format words).
ImuFileFormat ParseImuFileFormat(const std::string& word, const std::string& file);
// kAuto resolved from the extension: ".bin" -> binary, anything else -> text.
ImuFileFormat ResolveImuFileFormat(ImuFileFormat format, const std::string& path);

// Raw records of a file, in file order, not validated (t, gyro, accel; dt = 0).
// `where` (optional) receives the record / line number of each sample.
ImuSeries ReadWheelInsImuBinaryRaw(const std::string& path, RecordLocator* where = nullptr);
ImuSeries ReadImuTextRaw(const std::string& path, RecordLocator* where = nullptr);

// Reads, validates and selects IMU data as `source` says:
//   1. read all records (format by ImuSource::format / extension);
//   2. non-finite records: error, or dropped (ImuSource::drop_non_finite);
//   3. t += time_offset;
//   4. timestamps must increase strictly (error otherwise);
//   5. keep start_time <= t <= end_time (end_time < 0: to the end); an empty
//      selection is an error;
//   6. dt = t_k - t_{k-1} (the first kept sample's dt is its interval to the
//      record before it in the file, 0 if there is none);
//   7. gaps longer than max_gap reported and logged;
//   8. increments converted to rates (ImuSource::increments).
ImuData ReadImu(const ImuSource& source);

// Writes a Wheel-INS binary IMU file (t, gyro, accel of each sample).
void WriteWheelInsImuBinary(const std::string& path, const ImuSeries& samples);
// Writes a text IMU file: a '#' header line, then "t gx gy gz ax ay az".
void WriteImuText(const std::string& path, const ImuSeries& samples);

// ---------------------------------------------------------------------------
// Odometer: t [s], forward speed [m/s]
// ---------------------------------------------------------------------------
enum class OdoFileFormat { kAuto, kBinary, kText };
// Binary: little-endian float64 pairs (t, speed), no header (the layout of
// the Wheel-INS dataset's odo.bin). Text: two columns. kAuto: ".bin" ->
// binary. Non-finite values and non-increasing times are errors.
OdoSeries ReadOdometer(const std::string& path, OdoFileFormat format = OdoFileFormat::kAuto);
void WriteOdometer(const std::string& path, const OdoSeries& odo,
                   OdoFileFormat format = OdoFileFormat::kAuto);

// ---------------------------------------------------------------------------
// Truth
// ---------------------------------------------------------------------------
// The project's truth file (docs/formats.md): header line
//   "# wheelins-truth v1" then a column line, then 17 columns per row:
//   t, p_wheel_n (3) [m], v_wheel_n (3) [m/s], rpy_vehicle (3) [deg],
//   rpy_imu (3) [deg], p_imu_n (3) [m], distance [m].
constexpr std::size_t kTruthColumns = 17;
TruthSeries ReadTruth(const std::string& path);
// What a truth file's positions and headings are (docs/formats.md): optional
// "#" lines after the first, "# point: <text>" naming the point p_wheel_n
// holds (default "wheel centre"; a WID import writes "GNSS antenna") and
// "# heading: none" when rpy_vehicle is not a measured heading (then
// heading is not scored).
struct TruthDescription {
  std::string point = "wheel centre";
  bool has_heading = true;
};
// The description of a truth file; the defaults for a .nav reference or a
// file without the lines. Throws InputError if the file cannot be read.
TruthDescription ReadTruthDescription(const std::string& path);
void WriteTruth(const std::string& path, const TruthSeries& truth,
                const TruthDescription& description = {});

// The i2Nav `.nav` reference layout, 11 columns: GPS week, seconds of week,
// lat [deg], lon [deg], h [m], vn ve vd [m/s], roll pitch yaw [deg].
// Positions are converted to the local NED frame about the first record
// (geodesy.h, WGS-84). t = seconds of week + 604800 (week - first week).
// The file describes one reference point: p_wheel_n, v_wheel_n and
// rpy_vehicle hold it; distance is the accumulated 3-D path length;
// rpy_imu and p_imu_n are not in the file and are set to NaN.
constexpr std::size_t kNavColumns = 11;
struct NavReference {
  TruthSeries records;
  Geodetic origin;  // the first record, origin of n
};
NavReference ReadI2NavReference(const std::string& path);
// Truth by extension: ".nav" (any case) -> ReadI2NavReference(path).records,
// anything else -> ReadTruth (the RunConfig::truth_path rule, docs/config.md).
TruthSeries ReadTruthFile(const std::string& path);
// True when ReadTruthFile reads `path` as an i2Nav .nav reference.
bool IsI2NavPath(const std::string& path);

// ---------------------------------------------------------------------------
// Trajectories
// ---------------------------------------------------------------------------
// kWheelInsTraj: "t x y z vx vy vz roll pitch yaw", position [m] and
//   velocity [m/s] in n, attitude C_n_x Euler ZYX [deg] (the original
//   program's traj.txt / Navresult layout without the week column).
// kTum: "t x y z qx qy qz qw" (TUM RGB-D / evo). TUM has no velocity: the
//   reader sets v_n to NaN.
enum class TrajectoryFormat { kWheelInsTraj, kTum };
constexpr std::size_t kWheelInsTrajColumns = 10;
constexpr std::size_t kTumColumns = 8;
// "traj" / "wheelins" -> kWheelInsTraj, "tum" -> kTum.
TrajectoryFormat ParseTrajectoryFormat(const std::string& word, const std::string& file);

Trajectory ReadTrajectory(const std::string& path, TrajectoryFormat format);
void WriteTrajectory(const std::string& path, const Trajectory& trajectory,
                     TrajectoryFormat format);

// Streaming writer for estimators (epoch by epoch). Formats each row with
// AppendFixed (output_file.h) into a BufferedOutputFile (no iostreams): t
// with 9 decimals, position/velocity with 6, angles [deg] and quaternions
// with 9. Rows are flushed when the buffer fills and on Close() /
// destruction; every write is checked (InputError naming the file).
class TrajectoryWriter {
 public:
  // Opens (truncates) `path`; throws InputError if it cannot. `header` adds a
  // '#' line naming the columns.
  TrajectoryWriter(const std::string& path, TrajectoryFormat format, bool header = true);
  ~TrajectoryWriter();
  TrajectoryWriter(const TrajectoryWriter&) = delete;
  TrajectoryWriter& operator=(const TrajectoryWriter&) = delete;

  void Write(const TrajectoryPoint& point);
  void Write(const NavState& state);  // the IMU (frame b) in n
  void Close();                       // flush and close; throws on write error
  std::size_t rows() const { return rows_; }
  const std::string& path() const;

 private:
  TrajectoryFormat format_;
  std::unique_ptr<BufferedOutputFile> file_;
  std::size_t rows_ = 0;
};

}  // namespace wheelins
