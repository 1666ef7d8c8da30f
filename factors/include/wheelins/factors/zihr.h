// Zero integrated heading rate (ZIHR) while the vehicle stands still (paper
// Section III-B, end). Two models:
//
//   ZihrRateModel  (used by the EKF) the heading RATE is zero: a measurement
//                  of the gyro error states, relative by construction;
//   ZihrModel      the heading of a direction fixed in the IMU equals a held
//                  value: an ABSOLUTE heading measurement (for an estimator
//                  that carries the held heading as a state of its own, e.g.
//                  a smoother node at the start of the stop; repeated EKF
//                  updates against a held copy double-count, see below).
//
// Frames, signs, units: wheelins/core/conventions.h.
//
// ---------------------------------------------------------------------------
// ZihrRateModel
// ---------------------------------------------------------------------------
// Measurement: the raw gyro averaged over a window of T seconds ending at the
// update, omega~^b, during which the detector found the vehicle at rest. With
// the state's gyro errors (paper eq. 8, as in wheel_nhc.h)
//   omega_ib^b = (omega~^b - b_g) ./ (1 + s_g)
//   omega_nb^b = omega_ib^b - C_b_n omega_ie^n      (omega_ie^n: member, 0 default)
// the heading rate is the down component of the body rate resolved in n,
//   h(x) = e_D^T C_n_b omega_nb^b,   z = 0,   r = h(x)   (1 row, rad/s).
// At rest the true omega_nb^b is zero, so r = e_D^T C_n_b (d_bg-part + the
// mean gyro noise over the window): H has columns on b_g, s_g (and a phi
// column proportional to the tiny rate). Noise: the white gyro noise (ARW,
// density arw [rad/sqrt(s)]) averaged over T has std arw / sqrt(T); a
// configured floor sigma_extra [rad/s] (vibration, rocking) adds in
// quadrature:  sigma = sqrt(arw^2 / T + sigma_extra^2).
// Why it is honest when repeated every update interval: consecutive windows
// are disjoint, so their gyro noises are independent, and the quantity
// measured (the gyro error) is a state, not a copy of an earlier estimate.
// The heading itself is corrected only through the correlation P(phi, b_g)
// that the propagation built up, as Bayes says. Left out: the correlation
// between the window's mean gyro noise and the heading error the same noise
// made during the window (cov(phi_D, noise) = -arw^2, against R = arw^2 / T;
// it changes P by a term of order arw^2 * K_phi, far below P_phi_phi for
// windows of 0.5 s; the Monte-Carlo NEES test checks it, docs/models.md).
// With the 9-state filter (no gyro errors) the rate is the corrected gyro
// itself and H is (almost) zero: the update changes nothing.
//
// ---------------------------------------------------------------------------
// ZihrModel (absolute held heading)
// ---------------------------------------------------------------------------

// Direction d^b (unit or not; only its horizontal projection matters):
//   kAxle     the axle, d^b = C_b_w e_x = C_w_b^T e_x with the installation's
//             mounting angles (Wheel-IMU; the IMU roll about the axle is the
//             wheel angle, so the axle is the direction whose heading is
//             meaningful),
//   kFixed    a given d^b, e.g. the vehicle x axis C_b_v e_x of a body IMU.
//   d^n = C_n_b d^b,  psi_d = atan2(d_E, d_N),
//   r = wrap_(-pi, pi](psi_d - psi_held)      (1 row, not whitened).
// psi_held is usually HeadingOfDirection() of the state at the start of the
// stationary period. Returns false when d^n is (nearly) vertical.
//
// Used by: the smoother (with the held heading as a state); the EKF uses
// ZihrRateModel.
#pragma once

#include <Eigen/Core>
#include <cmath>

#include "wheelins/factors/cost.h"
#include "wheelins/factors/model_util.h"

namespace wheelins {
namespace factors {

struct ZihrRateModel {
  static constexpr int kResidualDim = 1;
  static constexpr int kDown = 2;  // index of the down axis of n

  Vec3 gyro_raw_b = Vec3::Zero();  // raw gyro averaged over the window [rad/s]
  Vec3 omega_ie_n = Vec3::Zero();  // Earth rate in n [rad/s]; zero = ignored
  double window = 0.5;             // T [s], the span the gyro was averaged over
  double arw = 0.0;                // gyro white-noise density [rad/sqrt(s)]
  double sigma_extra = 0.0;        // added rate std [rad/s]

  template <typename T>
  bool operator()(const ModelState<T>& x, const ModelInstallation<T>& /*inst*/,
                  T* residual) const {
    if (!(window > 0.0)) return false;
    const Vec3T<T> omega_ib_b = CorrectedGyro(gyro_raw_b, x);
    const Vec3T<T> omega_nb_b = BodyRateWrtNav(omega_ib_b, x.C_n_b, omega_ie_n);
    residual[0] = (x.C_n_b * omega_nb_b)(kDown);
    return true;
  }

  // sigma = sqrt(arw^2 / T + sigma_extra^2) [rad/s].
  double Sigma() const { return std::sqrt(arw * arw / window + sigma_extra * sigma_extra); }

  Eigen::Matrix<double, 1, 1> SqrtInformation() const {
    return Eigen::Matrix<double, 1, 1>::Constant(1.0 / Sigma());
  }

  static ceres::CostFunction* Create(const ZihrRateModel& m, const WheelInstallation& inst) {
    return ModelCost<ZihrRateModel>::Create(m, inst);
  }
};

struct ZihrModel {
  static constexpr int kResidualDim = 1;
  enum class Direction { kAxle, kFixed };

  Direction direction = Direction::kAxle;
  Vec3 direction_b = Vec3::UnitX();  // d^b for kFixed
  double heading_held = 0.0;         // psi_held [rad]
  double sigma = 0.1 * kDegToRad;    // [rad]

  template <typename T>
  Vec3T<T> DirectionInBody(const ModelInstallation<T>& inst) const {
    if (direction == Direction::kAxle) return inst.C_w_b().row(0).transpose();  // C_b_w e_x
    return direction_b.cast<T>();
  }

  template <typename T>
  bool operator()(const ModelState<T>& x, const ModelInstallation<T>& inst, T* residual) const {
    using std::atan2;
    const Vec3T<T> d_n = x.C_n_b * DirectionInBody(inst);
    const double h0 = ScalarPart(d_n.x());
    const double h1 = ScalarPart(d_n.y());
    const double d_norm2 = ScalarPart(d_n.squaredNorm());
    if (h0 * h0 + h1 * h1 < kMinAxleHorizontalNorm * kMinAxleHorizontalNorm * d_norm2) {
      return false;
    }
    residual[0] = WrapAngleResidual(T(atan2(d_n.y(), d_n.x())) - T(heading_held));
    return true;
  }

  // psi_d of a double state: the value to hold at the start of a stop.
  double HeadingOfDirection(const NavState& s, const WheelInstallation& inst) const {
    const ModelInstallation<double> q = ModelInstallation<double>::FromInstallation(inst);
    const Vec3 d_n = s.C_n_b() * DirectionInBody(q);
    return std::atan2(d_n.y(), d_n.x());
  }

  Eigen::Matrix<double, 1, 1> SqrtInformation() const {
    return Eigen::Matrix<double, 1, 1>::Constant(1.0 / sigma);
  }

  static ceres::CostFunction* Create(const ZihrModel& m, const WheelInstallation& inst) {
    return ModelCost<ZihrModel>::Create(m, inst);
  }
};

}  // namespace factors
}  // namespace wheelins
