// Truth readers and writers: the project's truth file and the i2Nav `.nav`
// reference layout (wheelins/core/io.h, docs/formats.md).
#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>
#include <memory>

#include "io_util.h"
#include "wheelins/core/error.h"
#include "wheelins/core/imu_checks.h"
#include "wheelins/core/io.h"
#include "wheelins/core/truth_stream.h"

namespace wheelins {

using io_internal::ReadTextTable;

namespace {
// Columns of the project's truth file.
enum TruthColumn : std::size_t {
  kTruthT = 0,
  kTruthPWheel = 1,     // 3
  kTruthVWheel = 4,     // 3
  kTruthRpyVehicle = 7, // 3, deg
  kTruthRpyImu = 10,    // 3, deg
  kTruthPImu = 13,      // 3
  kTruthDistance = 16,
};
constexpr const char* kTruthMagic = "# wheelins-truth v1";
const std::string kTruthPointPrefix = "# point: ";
constexpr const char* kTruthNoHeadingLine = "# heading: none";
constexpr const char* kTruthColumnLine =
    "# t p_wheel_n(3) v_wheel_n(3) rpy_vehicle(3) rpy_imu(3) p_imu_n(3) distance  "
    "(s, m, m/s, deg Euler ZYX [roll pitch yaw] of C_n_v, deg of C_n_b, m, m)";
const char* const kTruthNames[kTruthColumns] = {
    "t",          "p_wheel_n.x",   "p_wheel_n.y",   "p_wheel_n.z", "v_wheel_n.x", "v_wheel_n.y",
    "v_wheel_n.z", "roll_vehicle", "pitch_vehicle", "yaw_vehicle", "roll_imu",    "pitch_imu",
    "yaw_imu",    "p_imu_n.x",     "p_imu_n.y",     "p_imu_n.z",   "distance"};

// Columns of the i2Nav .nav layout.
enum NavColumn : std::size_t {
  kNavWeek = 0,
  kNavSow = 1,
  kNavLat = 2,  // deg
  kNavLon = 3,  // deg
  kNavH = 4,
  kNavVel = 5,  // 3, NED
  kNavRpy = 8,  // 3, deg
};
const char* const kNavNames[kNavColumns] = {"week", "seconds_of_week", "lat", "lon", "h", "vn",
                                            "ve",   "vd",              "roll", "pitch", "yaw"};
constexpr double kSecondsPerWeek = 604800.0;

Vec3 At(const double* v, std::size_t i) { return Vec3(v[i], v[i + 1], v[i + 2]); }

void CheckTimes(const std::string& path, const TruthSeries& s,
                const std::vector<std::size_t>& lines) {
  RecordLocator where;
  where.kind = "line";
  where.numbers = lines;
  std::vector<double> times(s.size());
  for (std::size_t i = 0; i < s.size(); ++i) times[i] = s[i].t;
  CheckIncreasingTimes(path, times, where);
}
}  // namespace

struct TruthStream::Table {
  Table(const std::string& path) : reader(path, {kTruthColumns}, false) {}
  io_internal::TextTableReader reader;
};

TruthStream::TruthStream(const std::string& path)
    : path_(path), table_(std::make_unique<Table>(path)) {
  // The table reader has checked that the file opens and is a regular file.
  std::ifstream in(path, std::ios::binary);
  std::string first;
  std::getline(in, first);
  if (first.compare(0, std::string(kTruthMagic).size(), kTruthMagic) != 0) {
    throw InputError(path, "line 1",
                     std::string("not a wheelins truth file: the first line must be '") +
                         kTruthMagic + "'");
  }
}

TruthStream::~TruthStream() = default;

bool TruthStream::Next(TruthRecord* r) {
  std::size_t line = 0, count = 0;
  const double* v = nullptr;
  if (!table_->reader.Next(&line, &v, &count)) return false;
  const std::string where = "line " + std::to_string(line);
  // The IMU columns may be NaN ("not available", e.g. converted from a
  // .nav reference); every other column must be finite.
  for (std::size_t c = 0; c < kTruthColumns; ++c) {
    const bool imu_column = c >= kTruthRpyImu && c < kTruthDistance;
    if (std::isinf(v[c]) || (!imu_column && std::isnan(v[c]))) {
      io_internal::RequireFinite(path_, where, v, kTruthColumns, kTruthNames);
    }
  }
  if (records_ > 0 && !(v[kTruthT] > prev_t_)) {
    throw TimeOrderError(path_, where, v[kTruthT], "line " + std::to_string(line_), prev_t_);
  }
  r->t = v[kTruthT];
  r->p_wheel_n = At(v, kTruthPWheel);
  r->v_wheel_n = At(v, kTruthVWheel);
  r->rpy_vehicle = At(v, kTruthRpyVehicle) * kDegToRad;
  r->rpy_imu = At(v, kTruthRpyImu) * kDegToRad;
  r->p_imu_n = At(v, kTruthPImu);
  r->distance = v[kTruthDistance];
  prev_t_ = r->t;
  line_ = line;
  ++records_;
  return true;
}

TruthSeries ReadTruth(const std::string& path) {
  TruthStream stream(path);
  TruthSeries out;
  TruthRecord r;
  while (stream.Next(&r)) out.push_back(r);
  return out;
}

TruthDescription ReadTruthDescription(const std::string& path) {
  TruthDescription d;
  if (IsI2NavPath(path)) return d;
  std::ifstream in(path);
  if (!in) throw InputError(path, "", "cannot open the truth file");
  std::string line;
  std::getline(in, line);  // the magic line
  while (std::getline(in, line) && line.rfind('#', 0) == 0) {
    if (line.rfind(kTruthPointPrefix, 0) == 0) {
      d.point = line.substr(std::string(kTruthPointPrefix).size());
    } else if (line == kTruthNoHeadingLine) {
      d.has_heading = false;
    }
  }
  return d;
}

void WriteTruth(const std::string& path, const TruthSeries& truth,
                const TruthDescription& description) {
  std::string text = std::string(kTruthMagic) + "\n";
  if (description.point != TruthDescription().point)
    text += kTruthPointPrefix + description.point + "\n";
  if (!description.has_heading) text += std::string(kTruthNoHeadingLine) + "\n";
  text += std::string(kTruthColumnLine) + "\n";
  char buf[kMaxFixedChars];
  for (const TruthRecord& r : truth) {
    double v[kTruthColumns];
    v[kTruthT] = r.t;
    for (int i = 0; i < 3; ++i) {
      v[kTruthPWheel + i] = r.p_wheel_n[i];
      v[kTruthVWheel + i] = r.v_wheel_n[i];
      v[kTruthRpyVehicle + i] = r.rpy_vehicle[i] * kRadToDeg;
      v[kTruthRpyImu + i] = r.rpy_imu[i] * kRadToDeg;
      v[kTruthPImu + i] = r.p_imu_n[i];
    }
    v[kTruthDistance] = r.distance;
    for (std::size_t c = 0; c < kTruthColumns; ++c) {
      if (c > 0) text += ' ';
      constexpr int kDecimals = 9;
      char* end = AppendFixed(buf, v[c], kDecimals);
      text.append(buf, static_cast<std::size_t>(end - buf));
    }
    text += '\n';
  }
  io_internal::WriteAndClose(io_internal::OpenForWrite(path, false), path, text);
}

NavReference ReadI2NavReference(const std::string& path) {
  NavReference ref;
  std::vector<std::size_t> lines;
  std::unique_ptr<LocalNed> ned;
  double week0 = 0.0;
  const double nan = std::numeric_limits<double>::quiet_NaN();
  ReadTextTable(path, {kNavColumns}, true, [&](std::size_t line, const double* v, std::size_t) {
    io_internal::RequireFinite(path, "line " + std::to_string(line), v, kNavColumns, kNavNames);
    Geodetic g;
    g.lat = v[kNavLat] * kDegToRad;
    g.lon = v[kNavLon] * kDegToRad;
    g.h = v[kNavH];
    if (!ned) {
      ned = std::make_unique<LocalNed>(g);
      ref.origin = g;
      week0 = v[kNavWeek];
    }
    TruthRecord r;
    r.t = v[kNavSow] + kSecondsPerWeek * (v[kNavWeek] - week0);
    r.p_wheel_n = ned->ToNed(g);
    r.v_wheel_n = At(v, kNavVel);
    r.rpy_vehicle = At(v, kNavRpy) * kDegToRad;
    r.rpy_imu = Vec3::Constant(nan);
    r.p_imu_n = Vec3::Constant(nan);
    r.distance = ref.records.empty()
                     ? 0.0
                     : ref.records.back().distance + (r.p_wheel_n - ref.records.back().p_wheel_n).norm();
    ref.records.push_back(r);
    lines.push_back(line);
  });
  CheckTimes(path, ref.records, lines);
  return ref;
}

bool IsI2NavPath(const std::string& path) {
  std::string ext = std::filesystem::path(path).extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return std::tolower(c); });
  return ext == ".nav";
}

TruthSeries ReadTruthFile(const std::string& path) {
  return IsI2NavPath(path) ? ReadI2NavReference(path).records : ReadTruth(path);
}

}  // namespace wheelins
