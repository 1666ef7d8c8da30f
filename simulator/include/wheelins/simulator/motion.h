// Vehicle motion: a route (route.h) driven with a speed profile, evaluated
// analytically at any time. Frames: wheelins/core/conventions.h (n NED, v
// forward-right-down, C_n_v = Rz(psi) Ry(theta) Rx(phi), Euler ZYX).
//
// Speed profile: v(t) a piecewise cubic (C1, so the acceleration is
// continuous), travelled distance s(t) = int v dt (exact), a = dv/dt,
// jerk = d2v/dt2. Before the first knot the vehicle stands still at s = 0;
// after the last it keeps its last speed.
//
// With the route angles as functions of s (psi', psi'' w.r.t. s):
//   psi_dot = psi' v,  psi_ddot = psi'' v^2 + psi' a   (same for theta, phi)
//   omega_nv^v = [phi_dot - psi_dot sin(theta),
//                 theta_dot cos(phi) + psi_dot cos(theta) sin(phi),
//                 -theta_dot sin(phi) + psi_dot cos(theta) cos(phi)]
//   and its time derivative (the same expression differentiated).
// Position of the curve P(s), its velocity v t(s) and acceleration
//   a t(s) + v^2 dt/ds,
//   dt/ds = psi' [-c(theta) s(psi), c(theta) c(psi), 0]
//         + theta' [-s(theta) c(psi), -s(theta) s(psi), -c(theta)].
// The v origin is offset from the curve by d^v(s) = [0, lateral, vertical]:
//   p = P + C_n_v d,  v = v t + C_n_v (omega x d + d_dot),
//   a = a t + v^2 dt/ds + C_n_v (omega_dot x d + omega x (omega x d)
//                                + 2 omega x d_dot + d_ddot).
#pragma once

#include <vector>

#include "wheelins/core/types.h"
#include "wheelins/simulator/profile.h"
#include "wheelins/simulator/route.h"

namespace wheelins::simulator {

struct SpeedState {
  double s = 0.0;     // travelled distance [m]
  double v = 0.0;     // speed [m/s]
  double a = 0.0;     // dv/dt [m/s^2]
  double jerk = 0.0;  // d2v/dt2 [m/s^3]
};

class SpeedProfile {
 public:
  SpeedProfile() = default;
  explicit SpeedProfile(PiecewiseCubic speed) : speed_(std::move(speed)) {}
  SpeedState Evaluate(double t) const;
  double t_begin() const { return speed_.x_begin(); }
  double t_end() const { return speed_.x_end(); }
  double distance() const { return Evaluate(t_end()).s; }

 private:
  PiecewiseCubic speed_;
};

// A held speed for a duration; consecutive phases are joined by a smooth
// (zero-slope cubic Hermite, C1) transition of duration 1.5 |dv| / max_accel
// (its peak acceleration is max_accel).
struct SpeedPhase {
  double speed = 0.0;     // [m/s]
  double duration = 0.0;  // [s]
};
SpeedProfile SpeedProfileFromPhases(const std::vector<SpeedPhase>& phases, double max_accel,
                                    double t0);

// Replay of a recorded speed (an odometer record, t strictly increasing):
// speeds below stop_threshold become 0 (stops stay stops), then a monotone
// cubic (Pchip) through the records. Time is shifted so that the first
// record is at t0 + static_start; the vehicle stands still for static_start
// before it (joined within one record interval) and for static_end after the
// last record. `stops` inserts static periods along the route: at the record
// nearest to record time t (seconds after the first record) the vehicle
// brakes to 0 in 1.5 v / max_accel, stands for the duration, and accelerates
// back to the recorded speed as quickly; later records are delayed.
struct InsertedStop {
  double time = 0.0;      // [s] after the first record
  double duration = 0.0;  // [s]
};
SpeedProfile SpeedProfileFromRecord(const OdoSeries& record, double stop_threshold,
                                    double static_start, double static_end, double t0,
                                    const std::vector<InsertedStop>& stops = {},
                                    double max_accel = 0.5);

// omega_nv^v and its time derivative (formula above) from the route angles
// psi, theta, phi (with their s-derivatives) at speed v and acceleration a.
// With v = 1, a = 0 they are the rates per metre travelled, Omega(s) =
// omega_nv^v / v and Omega'(s) = d Omega / ds (wheel_track.h).
void VehicleAngularRates(const Jet& psi, const Jet& theta, const Jet& phi, double v, double a,
                         Vec3* omega_nv_v, Vec3* domega_nv_v);

// The motion of the vehicle frame v at one time.
struct VehicleState {
  double t = 0.0;
  SpeedState speed;
  Vec3 p_n = Vec3::Zero();   // v origin [m] (only if position was asked for)
  Vec3 v_n = Vec3::Zero();   // [m/s]
  Vec3 a_n = Vec3::Zero();   // [m/s^2], relative to n
  Mat3 C_n_v = Mat3::Identity();
  Vec3 rpy = Vec3::Zero();                // [roll, pitch, yaw] of C_n_v
  Vec3 omega_nv_v = Vec3::Zero();         // [rad/s]
  Vec3 domega_nv_v = Vec3::Zero();        // d/dt omega_nv^v [rad/s^2]
};

class VehicleMotion {
 public:
  VehicleMotion(Route route, SpeedProfile speed);
  // Evaluates the motion at t; the position (the slower part) only when
  // with_position is true.
  VehicleState Evaluate(double t, bool with_position = true) const;
  const Route& route() const { return route_; }
  const SpeedProfile& speed() const { return speed_; }
  double t_begin() const { return speed_.t_begin(); }
  double t_end() const { return speed_.t_end(); }

 private:
  Route route_;
  SpeedProfile speed_;
};

}  // namespace wheelins::simulator
