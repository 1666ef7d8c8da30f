// A synthetic WID-like trial folder (an Xsens DOT CSV of a hub IMU and a
// GNSS.csv in the WID layout, docs/wid.md) with known truth, and the defects
// the importer's checks must find: a reference that creeps before the IMU's
// first sample, a reference that jumps while the wheel stands, a wheel whose
// true radius differs from the configured one, a drifting sensor clock and a
// gap in the IMU rows. Frames and signs: wheelins/core/conventions.h (a
// rolling wheel spins at v / (AxleSign r) about its axle).
//
// Clocks: GNSS row k is at t_ref = 0.01 k (the reference clock, the row
// clock of wid_gnss.h). The IMU's first row is at t_ref = imu_start, so
// t_sensor = (t_ref - imu_start) (1 + clock_drift) and, without drift, the
// importer's offset is L = -imu_start (t_ref = t_sensor - L).
#pragma once

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <fstream>
#include <random>
#include <string>
#include <vector>

#include "wheelins/core/conventions.h"
#include "wheelins/core/types.h"

namespace wheelins {
namespace test_support {

struct SyntheticTrialOptions {
  unsigned seed = 1;
  double imu_rate = 120.0;       // [Hz]
  double imu_start = 1.0;        // [s] reference time of the first IMU row
  double motion_start = 8.0;     // [s] reference time the wheel starts rolling
  double drive = 70.0;           // [s] of driving after motion_start
  double stop_begin = -1.0;      // [s] after motion_start: a stop of stop_length (< 0: none)
  double stop_length = 12.0;     // [s]
  double radius = 0.29;          // [m] true rolling radius of the wheel
  double speed = 6.0;            // [m/s] mean driving speed
  AxleDirection axle = AxleDirection::kRight;  // where DOT +z points
  Vec3 gyro_bias_deg = Vec3(0.8, -1.2, 2.0);  // [deg/s]
  double gyro_noise_deg = 0.1;   // [deg/s] per sample
  double accel_noise = 0.05;     // [m/s^2] per sample
  double idle_vibration = 0.2;   // [m/s^2] per sample, at rest (engine idling)
  double clock_drift = 0.0;      // sensor clock rate - 1
  // The reference creeps north by creep_distance [m], linearly over
  // [0, creep_end] s (reference clock), then keeps that offset.
  double creep_distance = 0.0;
  double creep_end = 0.0;
  // During the stop the reference jumps east by each of jump_steps [m], one
  // per update epoch from the stop's second second on, and keeps the sum.
  std::vector<double> jump_steps;
  // IMU rows removed over [gap_begin, gap_begin + gap_length) (sensor clock).
  double gap_begin = -1.0;
  double gap_length = 0.0;
  // Several hubs of one car (wid_vehicle.h): the GNSS track is the rear
  // axle centre, this wheel's centre is lateral_offset [m] to its right
  // (v frame y), so it rolls at v - psi_dot y; heading_amplitude [rad] of
  // the route's heading wave (0.3 by default: gentle turns).
  double lateral_offset = 0.0;
  double heading_amplitude = 0.3;
};

struct SyntheticTrial {
  std::string imu_path, gnss_path;
  double distance = 0.0;          // [m] driven by the wheel
  double initial_heading = 0.0;   // [rad]
  std::vector<std::size_t> gap_lines;  // file line of the first row after each gap
};

namespace synthetic_detail {

inline double Smooth(double x) {  // 0 -> 1 over x in [0, 1]
  if (x <= 0.0) return 0.0;
  if (x >= 1.0) return 1.0;
  return 0.5 * (1.0 - std::cos(kPi * x));
}

// Speed [m/s] at reference time t.
inline double Speed(const SyntheticTrialOptions& o, double t) {
  constexpr double kRamp = 4.0;
  const double s = t - o.motion_start;
  if (s <= 0.0 || s >= o.drive) return 0.0;
  double gate = Smooth(s / kRamp) * Smooth((o.drive - s) / kRamp);
  if (o.stop_begin >= 0.0) {
    const double into = s - o.stop_begin;
    gate *= 1.0 - Smooth((into + kRamp) / kRamp) * Smooth((o.stop_length + kRamp - into) / kRamp);
  }
  return gate * (o.speed + 1.5 * std::sin(2.0 * kPi * s / 11.0) + 0.8 * std::sin(2.0 * kPi * s / 4.7));
}

constexpr double kHeadingPeriod = 60.0;  // [s]
inline double Heading(const SyntheticTrialOptions& o, double t) {
  return 0.6 + o.heading_amplitude * std::sin(2.0 * kPi * t / kHeadingPeriod);
}
// This wheel centre's forward speed: the rigid car turning at psi_dot
// above kRigidSpeed; below, the turn fades out with the speed (at rest the
// heading wave goes on but the car does not turn, nor do its wheels).
constexpr double kRigidSpeed = 2.0;  // [m/s]
inline double WheelSpeed(const SyntheticTrialOptions& o, double t) {
  const double psi_dot =
      o.heading_amplitude * 2.0 * kPi / kHeadingPeriod * std::cos(2.0 * kPi * t / kHeadingPeriod);
  const double v = Speed(o, t);
  return v - psi_dot * o.lateral_offset * std::min(1.0, std::abs(v) / kRigidSpeed);
}

}  // namespace synthetic_detail

// Writes <dir>/<imu_name>.csv and <dir>/GNSS.csv (dir must exist).
inline SyntheticTrial WriteSyntheticTrial(const std::string& dir, const std::string& imu_name,
                                          const SyntheticTrialOptions& o) {
  using namespace synthetic_detail;
  SyntheticTrial out;
  out.imu_path = dir + "/" + imu_name + ".csv";
  out.gnss_path = dir + "/GNSS.csv";
  out.initial_heading = Heading(o, o.motion_start);
  std::mt19937 rng(o.seed);
  std::normal_distribution<double> normal(0.0, 1.0);
  const double t_end = o.motion_start + o.drive + 3.0;

  // Truth on a fine grid of reference time: position (N, E) and wheel angle.
  constexpr double kStep = 0.001;
  const std::size_t n = static_cast<std::size_t>(t_end / kStep) + 2;
  std::vector<double> north(n, 0.0), east(n, 0.0), angle(n, 0.0);
  for (std::size_t i = 1; i < n; ++i) {
    const double t = (static_cast<double>(i) - 0.5) * kStep;
    const double v = Speed(o, t);
    north[i] = north[i - 1] + v * std::cos(Heading(o, t)) * kStep;
    east[i] = east[i - 1] + v * std::sin(Heading(o, t)) * kStep;
    angle[i] = angle[i - 1] + WheelSpeed(o, t) / (AxleSign(o.axle) * o.radius) * kStep;
  }
  out.distance = 0.0;
  for (std::size_t i = 1; i < n; ++i) out.distance += WheelSpeed(o, (i - 0.5) * kStep) * kStep;
  const auto at = [&](const std::vector<double>& x, double t) {
    const double u = std::max(0.0, std::min(t / kStep, static_cast<double>(n - 2)));
    const std::size_t k = static_cast<std::size_t>(u);
    return x[k] + (u - k) * (x[k + 1] - x[k]);
  };

  // IMU rows: the DOT's layout (sep line, header, dummy row 0, trailing commas).
  std::ofstream imu(out.imu_path);
  imu << "sep=,\nPacketCounter,SampleTimeFine,Euler_X,Euler_Y,Euler_Z,Acc_X,Acc_Y,Acc_Z,Gyr_X,"
         "Gyr_Y,Gyr_Z,\n";
  constexpr std::uint64_t kClockBase = 1000000;  // [us]
  imu << "0," << kClockBase << ",0,0,0,0,0,0,0,0,0,\n";
  std::size_t line = 3;
  bool in_gap = false;
  const double dt = 1.0 / o.imu_rate;
  const Vec3 bias = o.gyro_bias_deg;
  for (int k = 1;; ++k) {
    const double t_ref = o.imu_start + k * dt;
    if (t_ref > t_end) break;
    const double t_sensor = (t_ref - o.imu_start) * (1.0 + o.clock_drift);
    if (o.gap_begin >= 0.0 && t_sensor >= o.gap_begin && t_sensor < o.gap_begin + o.gap_length) {
      in_gap = true;
      continue;
    }
    const double v = WheelSpeed(o, t_ref);
    const double v_dot = (WheelSpeed(o, t_ref + 1e-3) - WheelSpeed(o, t_ref - 1e-3)) / 2e-3;
    // Axle along DOT z; gravity and the forward acceleration turn in the
    // wheel plane (DOT x, y) with the wheel angle.
    const double alpha = at(angle, t_ref);
    const double spin = v / (AxleSign(o.axle) * o.radius);
    Vec3 f(kDefaultGravity * std::cos(alpha) + v_dot * std::sin(alpha),
           kDefaultGravity * std::sin(alpha) - v_dot * std::cos(alpha), 0.0);
    const double shake = std::abs(v) < 1e-6 ? o.idle_vibration : 0.0;
    for (int a = 0; a < 3; ++a) f[a] += (o.accel_noise + shake) * normal(rng);
    Vec3 w_deg(0.0, 0.0, spin * kRadToDeg);
    for (int a = 0; a < 3; ++a) w_deg[a] += bias[a] + o.gyro_noise_deg * normal(rng);
    ++line;
    if (in_gap) out.gap_lines.push_back(line);
    in_gap = false;
    const std::uint64_t clock = kClockBase + static_cast<std::uint64_t>(std::llround(t_sensor * 1e6));
    imu << k << "," << clock << ",0,0,0," << f.x() << "," << f.y() << "," << f.z() << ","
        << w_deg.x() << "," << w_deg.y() << "," << w_deg.z() << ",\n";
  }

  // GNSS rows at 100 Hz, positions updated every 20 rows and held between.
  constexpr double kLat0 = 32.7655346 * kDegToRad, kLon0 = 35.0136362 * kDegToRad, kH0 = 457.8;
  constexpr double kA = 6378137.0, kE2 = 6.69437999014e-3;
  const double s2 = std::sin(kLat0) * std::sin(kLat0);
  const double r_north = kA * (1.0 - kE2) / std::pow(1.0 - kE2 * s2, 1.5);
  const double r_east = kA / std::sqrt(1.0 - kE2 * s2) * std::cos(kLat0);
  std::ofstream g(out.gnss_path);
  g << "Timestamp,Lat_GNSS,Long_GNSS,Height_GNSS,Acc_X,Acc_Y,Acc_Z,Gyro_X,Gyro_Y,Gyro_Z,Magn_X,"
       "Magn_Y,Magn_Z\n";
  g.precision(12);
  double lat = kLat0, lon = kLon0;
  double jump = 0.0;
  std::size_t jumps_done = 0;
  const double stop_t = o.motion_start + o.stop_begin;
  for (int row = 0;; ++row) {
    const double t = 0.01 * row;
    if (t > t_end) break;
    if (row % 20 == 0) {
      double dn = at(north, t) + 0.003 * normal(rng);
      double de = at(east, t) + 0.003 * normal(rng);
      if (o.creep_distance > 0.0) dn += o.creep_distance * std::min(1.0, t / o.creep_end);
      if (o.stop_begin >= 0.0 && jumps_done < o.jump_steps.size() && t >= stop_t + 1.0)
        jump += o.jump_steps[jumps_done++];
      de += jump;
      lat = kLat0 + dn / r_north;
      lon = kLon0 + de / r_east;
    }
    g << 0.1 * row << "," << lat * kRadToDeg << "," << lon * kRadToDeg << "," << kH0
      << ",0,0,1,0,0,0,0,0,0\n";
  }
  return out;
}

}  // namespace test_support
}  // namespace wheelins
