// Strapdown mechanization; the equations are in mechanization.h.
#include "wheelins/core/mechanization.h"

namespace wheelins {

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
  if (have_prev_) phi += prev_dtheta_.cross(dtheta) / 12.0;

  const Mat3 C_n_b_prev = state->C_n_b();
  Vec3 dv_f_n = C_n_b_prev * (RightJacobianInverseSO3<double>(dtheta) * dvel);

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
