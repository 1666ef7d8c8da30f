// Test scenarios for the measurement-model tests (test_factors_*.cc): a
// Wheel-IMU on a rolling wheel, built from the vehicle motion by the frame
// chain of conventions.h, so that the state, the installation and the gyro
// are mutually consistent (noise-free kinematics).
#pragma once

#include <Eigen/Core>
#include <random>
#include <string>

#include "wheelins/core/types.h"

namespace wheelins {
namespace factors {
namespace test {

constexpr unsigned kSeed = 20240611u;
// Step of the 5-point numeric derivative: truncation O(h^4 f^(5)) ~ 1e-10,
// round-off eps |r| / h ~ 1e-12 for |r| ~ 100 (positions), both far below
// the 1e-6 tolerance.
constexpr double kNumericStep = 1e-3;
// A chassis IMU turns far slower than a wheel: fraction of the wheel's rate
// used for the body-IMU model's gyro.
constexpr double kBodyRateFraction = 0.02;
// Earth rate at 30 deg latitude, in n (NED).
constexpr double kTestLatitude = 30.0 * kDegToRad;

// The motion and the installation from which a scenario is built.
struct Motion {
  Vec3 rpy_vehicle = Vec3::Zero();   // C_n_v as Euler ZYX [rad]
  Vec3 omega_nv_v = Vec3::Zero();    // vehicle angular rate w.r.t. n, in v [rad/s]
  double speed = 5.0;                // forward speed of the wheel centre [m/s]
  double wheel_angle = 0.0;          // alpha [rad]
  Vec3 p_wheel_n = Vec3::Zero();     // wheel centre [m]
  bool earth_rotation = false;
};

struct Scenario {
  NavState x;                       // IMU state (true)
  ImuErrors e;                      // gyro/accel errors (true)
  WheelInstallation inst;
  Vec3 gyro_raw_b = Vec3::Zero();   // raw gyro: (1 + sg) omega_ib + bg
  Vec3 omega_ie_n = Vec3::Zero();
  Vec3 omega_nb_b = Vec3::Zero();   // true angular rate w.r.t. n
  Mat3 C_n_v = Mat3::Identity();    // true vehicle attitude
  Vec3 v_wheel_n = Vec3::Zero();    // true wheel-centre velocity
  std::string label;
};

// Builds the consistent state of an IMU on a wheel rolling without slip:
//   C_n_b = C_n_v C_v_w Rx(alpha) C_w_b, C_v_w = Rz(AxleYaw(axle)),
//   alpha_dot = v / (AxleSign r)        (v = AxleSign r omega_spin)
//   omega_nb^b = C_b_v omega_nv^v + C_b_w alpha_dot e_x,
//   v_wheel^n = C_n_v [v, 0, 0], v_imu^n = v_wheel^n - C_n_b (omega_nb^b x l^b),
//   p_imu^n = p_wheel^n - C_n_b l^b,
//   omega_ib^b = omega_nb^b + C_b_n omega_ie^n, raw = (1 + s_g) omega_ib + b_g.
// Note omega_spin = (C_w_b omega_nb^b)_x = alpha_dot + (C_w_v omega_nv^v)_x,
// so a vehicle rate about the axle (pitch rate) adds to the spin: pass
// omega_nv^v without a component along the axle for an exact speed.
inline Scenario BuildRolling(const Motion& m, const WheelInstallation& inst, const ImuErrors& e) {
  Scenario s;
  s.inst = inst;
  s.e = e;
  s.C_n_v = EulerToMatrix<double>(m.rpy_vehicle);
  const Mat3 C_v_w = Rz(AxleYaw(inst.axle));
  const Mat3 C_w_b = inst.C_w_b();
  const Mat3 C_v_b = C_v_w * Rx(m.wheel_angle) * C_w_b;
  const Mat3 C_n_b = s.C_n_v * C_v_b;
  const double alpha_dot = m.speed / (AxleSign(inst.axle) * inst.wheel_radius);
  s.omega_nb_b = C_v_b.transpose() * m.omega_nv_v + C_w_b.transpose() * (alpha_dot * Vec3::UnitX());
  s.v_wheel_n = s.C_n_v * Vec3(m.speed, 0.0, 0.0);
  s.x.q_n_b = Quat(C_n_b).normalized();
  s.x.v_n = s.v_wheel_n - C_n_b * s.omega_nb_b.cross(inst.lever_arm_b);
  s.x.p_n = m.p_wheel_n - C_n_b * inst.lever_arm_b;
  if (m.earth_rotation) {
    s.omega_ie_n = kEarthRate * Vec3(std::cos(kTestLatitude), 0.0, -std::sin(kTestLatitude));
  }
  const Vec3 omega_ib_b = s.omega_nb_b + C_n_b.transpose() * s.omega_ie_n;
  s.gyro_raw_b = (Vec3::Ones() + e.sg).cwiseProduct(omega_ib_b) + e.bg;
  return s;
}

// Nominal IMU axes for scenario k: the axle along b's x (Wheel-INS), along
// b's z (hub IMUs: C_w0_b = Ry(+90 deg) maps z_b to x_w), or along -y_b
// (C_w0_b = Rz(+90 deg) maps -y_b to x_w).
inline Mat3 NominalAxes(int k) {
  constexpr int kNumAxes = 3;
  switch (k % kNumAxes) {
    case 0:
      return Mat3::Identity();
    case 1:
      return Ry(kPi / 2.0);
    default:
      return Rz(kPi / 2.0);
  }
}

// Random, realistic scenario k: the axle direction alternates, the nominal
// axes cycle through NominalAxes, Earth rotation is on for every other pair.
inline Scenario RandomWheelScenario(std::mt19937* rng, int k) {
  std::uniform_real_distribution<double> unit(-1.0, 1.0);
  std::uniform_real_distribution<double> angle(-kPi, kPi);
  WheelInstallation inst;
  inst.axle = (k % 2 == 0) ? AxleDirection::kRight : AxleDirection::kLeft;
  inst.C_w0_b = NominalAxes(k / 2);
  inst.mount_pitch = 5.0 * kDegToRad * unit(*rng);
  inst.mount_heading = 5.0 * kDegToRad * unit(*rng);
  inst.lever_arm_b = 0.08 * Vec3(unit(*rng), unit(*rng), unit(*rng));
  inst.wheel_radius = 0.3 + 0.1 * unit(*rng);
  ImuErrors e;
  e.bg = 2e-3 * Vec3(unit(*rng), unit(*rng), unit(*rng));
  e.ba = 5e-2 * Vec3(unit(*rng), unit(*rng), unit(*rng));
  e.sg = 3e-3 * Vec3(unit(*rng), unit(*rng), unit(*rng));
  e.sa = 3e-3 * Vec3(unit(*rng), unit(*rng), unit(*rng));
  Motion m;
  m.rpy_vehicle = Vec3(0.05 * unit(*rng), 0.08 * unit(*rng), angle(*rng));
  m.omega_nv_v = Vec3(0.05 * unit(*rng), 0.05 * unit(*rng), 0.4 * unit(*rng));
  m.speed = 8.0 + 7.0 * unit(*rng);  // 1..15 m/s
  m.wheel_angle = angle(*rng);
  m.p_wheel_n = 100.0 * Vec3(unit(*rng), unit(*rng), 0.05 * unit(*rng));
  m.earth_rotation = (k / 4) % 2 == 1;
  Scenario s = BuildRolling(m, inst, e);
  s.label = "scenario " + std::to_string(k) +
            (inst.axle == AxleDirection::kRight ? " right" : " left") + " axes " +
            std::to_string((k / 2) % 3) + (m.earth_rotation ? " earth" : "");
  return s;
}

// max over columns j of |A_j - B_j| / max(|B_j|, kColumnFloor |B|_F): the
// relative error of each column, measured against a floor of 1e-3 of the
// whole Jacobian for (near-)zero columns (whose numeric value is round-off).
// `scale` replaces |B|_F when larger (for a Jacobian that may be all zero,
// e.g. the installation Jacobian of a model that does not use it, pass the
// norm of the model's state Jacobian).
constexpr double kColumnFloor = 1e-3;
inline double ColumnwiseRelativeError(const Eigen::MatrixXd& A, const Eigen::MatrixXd& B,
                                      double scale = 0.0) {
  const double floor = kColumnFloor * std::max(std::max(B.norm(), scale), 1e-12);
  double worst = 0.0;
  for (int j = 0; j < B.cols(); ++j) {
    worst = std::max(worst, (A.col(j) - B.col(j)).norm() / std::max(B.col(j).norm(), floor));
  }
  return worst;
}

}  // namespace test
}  // namespace factors
}  // namespace wheelins
