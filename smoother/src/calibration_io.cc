// The calibration's input and output (calibration.h): its options
// (docs/config.md, section calibration), the wheel-centre reference
// (truth file or TUM), calibration.json and the calibrated config. The
// calibration itself is in calibration.cc.
#include <yaml-cpp/yaml.h>

#include <filesystem>
#include <fstream>
#include <sstream>

#include "wheelins/core/error.h"
#include "wheelins/core/io.h"
#include "wheelins/core/output_file.h"
#include "wheelins/core/rotation.h"
#include "wheelins/smoother/calibration.h"

namespace wheelins {
namespace smoother {
namespace {

constexpr char kTruthMagic[] = "# wheelins-truth";

}  // namespace

CalibrationOptions ReadCalibrationOptions(const ConfigReader& c) {
  constexpr double kMaxBandwidth = 1.0e6;  // [s]
  CalibrationOptions o;
  o.covariance = c.Choice("covariance", "hac", {"hac", "white"}) == "hac" ? CovarianceModel::kHac
                                                                            : CovarianceModel::kWhite;
  o.hac_bandwidth_s = c.Number("hac_bandwidth", o.hac_bandwidth_s, 0.0, kMaxBandwidth);
  o.speed_window_s = c.Number("speed_window", o.speed_window_s, 0.0, kMaxBandwidth);
  const std::string plane = c.Choice("speed_in_wheel_plane", "auto", {"auto", "true", "false"});
  o.speed_in_wheel_plane = plane == "auto" ? WheelPlaneSpeed::kAuto
                                           : (plane == "true" ? WheelPlaneSpeed::kOn : WheelPlaneSpeed::kOff);
  constexpr double kMaxNonorthogonality = 10.0;  // [deg]
  o.weak_lever_arm_std = c.Number("weak_lever_arm_std", o.weak_lever_arm_std, 0.0, 1.0);
  o.weak_mount_std_deg = c.Number("weak_mount_std", o.weak_mount_std_deg, 0.0, 90.0);
  o.weak_radius_std = c.Number("weak_radius_std", o.weak_radius_std, 0.0, 1.0);
  o.gyro_nonorthogonality_deg = c.Number("gyro_nonorthogonality", o.gyro_nonorthogonality_deg,
                                         0.0, kMaxNonorthogonality);
  return o;
}

ReferenceFormat ParseReferenceFormat(const std::string& name, const std::string& flag) {
  for (const ReferenceFormat f :
       {ReferenceFormat::kAuto, ReferenceFormat::kTruth, ReferenceFormat::kTum, ReferenceFormat::kGnss}) {
    if (name == ReferenceFormatName(f)) return f;
  }
  throw InputError(flag, "", "'" + name + "' is not a reference format (auto, truth, tum, gnss)");
}

std::string ReferenceFormatName(ReferenceFormat format) {
  switch (format) {
    case ReferenceFormat::kTruth:
      return "truth";
    case ReferenceFormat::kTum:
      return "tum";
    case ReferenceFormat::kGnss:
      return "gnss";
    case ReferenceFormat::kAuto:
      break;
  }
  return "auto";
}

ReferenceFormat DetectReferenceFormat(const std::string& path) {
  // Field counts of the formats (header of DetectReferenceFormat).
  constexpr int kTumFields = 8;
  constexpr int kGnssFields = 7;
  constexpr int kGnssVelocityFields = 13;
  std::ifstream in(path);
  if (!in) throw InputError(path, "", "cannot open the reference file");
  std::string line;
  for (int number = 1; std::getline(in, line); ++number) {
    if (number == 1 && line.rfind(kTruthMagic, 0) == 0) return ReferenceFormat::kTruth;
    const std::size_t first = line.find_first_not_of(" \t\r");
    if (first == std::string::npos || line[first] == '#') continue;
    for (char& c : line) {
      if (c == ',' || c == ';' || c == '\t' || c == '\r') c = ' ';
    }
    std::istringstream fields(line);
    int count = 0;
    for (std::string f; fields >> f;) ++count;
    if (count == kTumFields) return ReferenceFormat::kTum;
    if (count == kGnssFields || count == kGnssVelocityFields) return ReferenceFormat::kGnss;
    throw InputError(path, "line " + std::to_string(number),
                     "cannot tell the reference's format from " + std::to_string(count) +
                         " fields: 8 is TUM (t x y z qx qy qz qw), 7 or 13 the KF-GINS GNSS file "
                         "(t lat lon h std_n std_e std_d); or give --reference_format");
  }
  throw InputError(path, "", "the reference file has no data line");
}

TruthSeries ReadWheelCentreReference(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw InputError(path, "", "cannot open the reference file");
  std::string first;
  std::getline(in, first);
  if (first.rfind(kTruthMagic, 0) == 0) {
    const TruthDescription d = ReadTruthDescription(path);
    if (d.point != TruthDescription().point) {
      throw InputError(path, "line '# point: " + d.point + "'",
                       "the reference must be the wheel centre's trajectory, this truth file holds "
                       "the " + d.point + " (its offset from the wheel would be taken into the "
                       "lever arm)");
    }
    return ReadTruth(path);
  }
  const Trajectory tum = ReadTrajectory(path, TrajectoryFormat::kTum);
  if (tum.size() < 2) throw InputError(path, "", "the TUM reference has fewer than 2 rows");
  TruthSeries out(tum.size());
  for (std::size_t i = 0; i < tum.size(); ++i) {
    out[i].t = tum[i].t;
    out[i].p_wheel_n = tum[i].p_n;
  }
  for (std::size_t i = 0; i < out.size(); ++i) {
    const std::size_t a = i == 0 ? 0 : i - 1, b = std::min(i + 1, out.size() - 1);
    out[i].v_wheel_n = (out[b].p_wheel_n - out[a].p_wheel_n) / (out[b].t - out[a].t);
  }
  return out;
}

namespace {
void JsonArray(std::ostringstream& os, const Eigen::VectorXd& v, int from, int count) {
  os << "[";
  for (int i = 0; i < count; ++i) os << (i ? ", " : "") << v[from + i];
  os << "]";
}
// ["a", "b"] (the names are plain identifiers, nothing to escape).
void JsonStrings(std::ostringstream& os, const std::vector<std::string>& v) {
  os << "[";
  for (std::size_t i = 0; i < v.size(); ++i) os << (i ? ", " : "") << "\"" << v[i] << "\"";
  os << "]";
}
}  // namespace

std::string CalibrationJson(const CalibrationResult& r) {
  std::ostringstream os;
  os.precision(10);
  const int n = static_cast<int>(r.names.size());
  os << "{\n";
  const auto scalar = [&](const char* name, int i) {
    os << "  \"" << name << "\": " << r.value[i] << ",\n";
    os << "  \"" << name << "_std\": " << r.std[i] << ",\n";
  };
  scalar("mount_pitch_deg", kCalMountPitch);
  scalar("mount_heading_deg", kCalMountHeading);
  os << "  \"lever_arm_m\": ";
  JsonArray(os, r.value, kCalLever, 3);
  os << ",\n  \"lever_arm_m_std\": ";
  JsonArray(os, r.std, kCalLever, 3);
  os << ",\n";
  scalar("radius_m", kCalRadius);
  if (n > kCalTimeOffset && r.names[kCalTimeOffset] == "time_offset_s") {
    scalar("time_offset_s", kCalTimeOffset);
  }
  if (r.reference_format == "gnss") {
    os << "  \"antenna_lever_arm_m\": [" << r.antenna_lever_arm_v.x() << ", "
       << r.antenna_lever_arm_v.y() << ", " << r.antenna_lever_arm_v.z() << "],\n";
    os << "  \"antenna_lever_arm_estimated\": "
       << (r.antenna_lever_arm_estimated ? "true" : "false") << ",\n";
    if (r.antenna_lever_arm_estimated) {
      os << "  \"antenna_lever_arm_m_std\": ";
      JsonArray(os, r.std, kCalAntennaLever, 3);
      os << ",\n";
    }
  }
  os << "  \"std_white\": ";
  JsonArray(os, r.std_white, 0, static_cast<int>(r.std_white.size()));
  os << ",\n  \"covariance\": \"" << r.covariance_model << "\",\n";
  os << "  \"hac_bandwidth_s\": " << r.hac_bandwidth_s << ",\n";
  os << "  \"residuals\": {";
  for (std::size_t i = 0; i < r.residual_kinds.size(); ++i) {
    const ResidualKindStats& k = r.residual_kinds[i];
    os << (i ? ",\n    " : "\n    ") << "\"" << k.kind << "\": {\"blocks\": " << k.blocks
       << ", \"mean_square\": " << k.mean_square << ", \"dof_fraction\": " << k.dof_fraction
       << ", \"lag1_correlation\": " << k.lag1_correlation << ", \"from_residuals\": "
       << (k.from_residuals ? "true" : "false") << "}";
  }
  os << "},\n";
  os << "  \"parameters\": ";
  JsonStrings(os, r.names);
  os << ",\n  \"correlation\": [";
  for (int i = 0; i < n; ++i) {
    os << (i ? ",\n    " : "\n    ");
    JsonArray(os, r.correlation.row(i).transpose(), 0, n);
  }
  os << "],\n  \"information_eigenvalues\": ";
  JsonArray(os, r.information_eigenvalues, 0, static_cast<int>(r.information_eigenvalues.size()));
  os << ",\n  \"unobservable\": ";
  JsonStrings(os, r.unobservable);
  os << ",\n  \"weakly_determined\": ";
  JsonStrings(os, r.weakly_determined);
  os << ",\n";
  os << "  \"initial_cost\": " << r.initial_cost << ",\n";
  os << "  \"final_cost\": " << r.final_cost << ",\n";
  os << "  \"with_reference\": " << (r.with_reference ? "true" : "false") << ",\n";
  os << "  \"reference_format\": \"" << r.reference_format << "\",\n";
  os << "  \"reference_nodes\": " << r.reference_nodes << ",\n";
  os << "  \"yaw_misfit_deg\": " << r.yaw_misfit_deg << ",\n";
  const GuessAlignment& a = r.guess_alignment;
  os << "  \"guess_drift_pct\": " << 100.0 * a.drift << ",\n";
  os << "  \"guess_max_error_m\": " << a.max_error_m << ",\n";
  os << "  \"reference_distance_m\": " << a.distance_m << ",\n";
  os << "  \"aligned_nodes\": " << a.aligned << ",\n";
  os << "  \"max_heading_correction_deg\": " << a.max_heading_correction * kRadToDeg << ",\n";
  os << "  \"origin_offset_m\": [" << r.origin_offset.x() << ", " << r.origin_offset.y() << ", "
     << r.origin_offset.z() << "],\n";
  os << "  \"guess\": {\"mount_pitch_deg\": " << r.guess.mount_pitch * kRadToDeg
     << ", \"mount_heading_deg\": " << r.guess.mount_heading * kRadToDeg
     << ", \"lever_arm_m\": [" << r.guess.lever_arm_b.x() << ", " << r.guess.lever_arm_b.y()
     << ", " << r.guess.lever_arm_b.z() << "], \"radius_m\": " << r.guess.wheel_radius << "},\n";
  os << "  \"nodes\": " << r.nodes << ",\n";
  os << "  \"iterations\": " << r.iterations << ",\n";
  os << "  \"termination\": \"" << r.termination << "\",\n";
  os << "  \"notes\": \"" << r.notes << "\"\n}\n";
  return os.str();
}

void WriteCalibratedConfig(const RunConfig& run, const CalibrationResult& r,
                           const std::string& out_path) {
  YAML::Node root = YAML::LoadFile(run.config_path);
  const WheelInstallation& w = r.installation;
  const auto vec = [](const Vec3& v) {
    YAML::Node n(YAML::NodeType::Sequence);
    for (int i = 0; i < 3; ++i) n.push_back(v[i]);
    n.SetStyle(YAML::EmitterStyle::Flow);
    return n;
  };
  if (run.original_layout) {
    Vec3 misalign(0.0, w.mount_pitch * kRadToDeg, w.mount_heading * kRadToDeg);
    if (root["MisalignAngle"] && root["MisalignAngle"].size() == 3) {
      misalign.x() = root["MisalignAngle"][0].as<double>();
    }
    root["MisalignAngle"] = vec(misalign);
    root["WheelLA"] = vec(w.lever_arm_b);
    root["Wheel_Radius"] = w.wheel_radius;
    root["imupath"] = run.imu.path;
    if (root["outputpath"]) root["outputpath"] = run.output_dir.empty() ? "./" : run.output_dir;
  } else {
    YAML::Node inst = root["installation"];
    inst["mount_pitch"] = w.mount_pitch * kRadToDeg;
    inst["mount_heading"] = w.mount_heading * kRadToDeg;
    inst["lever_arm"] = vec(w.lever_arm_b);
    inst["wheel_radius"] = w.wheel_radius;
    root["imu"]["path"] = run.imu.path;
    if (root["truth"] && root["truth"]["path"]) root["truth"]["path"] = run.truth_path;
    if (root["odometer"] && root["odometer"]["path"]) root["odometer"]["path"] = run.odometer_path;
    if (root["output"] && root["output"]["dir"]) root["output"]["dir"] = run.output_dir;
  }
  // The antenna lever arm estimated against a GNSS reference, and the GNSS
  // file's path made absolute like the others.
  if (root["gnss"] && root["gnss"].IsMap()) {
    YAML::Node g = root["gnss"];
    if (r.antenna_lever_arm_estimated) g["lever_arm"] = vec(r.antenna_lever_arm_v);
    if (g["path"]) {
      const std::filesystem::path p = g["path"].as<std::string>();
      if (p.is_relative()) {
        g["path"] = (std::filesystem::absolute(run.config_path).parent_path() / p)
                        .lexically_normal()
                        .string();
      }
    }
  }
  // wheelins_run does not know the calibration's own section.
  if (root["calibration"]) root.remove("calibration");
  YAML::Emitter em;
  em.SetDoublePrecision(12);
  em << root;
  WriteTextFile(out_path, "# " + run.config_path + " with the installation from wheelins_calibrate\n" +
                              em.c_str() + "\n");
}

}  // namespace smoother
}  // namespace wheelins
