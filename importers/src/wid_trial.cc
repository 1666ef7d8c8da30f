// WID trial import; what is estimated and how is in wid_trial.h.
#include "wheelins/importers/wid_trial.h"

#include <cmath>
#include <filesystem>
#include <sstream>

#include <glog/logging.h>

#include "wheelins/core/error.h"

namespace wheelins {
namespace importers {
namespace {

constexpr const char* kGnssFile = "GNSS.csv";
constexpr const char* kCsvExtension = ".csv";
constexpr double kTwoPi = 2.0 * kPi;

}  // namespace

WidImuImport ImportWidImu(const std::string& trial_dir, const std::string& imu_name,
                          const WidImportOptions& o) {
  namespace fs = std::filesystem;
  WidImuImport imp;
  imp.imu_path = (fs::path(trial_dir) / (imu_name + kCsvExtension)).string();
  imp.gnss_path = (fs::path(trial_dir) / kGnssFile).string();
  if (!fs::is_directory(trial_dir)) throw InputError(trial_dir, "", "trial folder not found");

  imp.recording = ReadXsensDotCsv(imp.imu_path);
  ImuCheckOptions check;
  check.max_gap = o.max_gap;
  imp.max_gap = o.max_gap;
  // Messages (gaps, non-finite rows) name the file line of the kept row.
  RecordLocator where;
  where.kind = "line";
  where.numbers = imp.recording.lines;
  imp.imu = ValidateImu(imp.imu_path, imp.recording.samples, check, where);

  imp.gnss = ReadWidGnssCsv(imp.gnss_path, o.gnss);
  imp.reference = ToLocalNed(imp.gnss, &imp.origin);
  if (imp.reference.size() < 3)
    throw InputError(imp.gnss_path, "", "fewer than 3 reference epochs: cannot align");

  imp.axle = estimation::DetectAxle(imp.imu.samples);
  if (o.axle_axis) {
    imp.axle.axis = *o.axle_axis;
    imp.axle.C_w0_b = estimation::AxleAxisRotation(imp.axle.axis);
    imp.axle.axle_b = imp.axle.C_w0_b.transpose() * Vec3::UnitX();
  }
  if (o.axle_direction) imp.axle.direction = *o.axle_direction;
  imp.kind = o.kind;
  if (imp.kind == ImuKind::kAuto)
    imp.kind = std::abs(imp.axle.net_angle) >= kMinWheelRevolutions * kTwoPi ? ImuKind::kWheel
                                                                              : ImuKind::kBody;

  if (imp.kind == ImuKind::kWheel) {
    imp.alignment = EstimateTimeOffset(WheelSpeedMagnitude(imp.imu.samples, imp.axle.axle_b, o.radius),
                                       ReferenceHorizontalSpeed(imp.reference), o.alignment);
  } else {
    if (imp.gnss.gyro_rate.empty())
      throw InputError(imp.gnss_path, "", "no Gyro_X/Y/Z columns: cannot align a body IMU");
    imp.alignment = EstimateTimeOffset(AngularRateMagnitude(imp.imu.samples),
                                       ScalarSeries{imp.gnss.gyro_t, imp.gnss.gyro_rate}, o.alignment);
  }
  if (!(imp.alignment.peak_correlation >= o.alignment.min_peak_correlation)) {
    std::ostringstream msg;
    msg << "time alignment failed: the peak correlation of the "
        << (imp.kind == ImuKind::kWheel ? "wheel speed with the reference speed"
                                        : "angular rate with the reference gyro (GNSS.csv)")
        << " is " << imp.alignment.peak_correlation << ", below "
        << o.alignment.min_peak_correlation
        << " (AlignmentOptions::min_peak_correlation): the two recordings do not describe the "
           "same motion (corrupt rows, a wrong file or IMU name?)";
    throw InputError(imp.imu_path, "", msg.str());
  }
  const double L = imp.alignment.offset;
  imp.first_motion_ref = estimation::FirstMotionTime(imp.reference, o.motion_distance);
  imp.imu_standstill = estimation::ImuStandstillAtStart(imp.imu.samples);
  imp.static_end_sensor =
      imp.imu_standstill.found ? imp.imu_standstill.end : imp.imu.samples.front().t;
  imp.heading = estimation::InitialHeading(imp.reference, o.heading_distance);
  if (imp.kind == ImuKind::kWheel) {
    imp.implied_radius =
        estimation::ImpliedRadius(imp.imu.samples, imp.axle.axle_b, L, imp.reference, imp.static_end_sensor);
    imp.lever_arm = estimation::EstimateLeverArm(imp.imu.samples, imp.axle.axle_b, o.lever_arm_min_rate);
    if (o.estimate_mount)
      imp.mount = estimation::EstimateMountAngles(imp.imu.samples, imp.axle, imp.static_end_sensor,
                                      o.lever_arm_min_rate);
    imp.reference_at_rest =
        MeasureReferenceAtRest(imp.imu.samples, imp.axle.axle_b, imp.implied_radius.spin_bias,
                               o.radius, L, imp.reference);
  } else {
    imp.body_mount = estimation::EstimateBodyMount(imp.imu.samples, L, imp.reference, imp.static_end_sensor);
  }
  imp.checks = CheckImport(imp, o.radius);
  for (const ImportCheck& c : imp.checks)
    if (!c.ok) LOG(WARNING) << imp.imu_path << ": check " << c.name << " failed: " << c.detail;
  return imp;
}

OdoSeries WheelOdometer(const WidImuImport& wheel, double radius) {
  OdoSeries odo;
  odo.reserve(wheel.imu.samples.size());
  const double sign = AxleSign(wheel.axle.direction);
  for (const ImuSample& s : wheel.imu.samples) {
    const double spin = wheel.axle.axle_b.dot(s.gyro) - wheel.implied_radius.spin_bias;
    odo.push_back({s.t - wheel.alignment.offset, sign * radius * spin});
  }
  return odo;
}

std::string Summary(const WidImuImport& imp) {
  std::ostringstream os;
  const DotRecording& r = imp.recording;
  os << "IMU file      " << Summary(r) << "\n";
  os << "IMU gaps      " << imp.imu.gaps.size() << " interval(s) longer than the gap limit";
  for (std::size_t i = 0; i < imp.imu.gaps.size() && i < 5; ++i)
    os << (i ? ", " : ": ") << imp.imu.gaps[i].length() << " s at t=" << imp.imu.gaps[i].t_begin;
  os << "\n";
  os << "reference     " << Summary(imp.gnss) << "\n";
  os << "kind          " << (imp.kind == ImuKind::kWheel ? "wheel IMU" : "body IMU") << "\n";
  const char* axis_name[] = {"x", "y", "z"};
  os << "spin axis     +" << axis_name[imp.axle.axis] << " (" << 100.0 * imp.axle.energy_fraction
     << " % of the gyro energy, net angle " << imp.axle.net_angle << " rad -> axle direction "
     << (imp.axle.direction == AxleDirection::kRight ? "right" : "left") << ")\n";
  const AlignmentResult& a = imp.alignment;
  os << "time offset   L = " << a.offset << " s (t_ref = t_imu - L; time_offset " << -a.offset
     << " s), peak correlation " << a.peak_correlation << ", halves " << a.offset_first_half
     << " s / " << a.offset_second_half << " s (difference " << a.HalfDifference()
     << " s, peaks " << a.peak_first_half << " / " << a.peak_second_half << "), overlap "
     << a.overlap << " s\n";
  os << "standstill    " << (imp.imu_standstill.found ? "" : "(none at the start) ")
     << "static until t_imu = " << imp.static_end_sensor
     << " s (from the IMU: rms |omega - b| below "
     << imp.imu_standstill.gyro_threshold * kRadToDeg << " deg/s); the reference moves from t_ref = "
     << imp.first_motion_ref << " s\n";
  if (imp.heading.found)
    os << "heading       " << imp.heading.heading * kRadToDeg
       << " deg, from the reference track: direction of the first " << imp.heading.distance
       << " m of motion (GNSS antenna, about 1 deg uncertain)\n";
  else
    os << "heading       not found: the reference never moves far enough\n";
  if (imp.kind == ImuKind::kWheel) {
    const estimation::RadiusEstimate& rr = imp.implied_radius;
    os << "radius        implied " << rr.radius << " m = reference distance "
       << rr.reference_distance << " m / wheel angle " << rr.wheel_angle
       << " rad (spin bias " << rr.spin_bias * kRadToDeg << " deg/s removed)\n";
    const estimation::LeverArmEstimate& l = imp.lever_arm;
    os << "lever arm     " << (l.valid ? "" : "(no fit) ") << "l_b = [" << l.lever_arm_b.transpose()
       << "] m, |l| = " << l.lever_arm_b.norm() << " m from the centripetal acceleration ("
       << l.samples << " samples, rms residual " << l.rms_residual << " m/s^2)\n";
    const estimation::MountEstimate& m = imp.mount;
    os << "mount angles  " << (m.valid ? "" : "(not estimated) ") << "pitch "
       << m.mount_pitch * kRadToDeg << " deg, heading " << m.mount_heading * kRadToDeg
       << " deg: spin axis a_b = [" << m.spin_axis_b.transpose() << "], "
       << m.tilt * kRadToDeg << " deg from the nominal axle (" << m.samples << " samples)\n";
  } else {
    const estimation::BodyMountEstimate& b = imp.body_mount;
    os << "body mount    rpy(C_v_b) = [" << (b.rpy_b_in_v * kRadToDeg).transpose()
       << "] deg (levelled at the standstill, forward axis from the acceleration, correlation "
       << b.fit_correlation << ")\n";
  }
  os << FormatChecks(imp.checks);
  return os.str();
}

}  // namespace importers
}  // namespace wheelins
