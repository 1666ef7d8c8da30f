// Analytic motions and their exact, rate-AVERAGED IMU samples, for testing
// the mechanization and the estimators against known truth.
//
// Frames, signs and units: wheelins/core/conventions.h (n NED, v FRD, w wheel
// with x along the axle, b IMU; C_n_b rotates b to n; lever arm l^b from the
// IMU centre to the wheel centre / vehicle reference point, in b).
//
// A motion gives, at any time t, the exact kinematics of the IMU relative to
// the (Earth-fixed) n frame: p^n, v^n, a^n = dv^n/dt, C_n_b and the angular
// rate omega_nb^b (defined by dC_n_b/dt = C_n_b [omega_nb^b x]).
//
// The sensed quantities (conventions.h, "IMU samples") are
//   omega_ib^b(t) = omega_nb^b(t) + C_b^n(t) omega_ie^n
//   f^b(t)        = C_b^n(t) (a^n(t) + 2 omega_ie^n x v^n(t) - g^n)
// with omega_ie^n and g^n from MechanizationOptions (omega_ie^n = 0 unless
// earth_rotation; the transport rate is ignored, n is fixed at the start
// point, as in the mechanization). Sample k at t_k holds their AVERAGE over
// (t_{k-1}, t_k], computed by composite Gauss-Legendre quadrature of the
// analytic expressions (kGaussPanels panels of 5 nodes per interval; for a
// rate of 25 rad/s at 120 Hz the quadrature error is below 1e-15 relative),
// never by differencing sampled truth.
//
// Lever arm (a rigid IMU at l^b from a reference point P):
//   p_imu = p_P - C_n_b l^b
//   v_imu = v_P - C_n_b (omega x l^b)
//   a_imu = a_P - C_n_b (omega_dot x l^b + omega x (omega x l^b))
// with omega = omega_nb^b and omega_dot its time derivative in b.
#pragma once

#include <memory>
#include <vector>

#include "wheelins/core/mechanization.h"
#include "wheelins/core/types.h"

namespace wheelins {
namespace test {

// Exact kinematics of the IMU at one instant (see the header comment).
struct Kinematics {
  Vec3 p_n = Vec3::Zero();         // [m]
  Vec3 v_n = Vec3::Zero();         // [m/s]
  Vec3 a_n = Vec3::Zero();         // dv^n/dt [m/s^2]
  Mat3 C_n_b = Mat3::Identity();
  Vec3 omega_nb_b = Vec3::Zero();  // [rad/s]
};

// A motion of the IMU, analytic in t.
class AnalyticMotion {
 public:
  virtual ~AnalyticMotion() = default;
  virtual Kinematics At(double t) const = 0;
};

// The instantaneous sensed rate and specific force (header comment).
void SensedAt(const Kinematics& k, const MechanizationOptions& env, Vec3* omega_ib_b,
              Vec3* f_b);

// Averaged sensed rates over (t0, t1].
ImuSample AveragedSample(const AnalyticMotion& motion, double t0, double t1,
                         const MechanizationOptions& env);

// IMU samples at t_k = t_start + k / rate, k = 0..N with N = round(duration *
// rate). Sample 0 is the first sample of a file: dt = 0 and the instantaneous
// rates at t_start (the mechanization skips it); samples 1..N hold the
// averages over (t_{k-1}, t_k].
ImuSeries SynthesizeImu(const AnalyticMotion& motion, double t_start, double duration,
                        double rate, const MechanizationOptions& env);

// The truth as a NavState of the IMU.
NavState TruthState(const AnalyticMotion& motion, double t);

// ---------------------------------------------------------------------------
// Rigid-body motions
// ---------------------------------------------------------------------------

// At rest at p_n with a constant attitude.
class StaticMotion : public AnalyticMotion {
 public:
  StaticMotion(const Vec3& p_n, const Mat3& C_n_b) : p_n_(p_n), C_n_b_(C_n_b) {}
  Kinematics At(double t) const override;

