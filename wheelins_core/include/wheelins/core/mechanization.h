// Strapdown mechanization in the local-level NED frame, as Wheel-INS does it.
//
// Frames, signs and units: wheelins/core/conventions.h. Samples hold rates
// averaged over their interval (t_{k-1}, t_k].
//
// Attitude (two-sample coning):
//   dtheta_k = omega_k dt_k,  phi_k = dtheta_k + 1/12 dtheta_{k-1} x dtheta_k
//   C_n_b(k) = Exp(-omega_ie^n dt_k) C_n_b(k-1) Exp(phi_k)
// Velocity: the specific-force increment is rotated with the exact rotation
//   over the interval, assuming the angular rate and the specific force in n
//   are constant across it:
//   dv^n_f = C_n_b(k-1) Jr^-1(dtheta_k) f_k dt_k,
//   where Jr is the right Jacobian of SO(3) (Jr(x) = int_0^1 Exp(-s x) ds).
//   This is exact for a gyro spinning at a constant rate in a constant
//   specific-force field (a wheel rolling at constant speed); the classic
//   two-sample rotation + sculling terms leave a spurious (omega dt)^2 g / 6
//   there (0.01-0.02 m/s^2 at wheel rates), see conventions.md. For slowly
//   rotating bodies both agree to second order.
//   v^n(k) = v^n(k-1) + dv^n_f + (g^n - 2 omega_ie^n x v^n(k-1)) dt_k
// Position (trapezoidal): p^n(k) = p^n(k-1) + (v^n(k-1) + v^n(k)) dt_k / 2.
//
// omega_ie^n = Omega [cos(lat), 0, -sin(lat)] when Earth rotation is enabled
// (off by default as in Wheel-INS); the transport rate is always ignored
// (n is fixed at the start point).
#pragma once

#include "wheelins/core/types.h"

namespace wheelins {

struct MechanizationOptions {
  double gravity = kDefaultGravity;  // |g^n| [m/s^2]
  bool earth_rotation = false;        // include omega_ie in n
  double latitude = 0.0;              // [rad], used when earth_rotation
  Vec3 omega_ie_n() const;            // zero unless earth_rotation
  Vec3 g_n() const { return Vec3(0.0, 0.0, gravity); }
};

// Propagates a navigation state over one IMU interval.
class Mechanization {
 public:
  explicit Mechanization(const MechanizationOptions& options = {});

  // Advances `state` (at time t_{k-1}) to the time of `sample` using the
  // error-corrected sample k. The previous sample's angular increment is
  // remembered for the coning term; call Reset() after a gap or a restart.
  void Propagate(const ImuSample& sample, NavState* state);

  // Forget the previous increment (no coning term on the next step).
  void Reset() { have_prev_ = false; }

  const MechanizationOptions& options() const { return options_; }

 private:
  MechanizationOptions options_;
  Vec3 omega_ie_n_;
  Vec3 prev_dtheta_ = Vec3::Zero();
  bool have_prev_ = false;
};

}  // namespace wheelins
