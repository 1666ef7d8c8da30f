// Dataset folder writer; the layout is in wid_dataset.h.
#include "wheelins/importers/wid_dataset.h"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <iomanip>
#include <sstream>

#include "wheelins/core/error.h"
#include "wheelins/core/gnss_io.h"
#include "wheelins/core/io.h"
#include "wheelins/core/output_file.h"

namespace wheelins {
namespace importers {
namespace {

constexpr const char* kImuFile = "imu.bin";
constexpr const char* kTruthFile = "truth.txt";
constexpr const char* kOdoFile = "odometer.txt";
constexpr const char* kGnssFile = kWidGnssFileName;
constexpr const char* kConfigFile = "config.yaml";
constexpr const char* kSummaryFile = "import_summary.txt";
constexpr int kPrecision = 9;
// Decimals of the origin's latitude and longitude [deg] (1e-12 deg = 0.1 um)
// and height [m] in the config, as gnss.txt writes them.
constexpr int kOriginAngleDecimals = 12;
constexpr int kOriginHeightDecimals = 6;

std::string Vec(const Vec3& v) {
  std::ostringstream os;
  os << std::setprecision(kPrecision) << "[" << v.x() << ", " << v.y() << ", " << v.z() << "]";
  return os.str();
}

double NominalRate(const ImuSeries& s) {
  std::vector<double> dt;
  for (const ImuSample& x : s)
    if (x.dt > 0.0) dt.push_back(x.dt);
  if (dt.empty()) return 0.0;
  std::nth_element(dt.begin(), dt.begin() + dt.size() / 2, dt.end());
  return 1.0 / dt[dt.size() / 2];
}

}  // namespace

std::string WidGnssSection(const WidImuImport& imp, const Vec3& gnss_std, std::size_t fixes,
                           const std::string& lever_arm_from) {
  std::ostringstream c;
  c << std::setprecision(kPrecision);
  std::ostringstream origin;
  origin << std::fixed << std::setprecision(kOriginAngleDecimals) << "[" << imp.origin.lat * kRadToDeg
         << ", " << imp.origin.lon * kRadToDeg << ", " << std::setprecision(kOriginHeightDecimals)
         << imp.origin.h << "]";
  c << "gnss:   # GNSS.csv's " << fixes << " RTK update epochs (held rows dropped), KF-GINS "
    << "format, std " << Vec(gnss_std) << " m (n, e, d)\n"
    << "  path: " << kGnssFile << "   # reference clock, like truth.txt\n"
    << "  lever_arm: [0, 0, 0]   # [m] antenna from " << lever_arm_from
    << " in v (x forward, y right, z down):\n"
    << "                         # NOT documented by WID (README: roughly 1 to 1.5 m from any "
       "wheel); zero, not measured\n"
    << "  origin: " << origin.str() << "   # [deg, deg, m] n origin: the reference's first epoch\n";
  return c.str();
}

std::string WidSharedSections(const WidImuImport& imp) {
  std::ostringstream c;
  c << std::setprecision(kPrecision);
  c << "updates:\n"
    << "  wheel_speed_std: [" << kDotWheelSpeedStd << ", " << kDotWheelSpeedStd << ", "
    << kDotWheelSpeedStd << "]   # [m/s] speed, lateral, vertical (DOT on a car wheel)\n";
  c << "mechanization:\n"
    << "  earth_rotation: true\n"
    << "  latitude: " << imp.origin.lat * kRadToDeg << "   # [deg] of the first GNSS epoch\n";
  return c.str();
}

WidDatasetFiles WriteWidDataset(const WidImuImport& imp, const WidDatasetOptions& o,
                                const std::string& output_dir) {
  namespace fs = std::filesystem;
  std::error_code ec;
  fs::create_directories(output_dir, ec);
  if (ec) throw InputError(output_dir, "", "cannot create the output folder: " + ec.message());
  WidDatasetFiles files;
  const fs::path dir(output_dir);
  files.imu = (dir / kImuFile).string();
  files.truth = (dir / kTruthFile).string();
  files.config = (dir / kConfigFile).string();
  files.summary = (dir / kSummaryFile).string();

  // First: its std is checked (a bad --gnss_std leaves no partial dataset).
  files.gnss = (dir / kGnssFile).string();
  const std::vector<GnssFix> gnss = ToGnssFixes(imp.gnss, o.gnss_std);
  WriteGnssFile(files.gnss, gnss);
  WriteWheelInsImuBinary(files.imu, imp.imu.samples);
  // The GNSS antenna; its course over ground is not a vehicle heading.
  TruthDescription truth_description;
  truth_description.point = "GNSS antenna";
  truth_description.has_heading = false;
  WriteTruth(files.truth, imp.reference, truth_description);
  const bool body = imp.kind == ImuKind::kBody;
  if (body && o.odometer) {
    files.odometer = (dir / kOdoFile).string();
    WriteOdometer(files.odometer, WheelOdometer(*o.odometer, o.radius), OdoFileFormat::kText);
  }

  // Run span in the reference clock.
  const double time_offset = imp.TimeOffset();
  const double start_time = std::max(imp.reference.front().t, imp.imu.samples.front().t + time_offset);
  const double end_time = std::min(imp.reference.back().t, imp.imu.samples.back().t + time_offset);
  const double static_end_ref = imp.static_end_sensor + time_offset;
  const double static_duration = std::max(0.0, static_end_ref - start_time);
  CheckGnssSpan(gnss, start_time, end_time, files.gnss);

  std::ostringstream c;
  c << std::setprecision(kPrecision);
  c << "# wheelins run configuration written by wheelins_import_wid (docs/wid.md).\n"
    << "# Source: " << imp.imu_path << " and " << imp.gnss_path
    << (o.trial_label.empty() ? "" : " (" + o.trial_label + ")") << "\n"
    << "# Clocks: imu.bin is in the sensor clock (first DOT row = 0 s); truth.txt, gnss.txt"
    << (files.odometer.empty() ? "" : ", odometer.txt") << " in the\n"
    << "# reference clock (GNSS.csv row index x row period). t_ref = t_imu - L, L = "
    << imp.alignment.offset << " s\n"
    << "# (cross-correlation, peak " << imp.alignment.peak_correlation << ", halves "
    << imp.alignment.offset_first_half << " / " << imp.alignment.offset_second_half << " s).\n";
  c << "imu:\n"
    << "  path: " << kImuFile << "\n"
    << "  format: wheelins_bin\n"
    << "  rate: " << NominalRate(imp.imu.samples) << "   # [Hz] median of the sample intervals\n"
    << "  time_offset: " << time_offset << "   # [s] = -L, estimated by the importer\n"
    << "  start_time: " << start_time << "   # [s] reference clock: first instant with both\n"
    << "  end_time: " << end_time << "   # [s] reference clock: last instant with both\n"
    << "  max_gap: " << imp.max_gap << "   # [s]\n";
  c << "truth:\n  path: " << kTruthFile << "   # GNSS antenna, update epochs only\n";
  if (o.gnss_section) c << WidGnssSection(imp, o.gnss_std, gnss.size(), "the wheel centre");
  if (!files.odometer.empty()) {
    c << "odometer:\n  path: " << kOdoFile << "   # wheel speed of " << o.odometer->imu_path
      << ", radius " << o.radius << " m\n";
  }
  if (!body) {
    const char* axis_word[] = {"+x", "+y", "+z"};
    Vec3 l = o.lever_arm_b ? *o.lever_arm_b : imp.lever_arm.lever_arm_b;
    const bool estimated = !o.lever_arm_b;
    if (estimated && (!imp.lever_arm.valid || l.norm() < kMinWrittenLeverArm)) l = Vec3::Zero();
    c << "installation:\n"
      << "  axle_axis: \"" << axis_word[imp.axle.axis] << "\"   # detected: "
      << 100.0 * imp.axle.energy_fraction << " % of the gyro energy\n"
      << "  axle_direction: " << (imp.axle.direction == AxleDirection::kRight ? "right" : "left")
      << "   # from the sign of the net wheel angle (" << imp.axle.net_angle << " rad)\n"
      << "  wheel_radius: " << o.radius << "   # [m] (implied by the reference distance: "
      << imp.implied_radius.radius << ")\n"
      << "  lever_arm: " << Vec(l) << "   # [m] "
      << (estimated ? "centripetal fit |l| = " + std::to_string(imp.lever_arm.lever_arm_b.norm()) +
                          " m (zero below " + std::to_string(kMinWrittenLeverArm) + " m)"
                    : std::string("given on the command line"))
      << "\n  mount_pitch: " << imp.mount.mount_pitch * kRadToDeg
      << "   # [deg] " << (imp.mount.valid ? "from the spin axis (principal axis of the gyro)"
                                            : "not estimated")
      << "\n  mount_heading: " << imp.mount.mount_heading * kRadToDeg << "   # [deg] spin axis "
      << imp.mount.tilt * kRadToDeg << " deg from the nominal axle\n";
  } else {
    const Mat3& C = imp.body_mount.C_v_b;
    c << "body:\n"
      << "  C_v_b: [" << Vec(C.row(0).transpose()) << ", " << Vec(C.row(1).transpose()) << ", "
      << Vec(C.row(2).transpose()) << "]   # levelled at the standstill, forward from the\n"
      << "         # acceleration (correlation " << imp.body_mount.fit_correlation << ")\n"
      << "  lever_arm: [0, 0, 0]   # [m] unknown (not documented)\n";
  }
  c << "imu_noise:   # starting values for an Xsens DOT\n"
    << "  arw: " << kDotArwDegPerSqrtHour << "   # [deg/sqrt(h)]\n"
    << "  vrw: " << kDotVrwMPerSecPerSqrtHour << "   # [m/s/sqrt(h)]\n"
    << "  gb_std: " << kDotGyroBiasStdDegPerHour << "   # [deg/h]\n"
    << "  ab_std: " << kDotAccelBiasStdMilliGal << "   # [mGal]\n"
    << "  gs_std: " << kDotScaleStdPpm << "   # [ppm]\n"
    << "  as_std: " << kDotScaleStdPpm << "   # [ppm]\n"
    << "  corr_time: " << kDotCorrTimeHours << "   # [h]\n";
  c << "initial:\n"
    << "  position: [0, 0, 0]   # [m] n origin = first GNSS epoch (antenna, not the wheel)\n";
  if (imp.heading.found)
    c << "  vehicle_heading: " << imp.heading.heading * kRadToDeg
      << "   # [deg] from the reference track: direction of the first " << imp.heading.distance
      << " m of motion\n";
  c << "  static_duration: " << static_duration
    << "   # [s] standstill from start_time, from the IMU (reference: motion from "
    << imp.first_motion_ref << " s)\n";
  c << WidSharedSections(imp);
  // Checked (output_file.h): a full disk or an unwritable folder is an
  // InputError naming the file and the system's reason.
  WriteTextFile(files.config, c.str());
  WriteTextFile(files.summary, Summary(imp));
  return files;
}

}  // namespace importers
}  // namespace wheelins