 private:
  Vec3 p_n_;
  Mat3 C_n_b_;
};

// Constant velocity v^n in a straight line from p0 (at t = 0), constant attitude.
class ConstantVelocityMotion : public AnalyticMotion {
 public:
  ConstantVelocityMotion(const Vec3& p0_n, const Vec3& v_n, const Mat3& C_n_b)
      : p0_n_(p0_n), v_n_(v_n), C_n_b_(C_n_b) {}
  Kinematics At(double t) const override;

 private:
  Vec3 p0_n_, v_n_;
  Mat3 C_n_b_;
};

// Spinning in place at p_n about the b-frame x axis:
//   C_n_b(t) = C_n_b0 Rx(spin_rate t),  omega_nb^b = [spin_rate, 0, 0].
class SpinInPlaceMotion : public AnalyticMotion {
 public:
  SpinInPlaceMotion(const Vec3& p_n, const Mat3& C_n_b0, double spin_rate)
      : p_n_(p_n), C_n_b0_(C_n_b0), spin_rate_(spin_rate) {}
  Kinematics At(double t) const override;

 private:
  Vec3 p_n_;
  Mat3 C_n_b0_;
  double spin_rate_;
};

// A varying-rate (coning-type) motion: Euler ZYX angles
//   roll(t)  = roll_rate t + roll_amp sin(w t)
//   pitch(t) = pitch_amp sin(w t + pitch_phase)
//   yaw(t)   = yaw0 + yaw_amp sin(w t)
// so that the rate vector changes direction within each sample, and a
// sinusoidal translation p^n(t) = p0 + trans_amp .* sin(trans_freq t)
// (component-wise). omega_nb^b from the Euler kinematics:
//   omega = [roll' - yaw' sin(pitch),
//            pitch' cos(roll) + yaw' sin(roll) cos(pitch),
//            -pitch' sin(roll) + yaw' cos(roll) cos(pitch)].
struct WobbleParams {
  double roll_rate = 0.0;    // [rad/s]
  double roll_amp = 0.0;     // [rad]
  double pitch_amp = 0.0;    // [rad]
  double pitch_phase = 0.0;  // [rad]
  double yaw0 = 0.0;         // [rad]
  double yaw_amp = 0.0;      // [rad]
  double freq = 0.0;         // w [rad/s]
  Vec3 p0_n = Vec3::Zero();
  Vec3 trans_amp = Vec3::Zero();  // [m]
  double trans_freq = 0.0;        // [rad/s]
};
class WobbleMotion : public AnalyticMotion {
 public:
  explicit WobbleMotion(const WobbleParams& p) : p_(p) {}
  Kinematics At(double t) const override;

 private:
  WobbleParams p_;
};

// ---------------------------------------------------------------------------
// Planar vehicle paths and the IMUs riding on them
// ---------------------------------------------------------------------------

// State of a level vehicle reference point moving in the n-frame north-east
// plane (roll = pitch = 0, C_n_v = Rz(psi)).
struct PlanarState {
  double distance = 0.0;  // travelled distance s [m]
  double speed = 0.0;     // ds/dt, forward along v x [m/s]
  double accel = 0.0;     // d speed / dt [m/s^2]
  double psi = 0.0;       // heading [rad]
  double psi_rate = 0.0;  // [rad/s]
  double psi_acc = 0.0;   // [rad/s^2]
  Vec3 p_n = Vec3::Zero();  // [m]
  // Velocity and acceleration of the reference point in n.
  Vec3 v_n() const;
  Vec3 a_n() const;  // accel * forward + speed * psi_rate * right
};

class PlanarPath {
 public:
  virtual ~PlanarPath() = default;
  virtual PlanarState At(double t) const = 0;
};

// Straight line at constant speed from p0 with heading psi.
class StraightPath : public PlanarPath {
 public:
  StraightPath(const Vec3& p0_n, double psi, double speed)
      : p0_n_(p0_n), psi_(psi), speed_(speed) {}
  PlanarState At(double t) const override;

