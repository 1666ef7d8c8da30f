// Exact kinematics of an IMU carried by the vehicle: fixed to the body, or
// spinning with a wheel. Frames, signs and the installation parameters:
// wheelins/core/conventions.h ("Chain", "General mounting", "Installation
// parameters").
//
// Attitude: C_n_b = C_n_v C_v_m Rx(alpha) C_m_b, with
//   wheel IMU: C_v_m = C_v_w = Rz(AxleYaw(axle)), C_m_b = C_w_b
//              = Rz(d_psi) Ry(d_theta) C_w0_b, alpha the wheel angle;
//   body IMU:  C_v_m = C_v_b, C_m_b = I, alpha = 0.
// Wheel angle, with sigma = AxleSign(axle) (v = sigma r alpha_dot) and a
// longitudinal slip proportional to the acceleration, slip = k a / g:
//   alpha_dot = sigma (v / r)(1 + k a / g),
//   alpha     = sigma (s + k v^2 / (2 g)) / r,
//   alpha_ddot = sigma (a + k (a^2 + v jerk) / g) / r.
// A wheel on a track (several-wheel vehicle, wheel_track.h: rolled distance
// S(s), its derivatives S' and S'', steering delta(s)), with the slip
// relative to the vehicle's speed v (g is gravity here):
//   alpha      = sigma (S + k v^2 / (2 g)) / r,
//   alpha_dot  = sigma v (S' + k a / g) / r,
//   alpha_ddot = sigma (a S' + v^2 S'' + k (a^2 + v jerk) / g) / r,
// C_v_m = Rz(delta) Rz(AxleYaw(axle)), delta_dot = delta' v,
// delta_ddot = delta'' v^2 + delta' a, and the wheel frame turns with the
// steering: omega_vb^b = C_b_v delta_dot e_z + e_b alpha_dot,
//   d/dt omega_nb^b = -omega_vb^b x (C_b_v (omega_nv^v + delta_dot e_z))
//                     + C_b_v (domega_nv^v + delta_ddot e_z) + e_b alpha_ddot;
// the reference point is the wheel centre at p^v (reference_offset_v).
// Rates, with e_b = C_b_m e_x (the axle in b) and omega_vb^b = e_b alpha_dot:
//   omega_nb^b = C_b_v omega_nv^v + e_b alpha_dot,
//   d/dt omega_nb^b = -(e_b alpha_dot) x (C_b_v omega_nv^v)
//                     + C_b_v domega_nv^v + e_b alpha_ddot.
// Reference point R (wheel IMU: the wheel centre = v origin; body IMU: the
// odometer point, offset d^v from the v origin):
//   p_R = p_v + C_n_v d,  v_R = v_v + C_n_v (omega_nv x d),
//   a_R = a_v + C_n_v (domega_nv x d + omega_nv x (omega_nv x d)).
// IMU centre, with the lever arm l^b from the IMU centre to R:
//   p = p_R - C_n_b l,  v = v_R - C_n_b (omega_nb x l),
//   a = a_R - C_n_b (domega_nb x l + omega_nb x (omega_nb x l)).
// Sensed (n is Earth-fixed; omega_ie^n = Omega [cos lat, 0, -sin lat] when
// Earth rotation is on, else 0; consistent with wheelins/core/mechanization.h):
//   omega_ib^b = omega_nb^b + C_b_n omega_ie^n,
//   f^b = C_b_n (a + 2 omega_ie^n x v - g^n).
// Samples (conventions.h, "IMU samples"): the rates AVERAGED over
// (t_{k-1}, t_k], integrated with Gauss-Legendre quadrature (kGaussNodes
// nodes on each of `substeps` sub-intervals) of the continuous kinematics.
#pragma once

#include <memory>

#include "wheelins/core/types.h"
#include "wheelins/simulator/motion.h"
#include "wheelins/simulator/wheel_track.h"

namespace wheelins::simulator {

struct ImuMount {
  bool spinning = false;
  Mat3 C_v_m = Mat3::Identity();
  Mat3 C_m_b = Mat3::Identity();
  Vec3 lever_arm_b = Vec3::Zero();        // IMU centre -> reference point, in b
  Vec3 reference_offset_v = Vec3::Zero(); // v origin -> reference point, in v
  double wheel_radius = 0.0;              // [m] (spinning only)
  AxleDirection axle = AxleDirection::kRight;
  double slip_gain = 0.0;                 // k: slip = k a / g [-]
  // Several-wheel vehicle: the wheel's rolling and steering (null: the
  // single wheel at the v origin).
  std::shared_ptr<const WheelTrack> track;

  static ImuMount Wheel(const WheelInstallation& inst, double slip_gain);
  // A wheel at track->position_v() on a several-wheel vehicle.
  static ImuMount WheelOnTrack(const WheelInstallation& inst, double slip_gain,
                               std::shared_ptr<const WheelTrack> track);
  static ImuMount Body(const BodyInstallation& inst, const Vec3& odometer_point_v);
};

struct ImuKinematics {
  Mat3 C_n_b = Mat3::Identity();
  Vec3 omega_nb_b = Vec3::Zero();
  Vec3 domega_nb_b = Vec3::Zero();
  Vec3 p_n = Vec3::Zero(), v_n = Vec3::Zero(), a_n = Vec3::Zero();  // IMU centre
  Vec3 p_ref_n = Vec3::Zero(), v_ref_n = Vec3::Zero();              // reference point
  double wheel_angle = 0.0;  // alpha [rad]
  double wheel_rate = 0.0;   // alpha_dot [rad/s]
  double steer = 0.0;        // delta [rad] (a steered wheel on a track)
  double distance = 0.0;     // rolled by the wheel (track: S(s); else s) [m]
};

struct SensedEnvironment {
  Vec3 g_n = Vec3(0.0, 0.0, kDefaultGravity);
  Vec3 omega_ie_n = Vec3::Zero();
};

ImuKinematics EvaluateImu(const VehicleState& vehicle, const ImuMount& mount, double gravity);

// Instantaneous sensed rates (omega_ib^b, f^b).
void SensedRates(const ImuKinematics& k, const SensedEnvironment& env, Vec3* gyro, Vec3* accel);

constexpr int kGaussNodes = 3;
// Abscissae (on [0, 1]) and weights (sum 1) of the quadrature over one
// interval split into `substeps` equal parts.
struct Quadrature {
  explicit Quadrature(int substeps);
  std::vector<double> nodes;
  std::vector<double> weights;
};

}  // namespace wheelins::simulator
