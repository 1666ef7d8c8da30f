// WID GNSS.csv reader; the rules are in wheelins/importers/wid_gnss.h.
#include "wheelins/importers/wid_gnss.h"

#include <glog/logging.h>

#include <cmath>
#include <fstream>
#include <limits>
#include <sstream>

#include "wheelins/core/error.h"
#include "wheelins/importers/csv_util.h"

namespace wheelins {
namespace importers {
namespace {

constexpr const char* kColLat = "Lat_GNSS";
constexpr const char* kColLon = "Long_GNSS";
constexpr const char* kColHeight = "Height_GNSS";
constexpr const char* kColGyro[3] = {"Gyro_X", "Gyro_Y", "Gyro_Z"};
constexpr double kMaxLatDeg = 90.0;
constexpr double kMaxLonDeg = 180.0;
// Ellipsoidal heights beyond this are impossible for a ground vehicle (the
// geoid is within about 110 m of the ellipsoid; the highest road is under
// 6 km) [m]; such a row is dropped as out_of_range.
constexpr double kMaxAbsHeight = 1.0e4;
// A stretch without a change longer than this many update periods is a hold.
constexpr double kHoldPeriods = 1.5;
constexpr int kMaxLoggedDrops = 20;
// Below this horizontal speed the track direction is noise [m/s].
constexpr double kMinCourseSpeed = 0.5;
constexpr char kSep = ',';

struct Row {
  int row;
  Geodetic g;
};

bool SamePosition(const Geodetic& a, const Geodetic& b) {
  return a.lat == b.lat && a.lon == b.lon && a.h == b.h;
}

}  // namespace

WidGnss ReadWidGnssCsv(const std::string& path, const GnssReadOptions& options) {
  if (!(options.row_period > 0.0) || options.update_rows < 1)
    throw InputError(path, "", "GNSS read options: row_period must be > 0 and update_rows >= 1");
  std::ifstream in(path);
  if (!in) throw InputError(path, "", "cannot open the GNSS file");
  WidGnss out;
  out.path = path;
  std::string line;
  int line_no = 0;
  std::vector<std::string> header;
  while (std::getline(in, line)) {
    ++line_no;
    if (line.find_first_not_of(" \t\r") == std::string::npos) continue;
    header = SplitCsvLine(line, kSep);
    break;
  }
  if (header.empty()) throw InputError(path, "line " + std::to_string(line_no), "no header line (empty file)");
  const int header_line = line_no;
  auto require = [&](const char* name) {
    const int i = ColumnIndex(header, name);
    if (i < 0)
      throw InputError(path, "line " + std::to_string(header_line),
                       std::string("column '") + name + "' missing from the header");
    return i;
  };
  const int i_lat = require(kColLat), i_lon = require(kColLon), i_h = require(kColHeight);
  int i_gyro[3];
  bool has_gyro = true;
  for (int k = 0; k < 3; ++k) {
    i_gyro[k] = ColumnIndex(header, kColGyro[k]);
    has_gyro = has_gyro && i_gyro[k] >= 0;
  }

  std::vector<Row> rows;
  int row_index = -1;
  int logged = 0;
  auto drop = [&](const char* reason, int* counter) {
    ++*counter;
    if (++logged <= kMaxLoggedDrops)
      LOG(WARNING) << path << ": line " << line_no << ": row dropped (" << reason << ")";
  };
  while (std::getline(in, line)) {
    ++line_no;
    if (line.find_first_not_of(" \t\r") == std::string::npos) continue;
    ++row_index;
    ++out.rows_read;
    const std::vector<std::string> f = SplitCsvLine(line, kSep);
    double lat = 0, lon = 0, h = 0;
    if (f.size() != header.size() || !ParseDouble(f[i_lat], &lat) || !ParseDouble(f[i_lon], &lon) ||
        !ParseDouble(f[i_h], &h)) {
      drop("malformed", &out.malformed);
      continue;
    }
    if (!std::isfinite(lat) || !std::isfinite(lon) || !std::isfinite(h)) {
      drop("non_finite", &out.non_finite);
      continue;
    }
    if (std::abs(lat) > kMaxLatDeg || std::abs(lon) > kMaxLonDeg || std::abs(h) > kMaxAbsHeight) {
      drop("out_of_range", &out.out_of_range);
      continue;
    }
    rows.push_back({row_index, Geodetic{lat * kDegToRad, lon * kDegToRad, h}});
    if (has_gyro) {
      Vec3 w;
      bool ok = true;
      for (int k = 0; k < 3; ++k) ok = ok && ParseDouble(f[i_gyro[k]], &w[k]);
      if (ok && w.allFinite()) {
        out.gyro_t.push_back(row_index * options.row_period);
        out.gyro_rate.push_back(w.norm() * kDegToRad);
      }
    }
  }
  if (logged > kMaxLoggedDrops)
    LOG(WARNING) << path << ": " << logged - kMaxLoggedDrops << " more dropped rows not logged";
  out.rows_kept = static_cast<int>(rows.size());
  out.last_row_time = row_index * options.row_period;
  if (rows.empty()) throw InputError(path, "line " + std::to_string(line_no), "no valid position rows");

  // Rule 1: change epochs (and the first row).
  std::vector<std::size_t> change;  // indices into rows
  for (std::size_t i = 1; i < rows.size(); ++i)
    if (!SamePosition(rows[i].g, rows[i - 1].g)) change.push_back(i);
  // The first row repeats an update made before the file began, at an
  // unknown time: it is an epoch only if it starts a stationary hold.
  if (change.empty() || rows[change.front()].row - rows.front().row > kHoldPeriods * options.update_rows)
    change.insert(change.begin(), 0);
  out.change_epochs = static_cast<int>(change.size());

  // Rule 2: fill stationary holds, phase-locked to the change that began them.
  const LocalNed ned(rows.front().g);
  const double hold_rows = kHoldPeriods * options.update_rows;
  auto push = [&](const Row& r, bool filled) {
    out.epochs.push_back({r.row, r.row * options.row_period, r.g, filled});
  };
  for (std::size_t c = 0; c < change.size(); ++c) {
    const Row& start = rows[change[c]];
    push(start, false);
    // End of the hold: the next change, or the end of the file.
    const bool has_next = c + 1 < change.size();
    const int end_row = has_next ? rows[change[c + 1]].row : rows.back().row;
    if (end_row - start.row <= hold_rows) continue;
    if (has_next) {
      const double jump = (ned.ToNed(rows[change[c + 1]].g) - ned.ToNed(start.g)).norm();
      if (jump > options.hold_jump_tolerance) {
        ++out.held_outages;
        LOG(WARNING) << path << ": rows " << start.row << ".." << end_row
                     << ": position held, then jumped " << jump
                     << " m: an outage, no reference epochs in it";
        continue;
      }
    }
    // Epochs every update_rows rows, strictly before the next change minus
    // half a period (so that no filled epoch crowds the next real one).
    const double last_allowed = end_row - (has_next ? 0.5 * options.update_rows : 0.0);
    for (int r = start.row + options.update_rows; r <= last_allowed; r += options.update_rows) {
      push(Row{r, start.g}, true);
      ++out.filled_epochs;
    }
  }
  return out;
}

TruthSeries ToLocalNed(const WidGnss& gnss, Geodetic* origin) {
  TruthSeries truth;
  if (gnss.epochs.empty()) return truth;
  const LocalNed ned(gnss.epochs.front().position);
  if (origin) *origin = ned.origin();
  const double nan = std::numeric_limits<double>::quiet_NaN();
  truth.reserve(gnss.epochs.size());
  for (const GnssEpoch& e : gnss.epochs) {
    TruthRecord r;
    r.t = e.t;
    r.p_wheel_n = ned.ToNed(e.position);
    r.rpy_imu = Vec3::Constant(nan);
    r.p_imu_n = Vec3::Constant(nan);
    truth.push_back(r);
  }
  for (std::size_t i = 0; i < truth.size(); ++i) {
    const std::size_t a = i == 0 ? 0 : i - 1;
    const std::size_t b = i + 1 < truth.size() ? i + 1 : i;
    const double dt = truth[b].t - truth[a].t;
    truth[i].v_wheel_n = dt > 0.0 ? Vec3((truth[b].p_wheel_n - truth[a].p_wheel_n) / dt) : Vec3::Zero();
    if (i > 0) {
      const Vec3 d = truth[i].p_wheel_n - truth[i - 1].p_wheel_n;
      truth[i].distance = truth[i - 1].distance + d.head<2>().norm();
    }
  }
  // Course over ground as the vehicle attitude (see the header): roll 0,
  // pitch = track slope, yaw = track direction while faster than
  // kMinCourseSpeed; held through slow stretches, back-filled at the start.
  int first_valid = -1;
  Vec3 held = Vec3::Zero();
  for (std::size_t i = 0; i < truth.size(); ++i) {
    const Vec3& v = truth[i].v_wheel_n;
    const double vh = v.head<2>().norm();
    if (vh > kMinCourseSpeed) {
      held = Vec3(0.0, std::atan2(-v.z(), vh), std::atan2(v.y(), v.x()));
      if (first_valid < 0) first_valid = static_cast<int>(i);
    }
    truth[i].rpy_vehicle = held;
  }
  for (int i = 0; i < first_valid; ++i) truth[i].rpy_vehicle = truth[first_valid].rpy_vehicle;
  return truth;
}

std::vector<GnssFix> ToGnssFixes(const WidGnss& gnss, const Vec3& std_ned) {
  std::vector<GnssFix> fixes;
  fixes.reserve(gnss.epochs.size());
  for (const GnssEpoch& e : gnss.epochs) {
    GnssFix f;
    f.t = e.t;
    f.position = e.position;
    f.std_ned = std_ned;
    fixes.push_back(f);
  }
  return fixes;
}

std::string Summary(const WidGnss& g) {
  std::ostringstream os;
  os << g.path << ": " << g.rows_read << " rows (" << g.last_row_time << " s at the row clock), "
     << g.rows_kept << " kept, dropped: malformed " << g.malformed << ", non_finite " << g.non_finite
     << ", out_of_range " << g.out_of_range << "; update epochs " << g.epochs.size() << " ("
     << g.change_epochs << " position changes, " << g.filled_epochs << " stationary-hold fills, "
     << g.held_outages << " outages)";
  return os.str();
}

}  // namespace importers
}  // namespace wheelins