 private:
  Vec3 p0_n_;
  double psi_, speed_;
};

// Circle of radius R at constant speed from p0 with initial heading psi0;
// turn_sign +1 turns right (heading increasing, NED), -1 left.
class CirclePath : public PlanarPath {
 public:
  CirclePath(const Vec3& p0_n, double psi0, double speed, double radius, double turn_sign)
      : p0_n_(p0_n), psi0_(psi0), speed_(speed), psi_rate_(turn_sign * speed / radius) {}
  PlanarState At(double t) const override;

 private:
  Vec3 p0_n_;
  double psi0_, speed_, psi_rate_;
};

// Slalom at constant speed: heading psi(t) = psi0 + amp sin(freq t), so the
// turn rate psi' = amp freq cos(freq t) changes sign and size (the case the
// three-sample coning correction is for, mechanization.h). The position
// p(t) = p0 + speed int_0^t [cos psi, sin psi, 0] dt has no closed form: it
// is tabulated at construction every kSlalomTableStep up to `duration`
// (Gauss-Legendre, 10 nodes per step) and completed the same way from the
// nearest knot (error far below 1e-12 m for freq * kSlalomTableStep << 1).
class SlalomPath : public PlanarPath {
 public:
  SlalomPath(const Vec3& p0_n, double psi0, double speed, double amp, double freq,
             double duration);
  PlanarState At(double t) const override;

 private:
  Vec3 Integral(double t0, double t1) const;  // int [cos psi, sin psi, 0] dt
  Vec3 p0_n_;
  double psi0_, speed_, amp_, freq_;
  std::vector<Vec3> table_;  // p at k * kSlalomTableStep
};

// Wheel-IMU on a wheel whose centre follows `path` (conventions.h chain):
//   C_n_b = Rz(psi) C_v_w Rx(alpha) C_w_b,  C_v_w = Rz(AxleYaw(axle)),
//   alpha = AxleSign(axle) * s / r   (v = AxleSign * r * omega_spin),
//   omega_nb^b = C_b^n [0, 0, psi'] + C_b^w [alpha', 0, 0],
//   omega_dot  = -omega x (C_b^n [0,0,psi']) + C_b^n [0,0,psi''] + C_b^w [alpha'',0,0],
// and the IMU at lever arm l^b from the wheel centre (header comment).
// alpha0 is the wheel angle at s = 0.
class WheelImuMotion : public AnalyticMotion {
 public:
  WheelImuMotion(std::shared_ptr<const PlanarPath> path, const WheelInstallation& inst,
                 double alpha0 = 0.0)
      : path_(std::move(path)), inst_(inst), alpha0_(alpha0) {}
  Kinematics At(double t) const override;
  // Wheel angle alpha at t [rad].
  double WheelAngle(double t) const;
  // The truth record at t: wheel centre = path point, C_n_v = Rz(psi),
  // IMU attitude and position, travelled distance.
  TruthRecord Truth(double t) const;
  const PlanarPath& path() const { return *path_; }
  const WheelInstallation& installation() const { return inst_; }

 private:
  std::shared_ptr<const PlanarPath> path_;
  WheelInstallation inst_;
  double alpha0_;
};

// Body IMU on the vehicle whose reference point follows `path`:
//   C_n_b = Rz(psi) C_v_b,  omega_nb^b = C_b^v [0, 0, psi'],
//   omega_dot = C_b^v [0, 0, psi''], lever arm l^b from the IMU to the point.
class VehicleImuMotion : public AnalyticMotion {
 public:
  VehicleImuMotion(std::shared_ptr<const PlanarPath> path, const BodyInstallation& inst)
      : path_(std::move(path)), inst_(inst) {}
  Kinematics At(double t) const override;

 private:
  std::shared_ptr<const PlanarPath> path_;
  BodyInstallation inst_;
};

// Applies the lever-arm relations of the header comment: the kinematics of
// the IMU from those of the reference point P and omega_dot.
Kinematics ImuFromReferencePoint(const Vec3& p_P_n, const Vec3& v_P_n, const Vec3& a_P_n,
                                 const Mat3& C_n_b, const Vec3& omega_nb_b,
                                 const Vec3& omega_dot_b, const Vec3& lever_arm_b);

}  // namespace test
}  // namespace wheelins
