// The interface of the measurement-model layer shared by the EKF and the
// smoother.
//
// A measurement model is a functor with a templated
//
//   template <typename T>
//   bool operator()(const ModelState<T>& x, const ModelInstallation<T>& inst,
//                   T* residual) const;
//
// and `static constexpr int kResidualDim`. It holds its measurement (the
// averaged gyro, the odometer speed, a GNSS fix, ...) and its noise as
// double members; `residual` is the predicted-minus-measured value, NOT
// whitened (whitening is done by the caller with `Sqrt information()`).
// The same function serves
//  - the EKF: H = d residual / d (error state), by automatic differentiation
//    of the model at x_hat (+) dx, dx = 0 (ekf/), or a hand-derived H that a
//    test checks against it;
//  - the smoother: a Ceres AutoDiffCostFunction over the parameter blocks,
//    which fill a ModelState<T> (smoother/).
//
// Frames, signs, units: wheelins/core/conventions.h.
#pragma once

#include "wheelins/core/types.h"

namespace wheelins {
namespace factors {

// Navigation state and IMU errors as a model sees them (IMU in n).
template <typename T>
struct ModelState {
  Vec3T<T> p_n;    // IMU position [m]
  Vec3T<T> v_n;    // IMU velocity [m/s]
  Mat3T<T> C_n_b;  // IMU attitude (rotates b to n)
  Vec3T<T> bg;     // gyro bias [rad/s]
  Vec3T<T> ba;     // accel bias [m/s^2]
  Vec3T<T> sg;     // gyro scale factor [-]
  Vec3T<T> sa;     // accel scale factor [-]
  // Gyro non-orthogonality N [rad] (ImuErrors::ng), used by the models only
  // when `has_ng` (a plain flag, not differentiated): the smoother's
  // parameter blocks have no N, and the per-axis correction is kept exact
  // and cheap there.
  Mat3T<T> ng = Mat3T<T>::Zero();
  bool has_ng = false;

  // A ModelState<T> from a double state and errors (T constructed from
  // double).
  static ModelState FromNav(const NavState& s, const ImuErrors& e) {
    ModelState m;
    m.p_n = s.p_n.cast<T>();
    m.v_n = s.v_n.cast<T>();
    m.C_n_b = s.C_n_b().cast<T>();
    m.bg = e.bg.cast<T>();
    m.ba = e.ba.cast<T>();
    m.sg = e.sg.cast<T>();
    m.sa = e.sa.cast<T>();
    m.ng = e.ng.cast<T>();
    m.has_ng = !e.ng.isZero(0.0);
    return m;
  }
};

// Installation parameters that a calibration may estimate, as T; the rest
// of the installation (nominal axes, axle direction, nominal radius) are
// double constants taken from WheelInstallation.
template <typename T>
struct ModelInstallation {
  Vec3T<T> lever_arm_b;  // IMU centre -> wheel centre, in b [m]
  T mount_pitch;         // d_theta [rad]
  T mount_heading;       // d_psi [rad]
  T radius_scale;        // wheel radius = radius_scale * nominal.wheel_radius
  WheelInstallation nominal;

  static ModelInstallation FromInstallation(const WheelInstallation& w) {
    ModelInstallation m;
    m.lever_arm_b = w.lever_arm_b.cast<T>();
    m.mount_pitch = T(w.mount_pitch);
    m.mount_heading = T(w.mount_heading);
    m.radius_scale = T(1.0);
    m.nominal = w;
    return m;
  }
  // C_w_b = Rz(d_psi) Ry(d_theta) C_w0_b (conventions.h), with Rz Ry in
  // closed form and the constant C_w0_b kept in double (cheaper under Jets).
  Mat3T<T> C_w_b() const {
    using std::cos;
    using std::sin;
    const T cp = cos(mount_heading), sp = sin(mount_heading);
    const T ct = cos(mount_pitch), st = sin(mount_pitch);
    Mat3T<T> RzRy;
    RzRy << cp * ct, -sp, cp * st,
            sp * ct, cp, sp * st,
            -st, T(0), ct;
    Mat3T<T> out;
    for (int i = 0; i < 3; ++i) {
      for (int j = 0; j < 3; ++j) {
        out(i, j) = RzRy(i, 0) * nominal.C_w0_b(0, j) + RzRy(i, 1) * nominal.C_w0_b(1, j) +
                    RzRy(i, 2) * nominal.C_w0_b(2, j);
      }
    }
    return out;
  }
  T wheel_radius() const { return radius_scale * T(nominal.wheel_radius); }
};

}  // namespace factors
}  // namespace wheelins
