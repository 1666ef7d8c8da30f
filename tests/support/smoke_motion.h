// A short analytic wheel-IMU "smoke" motion with exact truth, for tests and
// for a quick end-to-end run until the simulator lands.
//
// Frames, signs and units: wheelins/core/conventions.h. The IMU rides on a
// wheel (WheelImuMotion in analytic_motion.h: C_n_b = Rz(psi) C_v_w
// Rx(alpha) C_w_b, alpha = AxleSign * s / r) whose centre follows a level
// path:
//   static        [0, accel_start)
//   accelerate    speed = V g((t - accel_start) / T_acc)
//   roll straight at V
//   gentle turn   psi = psi0 + turn_angle g((t - turn_start) / T_turn)
//   roll straight at V
//   stop          speed = V (1 - g((t - decel_start) / T_dec)), then static
// with the smooth step g(x) = x - sin(2 pi x) / (2 pi) on [0, 1] (0 before,
// 1 after): its derivative (1 - cos(2 pi x)) and second derivative vanish at
// both ends, so speed, acceleration, heading rate and heading acceleration
// are continuous. Travelled distance and heading are closed-form; the
// position is the integral of speed * [cos psi, sin psi] by composite
// Gauss-Legendre quadrature (exact to ~1e-12 m).
// The IMU samples are the exact interval averages (analytic_motion.h).
#pragma once

#include <memory>
#include <vector>

#include "analytic_motion.h"

namespace wheelins {
namespace test {

struct SmokeProfile {
  double accel_start = 5.0;      // end of the initial static period [s]
  double accel_duration = 6.0;   // T_acc [s]
  double cruise_speed = 4.5;     // V [m/s]
  double turn_start = 20.0;      // [s]
  double turn_duration = 15.0;   // T_turn [s]
  double turn_angle = 90.0 * kDegToRad;  // [rad], positive = right turn (NED)
  double decel_start = 45.0;     // [s]
  double decel_duration = 6.0;   // T_dec [s]
  double duration = 60.0;        // total length [s]
  double initial_heading = 30.0 * kDegToRad;  // psi0 [rad]
  Vec3 start_n = Vec3::Zero();   // wheel centre at t = 0 [m]
};

struct SmokeOptions {
  SmokeProfile profile;
  double rate = 200.0;  // IMU rate [Hz]
  // Wheel radius 0.3 m, right axle, IMU at the wheel centre by default.
  WheelInstallation installation = DefaultInstallation();
  double initial_wheel_angle = 0.0;  // alpha at t = 0 [rad]
  // Gravity and the (optionally) sensed Earth rotation.
  MechanizationOptions env;

  static WheelInstallation DefaultInstallation() {
    WheelInstallation w;
    w.wheel_radius = 0.3;
    w.axle = AxleDirection::kRight;
    return w;
  }
};

// The level path of the smoke motion (header comment).
class SmokePath : public PlanarPath {
 public:
  explicit SmokePath(const SmokeProfile& profile);
  PlanarState At(double t) const override;

 private:
  // Speed, acceleration, distance and heading terms without the position.
  PlanarState Profile(double t) const;
  Vec3 Velocity(double t) const { return Profile(t).v_n(); }
  Vec3 IntegrateVelocity(double t0, double t1) const;  // int v^n dt
  SmokeProfile profile_;
  double knot_step_;
  std::vector<Vec3> knot_p_n_;  // position at t = j * knot_step_
};

struct SmokeDataset {
  SmokeOptions options;
  std::shared_ptr<const WheelImuMotion> motion;
  ImuSeries imu;                  // imu[0] at t = 0 with dt = 0, then averages
  TruthSeries truth;              // truth[i] at imu[i].t
  std::vector<NavState> states;   // IMU NavState at imu[i].t
};

SmokeDataset MakeSmokeDataset(const SmokeOptions& options = {});

}  // namespace test
}  // namespace wheelins
