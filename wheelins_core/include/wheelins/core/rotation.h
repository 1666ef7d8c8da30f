// Rotation utilities: skew, Euler ZYX, rotation vector (SO(3) Exp/Log and
// Jacobians), quaternions. Templated on the scalar so that the measurement
// models can use them under Ceres automatic differentiation.
//
// Conventions (names C_<to>_<from>, Euler ZYX stored [roll, pitch, yaw],
// Eigen quaternion storage x, y, z, w): wheelins/core/conventions.h.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cmath>

#include "wheelins/core/conventions.h"

namespace wheelins {

using Vec3 = Eigen::Vector3d;
using Mat3 = Eigen::Matrix3d;
using Quat = Eigen::Quaterniond;

template <typename T>
using Vec3T = Eigen::Matrix<T, 3, 1>;
template <typename T>
using Mat3T = Eigen::Matrix<T, 3, 3>;

// skew(a) * b == a.cross(b).
template <typename T>
Mat3T<T> Skew(const Vec3T<T>& a) {
  Mat3T<T> m;
  m << T(0), -a.z(), a.y(),
       a.z(), T(0), -a.x(),
       -a.y(), a.x(), T(0);
  return m;
}

// Elementary rotations C = R(angle): coordinates of a frame rotated by
// +angle about the axis, expressed in the original frame (active rotation).
template <typename T>
Mat3T<T> Rx(const T& a) {
  using std::cos;
  using std::sin;
  Mat3T<T> m;
  m << T(1), T(0), T(0), T(0), cos(a), -sin(a), T(0), sin(a), cos(a);
  return m;
}
template <typename T>
Mat3T<T> Ry(const T& a) {
  using std::cos;
  using std::sin;
  Mat3T<T> m;
  m << cos(a), T(0), sin(a), T(0), T(1), T(0), -sin(a), T(0), cos(a);
  return m;
}
template <typename T>
Mat3T<T> Rz(const T& a) {
  using std::cos;
  using std::sin;
  Mat3T<T> m;
  m << cos(a), -sin(a), T(0), sin(a), cos(a), T(0), T(0), T(0), T(1);
  return m;
}

// Euler ZYX [roll, pitch, yaw] -> C = Rz(yaw) Ry(pitch) Rx(roll).
template <typename T>
Mat3T<T> EulerToMatrix(const Vec3T<T>& rpy) {
  return Rz(rpy.z()) * Ry(rpy.y()) * Rx(rpy.x());
}

// C -> Euler ZYX [roll, pitch, yaw], yaw and roll in (-pi, pi], pitch in
// [-pi/2, pi/2]. At pitch = +-90 deg the split between roll and yaw is
// arbitrary (roll is set to 0).
template <typename T>
Vec3T<T> MatrixToEuler(const Mat3T<T>& C) {
  using std::asin;
  using std::atan2;
  using std::abs;
  Vec3T<T> rpy;
  T s = -C(2, 0);
  if (s > T(1)) s = T(1);
  if (s < T(-1)) s = T(-1);
  rpy.y() = asin(s);
  if (abs(C(2, 0)) < T(1.0 - 1e-12)) {
    rpy.x() = atan2(C(2, 1), C(2, 2));
    rpy.z() = atan2(C(1, 0), C(0, 0));
  } else {
    rpy.x() = T(0);
    rpy.z() = atan2(-C(0, 1), C(1, 1));
  }
  return rpy;
}

// Heading (yaw) of a rotation C_n_x: the direction of x's x axis in the
// north-east plane, atan2(C(1,0), C(0,0)).
template <typename T>
T Heading(const Mat3T<T>& C_n_x) {
  using std::atan2;
  return atan2(C_n_x(1, 0), C_n_x(0, 0));
}

// Wrap an angle to (-pi, pi].
inline double WrapPi(double a) {
  a = std::fmod(a + kPi, 2.0 * kPi);
  if (a <= 0.0) a += 2.0 * kPi;
  return a - kPi;
}

// SO(3) exponential of a rotation vector (Rodrigues), with a series for small
// angles so that it is smooth (and autodiff-safe) at zero.
template <typename T>
Mat3T<T> ExpSO3(const Vec3T<T>& phi) {
  using std::cos;
  using std::sin;
  using std::sqrt;
  const T theta2 = phi.squaredNorm();
  const Mat3T<T> K = Skew(phi);
  T a, b;  // C = I + a K + b K^2
  if (theta2 < T(1e-10)) {
    a = T(1) - theta2 / T(6);
    b = T(0.5) - theta2 / T(24);
  } else {
    const T theta = sqrt(theta2);
    a = sin(theta) / theta;
    b = (T(1) - cos(theta)) / theta2;
  }
  return Mat3T<T>::Identity() + a * K + b * K * K;
}

// SO(3) logarithm: rotation vector of C (angle in [0, pi]).
inline Vec3 LogSO3(const Mat3& C) {
  Eigen::AngleAxisd aa(C);
  return aa.angle() * aa.axis();
}

// Right Jacobian of SO(3): Exp(phi + d) ~= Exp(phi) Exp(Jr(phi) d).
// Jr(phi) = integral_0^1 Exp(-s phi) ds.
template <typename T>
Mat3T<T> RightJacobianSO3(const Vec3T<T>& phi) {
  using std::cos;
  using std::sin;
  using std::sqrt;
  const T theta2 = phi.squaredNorm();
  const Mat3T<T> K = Skew(phi);
  T a, b;  // Jr = I - a K + b K^2
  if (theta2 < T(1e-10)) {
    a = T(0.5) - theta2 / T(24);
    b = T(1.0 / 6.0) - theta2 / T(120);
  } else {
    const T theta = sqrt(theta2);
    a = (T(1) - cos(theta)) / theta2;
    b = (theta - sin(theta)) / (theta2 * theta);
  }
  return Mat3T<T>::Identity() - a * K + b * K * K;
}

// Inverse of the right Jacobian of SO(3).
template <typename T>
Mat3T<T> RightJacobianInverseSO3(const Vec3T<T>& phi) {
  using std::cos;
  using std::sin;
  using std::sqrt;
  const T theta2 = phi.squaredNorm();
  const Mat3T<T> K = Skew(phi);
  T c;  // Jr^-1 = I + K/2 + c K^2
  if (theta2 < T(1e-10)) {
    c = T(1.0 / 12.0) + theta2 / T(720);
  } else {
    const T theta = sqrt(theta2);
    c = (T(1) / theta2) - (T(1) + cos(theta)) / (T(2) * theta * sin(theta));
  }
  return Mat3T<T>::Identity() + T(0.5) * K + c * K * K;
}

// Quaternion from a rotation vector (unit, w >= 0 for |phi| <= pi).
inline Quat QuatFromRotVec(const Vec3& phi) {
  const double theta = phi.norm();
  if (theta < 1e-12) {
    Quat q(1.0, 0.5 * phi.x(), 0.5 * phi.y(), 0.5 * phi.z());
    return q.normalized();
  }
  return Quat(Eigen::AngleAxisd(theta, phi / theta));
}

inline Vec3 RotVecFromQuat(const Quat& q) { return LogSO3(q.toRotationMatrix()); }

inline Quat QuatFromEuler(const Vec3& rpy) { return Quat(EulerToMatrix<double>(rpy)).normalized(); }
inline Vec3 EulerFromQuat(const Quat& q) { return MatrixToEuler<double>(q.toRotationMatrix()); }

// Re-orthonormalise a nearly orthonormal matrix (nearest rotation).
inline Mat3 Orthonormalize(const Mat3& C) { return Quat(C).normalized().toRotationMatrix(); }

}  // namespace wheelins
