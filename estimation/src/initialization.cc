// Initial alignment; the equations are in initialization.h.
#include "wheelins/estimation/initialization.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include <glog/logging.h>

#include "wheelins/core/error.h"

namespace wheelins {
namespace estimation {

std::string ModeName(Mode mode) { return mode == Mode::kWheelImu ? "wheel_imu" : "odo_ins"; }
namespace {
// An axis within ~0.06 deg of the vertical has no usable heading.
constexpr double kMinHorizontalNorm = 1e-3;
// A first window that looks like this is not at rest: a rolling wheel sees
// gravity turn in b (a std of ~7 m/s^2 over a revolution; an idling car's
// front-wheel DOT reads up to 3 m/s^2 at rest); a MEMS gyro bias is a few
// deg/s, far below this rate.
constexpr double kRestMaxAccelStd = 5.0;  // [m/s^2]
constexpr double kRestMaxRate = 0.2;      // [rad/s] (11 deg/s)

}  // namespace

RestPattern FirstWindowRest(const ImuSeries& samples, double t0, double t_end, double window) {
  RestPattern r;
  const double t1 = std::min(t_end, t0 + window);
  double span = 0.0, sum_w2 = 0.0;
  Vec3 sum_w = Vec3::Zero(), sum_f = Vec3::Zero(), sum_f2 = Vec3::Zero();
  for (const ImuSample& s : samples) {
    if (s.t > t1) break;
    if (!(s.dt > 0.0)) continue;
    span += s.dt;
    sum_w += s.gyro * s.dt;
    sum_w2 += s.gyro.squaredNorm() * s.dt;
    sum_f += s.accel * s.dt;
    sum_f2 += s.accel.cwiseAbs2() * s.dt;
  }
  if (!(span > 0.0)) return r;
  r.gyro_mean = sum_w / span;
  r.gyro_rms = std::sqrt(std::max(0.0, sum_w2 / span - r.gyro_mean.squaredNorm()));
  const Vec3 f = sum_f / span;
  r.accel_std = std::sqrt((sum_f2 / span - f.cwiseAbs2()).cwiseMax(0.0).maxCoeff());
  r.at_rest = r.accel_std < kRestMaxAccelStd && r.gyro_mean.norm() < kRestMaxRate;
  return r;
}

Vec3 TiltFromSpecificForce(const Vec3& f_b) {
  const double pitch = std::atan2(f_b.x(), std::hypot(f_b.y(), f_b.z()));
  const double roll = std::atan2(-f_b.y(), -f_b.z());
  return Vec3(roll, pitch, 0.0);
}

double YawForVehicleHeading(double roll, double pitch, double psi_v, const Vec3& axis_b,
                            double axis_heading_offset) {
  const Vec3 a = Ry(pitch) * Rx(roll) * axis_b;
  if (std::hypot(a.x(), a.y()) < kMinHorizontalNorm) {
    throw std::domain_error("the heading axis is vertical");
  }
  return WrapPi(psi_v + axis_heading_offset - std::atan2(a.y(), a.x()));
}

double VehicleHeadingOf(const Mat3& C_n_b, const Vec3& axis_b, double axis_heading_offset) {
  const Vec3 a = C_n_b * axis_b;
  return WrapPi(std::atan2(a.y(), a.x()) - axis_heading_offset);
}

void HeadingAxis(const RunConfig& config, Mode mode, Vec3* axis_b, double* offset) {
  if (mode == Mode::kWheelImu) {
    // The axle; its heading is the vehicle heading + AxleYaw (model_util.h).
    *axis_b = config.installation.axle_b();
    *offset = AxleYaw(config.installation.axle);
  } else {
    *axis_b = config.body.C_v_b.transpose() * Vec3::UnitX();
    *offset = 0.0;
  }
}

AlignmentResult InitialAlignment(const RunConfig& config, Mode mode, const ImuSeries& samples,
                                 const StationaryOptions& detector_options) {
  AlignmentResult out;
  const InitialConditions& init = config.initial;
  const std::string& file = config.config_path;
  if (samples.empty()) throw InputError(config.imu.path, "", "no IMU samples to initialise from");
  const double t0 = samples.front().t;
  out.nav.t = t0;
  out.nav.p_n = init.position_n;
  out.nav.v_n = Vec3::Zero();

  if (init.static_duration > 0.0) {
    // End of the static period: the configured one, or earlier where the
    // detector first sees motion (the start of that window).
    double t_end = t0 + init.static_duration;
    if (detector_options.enabled) {
      StationaryDetector detector(detector_options);
      const RestPattern rest = FirstWindowRest(samples, t0, t_end, detector_options.window);
      if (rest.at_rest) {
        detector.SetRestRate(rest.gyro_mean);
        detector.SetRestStatistics(rest.gyro_rms, rest.accel_std);
      }
      for (const ImuSample& s : samples) {
        if (s.t > t_end) break;
        detector.Add(s);
        const Vec3 w = rest.at_rest ? Vec3(s.gyro - rest.gyro_mean) : s.gyro;
        const double speed = mode == Mode::kWheelImu ? config.installation.WheelSpeed(w) : 0.0;
        if (s.t - t0 >= detector_options.window && !detector.Stationary(speed)) {
          t_end = std::max(t0, s.t - detector_options.window);
          LOG(WARNING) << "static period cut to " << t_end - t0 << " s (configured "
                       << init.static_duration << " s): motion detected at t = " << s.t << " s";
          break;
        }
      }
    }
    double span = 0.0;
    Vec3 sum_f = Vec3::Zero();
    Vec3 sum_w = Vec3::Zero();
    Vec3 sum_f2 = Vec3::Zero();
    double sum_w2 = 0.0;
    for (const ImuSample& s : samples) {
      if (s.t > t_end) break;
      if (!(s.dt > 0.0)) continue;
      sum_f += s.accel * s.dt;
      sum_w += s.gyro * s.dt;
      sum_f2 += s.accel.cwiseAbs2() * s.dt;
      sum_w2 += s.gyro.squaredNorm() * s.dt;
      span += s.dt;
      ++out.static_samples;
    }
    if (!(span > 0.0)) {
      throw InputError(file, "key initial.static_duration",
                       "the static period holds no IMU interval (data start " +
                           std::to_string(t0) + " s)");
    }
    out.static_used = span;
    out.mean_accel = sum_f / span;
    out.mean_gyro = sum_w / span;
    out.rest_gyro_rms = std::sqrt(std::max(0.0, sum_w2 / span - out.mean_gyro.squaredNorm()));
    out.rest_accel_std =
        std::sqrt((sum_f2 / span - out.mean_accel.cwiseAbs2()).cwiseMax(0.0).maxCoeff());
    out.from_static = true;
  }

  Vec3 rpy;
  if (init.attitude_rpy) {
    rpy = *init.attitude_rpy;
    out.attitude_from_config = true;
  } else {
    if (!out.from_static) {
      throw InputError(file, "key initial.static_duration",
                       "no initial attitude: configure initial.attitude_rpy (roll, pitch, yaw) or a "
                       "static period initial.static_duration > 0 at the start of the data");
    }
    if (!(out.mean_accel.norm() > 0.5 * config.mechanization.gravity)) {
      throw InputError(file, "key initial.static_duration",
                       "mean specific force over the static period is " +
                           std::to_string(out.mean_accel.norm()) +
                           " m/s^2, not gravity: the data does not start at rest");
    }
    rpy = TiltFromSpecificForce(out.mean_accel);
    if (init.vehicle_heading) {
      Vec3 axis;
      double offset = 0.0;
      HeadingAxis(config, mode, &axis, &offset);
      try {
        rpy.z() = YawForVehicleHeading(rpy.x(), rpy.y(), *init.vehicle_heading, axis, offset);
      } catch (const std::domain_error&) {
        throw InputError(file, "key initial.vehicle_heading",
                         "the vehicle axis used for the heading is vertical at the start; "
                         "configure initial.attitude_rpy instead");
      }
    } else if (config.original_layout) {
      rpy.z() = 0.0;  // the original program's initial Euler angles are 0
    } else {
      throw InputError(file, "key initial.vehicle_heading",
                       "no initial heading: configure initial.vehicle_heading or "
                       "initial.attitude_rpy");
    }
  }
  out.nav.q_n_b = QuatFromEuler(rpy);
  if (out.from_static) {
    const Vec3 w_ie_b = out.nav.C_n_b().transpose() * config.mechanization.omega_ie_n();
    out.errors.bg = out.mean_gyro - w_ie_b;
  }
  return out;
}

}  // namespace estimation
}  // namespace wheelins
