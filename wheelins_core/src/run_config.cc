// LoadRunConfig (wheelins/core/config.h): the run configuration in the
// native layout and the original Wheel-INS layout, read through ConfigReader
// (config_reader.cc). The keys, units, defaults and ranges are documented in
// docs/config.md; this file and config_reader.cc are the only places where
// configuration units are converted (constants of wheelins/core/conventions.h).
#include <glog/logging.h>

#include <cmath>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "config_text.h"
#include "wheelins/core/config.h"
#include "wheelins/core/error.h"

namespace wheelins {

using config_internal::FormatRange;
using config_internal::Trim;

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

  ReadSharedRunSections(root, cfg);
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

void ReadSharedRunSections(const ConfigReader& root, RunConfig* cfg) {
  const ConfigReader mech = root.Child("mechanization");
  MechanizationOptions& m = cfg->mechanization;
  m.gravity = mech.Number("gravity", m.gravity, kMinGravity, kMaxGravity);
  m.earth_rotation = mech.Bool("earth_rotation", m.earth_rotation);
  m.latitude =
      mech.Number("latitude", m.latitude * kRadToDeg, -kMaxLatitudeDeg, kMaxLatitudeDeg) * kDegToRad;

  const ConfigReader upd = root.Child("updates");
  cfg->wheel_speed_std = upd.Vector3("wheel_speed_std", cfg->wheel_speed_std, 0.0, kMaxStd);
  cfg->update_interval = upd.Number("interval", cfg->update_interval, 0.0, kMaxInterval);
  if (upd.Has("clock_anchor")) {
    cfg->update_clock_anchor = upd.Number("clock_anchor", 0.0, -kMaxAbsTime, kMaxAbsTime);
  }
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
