// Cutting a gap out of an IMU record and running the Wheel-INS EKF over it
// (issue 12, "a gap while driving"): shared by the simulated and the WID
// gap tests. Frames, signs, units: wheelins/core/conventions.h.
#pragma once

#include <algorithm>
#include <cmath>
#include <vector>

#include "wheelins/core/rotation.h"
#include "wheelins/core/types.h"
#include "wheelins/ekf/wheel_ins_filter.h"

namespace wheelins {
namespace test {

// An IMU record with its gap flags (ImuData::AfterGap).
struct FlaggedImu {
  ImuSeries samples;
  std::vector<bool> after_gap;
};

inline FlaggedImu Unflagged(const ImuSeries& samples) {
  return {samples, std::vector<bool>(samples.size(), false)};
}

// The samples with t in (t_begin, t_begin + duration] removed; the first one
// after the cut gets dt = its interval from the last kept one and the gap
// flag, as the IMU reader reports a gap (wheelins/core/imu_checks.h).
inline FlaggedImu CutGap(const ImuSeries& in, double t_begin, double duration) {
  FlaggedImu out;
  bool flag_next = false;
  for (const ImuSample& s : in) {
    if (s.t > t_begin && s.t <= t_begin + duration) {
      flag_next = true;
      continue;
    }
    ImuSample k = s;
    if (flag_next && !out.samples.empty()) k.dt = k.t - out.samples.back().t;
    out.samples.push_back(k);
    out.after_gap.push_back(flag_next);
    flag_next = false;
  }
  return out;
}

// The vehicle-point track of a run (every epoch) and its statistics.
struct RunTrack {
  std::vector<double> t;
  std::vector<Vec3> p_n;
  std::vector<double> heading;  // vehicle heading [rad]
  ekf::FilterStats stats;
};

inline RunTrack RunFilter(const RunConfig& config, const ekf::EkfOptions& options,
                          const FlaggedImu& imu) {
  RunTrack out;
  ekf::WheelInsFilter filter(config, options);
  filter.SetEpochCallback([&out](const ekf::WheelInsFilter& f) {
    out.t.push_back(f.ekf().nav().t);
    out.p_n.push_back(f.VehiclePosition());
    out.heading.push_back(Heading<double>(f.Vehicle().q_n_x.toRotationMatrix()));
  });
  for (std::size_t i = 0; i < imu.samples.size(); ++i) {
    filter.AddImu(imu.samples[i], imu.after_gap[i]);
  }
  filter.Finish();
  out.stats = filter.stats();
  return out;
}

// Horizontal distance between two tracks at the last epoch of `a` (matched
// by time in `b`, which has every epoch of `a`): the extra error of a run with
// a gap against the same run without it.
inline double FinalHorizontalDifference(const RunTrack& a, const RunTrack& b) {
  if (a.t.empty() || b.t.empty()) return NAN;
  const auto it = std::lower_bound(b.t.begin(), b.t.end(), a.t.back() - 1e-9);
  if (it == b.t.end()) return NAN;
  const Vec3 d = a.p_n.back() - b.p_n[static_cast<std::size_t>(it - b.t.begin())];
  return std::hypot(d.x(), d.y());
}

// The same for the vehicle heading [rad] at the time t (first epoch at or
// after it in both).
inline double HeadingDifferenceAt(const RunTrack& a, const RunTrack& b, double t) {
  const auto ia = std::lower_bound(a.t.begin(), a.t.end(), t - 1e-9);
  const auto ib = std::lower_bound(b.t.begin(), b.t.end(), t - 1e-9);
  if (ia == a.t.end() || ib == b.t.end()) return NAN;
  return WrapPi(a.heading[static_cast<std::size_t>(ia - a.t.begin())] -
                b.heading[static_cast<std::size_t>(ib - b.t.begin())]);
}
inline double HorizontalDifferenceAt(const RunTrack& a, const RunTrack& b, double t) {
  const auto ia = std::lower_bound(a.t.begin(), a.t.end(), t - 1e-9);
  const auto ib = std::lower_bound(b.t.begin(), b.t.end(), t - 1e-9);
  if (ia == a.t.end() || ib == b.t.end()) return NAN;
  const Vec3 d = a.p_n[static_cast<std::size_t>(ia - a.t.begin())] -
                 b.p_n[static_cast<std::size_t>(ib - b.t.begin())];
  return std::hypot(d.x(), d.y());
}

// Wheel-centre distance driven over (t_begin, t_begin + duration], from the
// wheel speed of an error-free-enough gyro: sum |WheelSpeed| dt.
inline double DistanceDriven(const ImuSeries& in, const WheelInstallation& inst, double t_begin,
                             double duration) {
  double d = 0.0;
  for (const ImuSample& s : in) {
    if (s.t > t_begin && s.t <= t_begin + duration) d += std::abs(inst.WheelSpeed(s.gyro)) * s.dt;
  }
  return d;
}

// The first time t >= t_from from which the wheel speed stays at or above
// min_speed for `duration` seconds (a cut "while moving"); NAN if none.
inline double FindMovingStart(const ImuSeries& in, const WheelInstallation& inst, double t_from,
                              double min_speed, double duration) {
  double start = NAN;
  for (const ImuSample& s : in) {
    if (s.t < t_from) continue;
    if (std::abs(inst.WheelSpeed(s.gyro)) < min_speed) {
      start = NAN;
      continue;
    }
    if (std::isnan(start)) start = s.t;
    if (s.t - start >= duration) return start;
  }
  return NAN;
}

}  // namespace test
}  // namespace wheelins
