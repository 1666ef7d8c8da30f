// LoadVehicleRunConfig and FormatVehicleConfig (wheelins/core/vehicle_config.h,
// where the schema, the frame and the checks are stated; conventions.h for
// frames and signs; docs/config.md "Vehicle runs").
#include "wheelins/core/vehicle_config.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <limits>
#include <map>
#include <regex>
#include <sstream>

#include "wheelins/core/conventions.h"
#include "wheelins/core/error.h"
#include "wheelins/core/io.h"

namespace wheelins {
namespace {

constexpr double kMaxDimension = 100.0;    // [m] track width, wheelbase, positions
constexpr double kMaxTimeOffset = 1e10;    // [s]
constexpr double kHalf = 0.5;
constexpr double kQuarterTurn = kPi / 2.0;  // mount_heading beyond it turns the IMU's axle around
constexpr int kPrecision = 9;

const std::vector<std::pair<VehicleWheel, const char*>>& WheelWords() {
  static const std::vector<std::pair<VehicleWheel, const char*>> words = {
      {VehicleWheel::kRearLeft, "rear_left"},   {VehicleWheel::kRearRight, "rear_right"},
      {VehicleWheel::kFrontLeft, "front_left"}, {VehicleWheel::kFrontRight, "front_right"},
      {VehicleWheel::kBody, "body"}};
  return words;
}

std::vector<std::string> WheelChoices() {
  std::vector<std::string> c;
  for (const auto& w : WheelWords()) c.push_back(w.second);
  return c;
}

// An error about a key that may be absent: the line of the mapping then.
InputError ErrorAt(const ConfigReader& r, const std::string& key, const std::string& what) {
  if (r.Has(key) || r.line() == 0) return r.Error(key, what);
  return InputError(r.file(), "line " + std::to_string(r.line()) + ", key " + r.KeyPath(key), what);
}

// First and last sample time of an IMU file after imu.time_offset, cut to
// start_time / end_time (the IMU's own clock). A binary file: its first
// and last records only.
std::pair<double, double> ImuSpan(const ImuSource& src) {
  double first = 0.0, last = 0.0;
  const ImuFileFormat format = ResolveImuFileFormat(ParseImuFileFormat(src.format, src.config_file),
                                                    src.path);
  if (format == ImuFileFormat::kWheelInsBinary) {
    std::ifstream in(src.path, std::ios::binary | std::ios::ate);
    if (!in) throw InputError(src.path, "", "cannot open the IMU file");
    const std::streamoff bytes = in.tellg();
    const std::streamoff records = bytes / static_cast<std::streamoff>(kWheelInsImuRecordBytes);
    if (records == 0) throw InputError(src.path, "record 0", "the IMU file holds no record");
    in.seekg(0);
    in.read(reinterpret_cast<char*>(&first), sizeof(double));
    in.seekg((records - 1) * static_cast<std::streamoff>(kWheelInsImuRecordBytes));
    in.read(reinterpret_cast<char*>(&last), sizeof(double));
    if (!in) throw InputError(src.path, "", "cannot read the first and last records");
  } else {
    const ImuSeries s = ReadImuTextRaw(src.path);
    if (s.empty()) throw InputError(src.path, "line 1", "the IMU file holds no sample");
    first = s.front().t;
    last = s.back().t;
  }
  first = std::max(first + src.time_offset, src.start_time);
  last = src.end_time >= 0.0 ? std::min(last + src.time_offset, src.end_time)
                             : last + src.time_offset;
  return {first, last};
}

// Direction of the IMU's axle axis in v: installation.axle_direction,
// turned around by a mount_heading beyond +-90 deg.
AxleDirection ImuAxleSide(const WheelInstallation& w) {
  const bool turned = std::abs(std::remainder(w.mount_heading, 2.0 * kPi)) > kQuarterTurn;
  if (!turned) return w.axle;
  return w.axle == AxleDirection::kRight ? AxleDirection::kLeft : AxleDirection::kRight;
}

const char* SideWord(AxleDirection d) { return d == AxleDirection::kRight ? "right" : "left"; }

// One `imus:` entry: its own keys and its run config.
VehicleImu ReadEntry(const ConfigReader& item, const std::vector<std::string>& module_sections) {
  VehicleImu imu;
  for (const char* key : {"name", "wheel", "config"})
    if (!item.Has(key)) throw ErrorAt(item, key, "missing required key");
  imu.name = item.String("name");
  static const std::regex kName("[A-Za-z0-9_]+");
  if (!std::regex_match(imu.name, kName))
    throw item.Error("name", "'" + imu.name + "' is not a name of [A-Za-z0-9_]+");
  imu.wheel = *ParseVehicleWheel(item.Choice("wheel", "", WheelChoices()));
  imu.config_path = item.Path("config");
  std::error_code ec;
  if (!std::filesystem::is_regular_file(imu.config_path, ec))
    throw item.Error("config", "IMU config '" + imu.config_path + "' does not exist");
  imu.time_offset = item.Number("time_offset", 0.0, -kMaxTimeOffset, kMaxTimeOffset);
  if (item.Has("position")) {
    imu.p_v_wheel = item.Vector3("position", Vec3::Zero(), -kMaxDimension, kMaxDimension);
    imu.position_given = true;
  }
  item.Ignore("position");

  const ConfigReader sub = ConfigReader::Load(imu.config_path);
  const bool wheel_config = IsOriginalWheelInsLayout(sub) || sub.Has("installation");
  const bool body_config = !IsOriginalWheelInsLayout(sub) && sub.Has("body");
  imu.run = LoadRunConfig(sub, module_sections);
  if (imu.wheel == VehicleWheel::kBody && !body_config)
    throw item.Error("config", "'" + imu.config_path + "' has no body: section (C_v_b, lever_arm), "
                               "which a body entry needs");
  if (imu.wheel != VehicleWheel::kBody && !wheel_config)
    throw item.Error("config", "'" + imu.config_path + "' has no installation: section, which a " +
                                   VehicleWheelName(imu.wheel) + " wheel entry needs");
  return imu;
}

void CheckGeometry(const ConfigReader& veh, const VehicleRunConfig& cfg,
                   const std::vector<ConfigReader>& items) {
  const ConfigReader& at = veh;  // an absent vehicle: section: its key path, no line
  const auto has = [&](VehicleWheel w) {
    return std::any_of(cfg.imus.begin(), cfg.imus.end(),
                       [&](const VehicleImu& i) { return i.wheel == w && !i.position_given; });
  };
  const bool rear_axle = has(VehicleWheel::kRearLeft) && has(VehicleWheel::kRearRight);
  const bool front_axle = has(VehicleWheel::kFrontLeft) && has(VehicleWheel::kFrontRight);
  if (!cfg.geometry.track_width && (rear_axle || front_axle)) {
    throw ErrorAt(at, "track_width", std::string("missing: ") +
                                         (rear_axle ? "rear_left and rear_right" : "front_left and front_right") +
                                         " share an axle (m, between their wheel centres)");
  }
  for (std::size_t i = 0; i < cfg.imus.size(); ++i) {
    const VehicleImu& imu = cfg.imus[i];
    if (imu.wheel == VehicleWheel::kBody || imu.position_given) continue;
    if (!cfg.geometry.track_width)
      throw ErrorAt(at, "track_width", "missing: wheel " + VehicleWheelName(imu.wheel) + " (" +
                                           items[i].KeyPath("wheel") + ") has no position:");
    if (IsFrontWheel(imu.wheel) && !cfg.geometry.wheelbase)
      throw ErrorAt(at, "wheelbase", "missing: front wheel " + VehicleWheelName(imu.wheel) + " (" +
                                         items[i].KeyPath("wheel") + ") has no position:");
  }
}

// Mirrored mounts: the two wheel IMUs of one axle point their axles opposite
// ways (both outward or both inward).
void CheckAxleSides(const ConfigReader& veh, const VehicleRunConfig& cfg,
                    const std::vector<ConfigReader>& items) {
  if (!veh.Bool("mirrored_hubs", true)) return;
  for (std::size_t i = 0; i < cfg.imus.size(); ++i) {
    for (std::size_t j = i + 1; j < cfg.imus.size(); ++j) {
      const VehicleImu& a = cfg.imus[i];
      const VehicleImu& b = cfg.imus[j];
      const bool one_axle = a.wheel != VehicleWheel::kBody && b.wheel != VehicleWheel::kBody &&
                            IsFrontWheel(a.wheel) == IsFrontWheel(b.wheel);
      if (!one_axle) continue;
      const AxleDirection da = ImuAxleSide(a.run.installation);
      const AxleDirection db = ImuAxleSide(b.run.installation);
      if (da != db) continue;
      throw items[j].Error(
          "wheel", VehicleWheelName(b.wheel) + " and " + VehicleWheelName(a.wheel) +
                       " (" + items[i].KeyPath("wheel") + ") share an axle but both IMUs' axles point " +
                       SideWord(da) + " (installation.axle_direction, turned by a mount_heading "
                       "beyond 90 deg) in '" + b.config_path + "' and '" + a.config_path +
                       "': mirrored hubs point opposite ways (both outward or both inward); a wheel "
                       "is on the wrong side, or set vehicle.mirrored_hubs: false");
    }
  }
}

void CheckOverlap(VehicleRunConfig* cfg, const std::vector<ConfigReader>& items) {
  std::size_t latest = 0, earliest = 0;
  for (std::size_t i = 0; i < cfg->imus.size(); ++i) {
    VehicleImu& imu = cfg->imus[i];
    const auto [first, last] = ImuSpan(imu.run.imu);
    imu.first_time = first + imu.time_offset;
    imu.last_time = last + imu.time_offset;
    if (imu.first_time > cfg->imus[latest].first_time) latest = i;
    if (imu.last_time < cfg->imus[earliest].last_time) earliest = i;
  }
  cfg->overlap_begin = cfg->imus[latest].first_time;
  cfg->overlap_end = cfg->imus[earliest].last_time;
  if (cfg->overlap_begin < cfg->overlap_end) return;
  const VehicleImu& a = cfg->imus[latest];
  const VehicleImu& b = cfg->imus[earliest];
  std::ostringstream os;
  os << std::setprecision(kPrecision) << "the IMU files do not overlap in time: " << a.name
     << " covers [" << a.first_time << ", " << a.last_time << "] s and " << b.name << " ("
     << items[earliest].KeyPath("config") << ") [" << b.first_time << ", " << b.last_time
     << "] s in the vehicle clock (after imu.time_offset, start_time/end_time and time_offset)";
  throw ErrorAt(items[latest], "time_offset", os.str());
}

}  // namespace

std::string VehicleWheelName(VehicleWheel wheel) {
  for (const auto& w : WheelWords())
    if (w.first == wheel) return w.second;
  return "?";
}

std::optional<VehicleWheel> ParseVehicleWheel(const std::string& word) {
  for (const auto& w : WheelWords())
    if (word == w.second) return w.first;
  return std::nullopt;
}

bool IsLeftWheel(VehicleWheel w) { return w == VehicleWheel::kRearLeft || w == VehicleWheel::kFrontLeft; }
bool IsRightWheel(VehicleWheel w) { return w == VehicleWheel::kRearRight || w == VehicleWheel::kFrontRight; }
bool IsFrontWheel(VehicleWheel w) { return w == VehicleWheel::kFrontLeft || w == VehicleWheel::kFrontRight; }

Vec3 NominalWheelCentre(VehicleWheel wheel, const VehicleGeometry& g) {
  const double half_track = kHalf * g.track_width.value_or(0.0);
  const double y = IsLeftWheel(wheel) ? -half_track : (IsRightWheel(wheel) ? half_track : 0.0);
  const double x = IsFrontWheel(wheel) ? g.wheelbase.value_or(0.0) : 0.0;
  return Vec3(x, y, 0.0);
}

bool IsVehicleConfig(const ConfigReader& root) { return root.Has("imus"); }

bool IsVehicleConfig(const std::string& path) { return IsVehicleConfig(ConfigReader::Load(path)); }

VehicleRunConfig LoadVehicleRunConfig(const ConfigReader& root,
                                      const std::vector<std::string>& module_sections) {
  VehicleRunConfig cfg;
  cfg.config_path = root.file();
  for (const auto& s : module_sections) root.Ignore(s);
  const ConfigReader veh = root.Child("vehicle");
  if (veh.Has("track_width"))
    cfg.geometry.track_width = veh.Number("track_width", std::numeric_limits<double>::min(), kMaxDimension);
  if (veh.Has("wheelbase"))
    cfg.geometry.wheelbase = veh.Number("wheelbase", std::numeric_limits<double>::min(), kMaxDimension);
  veh.Ignore("track_width");
  veh.Ignore("wheelbase");

  if (!root.Has("imus")) throw root.Error("imus", "missing required key (the list of IMUs)");
  const std::vector<ConfigReader> items = root.Items("imus");
  if (items.empty() || static_cast<int>(items.size()) > kMaxVehicleImus)
    throw root.Error("imus", "expected 1 to " + std::to_string(kMaxVehicleImus) + " entries, got " +
                                 std::to_string(items.size()));
  std::map<std::string, std::size_t> names;
  std::map<VehicleWheel, std::size_t> wheels;
  for (std::size_t i = 0; i < items.size(); ++i) {
    VehicleImu imu = ReadEntry(items[i], module_sections);
    if (!names.emplace(imu.name, i).second)
      throw items[i].Error("name", "duplicate name '" + imu.name + "' (also " +
                                       items[names[imu.name]].KeyPath("name") + ")");
    if (!wheels.emplace(imu.wheel, i).second)
      throw items[i].Error("wheel", "duplicate wheel '" + VehicleWheelName(imu.wheel) + "' (also " +
                                        items[wheels[imu.wheel]].KeyPath("wheel") + ")");
    cfg.imus.push_back(std::move(imu));
    items[i].CheckNoUnknownKeys();
  }
  CheckGeometry(veh, cfg, items);
  for (VehicleImu& imu : cfg.imus) {
    if (imu.position_given) continue;
    imu.p_v_wheel = imu.wheel == VehicleWheel::kBody
                        ? Vec3(-imu.run.body.C_v_b * imu.run.body.lever_arm_b)
                        : NominalWheelCentre(imu.wheel, cfg.geometry);
  }
  CheckAxleSides(veh, cfg, items);

  cfg.shared.config_path = root.file();
  cfg.shared.truth_path = root.Child("truth").Path("path", "");
  cfg.shared.output_dir = root.Child("output").Path("dir", "");
  ReadSharedRunSections(root, &cfg.shared);
  root.CheckNoUnknownKeys();
  CheckOverlap(&cfg, items);
  return cfg;
}

VehicleRunConfig LoadVehicleRunConfig(const std::string& path,
                                      const std::vector<std::string>& module_sections) {
  return LoadVehicleRunConfig(ConfigReader::Load(path), module_sections);
}

RunConfig VehicleImuRun(const VehicleRunConfig& vehicle, std::size_t i) {
  const VehicleImu& imu = vehicle.imus.at(i);
  RunConfig run = imu.run;
  run.imu.time_offset += imu.time_offset;
  run.imu.start_time += imu.time_offset;
  if (run.imu.end_time >= 0.0) run.imu.end_time += imu.time_offset;
  const RunConfig& s = vehicle.shared;
  run.mechanization = s.mechanization;
  run.wheel_speed_std = s.wheel_speed_std;
  run.update_interval = s.update_interval;
  // The IMUs' update epochs on common ticks (updates.clock_anchor, default
  // 0 here): the nodes the several-IMU estimators tie are then at most one
  // sample apart.
  run.update_clock_anchor = std::isnan(s.update_clock_anchor) ? 0.0 : s.update_clock_anchor;
  run.speed_window = s.speed_window;
  run.wheel_speed_gyro_compensation = s.wheel_speed_gyro_compensation;
  run.wheel_speed_in_wheel_plane = s.wheel_speed_in_wheel_plane;
  return run;
}

std::string FormatVehicleConfig(const VehicleConfigText& t) {
  std::ostringstream c;
  c << std::setprecision(kPrecision);
  std::istringstream header(t.header_comment);
  for (std::string line; std::getline(header, line);) c << "# " << line << "\n";
  c << "vehicle:" << (t.geometry_comment.empty() ? "" : "   # " + t.geometry_comment) << "\n";
  if (t.geometry.track_width)
    c << "  track_width: " << *t.geometry.track_width << "   # [m] between the wheel centres of one axle\n";
  if (t.geometry.wheelbase)
    c << "  wheelbase: " << *t.geometry.wheelbase << "   # [m] rear axle -> front axle\n";
  c << "imus:\n";
  for (const VehicleConfigEntry& e : t.imus) {
    c << "  - name: " << e.name << "\n"
      << "    wheel: " << VehicleWheelName(e.wheel) << "\n"
      << "    config: " << e.config << "\n"
      << "    time_offset: " << e.time_offset << "   # [s] IMU time + time_offset = vehicle clock\n";
    if (e.position)
      c << "    position: [" << e.position->x() << ", " << e.position->y() << ", " << e.position->z()
        << "]   # [m] in v\n";
    if (!e.comment.empty()) c << "    # " << e.comment << "\n";
  }
  if (!t.truth_path.empty()) c << "truth:\n  path: " << t.truth_path << "\n";
  c << t.extra_sections;
  return c.str();
}

}  // namespace wheelins
