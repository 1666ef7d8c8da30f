// Strapdown mechanization in the local-level NED frame, as Wheel-INS does it.
//
// Frames, signs and units: wheelins/core/conventions.h. Samples hold rates
// averaged over their interval (t_{k-1}, t_k].
//
// Attitude:
//   dtheta_k = omega_k dt_k,
//   phi_k = dtheta_k + ConingCorrection3(dtheta_{k-2}, dtheta_{k-1}, dtheta_k)
//   (ConingCorrection(dtheta_{k-1}, dtheta_k) on the second sample after a
//   start or Reset, nothing on the first)
//   C_n_b(k) = Exp(-omega_ie^n dt_k) C_n_b(k-1) Exp(phi_k)
// Velocity: the specific-force increment is rotated with the exact rotation
//   over the interval, assuming the angular rate and the specific force in n
//   are constant across it:
//   dv^n_f = C_n_b(k-1) (Jr^-1(dtheta_k) f_k dt_k + SpinScullingCorrection(...)),
//   where Jr is the right Jacobian of SO(3) (Jr(x) = int_0^1 Exp(-s x) ds).
//   This is exact for a gyro spinning at a constant rate in a constant
//   specific-force field (a wheel rolling at constant speed); the classic
//   two-sample rotation + sculling terms leave a spurious (omega dt)^2 g / 6
//   there (0.01-0.02 m/s^2 at wheel rates), see conventions.md. For slowly
//   rotating bodies both agree to second order.
//   v^n(k) = v^n(k-1) + dv^n_f + (g^n - 2 omega_ie^n x v^n(k-1)) dt_k
//
// Why the textbook coning term is not enough on a wheel (derivation; tests in
// tests/test_mechanization.cc, RollingWheelOnACircle and SmokeDataset).
// A wheel spinning at Omega about its axle while the vehicle turns at psi'
// moves as C(t) = Exp(w_n t) C0 Exp(w_b t): a rate w_b constant in b (the
// spin) and a rate w_n constant in n (the turn). Over one interval, with
// theta = w_b dt, K = [theta x], E = Exp(theta) and u = C_n_b(k-1)^T w_n
// (small, first order):
//   exact increment   phi = theta + Jl^-1(theta) u dt    (Jl(x) = Jr(-x))
//   averaged samples  dtheta_k = theta + Jr(theta) u dt,
//                     dtheta_k - dtheta_{k-1} = Jr(theta) (I - E) u dt.
// The textbook phi = dtheta_k + dtheta_{k-1} x dtheta_k / 12 then errs by
// K^3 u dt / 24 per sample: in b it turns with the spin, so in n it does not
// average out but is a steady tilt rate Omega^3 psi' dt^3 / 24 about the
// vehicle's forward axis (at 15 rad/s, 200 Hz, R = 20 m: 2.8 cm of position
// error after 20 s, growing as t^3). Solving the two sample equations for u gives, for
// every spin angle |theta| < 2 pi, exactly (to first order in u):
//   phi = dtheta_k + M(theta) (dtheta_k - dtheta_{k-1}),  M = a K + b K^2,
//   a = g cos(x) / |theta|,  b = -g sin(x) / |theta|^2,  x = |theta| / 2,
//   g = |theta| (s - 1/s) / (4 sin^2 x),  s = x / sin(x);
//   a = 1/12 - |theta|^2/360 + ..., b = -(1/24 + |theta|^2/480) + ...
// whose first term is the textbook one (ConingCorrection).
//
// Second order in u, along the spin axis (ConingCorrection). With the same
// model, phi = Log(Exp(u dt) E) and the two-sample phi differ at second
// order by an error along the axle, theta^3 |u dt|^2 / 180 (times the unit
// axle; measured, relative deviation < 1 % for |theta| < 0.8). It does not
// rotate with the spin: it is a steady error of the wheel angle, i.e. a tilt
// about the axle (the vehicle pitch), that does not cancel when the turns
// alternate (|u|^2 = psi'^2 has one sign). With
// |d_perp| = |u dt| 4 sin^2(theta/2) / theta = |u dt| theta (1 + O(theta^2)),
// the samples give it as -|d_perp|^2 dtheta_k / 180.
//
// A turn rate that changes (ConingCorrection3). The two-sample solution
// assumes u constant; a turn rate w_n(t) = w0 + w1 t changing over the
// samples (psi'' != 0: every real route, a slalom, the T-shaped robot track)
// leaves an error of first order in w1 along the vehicle's forward axis
// (the tilt that integrates, through the turns, to a steady roll/pitch
// error: 0.61 m of horizontal error over robot-track1 with every error off,
// whether or not there is a lever arm or a mounting angle). On the plane
// perpendicular to the spin axis e, every function of K acts as a complex
// number (K -> i theta, i = e x), so with tau = t / dt from t_{k-1},
// A = C_b^n w0 dt and B = C_b^n w1 dt^2 (b at t_{k-1}):
//   dtheta_j,perp = I0_j A + I1_j B,
//   I0_j = int exp(-i theta tau) dtau, I1_j = int tau exp(-i theta tau) dtau
//   over tau in [0,1] (j = k), [-1,0] (k-1), [-2,-1] (k-2);
//   exact phi_perp - dtheta_k,perp = (Jl^-1 - I0_k) A + (Jl^-1 / 2 - I1_k) B,
//   Jl^-1 = i theta / (exp(i theta) - 1).
// The two differences d1 = dtheta_k - dtheta_{k-1}, d2 = dtheta_{k-1} -
// dtheta_{k-2} (their parts perpendicular to dtheta_k; the axial parts are a
// changing spin, integrated exactly) are a 2x2 complex linear system in A
// and B; solving it gives
//   phi_k = dtheta_k + c1 d1 + c2 d2 - |d1_perp|^2 dtheta_k / 180,
//   c1 = 37 theta^2 / 720 + i theta / 8 + ...,  c2 = -37 theta^2 / 720 - i theta / 24 + ...
// (the series below |theta| = 1e-2, the closed form above). With B = 0 it
// is the two-sample solution. Measured on the slalom of
// tests/test_mechanization.cc (RollingWheelOnASlalom): the horizontal tilt
// grows by 2.4e-7 rad in 55 s with the two-sample correction and by 3e-9
// rad with this one; robot-track1 with every error off: 0.61 m -> 0.023 m.
// Velocity in the same model, with the specific force co-rotating with the
// turn (f^n(t) = Exp(w_n t) f^n: gravity is along a vertical w_n):
//   exact dv = C_n_b(k-1) Jl(u dt) Jr^-1(theta) f_k dt.
// Expanded to the first order in u and in theta and written with the
// samples, its difference from C_n_b(k-1) Jr^-1(dtheta_k) f_k dt is
//   (dtheta_k (dtheta_k . e_perp) / |dtheta_k|^2) / 12 - e_perp / 6,
//   e_perp = d_perp x dvel_k,
// with d_perp the part of d = dtheta_k - dtheta_{k-1} perpendicular to
// dtheta_k (the turn of the rate axis). The part of d along dtheta_k (a
// changing spin rate: the wheel accelerating) is the textbook case of a
// rate that changes linearly along a fixed axis, whose correction is
// -d_axial x dvel_k / 12. SpinScullingCorrection returns the sum; every term
// is bounded by |d| |dvel_k| (no division by a small angle survives), so
// noise is not amplified, and for a slowly rotating body it is second order.
// Position (trapezoidal): p^n(k) = p^n(k-1) + (v^n(k-1) + v^n(k)) dt_k / 2.
//
// omega_ie^n = Omega [cos(lat), 0, -sin(lat)] when Earth rotation is enabled
// (off by default as in Wheel-INS); the transport rate is always ignored
// (n is fixed at the start point).
#pragma once

