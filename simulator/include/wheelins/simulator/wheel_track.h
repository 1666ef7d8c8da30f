// Rolling and steering of one wheel rigidly attached to the vehicle of a
// several-wheel simulation (docs/datasets.md "wheel_imus"). Frames and signs:
// wheelins/core/conventions.h (v forward-right-down, origin at the rear axle
// centre when the definition has wheel_imus).
//
// All quantities are functions of the arc length s of the route (the path of
// the v origin), so that a stopped vehicle stays still. With the vehicle's
// angular rate per metre Omega(s) = omega_nv^v / v and Omega'(s) = dOmega/ds
// (motion.h, VehicleAngularRates at v = 1, a = 0), the wheel centre at p^v
// (in v, before steering) moves along the route curve, per metre of the
// v origin, with
//   w(s) = e_x + Omega x p,   w'(s) = Omega' x p
// (the NHC offsets of the v origin are not rolled, as for the single wheel).
// Steering (a steered wheel; Ackermann: no side slip at its centre):
//   delta  = atan2(w_y, w_x),
//   delta' = (w_x w_y' - w_y w_x') / (w_x^2 + w_y^2),
//   delta'' by the central difference (delta'(s + h) - delta'(s - h)) / (2 h),
//           h = kSteerStep (the heading's third derivative is not tabulated);
// an unsteered wheel has delta = delta' = delta'' = 0. For a front wheel at
// (wheelbase, y, 0) on a flat turn of curvature kappa (Omega = kappa e_z),
// delta = atan(wheelbase kappa / (1 - y kappa)): the bicycle model's
// atan(wheelbase kappa) at the axle centre (y = 0).
// Rolling speed per metre (the component of w along the wheel's heading):
//   g  = cos(delta) w_x + sin(delta) w_y,
//   g' = cos(delta) w_x' + sin(delta) w_y' + delta' (cos(delta) w_y - sin(delta) w_x).
// Rolled distance S(s) = int_0^s g ds', tabulated every kTableStep with
// Gauss-Legendre quadrature (imu_kinematics.h, Quadrature) and evaluated
// between the table nodes the same way. The spin (imu_kinematics.h) uses
// S, g, g'; at p = 0 (the single wheel) S = s, g = 1, g' = 0.
#pragma once

#include <vector>

#include "wheelins/core/types.h"
#include "wheelins/simulator/route.h"

namespace wheelins::simulator {

struct WheelTrackState {
  double distance = 0.0;   // S [m]
  double rate = 1.0;       // g = dS/ds [-]
  double rate_d1 = 0.0;    // g' [1/m]
  double steer = 0.0;      // delta [rad]
  double steer_d1 = 0.0;   // delta' [rad/m]
  double steer_d2 = 0.0;   // delta'' [rad/m^2]
};

class WheelTrack {
 public:
  // The route (copied) must be prepared (Route::Prepare) up to max_distance; the
  // table covers [0, max_distance] and S is integrated on past its end.
  WheelTrack(const Route& route, const Vec3& p_v, bool steered, double max_distance);
  WheelTrackState Evaluate(double s) const;
  const Vec3& position_v() const { return p_v_; }
  bool steered() const { return steered_; }

  static constexpr double kTableStep = 0.25;  // [m]
  static constexpr double kSteerStep = 1e-3;  // [m]

 private:
  struct Local {  // w, w' and the steering of the wheel at s
    Vec3 w, dw;
    double steer = 0.0, steer_d1 = 0.0;
  };
  Local LocalAt(double s) const;
  static double RollingRate(const Local& l);        // g
  double Rate(double s) const;                      // g(s)
  double Integrate(double s0, double s1) const;     // int_s0^s1 g ds
  Route route_;  // a copy: a mount stays valid after the motion it came from
  Vec3 p_v_;
  bool steered_;
  std::vector<double> table_;  // S at s = i kTableStep
};

}  // namespace wheelins::simulator
