// Xsens DOT CSV reader; the rules are in wheelins/importers/xsens_dot.h.
#include "wheelins/importers/xsens_dot.h"

#include <glog/logging.h>

#include <array>
#include <cmath>
#include <fstream>
#include <sstream>

#include "wheelins/core/error.h"
#include "wheelins/core/imu_checks.h"
#include "wheelins/importers/csv_util.h"

namespace wheelins {
namespace importers {
namespace {

constexpr double kMicrosecondsToSeconds = 1e-6;
// The SampleTimeFine counter is an unsigned 32-bit number of microseconds.
constexpr double kClockRange = 4294967296.0;  // 2^32
constexpr std::uint64_t kClockModulus = 4294967296ULL;
// A step of more than half the counter range is read as time going backwards.
constexpr std::uint64_t kMaxForwardStep = kClockModulus / 2;
// Dropped rows logged individually per file; the rest only counted.
constexpr int kMaxLoggedDrops = 20;

constexpr const char* kSepLinePrefix = "sep=";
constexpr const char* kColTime = "SampleTimeFine";
constexpr const char* kColStatus = "Status";
constexpr std::array<const char*, 3> kColAcc = {"Acc_X", "Acc_Y", "Acc_Z"};
constexpr std::array<const char*, 3> kColGyr = {"Gyr_X", "Gyr_Y", "Gyr_Z"};

int RequireColumn(const std::vector<std::string>& header, const char* name,
                  const std::string& path, int header_line) {
  const int i = ColumnIndex(header, name);
  if (i < 0)
    throw InputError(path, "line " + std::to_string(header_line),
                     std::string("column '") + name + "' missing from the header");
  return i;
}

}  // namespace

DotRecording ReadXsensDotCsv(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw InputError(path, "", "cannot open the Xsens DOT file");
  DotRecording rec;
  rec.path = path;

  std::string line;
  int line_no = 0;
  char sep = ',';
  // First non-empty line: either "sep=<c>" or the header.
  bool have_header = false;
  std::vector<std::string> header;
  int header_line = 0;
  while (std::getline(in, line)) {
    ++line_no;
    if (line.find_first_not_of(" \t\r") == std::string::npos) continue;
    if (line.rfind(kSepLinePrefix, 0) == 0) {
      const std::string rest = line.substr(std::string(kSepLinePrefix).size());
      if (!rest.empty() && rest[0] != '\r') sep = rest[0];
      continue;
    }
    header = SplitCsvLine(line, sep);
    header_line = line_no;
    have_header = true;
    break;
  }
  if (!have_header) throw InputError(path, "line " + std::to_string(line_no), "no header line (empty file)");

  const int i_time = RequireColumn(header, kColTime, path, header_line);
  std::array<int, 3> i_acc{}, i_gyr{};
  for (int k = 0; k < 3; ++k) {
    i_acc[k] = RequireColumn(header, kColAcc[k], path, header_line);
    i_gyr[k] = RequireColumn(header, kColGyr[k], path, header_line);
  }
  const int i_status = ColumnIndex(header, kColStatus);
  rec.has_status = i_status >= 0;

  bool have_origin = false;   // raw clock of the first data row known
  std::uint64_t raw_prev = 0; // raw clock of the last kept row (or origin)
  double t_prev = 0.0;        // its time from the origin [s]
  bool have_kept = false;

  auto drop = [&](const char* reason, int* counter) {
    ++*counter;
    rec.dropped.push_back({line_no, reason});
    if (static_cast<int>(rec.dropped.size()) <= kMaxLoggedDrops)
      LOG(WARNING) << path << ": line " << line_no << ": row dropped (" << reason << ")";
  };

  while (std::getline(in, line)) {
    ++line_no;
    if (line.find_first_not_of(" \t\r") == std::string::npos) continue;
    ++rec.rows_read;
    const std::vector<std::string> f = SplitCsvLine(line, sep);
    if (f.size() != header.size()) {
      drop("malformed", &rec.drops.malformed);
      continue;
    }
    double time_raw = 0.0;
    std::array<double, 3> acc{}, gyr{};
    bool ok = ParseDouble(f[i_time], &time_raw);
    for (int k = 0; k < 3 && ok; ++k)
      ok = ParseDouble(f[i_acc[k]], &acc[k]) && ParseDouble(f[i_gyr[k]], &gyr[k]);
    double status = 0.0;
    if (ok && rec.has_status) ok = ParseDouble(f[i_status], &status);
    if (!ok) {
      drop("malformed", &rec.drops.malformed);
      continue;
    }
    bool finite = std::isfinite(time_raw);
    for (int k = 0; k < 3; ++k) finite = finite && std::isfinite(acc[k]) && std::isfinite(gyr[k]);
    if (std::isfinite(time_raw) && (time_raw < 0.0 || time_raw >= kClockRange ||
                                    time_raw != std::floor(time_raw))) {
      drop("malformed", &rec.drops.malformed);
      continue;
    }
    // The first row with a valid clock is the time origin, even if dropped.
    if (std::isfinite(time_raw) && !have_origin) {
      have_origin = true;
      raw_prev = static_cast<std::uint64_t>(time_raw);
      rec.first_sample_time_fine = static_cast<std::uint32_t>(raw_prev);
    }
    if (!finite) {
      drop("non_finite", &rec.drops.non_finite);
      continue;
    }
    if (rec.has_status && status != 0.0) {
      drop("bad_status", &rec.drops.bad_status);
      continue;
    }
    bool impossible = false;
    for (int k = 0; k < 3; ++k) {
      impossible = impossible || std::abs(acc[k]) > kMaxPlausibleAccel ||
                   std::abs(gyr[k] * kDegToRad) > kMaxPlausibleGyro;
    }
    if (impossible) {
      drop("impossible", &rec.drops.impossible);
      continue;
    }
    bool all_zero = true;
    for (int k = 0; k < 3; ++k) all_zero = all_zero && acc[k] == 0.0 && gyr[k] == 0.0;
    if (all_zero) {
      drop("dummy_zero", &rec.drops.dummy_zero);
      continue;
    }
    const std::uint64_t raw = static_cast<std::uint64_t>(time_raw);
    const std::uint64_t step = (raw + kClockModulus - raw_prev) % kClockModulus;
    const bool first_kept_is_origin_row = !have_kept && step == 0;
    if (!first_kept_is_origin_row && (step == 0 || step > kMaxForwardStep)) {
      drop("time_order", &rec.drops.time_order);
      continue;
    }
    if (raw < raw_prev) ++rec.wraps;
    ImuSample s;
    s.t = t_prev + static_cast<double>(step) * kMicrosecondsToSeconds;
    s.dt = have_kept ? s.t - t_prev : 0.0;
    s.accel = Vec3(acc[0], acc[1], acc[2]);
    s.gyro = Vec3(gyr[0], gyr[1], gyr[2]) * kDegToRad;
    rec.samples.push_back(s);
    rec.lines.push_back(static_cast<std::size_t>(line_no));
    raw_prev = raw;
    t_prev = s.t;
    have_kept = true;
  }
  if (static_cast<int>(rec.dropped.size()) > kMaxLoggedDrops)
    LOG(WARNING) << path << ": " << rec.dropped.size() - kMaxLoggedDrops
                 << " more dropped rows not logged individually";
  if (rec.samples.empty())
    throw InputError(path, "line " + std::to_string(line_no), "no valid sample rows");
  return rec;
}

std::string Summary(const DotRecording& rec) {
  std::ostringstream os;
  os << rec.path << ": " << rec.rows_read << " rows, " << rec.samples.size() << " kept, "
     << rec.drops.Total() << " dropped (malformed " << rec.drops.malformed << ", non_finite "
     << rec.drops.non_finite << ", bad_status " << rec.drops.bad_status << ", dummy_zero "
     << rec.drops.dummy_zero << ", time_order " << rec.drops.time_order << ", impossible "
     << rec.drops.impossible << ")";
  if (rec.wraps > 0) os << ", clock wrapped " << rec.wraps << "x";
  return os.str();
}

}  // namespace importers
}  // namespace wheelins