#include "wheelins/core/types.h"

namespace wheelins {

// The attitude correction phi_k - dtheta_k of the header comment:
//   a(|dtheta_k|) K d + b(|dtheta_k|) K^2 d,  K = [dtheta_k x],
//   d = dtheta_k - dtheta_{k-1}
// (= dtheta_{k-1} x dtheta_k / 12 + dtheta_k x (dtheta_k x dtheta_{k-1}) / 24
//  + O(theta^4 |d|)).
Vec3 ConingCorrection(const Vec3& dtheta_prev, const Vec3& dtheta);

// The three-sample attitude correction phi_k - dtheta_k of the header
// comment (a turn rate changing linearly over the three samples):
//   Re(c1) d1_perp + Im(c1) e x d1_perp + Re(c2) d2_perp + Im(c2) e x d2_perp
//   - |d1_perp|^2 dtheta_k / 180,
//   d1 = dtheta_k - dtheta_{k-1}, d2 = dtheta_{k-1} - dtheta_{k-2}, e = dtheta_k / |dtheta_k|
// (c1 = 37 theta^2 / 720 + i theta / 8 + ..., c2 = -37 theta^2 / 720 - i theta / 24 + ...).
// Falls back to ConingCorrection for |dtheta_k| = 0 or >= pi.
Vec3 ConingCorrection3(const Vec3& dtheta_prev2, const Vec3& dtheta_prev, const Vec3& dtheta);

// The velocity correction of the header comment (in b at t_{k-1}, [m/s]):
//   -d_axial x dvel / 12 + (dtheta (dtheta . e_perp) / |dtheta|^2) / 12 - e_perp / 6,
//   d = dtheta - dtheta_prev = d_axial (along dtheta) + d_perp,
//   e_perp = d_perp x dvel.
Vec3 SpinScullingCorrection(const Vec3& dtheta_prev, const Vec3& dtheta, const Vec3& dvel);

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
  void Reset() { have_prev_ = have_prev2_ = false; }

  const MechanizationOptions& options() const { return options_; }

 private:
  MechanizationOptions options_;
  Vec3 omega_ie_n_;
  Vec3 prev_dtheta_ = Vec3::Zero();   // dtheta_{k-1}
  Vec3 prev2_dtheta_ = Vec3::Zero();  // dtheta_{k-2}
  bool have_prev_ = false;
  bool have_prev2_ = false;
};

}  // namespace wheelins
