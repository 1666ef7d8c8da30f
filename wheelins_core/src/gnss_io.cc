// KF-GINS / OB_GINS GNSS file; the layout and the rules are in
// wheelins/core/gnss_io.h (docs/formats.md "GNSS positions").
#include "wheelins/core/gnss_io.h"

#include <cmath>
#include <cstdio>
#include <string>

#include "io_util.h"
#include "wheelins/core/error.h"
#include "wheelins/core/output_file.h"

namespace wheelins {
namespace {

// The 7-column layout (and the first columns of the 13-column one).
enum GnssColumn : std::size_t {
  kTime, kLat, kLon, kHeight, kStdNorth, kStdEast, kStdDown, kGnssColumns
};
constexpr std::size_t kVelocityColumns = 3;  // vel_north .. vel_down, after the height
constexpr std::size_t kGnssColumnsWithVelocity = kGnssColumns + 2 * kVelocityColumns;  // 13

const char* const kNames[kGnssColumns] = {"time", "lat", "lon", "height",
                                           "std_north", "std_east", "std_down"};
const char* const kNamesWithVelocity[kGnssColumnsWithVelocity] = {
    "time", "lat", "lon", "height", "vel_north", "vel_east", "vel_down",
    "std_north", "std_east", "std_down", "std_vel_north", "std_vel_east", "std_vel_down"};

// Both layouts' names for the tokenizer's "not a number" message.
const io_internal::ColumnNames& Names() {
  static const io_internal::ColumnNames names = {
      {kNames, kNames + kGnssColumns},
      {kNamesWithVelocity, kNamesWithVelocity + kGnssColumnsWithVelocity}};
  return names;
}

constexpr double kMaxLatDeg = 90.0;
constexpr double kMaxLonDeg = 180.0;
constexpr int kTimeDecimals = 9;
constexpr int kAngleDecimals = 12;
constexpr int kHeightDecimals = 6;

std::string Num(double v) {
  std::string s;
  io_internal::AppendG17(&s, v);
  return s;
}

// "column 8 (std_north)": `shift` columns after the 7-column position (the
// velocity of the 13-column layout before the stds).
std::string ColumnLabel(GnssColumn c, std::size_t shift = 0) {
  return "column " + std::to_string(c + shift + 1) + " (" + kNames[c] + ")";
}

// The reader's rules on one epoch in file units (v[kTime..kStdDown]);
// `previous_t` is the time of the epoch before (NaN for the first);
// `std_shift` columns stand between the height and the stds in the file.
void CheckEpoch(const std::string& path, const std::string& where, const double* v,
                double previous_t, std::size_t std_shift) {
  io_internal::RequireFinite(path, where, v, kGnssColumns, kNames);
  if (!(v[kTime] > previous_t) && !std::isnan(previous_t))
    throw InputError(path, where, ColumnLabel(kTime) + ": not increasing: " + Num(v[kTime]) +
                                      " after " + Num(previous_t));
  if (std::abs(v[kLat]) > kMaxLatDeg)
    throw InputError(path, where, ColumnLabel(kLat) + ": outside [-90, 90] deg: " + Num(v[kLat]));
  if (std::abs(v[kLon]) > kMaxLonDeg)
    throw InputError(path, where, ColumnLabel(kLon) + ": outside [-180, 180] deg: " + Num(v[kLon]));
  for (GnssColumn c : {kStdNorth, kStdEast, kStdDown})
    if (!(v[c] > 0.0))
      throw InputError(path, where,
                       ColumnLabel(c, std_shift) + ": a std must be > 0 [m], got " + Num(v[c]));
}

}  // namespace

std::vector<GnssFix> ReadGnssFile(const std::string& path) {
  std::vector<GnssFix> fixes;
  const double nan = std::nan("");
  io_internal::ReadTextTable(
      path, {kGnssColumns, kGnssColumnsWithVelocity}, /*allow_header=*/false,
      [&](std::size_t line, const double* v, std::size_t count) {
        const std::string where = "line " + std::to_string(line);
        const bool with_velocity = count == kGnssColumnsWithVelocity;
        if (with_velocity) io_internal::RequireFinite(path, where, v, count, kNamesWithVelocity);
        // The position std of the 13-column layout follows the velocity.
        const std::size_t shift = with_velocity ? kVelocityColumns : 0;
        const std::size_t std_first = kStdNorth + shift;
        const double e[kGnssColumns] = {v[kTime], v[kLat], v[kLon], v[kHeight],
                                        v[std_first], v[std_first + 1], v[std_first + 2]};
        CheckEpoch(path, where, e, fixes.empty() ? nan : fixes.back().t, shift);
        GnssFix f;
        f.t = e[kTime];
        f.position.lat = e[kLat] * kDegToRad;
        f.position.lon = e[kLon] * kDegToRad;
        f.position.h = e[kHeight];
        f.std_ned = Vec3(e[kStdNorth], e[kStdEast], e[kStdDown]);
        fixes.push_back(f);
      },
      Names());
  if (fixes.empty()) throw InputError(path, "", "no GNSS epoch in the file");
  return fixes;
}

void WriteGnssFile(const std::string& path, const std::vector<GnssFix>& fixes) {
  std::string text =
      "# time[s] lat[deg] lon[deg] height[m] std_north[m] std_east[m] std_down[m]"
      " (KF-GINS GNSS file, docs/formats.md)\n";
  char buf[kMaxFixedChars + 1];
  const double nan = std::nan("");
  for (std::size_t k = 0; k < fixes.size(); ++k) {
    const GnssFix& f = fixes[k];
    const double v[kGnssColumns] = {f.t, f.position.lat * kRadToDeg, f.position.lon * kRadToDeg,
                                    f.position.h, f.std_ned.x(), f.std_ned.y(), f.std_ned.z()};
    CheckEpoch(path, "epoch " + std::to_string(k + 1), v, k == 0 ? nan : fixes[k - 1].t, 0);
    const int decimals[kStdNorth] = {kTimeDecimals, kAngleDecimals, kAngleDecimals,
                                     kHeightDecimals};
    for (std::size_t c = kTime; c < kStdNorth; ++c) {
      text.append(buf, static_cast<std::size_t>(AppendFixed(buf, v[c], decimals[c]) - buf));
      text += ' ';
    }
    for (std::size_t c = kStdNorth; c < kGnssColumns; ++c) {
      std::snprintf(buf, sizeof(buf), "%.9g", v[c]);
      text += buf;
      text += c + 1 < kGnssColumns ? ' ' : '\n';
    }
  }
  WriteTextFile(path, text);
}

void CheckGnssSpan(const std::vector<GnssFix>& fixes, double t_begin, double t_end,
                   const std::string& path) {
  for (const GnssFix& f : fixes)
    if (f.t >= t_begin && f.t <= t_end) return;
  const std::string covered =
      fixes.empty() ? std::string("no epochs")
                    : "epochs from " + Num(fixes.front().t) + " to " + Num(fixes.back().t) + " s";
  throw InputError(path, "", "no GNSS epoch inside the IMU's span [" + Num(t_begin) + ", " +
                                 Num(t_end) + "] s (the file has " + covered +
                                 "): are both on the same clock?");
}

}  // namespace wheelins
