// Strapdown mechanization; the equations are in mechanization.h.
#include "wheelins/core/mechanization.h"

namespace wheelins {

namespace {
// Below this increment angle [rad] the coefficients of ConingCorrection use
// their series (error O(theta^4), avoids the cancellation in s1 - 1/s1).
constexpr double kConingSeriesAngle = 1e-2;
}  // namespace

Vec3 ConingCorrection(const Vec3& dtheta_prev, const Vec3& dtheta) {
  const double theta = dtheta.norm();
  double a, b;  // correction = a K d + b K^2 d (mechanization.h)
  if (theta < kConingSeriesAngle) {
    const double theta2 = theta * theta;
    a = 1.0 / 12.0 - theta2 / 360.0;
    b = -(1.0 / 24.0 + theta2 / 480.0);
  } else {
    const double x = 0.5 * theta;
    const double sin_x = std::sin(x);
    const double s1 = x / sin_x;
    const double g = theta * (s1 - 1.0 / s1) / (4.0 * sin_x * sin_x);
    a = g * std::cos(x) / theta;
    b = -g * sin_x / (theta * theta);
  }
  const Vec3 Kd = dtheta.cross(dtheta - dtheta_prev);
  return a * Kd + b * dtheta.cross(Kd);
}

Vec3 SpinScullingCorrection(const Vec3& dtheta_prev, const Vec3& dtheta, const Vec3& dvel) {
  const Vec3 d = dtheta - dtheta_prev;
  const double theta2 = dtheta.squaredNorm();
  // Split d into the change of the spin rate (along dtheta_k) and the turn
  // of the rate axis (perpendicular to it).
  const Vec3 d_axial = theta2 > 0.0 ? Vec3(dtheta * (dtheta.dot(d) / theta2)) : d;
  const Vec3 d_perp = d - d_axial;
  const Vec3 e_perp = d_perp.cross(dvel);
  const Vec3 e_perp_axial =
      theta2 > 0.0 ? Vec3(dtheta * (dtheta.dot(e_perp) / theta2)) : Vec3::Zero();
  return -d_axial.cross(dvel) / 12.0 + e_perp_axial / 12.0 - e_perp / 6.0;
}

Vec3 MechanizationOptions::omega_ie_n() const {
  if (!earth_rotation) return Vec3::Zero();
  return kEarthRate * Vec3(std::cos(latitude), 0.0, -std::sin(latitude));
}

Mechanization::Mechanization(const MechanizationOptions& options)
    : options_(options), omega_ie_n_(options.omega_ie_n()) {}

void Mechanization::Propagate(const ImuSample& sample, NavState* state) {
  const double dt = sample.t - state->t;
  if (!(dt > 0.0)) {  // nothing to integrate (repeated or first sample)
    state->t = sample.t;
    return;
  }
  const Vec3 dtheta = sample.gyro * dt;
  const Vec3 dvel = sample.accel * dt;

  Vec3 phi = dtheta;
  if (have_prev_) phi += ConingCorrection(prev_dtheta_, dtheta);

  const Mat3 C_n_b_prev = state->C_n_b();
  Vec3 dv_b = RightJacobianInverseSO3<double>(dtheta) * dvel;
  if (have_prev_) dv_b += SpinScullingCorrection(prev_dtheta_, dtheta, dvel);
  Vec3 dv_f_n = C_n_b_prev * dv_b;

  Quat q_new = state->q_n_b * QuatFromRotVec(phi);
  if (options_.earth_rotation) {
    const Vec3 zeta = omega_ie_n_ * dt;
    q_new = QuatFromRotVec(-zeta) * q_new;
    dv_f_n -= 0.5 * zeta.cross(dv_f_n);
  }

  const Vec3 v_prev = state->v_n;
  const Vec3 coriolis = -2.0 * omega_ie_n_.cross(v_prev);
  state->v_n = v_prev + dv_f_n + (options_.g_n() + coriolis) * dt;
  state->p_n += 0.5 * (v_prev + state->v_n) * dt;
  state->q_n_b = q_new.normalized();
  state->t = sample.t;

  prev_dtheta_ = dtheta;
  have_prev_ = true;
}

}  // namespace wheelins
