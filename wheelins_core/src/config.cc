// ConfigReader and LoadRunConfig (wheelins/core/config.h). The keys, units,
// defaults and ranges are documented in docs/config.md; this file is the only
// place where configuration units are converted (constants of
// wheelins/core/conventions.h).
#include "wheelins/core/config.h"

#include <glog/logging.h>
#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <map>
#include <sstream>

#include "wheelins/core/error.h"

namespace wheelins {

namespace {

// Ranges used by the layouts (docs/config.md).
constexpr double kMaxAbsTime = 1e10;        // [s] any timestamp
constexpr double kMaxRate = 1e5;            // [Hz]
constexpr double kMinGap = 1e-6;            // [s]
constexpr double kMaxGap = 1e6;             // [s]
constexpr double kMaxLeverArm = 10.0;       // [m] per component
constexpr double kMinWheelRadius = 1e-3;    // [m]
constexpr double kMaxWheelRadius = 10.0;    // [m]
constexpr double kMaxAngleDeg = 180.0;      // [deg] mounting and Euler angles
constexpr double kMaxLatitudeDeg = 90.0;    // [deg]
constexpr double kMinGravity = 9.7;         // [m/s^2]
constexpr double kMaxGravity = 9.9;         // [m/s^2]
constexpr double kMaxStd = 1e6;             // generous upper bound of any std
constexpr double kMaxNoise = 1e6;           // noise densities in config units
constexpr double kMaxCorrTimeHours = 1e6;   // [h]
constexpr double kMaxInterval = 1e4;        // [s] update interval, windows
constexpr double kOrthonormalTol = 1e-6;    // C_w0_b / C_v_b check
// The original Wheel-INS program reads 7 doubles per record only.
constexpr int kOriginalImuDataLen = 7;

std::string Trim(const std::string& s) {
  const auto b = s.find_first_not_of(" \t\r\n");
  if (b == std::string::npos) return "";
  const auto e = s.find_last_not_of(" \t\r\n");
  return s.substr(b, e - b + 1);
}

std::string Describe(const YAML::Node& n) {
  if (n.IsScalar()) return "'" + n.Scalar() + "'";
  if (n.IsSequence()) return "a list";
  if (n.IsMap()) return "a mapping";
  if (n.IsNull()) return "nothing (null)";
  return "an undefined value";
}

std::string FormatRange(double lo, double hi) {
  std::ostringstream os;
  os << "[" << lo << ", " << hi << "]";
  return os.str();
}

bool ParseDouble(const std::string& text, double* out) {
  const std::string t = Trim(text);
  if (t.empty()) return false;
  errno = 0;
  char* end = nullptr;
  const double v = std::strtod(t.c_str(), &end);
  if (end != t.c_str() + t.size() || errno == ERANGE) return false;
  *out = v;
  return true;
}

// Throws InputError on the first key that appears twice in one mapping
// (anywhere in the document): yaml-cpp would keep one of them silently; and
// on a key that is not a plain scalar (a list or a mapping used as a key, or
// YAML's explicit `? ` key), which no reader could name (found by
// fuzz_config: yaml-cpp's bad-conversion exception escaped the key walk).
void CheckKeys(const std::string& file, const YAML::Node& root) {
  std::vector<std::pair<YAML::Node, std::string>> pending{{root, ""}};  // (node, key path)
  while (!pending.empty()) {
    const YAML::Node node = pending.back().first;
    const std::string prefix = pending.back().second;
    pending.pop_back();
    if (node.IsSequence()) {
      for (std::size_t i = 0; i < node.size(); ++i) {
        pending.emplace_back(node[i], prefix + "[" + std::to_string(i) + "]");
      }
      continue;
    }
    if (!node.IsMap()) continue;
    std::map<std::string, int> first_line;  // key -> line (1-based)
    for (const auto& kv : node) {
      const int line = kv.first.Mark().line + 1;
      if (!kv.first.IsScalar()) {
        throw InputError(file,
                         "line " + std::to_string(line) + ", key " +
                             (prefix.empty() ? "at the top level" : "in " + prefix),
                         "a key must be a plain name (this one is a YAML list, mapping or "
                         "`? ` complex key)");
      }
      const std::string key = kv.first.Scalar();
      const std::string full = prefix.empty() ? key : prefix + "." + key;
      const auto [it, inserted] = first_line.emplace(key, line);
      if (!inserted) {
        throw InputError(file, "line " + std::to_string(line) + ", key " + full,
                         "duplicate key (first at line " + std::to_string(it->second) +
                             "): give each key once");
      }
      pending.emplace_back(kv.second, full);
    }
  }
}

}  // namespace

struct ConfigReader::Shared {
  std::string file;
  std::string base_dir;
  std::set<std::string> used;      // full key paths asked for or ignored
  std::set<std::string> children;  // full key paths obtained through Child
};

ConfigReader::ConfigReader(std::shared_ptr<Shared> shared, std::shared_ptr<YAML::Node> node,
                           std::string prefix)
    : shared_(std::move(shared)), node_(std::move(node)), prefix_(std::move(prefix)) {}

ConfigReader ConfigReader::Load(const std::string& path) {
  namespace fs = std::filesystem;
  auto shared = std::make_shared<Shared>();
  shared->file = path;
  std::error_code ec;
  if (!fs::exists(path, ec) || fs::is_directory(path, ec)) {
    throw InputError(path, "", "configuration file not found (or is a folder)");
  }
  shared->base_dir = fs::absolute(fs::path(path), ec).parent_path().string();
  auto node = std::make_shared<YAML::Node>();
  try {
    *node = YAML::LoadFile(path);
  } catch (const YAML::ParserException& e) {
    throw InputError(path, "line " + std::to_string(e.mark.line + 1),
                     "YAML syntax error: " + e.msg);
  } catch (const YAML::BadFile&) {
    throw InputError(path, "", "cannot open the configuration file");
  } catch (const YAML::Exception& e) {
    throw InputError(path, "", std::string("YAML error: ") + e.what());
  }
  CheckKeys(path, *node);
  if (node->IsNull()) {
    *node = YAML::Node(YAML::NodeType::Map);  // an empty file is an empty mapping
  } else if (!node->IsMap()) {
    throw InputError(path, "line " + std::to_string(node->Mark().line + 1),
                     "the configuration must be a YAML mapping (key: value), got " +
                         Describe(*node));
  }
  return ConfigReader(shared, node, "");
}

const std::string& ConfigReader::file() const { return shared_->file; }
const std::string& ConfigReader::base_dir() const { return shared_->base_dir; }

std::string ConfigReader::KeyPath(const std::string& key) const {
  return prefix_.empty() ? key : prefix_ + "." + key;
}

InputError ConfigReader::Error(const std::string& key, const std::string& what) const {
  std::string where;
  if (node_ && node_->IsMap()) {
    const YAML::Node& map = *node_;
    const YAML::Node value = map[key];
    if (value.IsDefined() && value.Mark().line >= 0) {
      where = "line " + std::to_string(value.Mark().line + 1) + ", ";
    }
  }
  return InputError(shared_->file, where + "key " + KeyPath(key), what);
}

bool ConfigReader::Has(const std::string& key) const {
  if (!node_ || !node_->IsMap()) return false;
  const YAML::Node& map = *node_;
  return map[key].IsDefined();
}

std::vector<std::string> ConfigReader::Keys() const {
  std::vector<std::string> keys;
  if (!node_ || !node_->IsMap()) return keys;
  for (const auto& kv : *node_) keys.push_back(kv.first.as<std::string>());
  return keys;
}

ConfigReader ConfigReader::Child(const std::string& key, bool required) const {
  const std::string full = KeyPath(key);
  shared_->used.insert(full);
  shared_->children.insert(full);
  if (!Has(key)) {
    if (required) throw Error(key, "missing required section");
    return ConfigReader(shared_, nullptr, full);
  }
  const YAML::Node& map = *node_;
  const YAML::Node value = map[key];
  if (value.IsNull()) return ConfigReader(shared_, nullptr, full);  // "key:" with nothing
  if (!value.IsMap()) throw Error(key, "expected a mapping (a section), got " + Describe(value));
  return ConfigReader(shared_, std::make_shared<YAML::Node>(value), full);
}

void ConfigReader::Ignore(const std::string& key) const { shared_->used.insert(KeyPath(key)); }

namespace {
// Fetches a defined value or throws "missing required key".
YAML::Node Fetch(const ConfigReader& r, const YAML::Node* node, const std::string& key) {
  if (!node || !node->IsMap() || !(*node)[key].IsDefined()) {
    throw r.Error(key, "missing required key");
  }
  return (*node)[key];
}
}  // namespace

double ConfigReader::Number(const std::string& key, double lo, double hi) const {
  shared_->used.insert(KeyPath(key));
  const YAML::Node value = Fetch(*this, node_.get(), key);
  double v = 0.0;
  if (!value.IsScalar() || !ParseDouble(value.Scalar(), &v)) {
    throw Error(key, "expected a number in " + FormatRange(lo, hi) + ", got " + Describe(value));
  }
  if (!std::isfinite(v) || v < lo || v > hi) {
    throw Error(key, "value " + value.Scalar() + " is out of range " + FormatRange(lo, hi));
  }
  return v;
}

double ConfigReader::Number(const std::string& key, double def, double lo, double hi) const {
  shared_->used.insert(KeyPath(key));
  return Has(key) ? Number(key, lo, hi) : def;
}

int ConfigReader::Integer(const std::string& key, int def, int lo, int hi) const {
  shared_->used.insert(KeyPath(key));
  if (!Has(key)) return def;
  const YAML::Node& map = *node_;
  const YAML::Node value = map[key];
  const std::string text = value.IsScalar() ? Trim(value.Scalar()) : std::string();
  errno = 0;
  char* end = nullptr;
  const long v = text.empty() ? 0 : std::strtol(text.c_str(), &end, 10);
  if (text.empty() || end != text.c_str() + text.size() || errno == ERANGE) {
    throw Error(key, "expected an integer in " + FormatRange(lo, hi) + ", got " + Describe(value));
  }
  if (v < lo || v > hi) {
    throw Error(key, "value " + text + " is out of range " + FormatRange(lo, hi));
  }
  return static_cast<int>(v);
}

bool ConfigReader::Bool(const std::string& key, bool def) const {
  shared_->used.insert(KeyPath(key));
  if (!Has(key)) return def;
  const YAML::Node& map = *node_;
  const YAML::Node value = map[key];
  if (value.IsScalar()) {
    std::string t = Trim(value.Scalar());
    std::transform(t.begin(), t.end(), t.begin(), [](unsigned char c) { return std::tolower(c); });
    // YAML 1.1 booleans, and 0/1 as the original Wheel-INS configs write them.
    if (t == "true" || t == "yes" || t == "on" || t == "1") return true;
    if (t == "false" || t == "no" || t == "off" || t == "0") return false;
  }
  throw Error(key, "expected true or false, got " + Describe(value));
}

std::string ConfigReader::String(const std::string& key) const {
  shared_->used.insert(KeyPath(key));
  const YAML::Node value = Fetch(*this, node_.get(), key);
  if (!value.IsScalar()) throw Error(key, "expected a string, got " + Describe(value));
  return value.Scalar();
}

std::string ConfigReader::String(const std::string& key, const std::string& def) const {
  shared_->used.insert(KeyPath(key));
  return Has(key) ? String(key) : def;
}

std::string ConfigReader::Choice(const std::string& key, const std::string& def,
                                 const std::vector<std::string>& choices) const {
  const std::string v = String(key, def);
  if (std::find(choices.begin(), choices.end(), v) == choices.end()) {
    std::string list;
    for (const auto& c : choices) list += (list.empty() ? "" : ", ") + c;
    throw Error(key, "expected one of {" + list + "}, got '" + v + "'");
  }
  return v;
}

std::vector<double> ConfigReader::Numbers(const std::string& key, int n) const {
  shared_->used.insert(KeyPath(key));
  const YAML::Node value = Fetch(*this, node_.get(), key);
  const std::string expected =
      n < 0 ? std::string("a list of numbers") : "a list of " + std::to_string(n) + " numbers";
  if (!value.IsSequence()) throw Error(key, "expected " + expected + ", got " + Describe(value));
  if (n >= 0 && value.size() != static_cast<std::size_t>(n)) {
    throw Error(key, "expected " + expected + ", got " + std::to_string(value.size()));
  }
  std::vector<double> out;
  for (std::size_t i = 0; i < value.size(); ++i) {
    double v = 0.0;
    if (!value[i].IsScalar() || !ParseDouble(value[i].Scalar(), &v) || !std::isfinite(v)) {
      throw Error(key, "element " + std::to_string(i) + ": expected a finite number, got " +
                           Describe(value[i]));
    }
    out.push_back(v);
  }
  return out;
}

Vec3 ConfigReader::Vector3(const std::string& key) const {
  const std::vector<double> v = Numbers(key, 3);
  return Vec3(v[0], v[1], v[2]);
}

Vec3 ConfigReader::Vector3(const std::string& key, const Vec3& def) const {
  shared_->used.insert(KeyPath(key));
  return Has(key) ? Vector3(key) : def;
}

Vec3 ConfigReader::Vector3(const std::string& key, const Vec3& def, double lo, double hi) const {
  const Vec3 v = Vector3(key, def);
  for (int i = 0; i < 3; ++i) {
    if (v[i] < lo || v[i] > hi) {
      throw Error(key, "element " + std::to_string(i) + " (" + std::to_string(v[i]) +
                           ") is out of range " + FormatRange(lo, hi));
    }
  }
  return v;
}

Mat3 ConfigReader::Matrix3(const std::string& key) const {
  constexpr int kDim = 3;
  shared_->used.insert(KeyPath(key));
  const YAML::Node value = Fetch(*this, node_.get(), key);
  std::vector<double> flat;
  if (value.IsSequence() && value.size() == kDim && value[0].IsSequence()) {
    for (int r = 0; r < kDim; ++r) {
      if (!value[r].IsSequence() || value[r].size() != kDim) {
        throw Error(key, "row " + std::to_string(r) + ": expected 3 numbers");
      }
      for (int c = 0; c < kDim; ++c) {
        double v = 0.0;
        if (!value[r][c].IsScalar() || !ParseDouble(value[r][c].Scalar(), &v) ||
            !std::isfinite(v)) {
          throw Error(key, "row " + std::to_string(r) + ": expected a finite number, got " +
                               Describe(value[r][c]));
        }
        flat.push_back(v);
      }
    }
  } else if (value.IsSequence() && value.size() == kDim * kDim) {
    flat = Numbers(key, kDim * kDim);
  } else {
    throw Error(key, "expected a 3x3 matrix (3 rows of 3 numbers, or 9 numbers), got " +
                         Describe(value));
  }
  Mat3 m;
  for (int r = 0; r < kDim; ++r)
    for (int c = 0; c < kDim; ++c) m(r, c) = flat[r * kDim + c];
  return m;
}

std::string ConfigReader::Path(const std::string& key) const {
  return ResolvePath(String(key), shared_->base_dir);
}

std::string ConfigReader::Path(const std::string& key, const std::string& def) const {
  shared_->used.insert(KeyPath(key));
  if (!Has(key)) return def.empty() ? def : ResolvePath(def, shared_->base_dir);
  return Path(key);
}

void ConfigReader::CheckNoUnknownKeys() const {
  std::vector<std::pair<int, std::string>> unknown;  // (line, key path)
  // Iterative walk over this mapping and the children obtained through Child.
  std::vector<ConfigReader> pending{*this};
  while (!pending.empty()) {
    const ConfigReader r = pending.back();
    pending.pop_back();
    if (!r.node_ || !r.node_->IsMap()) continue;
    for (const auto& kv : *r.node_) {
      const std::string key = kv.first.as<std::string>();
      const std::string full = r.KeyPath(key);
      if (!shared_->used.count(full)) {
        unknown.emplace_back(kv.first.Mark().line + 1, full);
      } else if (shared_->children.count(full) && kv.second.IsMap()) {
        pending.push_back(ConfigReader(shared_, std::make_shared<YAML::Node>(kv.second), full));
      }
    }
  }
  if (unknown.empty()) return;
  std::sort(unknown.begin(), unknown.end());
  std::string list;
  for (std::size_t i = 1; i < unknown.size(); ++i) {
    list += (list.empty() ? "" : ", ") + unknown[i].second + " (line " +
            std::to_string(unknown[i].first) + ")";
  }
  throw InputError(shared_->file,
                   "line " + std::to_string(unknown[0].first) + ", key " + unknown[0].second,
                   "unknown key (mistyped? every key is listed in docs/config.md)" +
                       (list.empty() ? std::string() : "; also unknown: " + list));
}

std::string ResolvePath(const std::string& path, const std::string& base_dir) {
  namespace fs = std::filesystem;
  if (path.empty()) return path;
  std::string p = path;
  if (p[0] == '~' && (p.size() == 1 || p[1] == '/')) {
    const char* home = std::getenv("HOME");
    p = std::string(home ? home : "") + p.substr(1);
  }
  fs::path fp(p);
  if (fp.is_relative() && !base_dir.empty()) fp = fs::path(base_dir) / fp;
  return fp.lexically_normal().string();
}

// ---------------------------------------------------------------------------
// Run configuration
// ---------------------------------------------------------------------------
namespace {

// Rotation given as a signed axis word "+x", "-y", ...: the IMU axis that
// points along the wheel x axis (the axle). Completion (docs/config.md):
// for axis s*e_i, the w0 axes in b are x = s e_i, y = e_{i+1}, z = s e_{i+2}
// (indices mod 3), a right-handed cyclic completion; "+x" gives I.
Mat3 RotationFromAxleAxis(const ConfigReader& r, const std::string& key) {
  constexpr int kDim = 3;
  const std::string word = r.String(key);
  const std::string t = Trim(word);
  const bool ok = t.size() == 2 && (t[0] == '+' || t[0] == '-') &&
                  (t[1] == 'x' || t[1] == 'y' || t[1] == 'z');
  if (!ok) throw r.Error(key, "expected a signed IMU axis (+x, -x, +y, -y, +z, -z), got '" + word + "'");
  const double s = t[0] == '+' ? 1.0 : -1.0;
  const int i = t[1] - 'x';
  Mat3 C_w0_b = Mat3::Zero();  // row k = w0 axis k expressed in b
  C_w0_b.row(0) = s * Vec3::Unit(i).transpose();
  C_w0_b.row(1) = Vec3::Unit((i + 1) % kDim).transpose();
  C_w0_b.row(2) = s * Vec3::Unit((i + 2) % kDim).transpose();
  return C_w0_b;
}

void CheckRotation(const ConfigReader& r, const std::string& key, const Mat3& C) {
  const double err = (C.transpose() * C - Mat3::Identity()).cwiseAbs().maxCoeff();
  if (err > kOrthonormalTol || C.determinant() < 0.0) {
    throw r.Error(key, "not a rotation matrix (orthonormal with determinant +1 expected, "
                       "max |C^T C - I| = " + std::to_string(err) + ", det = " +
                       std::to_string(C.determinant()) + ")");
  }
}

// Nominal rotation of the installation: exactly one of axle_axis, C_w0_b,
// rpy_w0_b [deg]; none = "+x" (identity).
Mat3 ReadNominalRotation(const ConfigReader& inst) {
  const char* kAxis = "axle_axis";
  const char* kMatrix = "C_w0_b";
  const char* kEuler = "rpy_w0_b";
  const int given = int(inst.Has(kAxis)) + int(inst.Has(kMatrix)) + int(inst.Has(kEuler));
  if (given > 1) {
    throw inst.Error(inst.Has(kAxis) ? kAxis : kMatrix,
                     "give only one of axle_axis, C_w0_b, rpy_w0_b");
  }
  inst.Ignore(kAxis);
  inst.Ignore(kMatrix);
  inst.Ignore(kEuler);
  if (inst.Has(kAxis)) return RotationFromAxleAxis(inst, kAxis);
  if (inst.Has(kMatrix)) {
    const Mat3 C = inst.Matrix3(kMatrix);
    CheckRotation(inst, kMatrix, C);
    return C;
  }
  if (inst.Has(kEuler)) {
    return EulerToMatrix<double>(
        inst.Vector3(kEuler, Vec3::Zero(), -kMaxAngleDeg, kMaxAngleDeg) * kDegToRad);
  }
  return Mat3::Identity();
}

// A path key that names an input file: a folder there is an error naming
// the key and the path (a missing file is reported by the reader).
std::string InputFilePath(const ConfigReader& r, const std::string& key,
                          const std::optional<std::string>& def = std::nullopt) {
  const std::string path = def ? r.Path(key, *def) : r.Path(key);
  std::error_code ec;
  if (!path.empty() && std::filesystem::is_directory(path, ec)) {
    throw r.Error(key, "'" + path + "' is a folder, not a file");
  }
  return path;
}

void ReadImuSource(const ConfigReader& imu, ImuSource* src) {
  src->path = InputFilePath(imu, "path");
  src->format = imu.Choice("format", "auto", {"auto", "wheelins_bin", "text"});
  src->rate = imu.Number("rate", 0.0, 0.0, kMaxRate);
  src->start_time = imu.Number("start_time", 0.0, -kMaxAbsTime, kMaxAbsTime);
  src->end_time = imu.Number("end_time", -1.0, -kMaxAbsTime, kMaxAbsTime);
  if (src->end_time >= 0.0 && src->end_time < src->start_time) {
    throw imu.Error("end_time", "end_time is before start_time (use a negative value for "
                                "'to the end')");
  }
  src->time_offset = imu.Number("time_offset", 0.0, -kMaxAbsTime, kMaxAbsTime);
  src->max_gap = imu.Number("max_gap", src->max_gap, kMinGap, kMaxGap);
  src->increments = imu.Bool("increments", false);
  src->drop_non_finite = imu.Choice("non_finite", "error", {"error", "drop"}) == "drop";
}

void ReadNative(const ConfigReader& root, RunConfig* cfg) {
  ReadImuSource(root.Child("imu", true), &cfg->imu);

  cfg->truth_path = InputFilePath(root.Child("truth"), "path", "");
  cfg->odometer_path = InputFilePath(root.Child("odometer"), "path", "");
  cfg->output_dir = root.Child("output").Path("dir", "");

  const ConfigReader inst = root.Child("installation");
  const ConfigReader body = root.Child("body");
  if (!root.Has("installation") && !root.Has("body")) {
    throw root.Error("installation",
                     "missing required section (installation for a wheel IMU, or body for "
                     "the ODO/INS baseline)");
  }
  if (root.Has("installation")) {
    WheelInstallation& w = cfg->installation;
    w.C_w0_b = ReadNominalRotation(inst);
    w.axle = inst.Choice("axle_direction", "right", {"right", "left"}) == "right"
                 ? AxleDirection::kRight
                 : AxleDirection::kLeft;
    w.mount_pitch = inst.Number("mount_pitch", 0.0, -kMaxAngleDeg, kMaxAngleDeg) * kDegToRad;
    w.mount_heading = inst.Number("mount_heading", 0.0, -kMaxAngleDeg, kMaxAngleDeg) * kDegToRad;
    w.lever_arm_b = inst.Vector3("lever_arm", Vec3::Zero(), -kMaxLeverArm, kMaxLeverArm);
    w.wheel_radius = inst.Number("wheel_radius", kMinWheelRadius, kMaxWheelRadius);
  }
  if (root.Has("body")) {
    BodyInstallation& b = cfg->body;
    if (body.Has("C_v_b") && body.Has("rpy_v_b")) {
      throw body.Error("C_v_b", "give only one of C_v_b, rpy_v_b");
    }
    body.Ignore("C_v_b");
    if (body.Has("C_v_b")) {
      b.C_v_b = body.Matrix3("C_v_b");
      CheckRotation(body, "C_v_b", b.C_v_b);
    } else {
      b.C_v_b = EulerToMatrix<double>(
          body.Vector3("rpy_v_b", Vec3::Zero(), -kMaxAngleDeg, kMaxAngleDeg) * kDegToRad);
    }
    b.lever_arm_b = body.Vector3("lever_arm", Vec3::Zero(), -kMaxLeverArm, kMaxLeverArm);
  }

  const ConfigReader noise = root.Child("imu_noise", true);
  ImuNoise& n = cfg->imu_noise;
  n.arw = noise.Number("arw", 0.0, kMaxNoise) * kDegPerSqrtHourToRadPerSqrtSec;
  n.vrw = noise.Number("vrw", 0.0, kMaxNoise) * kMPerSecPerSqrtHourToMPerSecPerSqrtSec;
  n.gb_std = noise.Number("gb_std", 0.0, kMaxNoise) * kDegPerHourToRadPerSec;
  n.ab_std = noise.Number("ab_std", 0.0, kMaxNoise) * kMilliGalToMPerSec2;
  n.gs_std = noise.Number("gs_std", 0.0, kMaxNoise) * kPpm;
  n.as_std = noise.Number("as_std", 0.0, kMaxNoise) * kPpm;
  n.corr_time = noise.Number("corr_time", n.corr_time / kSecondsPerHour, kMinGap / kSecondsPerHour,
                             kMaxCorrTimeHours) *
                kSecondsPerHour;

  const ConfigReader init = root.Child("initial");
  InitialConditions& ic = cfg->initial;
  ic.position_n = init.Vector3("position", ic.position_n);
  ic.position_std = init.Vector3("position_std", ic.position_std, 0.0, kMaxStd);
  ic.velocity_std = init.Vector3("velocity_std", ic.velocity_std, 0.0, kMaxStd);
  ic.attitude_std =
      init.Vector3("attitude_std", ic.attitude_std * kRadToDeg, 0.0, kMaxAngleDeg) * kDegToRad;
  if (init.Has("attitude_rpy")) {
    ic.attitude_rpy =
        init.Vector3("attitude_rpy", Vec3::Zero(), -kMaxAngleDeg, kMaxAngleDeg) * kDegToRad;
  }
  init.Ignore("attitude_rpy");
  if (init.Has("vehicle_heading")) {
    ic.vehicle_heading = init.Number("vehicle_heading", -kMaxAngleDeg, kMaxAngleDeg) * kDegToRad;
  }
  init.Ignore("vehicle_heading");
  ic.static_duration = init.Number("static_duration", 0.0, 0.0, kMaxInterval);

  const ConfigReader mech = root.Child("mechanization");
  MechanizationOptions& m = cfg->mechanization;
  m.gravity = mech.Number("gravity", m.gravity, kMinGravity, kMaxGravity);
  m.earth_rotation = mech.Bool("earth_rotation", m.earth_rotation);
  m.latitude = mech.Number("latitude", 0.0, -kMaxLatitudeDeg, kMaxLatitudeDeg) * kDegToRad;

  const ConfigReader upd = root.Child("updates");
  cfg->wheel_speed_std = upd.Vector3("wheel_speed_std", cfg->wheel_speed_std, 0.0, kMaxStd);
  cfg->update_interval = upd.Number("interval", cfg->update_interval, 0.0, kMaxInterval);
  cfg->speed_window = upd.Number("speed_window", cfg->speed_window, 0.0, kMaxInterval);
  if (!(cfg->speed_window > 0.0)) {
    throw upd.Error("speed_window",
                    "must be > 0 s: the wheel speed is the gyro averaged over this window, and "
                    "an empty window would disable every wheel update (a window shorter than "
                    "the sample interval uses the latest sample)");
  }
  cfg->wheel_speed_gyro_compensation =
      upd.Bool("wheel_speed_gyro_compensation", cfg->wheel_speed_gyro_compensation);
  cfg->wheel_speed_in_wheel_plane =
      upd.Bool("wheel_speed_in_wheel_plane", cfg->wheel_speed_in_wheel_plane);
}

// The original Wheel-INS layout (i2Nav-WHU/Wheel-INS config/*.yaml). All the
// keys its loader requires are required here too.
void ReadOriginal(const ConfigReader& root, RunConfig* cfg) {
  cfg->original_layout = true;
  ImuSource& src = cfg->imu;
  src.path = InputFilePath(root, "imupath");
  src.format = "wheelins_bin";  // the original reads binary files only
  cfg->output_dir = root.Path("outputpath");
  root.Integer("imudatalen", kOriginalImuDataLen, kOriginalImuDataLen, kOriginalImuDataLen);
  if (!root.Has("imudatalen")) throw root.Error("imudatalen", "missing required key");
  src.rate = root.Number("imudatarate", 0.0, kMaxRate);
  src.start_time = root.Number("starttime", -kMaxAbsTime, kMaxAbsTime);
  src.end_time = root.Number("endtime", -kMaxAbsTime, kMaxAbsTime);
  if (src.end_time >= 0.0 && src.end_time < src.start_time) {
    throw root.Error("endtime", "endtime is before starttime (negative = to the end)");
  }

  InitialConditions& ic = cfg->initial;
  ic.position_std = root.Vector3("initposstd", Vec3::Zero(), 0.0, kMaxStd);
  if (!root.Has("initposstd")) throw root.Error("initposstd", "missing required key");
  ic.velocity_std = root.Vector3("initvelstd", Vec3::Zero(), 0.0, kMaxStd);
  if (!root.Has("initvelstd")) throw root.Error("initvelstd", "missing required key");
  ic.attitude_std = root.Vector3("initattstd", Vec3::Zero(), 0.0, kMaxAngleDeg) * kDegToRad;
  if (!root.Has("initattstd")) throw root.Error("initattstd", "missing required key");

  const ConfigReader noise = root.Child("imunoise", true);
  ImuNoise& n = cfg->imu_noise;
  n.arw = noise.Number("arw", 0.0, kMaxNoise) * kDegPerSqrtHourToRadPerSqrtSec;
  n.vrw = noise.Number("vrw", 0.0, kMaxNoise) * kMPerSecPerSqrtHourToMPerSecPerSqrtSec;
  n.gb_std = noise.Number("gbstd", 0.0, kMaxNoise) * kDegPerHourToRadPerSec;
  n.ab_std = noise.Number("abstd", 0.0, kMaxNoise) * kMilliGalToMPerSec2;
  n.gs_std = noise.Number("gsstd", 0.0, kMaxNoise) * kPpm;
  n.as_std = noise.Number("asstd", 0.0, kMaxNoise) * kPpm;
  n.corr_time =
      noise.Number("corrtime", kMinGap / kSecondsPerHour, kMaxCorrTimeHours) * kSecondsPerHour;

  // MisalignAngle [roll, pitch, heading] deg: pitch and heading are the
  // mounting angles; a roll about the axle only shifts the wheel angle.
  WheelInstallation& w = cfg->installation;
  const Vec3 misalign = root.Vector3("MisalignAngle");
  for (int i = 0; i < 3; ++i) {
    if (std::abs(misalign[i]) > kMaxAngleDeg) {
      throw root.Error("MisalignAngle", "element " + std::to_string(i) + " is out of range " +
                                            FormatRange(-kMaxAngleDeg, kMaxAngleDeg));
    }
  }
  if (misalign.x() != 0.0) {
    LOG(INFO) << root.file() << ": MisalignAngle roll " << misalign.x()
              << " deg ignored (a roll about the axle only shifts the wheel angle)";
  }
  w.C_w0_b = Mat3::Identity();  // original layout: IMU x along the axle
  w.axle = AxleDirection::kRight;  // the original uses v = -r * gyro_x
  w.mount_pitch = misalign.y() * kDegToRad;
  w.mount_heading = misalign.z() * kDegToRad;
  w.lever_arm_b = root.Vector3("WheelLA");
  if ((w.lever_arm_b.cwiseAbs().array() > kMaxLeverArm).any()) {
    throw root.Error("WheelLA", "a component is out of range " +
                                    FormatRange(-kMaxLeverArm, kMaxLeverArm));
  }
  cfg->wheel_speed_std = root.Vector3("ODO_std");
  if ((cfg->wheel_speed_std.array() < 0.0).any()) {
    throw root.Error("ODO_std", "standard deviations must be >= 0");
  }
  cfg->update_interval = root.Number("ODO_dt", 0.0, kMaxInterval);
  w.wheel_radius = root.Number("Wheel_Radius", kMinWheelRadius, kMaxWheelRadius);
  if (!root.Has("ifCompVel")) throw root.Error("ifCompVel", "missing required key");
  cfg->wheel_speed_gyro_compensation = root.Bool("ifCompVel", false);
}

}  // namespace

bool IsOriginalWheelInsLayout(const ConfigReader& root) {
  return root.Has("imupath") || root.Has("imunoise");
}

RunConfig LoadRunConfig(const ConfigReader& root,
                        const std::vector<std::string>& module_sections) {
  RunConfig cfg;
  cfg.config_path = root.file();
  cfg.imu.config_file = root.file();
  for (const auto& s : module_sections) root.Ignore(s);
  if (IsOriginalWheelInsLayout(root)) {
    ReadOriginal(root, &cfg);
  } else {
    ReadNative(root, &cfg);
  }
  root.CheckNoUnknownKeys();
  return cfg;
}

RunConfig LoadRunConfig(const std::string& path,
                        const std::vector<std::string>& module_sections) {
  return LoadRunConfig(ConfigReader::Load(path), module_sections);
}

}  // namespace wheelins
