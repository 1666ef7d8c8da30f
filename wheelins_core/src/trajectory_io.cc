// Trajectory readers and writers: the Wheel-INS traj.txt layout and TUM
// (wheelins/core/io.h, docs/formats.md).
#include <glog/logging.h>

#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>

#include "io_util.h"
#include "wheelins/core/error.h"
#include "wheelins/core/io.h"

namespace wheelins {

namespace {
enum TrajColumn : std::size_t { kTrajT = 0, kTrajP = 1, kTrajV = 4, kTrajRpy = 7 };
enum TumColumn : std::size_t { kTumT = 0, kTumP = 1, kTumQx = 4, kTumQy = 5, kTumQz = 6, kTumQw = 7 };
const char* const kTrajNames[kWheelInsTrajColumns] = {"t",  "x",  "y",    "z",     "vx",
                                                      "vy", "vz", "roll", "pitch", "yaw"};
const char* const kTumNames[kTumColumns] = {"t", "x", "y", "z", "qx", "qy", "qz", "qw"};
// A TUM quaternion whose norm is further than this from 1 is an error.
constexpr double kQuatNormTolerance = 1e-3;

// Decimals of the written columns.
constexpr int kTimeDecimals = 9;
constexpr int kLengthDecimals = 6;  // m, m/s
constexpr int kAngleDecimals = 9;   // deg, quaternion components
// A row: at most kWheelInsTrajColumns fields of kMaxFixedChars, each with a
// separator (the last one is the newline).
constexpr std::size_t kMaxRowBytes = kWheelInsTrajColumns * (kMaxFixedChars + 1);

const char* kTrajHeader =
    "# t x y z vx vy vz roll pitch yaw  (s; position m and velocity m/s in n (NED); Euler ZYX "
    "of C_n_x in deg)\n";
const char* kTumHeader = "# t x y z qx qy qz qw  (s; position m in n (NED); q_n_x Hamilton)\n";

Vec3 At(const double* v, std::size_t i) { return Vec3(v[i], v[i + 1], v[i + 2]); }
}  // namespace

TrajectoryFormat ParseTrajectoryFormat(const std::string& word, const std::string& file) {
  if (word == "traj" || word == "wheelins") return TrajectoryFormat::kWheelInsTraj;
  if (word == "tum") return TrajectoryFormat::kTum;
  throw InputError(file, "", "unknown trajectory format '" + word + "' (expected traj or tum)");
}

Trajectory ReadTrajectory(const std::string& path, TrajectoryFormat format) {
  Trajectory out;
  RecordLocator where;
  where.kind = "line";
  const bool tum = format == TrajectoryFormat::kTum;
  const std::size_t columns = tum ? kTumColumns : kWheelInsTrajColumns;
  io_internal::ReadTextTable(
      path, {columns}, true, [&](std::size_t line, const double* v, std::size_t) {
        const std::string loc = "line " + std::to_string(line);
        io_internal::RequireFinite(path, loc, v, columns, tum ? kTumNames : kTrajNames);
        TrajectoryPoint p;
        if (tum) {
          p.t = v[kTumT];
          p.p_n = At(v, kTumP);
          p.v_n = Vec3::Constant(std::numeric_limits<double>::quiet_NaN());
          Quat q(v[kTumQw], v[kTumQx], v[kTumQy], v[kTumQz]);
          if (std::abs(q.norm() - 1.0) > kQuatNormTolerance) {
            throw InputError(path, loc,
                             "quaternion (qx qy qz qw) is not unit: norm " + std::to_string(q.norm()));
          }
          p.q_n_x = q.normalized();
        } else {
          p.t = v[kTrajT];
          p.p_n = At(v, kTrajP);
          p.v_n = At(v, kTrajV);
          p.q_n_x = QuatFromEuler(At(v, kTrajRpy) * kDegToRad);
        }
        out.push_back(p);
        where.numbers.push_back(line);
      });
  std::vector<double> times(out.size());
  for (std::size_t i = 0; i < out.size(); ++i) times[i] = out[i].t;
  CheckIncreasingTimes(path, times, where);
  return out;
}

void WriteTrajectory(const std::string& path, const Trajectory& trajectory,
                     TrajectoryFormat format) {
  TrajectoryWriter w(path, format);
  for (const TrajectoryPoint& p : trajectory) w.Write(p);
  w.Close();
}

TrajectoryWriter::TrajectoryWriter(const std::string& path, TrajectoryFormat format, bool header)
    : format_(format), file_(std::make_unique<BufferedOutputFile>(path)) {
  if (header) file_->Append(format == TrajectoryFormat::kTum ? kTumHeader : kTrajHeader);
}

TrajectoryWriter::~TrajectoryWriter() = default;  // BufferedOutputFile logs a close error

const std::string& TrajectoryWriter::path() const { return file_->path(); }

void TrajectoryWriter::Write(const TrajectoryPoint& p) {
  char* const begin = file_->Reserve(kMaxRowBytes);
  char* out = begin;
  auto field = [&out](double x, int decimals) {
    out = AppendFixed(out, x, decimals);
    *out++ = ' ';
  };
  field(p.t, kTimeDecimals);
  for (int i = 0; i < 3; ++i) field(p.p_n[i], kLengthDecimals);
  if (format_ == TrajectoryFormat::kTum) {
    const Quat q = p.q_n_x.normalized();
    field(q.x(), kAngleDecimals);
    field(q.y(), kAngleDecimals);
    field(q.z(), kAngleDecimals);
    field(q.w(), kAngleDecimals);
  } else {
    for (int i = 0; i < 3; ++i) field(p.v_n[i], kLengthDecimals);
    const Vec3 rpy_deg = EulerFromQuat(p.q_n_x) * kRadToDeg;
    for (int i = 0; i < 3; ++i) field(rpy_deg[i], kAngleDecimals);
  }
  out[-1] = '\n';  // replaces the last separator
  file_->Commit(out);
  ++rows_;
}

void TrajectoryWriter::Write(const NavState& state) {
  TrajectoryPoint p;
  p.t = state.t;
  p.p_n = state.p_n;
  p.v_n = state.v_n;
  p.q_n_x = state.q_n_b;
  Write(p);
}

void TrajectoryWriter::Close() { file_->Close(); }

}  // namespace wheelins
