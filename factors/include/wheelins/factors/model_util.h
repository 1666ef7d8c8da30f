// Building blocks shared by the measurement models, templated on the scalar
// (double or ceres::Jet). Frames, signs, units: wheelins/core/conventions.h.
#pragma once

#include <ceres/jet.h>

#include <cmath>

#include "wheelins/core/rotation.h"
#include "wheelins/factors/model_state.h"

namespace wheelins {
namespace factors {

// The value part of a scalar (the Jet's a), for decisions that must not be
// differentiated (branching, angle wrapping).
inline double ScalarPart(double x) { return x; }
template <typename T, int N>
double ScalarPart(const ceres::Jet<T, N>& x) {
  return x.a;
}

// An angle difference wrapped to (-pi, pi]: the 2*pi multiple is chosen on
// the value and subtracted as a constant, so the derivative is 1.
template <typename T>
T WrapAngleResidual(const T& a) {
  const double value = ScalarPart(a);
  return a + T(WrapPi(value) - value);
}

// Smallest horizontal component |a_h| of a unit axle direction for which the
// vehicle heading is defined (the axle within 0.06 deg of the vertical is
// a wheel lying flat: the models report a degenerate geometry).
constexpr double kMinAxleHorizontalNorm = 1e-3;

// omega_ib^b from a raw gyro (conventions.h, "IMU errors"):
// (I + diag(sg) + ng)^-1 (omega_raw - bg) when the state carries a
// non-orthogonality (x.has_ng), else (omega_raw - bg) ./ (1 + sg); the same
// as ImuErrors::CorrectGyro.
template <typename T>
Vec3T<T> CorrectedGyro(const Vec3& omega_raw_b, const ModelState<T>& x) {
  const Vec3T<T> d = omega_raw_b.cast<T>() - x.bg;
  if (!x.has_ng) return d.cwiseQuotient(Vec3T<T>::Ones() + x.sg);
  Mat3T<T> M = x.ng;
  for (int i = 0; i < 3; ++i) M(i, i) += T(1.0) + x.sg(i);
  return M.inverse() * d;
}

// omega_nb^b = omega_ib^b - C_b_n omega_ie^n (no transport rate: n is fixed).
template <typename T>
Vec3T<T> BodyRateWrtNav(const Vec3T<T>& omega_ib_b, const Mat3T<T>& C_n_b,
                        const Vec3& omega_ie_n) {
  return omega_ib_b - C_n_b.transpose() * omega_ie_n.cast<T>();
}

// Level vehicle frame of a Wheel-IMU from the axle (the header of
// wheel_nhc.h gives the reasoning):
//   a^n   = C_n_b C_b_w e_x                      (axle direction in n)
//   psi_a = atan2(a_E, a_N)                      (heading of its horizontal part)
//   psi_v = psi_a - AxleYaw(axle)                (right: -90 deg, left: +90 deg)
//   C_n_v = Rz(psi_v)                            (roll = pitch = 0)
// Returns false when the axle is (nearly) vertical.
template <typename T>
bool LevelVehicleFromAxle(const Mat3T<T>& C_n_b, const Mat3T<T>& C_w_b, AxleDirection axle,
                          Mat3T<T>* C_n_v) {
  using std::atan2;
  const Vec3T<T> a_n = C_n_b * Vec3T<T>(C_w_b.row(0).transpose());  // C_b_w e_x = row 0 of C_w_b
  const double horizontal2 =
      ScalarPart(a_n.x()) * ScalarPart(a_n.x()) + ScalarPart(a_n.y()) * ScalarPart(a_n.y());
  if (horizontal2 < kMinAxleHorizontalNorm * kMinAxleHorizontalNorm) return false;
  const T psi_v = atan2(a_n.y(), a_n.x()) - T(AxleYaw(axle));
  *C_n_v = Rz(psi_v);
  return true;
}

}  // namespace factors
}  // namespace wheelins
