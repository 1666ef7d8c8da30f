// Mechanization (wheelins/core/mechanization.h) on analytic motions whose
// exact rate-averaged IMU samples come from analytic_motion.h; frames and
// signs: wheelins/core/conventions.h. Every case runs 60 s at 200 Hz (or the
// stated rate) from the true initial state and compares with the truth.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <memory>
#include <string>

#include "analytic_motion.h"
#include "smoke_motion.h"
#include "wheelins/core/mechanization.h"

namespace wheelins {
namespace test {
namespace {

constexpr double kDuration = 60.0;      // [s]
constexpr double kRate = 200.0;         // [Hz]
constexpr double kPosTol = 0.01;        // the bound on the final position error [m]
constexpr double kWheelRadius = 0.3;    // [m]
constexpr double kWheelSpeed = 4.5;     // [m/s] -> 15 rad/s on a 0.3 m wheel
constexpr double kFastWheelSpeed = 7.5; // [m/s] -> 25 rad/s
constexpr double kSpinRate = 15.0;      // [rad/s]
constexpr double kFastSpinRate = 25.0;  // [rad/s]
constexpr double kSlowRate = 120.0;     // [Hz]
constexpr double kLatitude = 30.0 * kDegToRad;

struct RunResult {
  double pos_err = 0.0;      // final |p - p_true| [m]
  double max_pos_err = 0.0;  // over the run [m]
  double vel_err = 0.0;      // final |v - v_true| [m/s]
  double att_err = 0.0;      // final attitude error angle [rad]
  NavState final_state;
};

double AttitudeError(const Mat3& C_est, const Mat3& C_true) {
  return LogSO3(C_true.transpose() * C_est).norm();
}

// Any propagator with the Mechanization::Propagate signature.
template <typename Propagator>
RunResult RunWith(Propagator* prop, const AnalyticMotion& motion, const ImuSeries& imu) {
  NavState s = TruthState(motion, imu.front().t);
  RunResult r;
  for (const ImuSample& sample : imu) {
    prop->Propagate(sample, &s);
    r.max_pos_err = std::max(r.max_pos_err, (s.p_n - motion.At(sample.t).p_n).norm());
  }
  const Kinematics truth = motion.At(s.t);
  r.pos_err = (s.p_n - truth.p_n).norm();
  r.vel_err = (s.v_n - truth.v_n).norm();
  r.att_err = AttitudeError(s.C_n_b(), truth.C_n_b);
  r.final_state = s;
  return r;
}

RunResult RunMotion(const AnalyticMotion& motion, double rate = kRate,
              const MechanizationOptions& sensed = {}, const MechanizationOptions& mech = {}) {
  const ImuSeries imu = SynthesizeImu(motion, 0.0, kDuration, rate, sensed);
  Mechanization m(mech);
  return RunWith(&m, motion, imu);
}

// The measured figures, for the report (ctest --output-on-failure -V).
void Report(const std::string& name, const RunResult& r) {
  std::printf("[ measured ] %-34s pos %.3e m (max %.3e)  vel %.3e m/s  att %.3e rad\n",
              name.c_str(), r.pos_err, r.max_pos_err, r.vel_err, r.att_err);
}

void ExpectAccurate(const std::string& name, const RunResult& r, double vel_tol,
                    double att_tol) {
  Report(name, r);
  EXPECT_LT(r.pos_err, kPosTol) << name;
  EXPECT_LT(r.max_pos_err, kPosTol) << name;
  EXPECT_LT(r.vel_err, vel_tol) << name;
  EXPECT_LT(r.att_err, att_tol) << name;
}

// Velocity and attitude tolerances for motions the algorithm integrates
// exactly (constant rate axis, specific force constant in n or in b at
// small angles): only rounding and the O(dt^2) trapezoidal position rule.
constexpr double kExactVelTol = 1e-5;  // [m/s]
constexpr double kExactAttTol = 1e-8;  // [rad]

WheelInstallation Wheel(AxleDirection axle) {
  WheelInstallation w;
  w.wheel_radius = kWheelRadius;
  w.axle = axle;
  return w;
}

// ---------------------------------------------------------------------------
// The generator itself: analytic derivatives agree with the analytic values
// (central differences of the truth are used only to CHECK the generator).
// ---------------------------------------------------------------------------
void ExpectConsistentKinematics(const AnalyticMotion& m, double t) {
  constexpr double kH = 1e-5;  // [s]
  const Kinematics k = m.At(t), kp = m.At(t + kH), km = m.At(t - kH);
  const Vec3 omega_num = LogSO3(km.C_n_b.transpose() * kp.C_n_b) / (2.0 * kH);
  EXPECT_LT((omega_num - k.omega_nb_b).norm(), 1e-6 * (1.0 + k.omega_nb_b.norm())) << t;
  EXPECT_LT(((kp.p_n - km.p_n) / (2.0 * kH) - k.v_n).norm(), 1e-6 * (1.0 + k.v_n.norm()));
  EXPECT_LT(((kp.v_n - km.v_n) / (2.0 * kH) - k.a_n).norm(), 1e-5 * (1.0 + k.a_n.norm()));
}

// A wheel-like spin with a 1.3 Hz wobble of all three angles (the rate vector
// turns within each sample) plus a sinusoidal translation.
WobbleParams WheelLikeWobble() {
  WobbleParams wp;
  wp.roll_rate = kSpinRate;
  wp.roll_amp = 0.2;
  wp.pitch_amp = 0.15;
  wp.pitch_phase = 0.7;
  wp.yaw_amp = 0.1;
  wp.freq = 2.0 * kPi * 1.3;
  wp.trans_amp = Vec3(0.5, -0.3, 0.1);
  wp.trans_freq = 2.0;
  return wp;
}

TEST(AnalyticMotion, DerivativesAreConsistent) {
  const WobbleMotion wobble(WheelLikeWobble());

  WheelInstallation inst = Wheel(AxleDirection::kLeft);
  inst.lever_arm_b = Vec3(0.02, -0.05, 0.04);
  inst.mount_pitch = 2.0 * kDegToRad;
  inst.mount_heading = -1.5 * kDegToRad;
  SmokeProfile profile;
  const WheelImuMotion wheel(std::make_shared<SmokePath>(profile), inst, 0.4);

  BodyInstallation body;
  body.C_v_b = EulerToMatrix<double>(Vec3(0.03, -0.05, 0.02));
  body.lever_arm_b = Vec3(0.6, -0.3, 0.2);
  const VehicleImuMotion car(
      std::make_shared<CirclePath>(Vec3(1, 2, 0), 0.4, 5.0, 20.0, -1.0), body);

  for (double t : {0.3, 7.1, 12.0, 24.9, 31.2, 47.5, 55.0}) {
    ExpectConsistentKinematics(wobble, t);
    ExpectConsistentKinematics(wheel, t);
    ExpectConsistentKinematics(car, t);
  }
}

// Averaging a g vector that spins at omega over dt has the closed form
// |f_avg| = g sin(omega dt / 2) / (omega dt / 2): checks the quadrature.
TEST(AnalyticMotion, AveragedSpecificForceOfASpinningImu) {
  const SpinInPlaceMotion spin(Vec3::Zero(), Rz(kPi / 2.0), kFastSpinRate);
  const MechanizationOptions env;
  const double dt = 1.0 / kSlowRate;
  const double half = 0.5 * kFastSpinRate * dt;
  const ImuSample s = AveragedSample(spin, 1.0, 1.0 + dt, env);
  EXPECT_NEAR(s.accel.norm(), env.gravity * std::sin(half) / half, 1e-12);
  EXPECT_NEAR(s.accel.x(), 0.0, 1e-12);
  EXPECT_LT((s.gyro - Vec3(kFastSpinRate, 0, 0)).norm(), 1e-12);
}

// Rolling without slipping: the wheel's contact point (r below the centre)
// is at rest, v_c + omega_nw^n x [0, 0, r] = 0, for both axle directions;
// the gyro's axle rate gives the speed (WheelInstallation::WheelSpeed), and
// at alpha = 0 C_n_b = Rz(psi +- 90 deg) (conventions.md).
TEST(AnalyticMotion, WheelRollsWithoutSlippingOnBothSides) {
  for (AxleDirection axle : {AxleDirection::kRight, AxleDirection::kLeft}) {
    const WheelInstallation inst = Wheel(axle);
    const double psi = 0.5;
    const WheelImuMotion m(std::make_shared<StraightPath>(Vec3::Zero(), psi, kWheelSpeed),
                           inst);
    for (double t : {0.0, 0.37, 2.0}) {
      const Kinematics k = m.At(t);
      const Vec3 omega_n = k.C_n_b * k.omega_nb_b;
      const Vec3 v_contact = k.v_n + omega_n.cross(Vec3(0, 0, kWheelRadius));
      EXPECT_LT(v_contact.norm(), 1e-12);
      EXPECT_NEAR(inst.WheelSpeed(k.omega_nb_b), kWheelSpeed, 1e-12);
    }
    const Mat3 expected = Rz(psi + AxleYaw(axle));
    EXPECT_LT((m.At(0.0).C_n_b - expected).norm(), 1e-12);
  }
}

// ---------------------------------------------------------------------------
// The correction terms of mechanization.h
// ---------------------------------------------------------------------------

// The closed form and the series of ConingCorrection's coefficients meet at
// the series threshold (1e-2 rad), and for small angles the correction is
// the textbook dtheta_{k-1} x dtheta_k / 12 plus dtheta_k x (dtheta_k x
// dtheta_{k-1}) / 24.
TEST(MechanizationTerms, ConingCorrectionSeriesAndClosedFormAgree) {
  const Vec3 axis = Vec3(0.8, -0.36, 0.48).normalized();
  const Vec3 turn(0.0, 3e-3, -2e-3);
  constexpr double kThreshold = 1e-2, kEps = 1e-9;
  const Vec3 below = ConingCorrection(kThreshold * (1.0 - kEps) * axis + turn,
                                      kThreshold * (1.0 - kEps) * axis);
  const Vec3 above = ConingCorrection(kThreshold * (1.0 + kEps) * axis + turn,
                                      kThreshold * (1.0 + kEps) * axis);
  // The series is accurate to O(theta^4) ~ 1e-8 relative.
  EXPECT_LT((below - above).norm(), 1e-7 * below.norm());
  for (double theta : {1e-3, 5e-2, 0.2}) {
    const Vec3 cur = theta * axis, prev = cur + Vec3(1e-4, -2e-4, 3e-4);
    const Vec3 d = cur - prev;
    const Vec3 d_perp = d - cur * (cur.dot(d) / cur.squaredNorm());
    const Vec3 low_order = prev.cross(cur) / 12.0 + cur.cross(cur.cross(prev)) / 24.0 -
                           d_perp.squaredNorm() / 180.0 * cur;
    const Vec3 c = ConingCorrection(prev, cur);
    // The next terms are O(theta^3 |d|) relative to the first.
    EXPECT_LT((c - low_order).norm(), theta * theta * (prev.cross(cur)).norm()) << theta;
  }
}

// Per sample, on a wheel that spins at 15 rad/s and turns (the model of the
// derivation), the corrected increment matches the exact one
// Log(C_n_b(k-1)^T C_n_b(k)) far better than the textbook term does.
TEST(MechanizationTerms, ConingCorrectionIsExactForASpinningTurningWheel) {
  WheelInstallation inst;
  inst.wheel_radius = kWheelRadius;
  const WheelImuMotion m(
      std::make_shared<CirclePath>(Vec3::Zero(), 0.2, kWheelSpeed, 5.0, 1.0), inst, 0.3);
  const double dt = 1.0 / kRate;
  const double t1 = 3.0;
  const ImuSample prev = AveragedSample(m, t1 - 2.0 * dt, t1 - dt, {});
  const ImuSample cur = AveragedSample(m, t1 - dt, t1, {});
  const Vec3 dth_prev = prev.gyro * dt, dth = cur.gyro * dt;
  const Vec3 exact = LogSO3(m.At(t1 - dt).C_n_b.transpose() * m.At(t1).C_n_b);
  const double err_classic = (dth + dth_prev.cross(dth) / 12.0 - exact).norm();
  const double err_mech = (dth + ConingCorrection(dth_prev, dth) - exact).norm();
  std::printf("[ measured ] one-sample increment error: classic %.3e rad, mechanization %.3e rad\n",
              err_classic, err_mech);
  EXPECT_LT(err_mech, 0.01 * err_classic);
}

// ConingCorrection3: its series and closed form meet at |theta| = 1e-2; on
// a wheel whose turn rate changes (a slalom, at the largest psi''), one
// increment is much closer to the exact Log(C_n_b(k-1)^T C_n_b(k)) than
// with the two-sample ConingCorrection.
TEST(MechanizationTerms, ConingCorrection3SeriesClosedFormAndChangingTurn) {
  const Vec3 axis = Vec3(0.8, -0.36, 0.48).normalized();
  constexpr double kThreshold = 1e-2, kEps = 1e-9;
  const Vec3 t1(0.0, 3e-4, -2e-4), t2(1e-4, -2e-4, 4e-4);
  const double lo = kThreshold * (1.0 - kEps), hi = kThreshold * (1.0 + kEps);
  const Vec3 below = ConingCorrection3(lo * axis + t1 + t2, lo * axis + t1, lo * axis);
  const Vec3 above = ConingCorrection3(hi * axis + t1 + t2, hi * axis + t1, hi * axis);
  // The series drops O(theta^3) terms of c1, c2: O(theta^2) = 1e-4 relative.
  EXPECT_LT((below - above).norm(), kThreshold * kThreshold * below.norm());

  WheelInstallation inst;
  inst.wheel_radius = kWheelRadius;
  constexpr double kAmp = 0.5, kFreq = 1.0;
  const WheelImuMotion m(
      std::make_shared<SlalomPath>(Vec3::Zero(), 0.2, kWheelSpeed, kAmp, kFreq, 5.0), inst, 0.3);
  const double dt = 1.0 / kRate;
  const double tk = 0.5 * kPi / kFreq;  // |psi''| largest
  const Vec3 d2 = AveragedSample(m, tk - 3.0 * dt, tk - 2.0 * dt, {}).gyro * dt;
  const Vec3 d1 = AveragedSample(m, tk - 2.0 * dt, tk - dt, {}).gyro * dt;
  const Vec3 d0 = AveragedSample(m, tk - dt, tk, {}).gyro * dt;
  const Vec3 exact = LogSO3(m.At(tk - dt).C_n_b.transpose() * m.At(tk).C_n_b);
  const double err2 = (d0 + ConingCorrection(d1, d0) - exact).norm();
  const double err3 = (d0 + ConingCorrection3(d2, d1, d0) - exact).norm();
  std::printf("[ measured ] slalom one-sample increment error: two-sample %.3e rad, "
              "three-sample %.3e rad\n", err2, err3);
  EXPECT_LT(err3, 0.1 * err2);
}

// SpinScullingCorrection: zero for a constant rate; for a rate changing
// along a fixed axis it is -d x dvel / 12; it is bounded by |d| |dvel| even
// for a vanishing rotation.
TEST(MechanizationTerms, SpinScullingCorrectionCases) {
  const Vec3 dvel(0.01, -0.02, 0.05);
  const Vec3 dth(0.07, 0.01, -0.02);
  EXPECT_LT(SpinScullingCorrection(dth, dth, dvel).norm(), 1e-18);
  const Vec3 d_axial = 0.01 * dth;
  EXPECT_LT((SpinScullingCorrection(dth - d_axial, dth, dvel) + d_axial.cross(dvel) / 12.0)
                .norm(), 1e-15);
  const Vec3 d(1e-6, -2e-6, 5e-7);
  for (double theta : {0.0, 1e-12, 1e-3}) {
    const Vec3 cur = theta * Vec3::UnitX();
    EXPECT_LE(SpinScullingCorrection(cur - d, cur, dvel).norm(),
              (1.0 / 12.0 + 1.0 / 6.0) * d.norm() * dvel.norm() * (1.0 + 1e-12));
  }
}

// ---------------------------------------------------------------------------
// Mechanization on analytic motions
// ---------------------------------------------------------------------------
TEST(Mechanization, AtRestLevelAndTilted) {
  const StaticMotion level(Vec3(1, 2, 3), Mat3::Identity());
  ExpectAccurate("rest level", RunMotion(level), kExactVelTol, kExactAttTol);
  const StaticMotion tilted(Vec3(-4, 5, 0),
                            EulerToMatrix<double>(Vec3(10, -20, 135) * kDegToRad));
  ExpectAccurate("rest tilted", RunMotion(tilted), kExactVelTol, kExactAttTol);
}

TEST(Mechanization, ConstantVelocityWithConstantAttitude) {
  const ConstantVelocityMotion m(Vec3(0, 0, 0), Vec3(3.0, -4.0, 0.5),
                                 EulerToMatrix<double>(Vec3(5, -8, 40) * kDegToRad));
  ExpectAccurate("constant velocity", RunMotion(m), kExactVelTol, kExactAttTol);
}

// A body IMU (tilted in the vehicle, with a lever arm) on a car driving a
// circle R = 20 m at 5 m/s, both turn directions.
TEST(Mechanization, ConstantTurn) {
  constexpr double kRadius = 20.0, kSpeed = 5.0;
  BodyInstallation body;
  body.C_v_b = EulerToMatrix<double>(Vec3(2, -3, 1) * kDegToRad);
  body.lever_arm_b = Vec3(0.8, -0.4, 0.3);
  for (double turn : {+1.0, -1.0}) {
    const VehicleImuMotion m(
        std::make_shared<CirclePath>(Vec3::Zero(), 0.3, kSpeed, kRadius, turn), body);
    ExpectAccurate(turn > 0 ? "circle right turn" : "circle left turn", RunMotion(m), 1e-4, 1e-8);
  }
}

TEST(Mechanization, SpinningInPlaceLikeAWheel) {
  // Axle horizontal (the worst case: g perpendicular to the spin axis).
  const SpinInPlaceMotion m(Vec3::Zero(), Rz(120.0 * kDegToRad), kSpinRate);
  ExpectAccurate("spin in place 15 rad/s 200 Hz", RunMotion(m), kExactVelTol, 1e-8);
  const SpinInPlaceMotion fast(Vec3::Zero(), Rz(120.0 * kDegToRad), kFastSpinRate);
  ExpectAccurate("spin in place 25 rad/s 120 Hz", RunMotion(fast, kSlowRate), kExactVelTol, 1e-8);
}

// The Wheel-INS case: the IMU at the centre of a wheel rolling straight at
// constant speed, left and right axle, with and without mounting angles.
TEST(Mechanization, RollingWheelImuAtTheCentre) {
  struct Case {
    double speed, rate;
    const char* label;
  };
  for (const Case& c : {Case{kWheelSpeed, kRate, "15 rad/s 200 Hz"},
                        Case{kFastWheelSpeed, kSlowRate, "25 rad/s 120 Hz"}}) {
    for (AxleDirection axle : {AxleDirection::kRight, AxleDirection::kLeft}) {
      for (bool mounted : {false, true}) {
        WheelInstallation inst = Wheel(axle);
        if (mounted) {
          inst.mount_pitch = 2.0 * kDegToRad;
          inst.mount_heading = -1.5 * kDegToRad;
        }
        const WheelImuMotion m(std::make_shared<StraightPath>(Vec3::Zero(), 0.6, c.speed),
                               inst, 0.25);
        const std::string name = std::string("rolling ") +
                                 (axle == AxleDirection::kRight ? "right " : "left ") +
                                 (mounted ? "mounted " : "") + c.label;
        ExpectAccurate(name, RunMotion(m, c.rate), kExactVelTol, 1e-8);
      }
    }
  }
}

// The textbook two-sample algorithm (attitude with the same coning term,
// velocity with the rotation and sculling corrections
//   dv = C_n_b(k-1) (dvel + dtheta x dvel / 2
//                    + (dtheta_{k-1} x dvel + dvel_{k-1} x dtheta) / 12)
// ), kept here only to show what the exact rotation of the specific force in
// the mechanization removes.
class ClassicTwoSample {
 public:
  void Propagate(const ImuSample& s, NavState* st) {
    const double dt = s.t - st->t;
    if (!(dt > 0.0)) {
      st->t = s.t;
      return;
    }
    const Vec3 dth = s.gyro * dt, dvel = s.accel * dt;
    Vec3 phi = dth, dv_b = dvel + 0.5 * dth.cross(dvel);
    if (have_prev_) {
      phi += prev_dth_.cross(dth) / 12.0;
      dv_b += (prev_dth_.cross(dvel) + prev_dvel_.cross(dth)) / 12.0;
    }
    const Vec3 v_prev = st->v_n;
    st->v_n += st->C_n_b() * dv_b + MechanizationOptions().g_n() * dt;
    st->p_n += 0.5 * (v_prev + st->v_n) * dt;
    st->q_n_b = (st->q_n_b * QuatFromRotVec(phi)).normalized();
    st->t = s.t;
    prev_dth_ = dth;
    prev_dvel_ = dvel;
    have_prev_ = true;
  }

 private:
  Vec3 prev_dth_ = Vec3::Zero(), prev_dvel_ = Vec3::Zero();
  bool have_prev_ = false;
};

// At 25 rad/s and 120 Hz the textbook algorithm leaves a spurious specific
// force of about (omega dt)^2 g / 6 (conventions.md); the mechanization's
// exact rotation removes it.
TEST(Mechanization, SpuriousSpecificForceIsGoneAtWheelRates) {
  const SpinInPlaceMotion m(Vec3::Zero(), Rz(30.0 * kDegToRad), kFastSpinRate);
  const ImuSeries imu = SynthesizeImu(m, 0.0, kDuration, kSlowRate, {});
  const double theta = kFastSpinRate / kSlowRate;
  const double spurious = theta * theta * kDefaultGravity / 6.0;  // [m/s^2]

  ClassicTwoSample classic;
  const RunResult rc = RunWith(&classic, m, imu);
  const double classic_force = rc.vel_err / kDuration;  // mean acceleration error
  std::printf("[ measured ] classic two-sample: force error %.4e m/s^2, (w dt)^2 g/6 = %.4e,"
              " pos err %.3f m\n", classic_force, spurious, rc.pos_err);
  EXPECT_NEAR(classic_force, spurious, 0.2 * spurious);

  Mechanization mech;
  const RunResult r = RunWith(&mech, m, imu);
  ExpectAccurate("spin 25 rad/s 120 Hz (vs classic)", r, kExactVelTol, 1e-8);
  EXPECT_LT(r.vel_err / kDuration, 1e-4 * spurious);
}

// A stationary IMU senses Earth rotation. With earth_rotation on, it stays
// put; off, the attitude turns at omega_ie^n: heading at -Omega sin(lat)
// (the vertical, down, component) and a tilt about north at Omega cos(lat)
// that leaks gravity east: p_E = g Omega cos(lat) t^3 / 6.
TEST(Mechanization, EarthRotation) {
  MechanizationOptions env;
  env.earth_rotation = true;
  env.latitude = kLatitude;
  const Mat3 C0 = EulerToMatrix<double>(Vec3(3, -2, 50) * kDegToRad);
  const StaticMotion m(Vec3::Zero(), C0);

  ExpectAccurate("earth rotation on", RunMotion(m, kRate, env, env), kExactVelTol, 1e-8);

  // Earth rotation off, level IMU (for a tilted one the heading rate picks up
  // tan(pitch) times the horizontal Earth rate as well).
  const Mat3 C_level = Rz(50.0 * kDegToRad);
  const StaticMotion level(Vec3::Zero(), C_level);
  const RunResult off = RunMotion(level, kRate, env, MechanizationOptions{});
  const double heading_rate =
      WrapPi(Heading<double>(off.final_state.C_n_b()) - Heading<double>(C_level)) / kDuration;
  const double expected_rate = -kEarthRate * std::sin(kLatitude);
  std::printf("[ measured ] earth rotation off: heading rate %.4f deg/h (expected %.4f),"
              " east drift %.3f m\n", heading_rate * kRadToDeg * kSecondsPerHour,
              expected_rate * kRadToDeg * kSecondsPerHour, off.final_state.p_n.y());
  EXPECT_NEAR(heading_rate, expected_rate, 0.01 * std::abs(expected_rate));
  const double expected_east = kDefaultGravity * kEarthRate * std::cos(kLatitude) *
                               std::pow(kDuration, 3) / 6.0;
  EXPECT_NEAR(off.final_state.p_n.y(), expected_east, 0.02 * expected_east);
}

// Varying rate: a wheel-like spin with a 1.3 Hz wobble of all three angles
// (the rate vector turns within each sample) plus a sinusoidal translation.
// The coning term reduces the attitude error against the same update without it.
TEST(Mechanization, VaryingRateConingMotion) {
  const WobbleMotion m(WheelLikeWobble());
  const ImuSeries imu = SynthesizeImu(m, 0.0, kDuration, kRate, {});
  Mechanization mech;
  const RunResult r = RunWith(&mech, m, imu);
  Report("wobble (coning) 200 Hz", r);
  EXPECT_LT(r.pos_err, 0.1);
  EXPECT_LT(r.vel_err, 0.01);
  EXPECT_LT(r.att_err, 1e-4);

  // Attitude alone: no coning term, the textbook two-sample term
  // dtheta_{k-1} x dtheta_k / 12, the two-sample ConingCorrection, and the
  // mechanization's update (ConingCorrection3 once two previous increments
  // exist, ConingCorrection on the second sample).
  const Mat3 C0 = m.At(0.0).C_n_b;
  Mat3 C_none = C0, C_classic = C0, C_two = C0, C_mech = C0;
  for (std::size_t i = 1; i < imu.size(); ++i) {
    const Vec3 dth = imu[i].gyro * imu[i].dt;
    const Vec3 prev = imu[i - 1].gyro * imu[i - 1].dt;
    const bool have_prev = i > 1;
    const bool have_prev2 = i > 2;
    const Vec3 classic = have_prev ? Vec3(prev.cross(dth) / 12.0) : Vec3::Zero();
    const Vec3 two_term = have_prev ? ConingCorrection(prev, dth) : Vec3::Zero();
    const Vec3 mech_term =
        have_prev2 ? ConingCorrection3(imu[i - 2].gyro * imu[i - 2].dt, prev, dth) : two_term;
    C_none = Orthonormalize(C_none * ExpSO3<double>(dth));
    C_classic = Orthonormalize(C_classic * ExpSO3<double>(Vec3(dth + classic)));
    C_two = Orthonormalize(C_two * ExpSO3<double>(Vec3(dth + two_term)));
    C_mech = Orthonormalize(C_mech * ExpSO3<double>(Vec3(dth + mech_term)));
  }
  const Mat3 C_true = m.At(imu.back().t).C_n_b;
  const double e_none = AttitudeError(C_none, C_true);
  const double e_classic = AttitudeError(C_classic, C_true);
  const double e_two = AttitudeError(C_two, C_true);
  const double e_mech = AttitudeError(C_mech, C_true);
  std::printf("[ measured ] wobble attitude: none %.3e rad, classic two-sample %.3e rad,"
              " ConingCorrection %.3e rad, mechanization (three-sample) %.3e rad\n", e_none,
              e_classic, e_two, e_mech);
  EXPECT_LT(e_classic, 0.1 * e_none);
  EXPECT_LT(e_two, 0.1 * e_classic);
  EXPECT_LT(e_mech, e_two);
  EXPECT_NEAR(e_mech, r.att_err, 1e-9);  // the same update as Propagate
}

// The Wheel-INS case with a turn: the IMU at the centre of a wheel rolling
// on a circle (R = 20 m, 4.5 m/s: 15 rad/s spin, 0.225 rad/s yaw), both
// axle directions. The spin makes the rate axis turn by ~0.075 rad per
// sample; the textbook coning term leaves a tilt drift of
// Omega^3 psi' dt^3 / 24 (mechanization.h), which the mechanization removes.
TEST(Mechanization, RollingWheelOnACircle) {
  constexpr double kRadius = 20.0;
  for (AxleDirection axle : {AxleDirection::kRight, AxleDirection::kLeft}) {
    for (double turn : {+1.0, -1.0}) {
      const WheelImuMotion m(
          std::make_shared<CirclePath>(Vec3::Zero(), 0.2, kWheelSpeed, kRadius, turn),
          Wheel(axle), 0.1);
      const std::string name = std::string("rolling circle ") +
                               (axle == AxleDirection::kRight ? "right axle " : "left axle ") +
                               (turn > 0 ? "right turn" : "left turn");
      ExpectAccurate(name, RunMotion(m), 2e-4, 1e-5);
    }
  }
}

// A wheel on a slalom (psi = 0.2 + 0.5 sin(t) rad: the turn rate changes
// sign and size), IMU with the robot's mounting angles (-4.5 deg heading,
// 2.5 deg pitch) and lever arm, both axle directions. The two-sample
// correction, exact only for a constant turn rate, left a steady tilt here:
// a turn-rate change psi'' along the vehicle's forward axis and a
// psi'^2 theta^3 / 180 term along the axle (mechanization.h), which do not
// average out when the turns alternate; the robot-track1 route (errors off)
// kept 0.61 m of horizontal error from them. The bound is on the GROWTH of
// the horizontal tilt (n-frame x, y of the attitude error) from t = 5 s to
// the end: the start (no previous increment for the first two samples)
// leaves a constant offset, mostly in heading. Measured (this test's
// report): the two-sample correction let the tilt grow by 2.4e-7 rad over
// the 55 s, the three-sample one by 3e-9 rad.
TEST(Mechanization, RollingWheelOnASlalom) {
  constexpr double kAmp = 0.5;                // [rad]
  constexpr double kFreq = 1.0;               // [rad/s]
  constexpr double kTiltStart = 5.0;          // [s]
  constexpr double kTiltGrowthTol = 2e-8;     // [rad]
  constexpr double kSlalomVelTol = 5e-4;      // [m/s] (vertical: see the circle test)
  constexpr double kSlalomAttTol = 1e-5;      // [rad] (start-up heading offset)
  for (AxleDirection axle : {AxleDirection::kRight, AxleDirection::kLeft}) {
    WheelInstallation inst = Wheel(axle);
    inst.mount_heading = -4.5 * kDegToRad;
    inst.mount_pitch = 2.5 * kDegToRad;
    inst.lever_arm_b = Vec3(-0.015, 0.005, 0.005);
    const WheelImuMotion m(std::make_shared<SlalomPath>(Vec3::Zero(), 0.2, kWheelSpeed, kAmp,
                                                        kFreq, kDuration + 1.0),
                           inst, 0.4);
    for (double t : {0.3, 17.1, 42.7}) ExpectConsistentKinematics(m, t);
    const std::string name =
        std::string("slalom ") + (axle == AxleDirection::kRight ? "right axle" : "left axle");
    const ImuSeries imu = SynthesizeImu(m, 0.0, kDuration, kRate, {});
    Mechanization mech;
    NavState s = TruthState(m, imu.front().t);
    auto tilt = [&m](const NavState& x) {
      return Eigen::Vector2d(LogSO3(x.C_n_b() * m.At(x.t).C_n_b.transpose()).head<2>());
    };
    Eigen::Vector2d tilt_start = Eigen::Vector2d::Zero();
    for (const ImuSample& sample : imu) {
      const bool before_start = s.t < kTiltStart;
      mech.Propagate(sample, &s);
      if (before_start && s.t >= kTiltStart) tilt_start = tilt(s);
    }
    const double growth = (tilt(s) - tilt_start).norm();
    std::printf("[ measured ] %s: horizontal tilt growth %.3e rad from %.0f s to %.0f s\n",
                name.c_str(), growth, kTiltStart, s.t);
    EXPECT_LT(growth, kTiltGrowthTol) << name;
    ExpectAccurate(name, RunMotion(m), kSlalomVelTol, kSlalomAttTol);
  }
}

// ---------------------------------------------------------------------------
// The smoke dataset
// ---------------------------------------------------------------------------
TEST(SmokeDataset, MechanizationReproducesTheTruthOnBothSides) {
  for (AxleDirection axle : {AxleDirection::kRight, AxleDirection::kLeft}) {
    SmokeOptions opt;
    opt.installation.axle = axle;
    const SmokeDataset d = MakeSmokeDataset(opt);
    ASSERT_EQ(d.imu.size(), d.truth.size());
    ASSERT_EQ(d.imu.size(), d.states.size());
    const std::string side = axle == AxleDirection::kRight ? "right" : "left";

    // Static start: no rotation, f^b = -C_b^n g^n; then the gyro speed.
    for (std::size_t i = 1; i < d.imu.size(); ++i) {
      const ImuSample& s = d.imu[i];
      if (s.t <= opt.profile.accel_start) {
        EXPECT_LT(s.gyro.norm(), 1e-12);
        EXPECT_LT((s.accel + d.states[i].C_n_b().transpose() * opt.env.g_n()).norm(), 1e-9);
      }
      // The gyro's averaged axle rate is the interval-average speed.
      const double mean_speed = (d.truth[i].distance - d.truth[i - 1].distance) / s.dt;
      EXPECT_NEAR(opt.installation.WheelSpeed(s.gyro), mean_speed, 1e-9);
    }
    const TruthRecord& end = d.truth.back();
    EXPECT_LT(d.states.back().v_n.norm(), 1e-12);  // stopped
    EXPECT_NEAR(end.rpy_vehicle.z(),
                WrapPi(opt.profile.initial_heading + opt.profile.turn_angle), 1e-12);

    NavState s = d.states.front();
    Mechanization mech(opt.env);
    RunResult r;
    for (std::size_t i = 0; i < d.imu.size(); ++i) {
      mech.Propagate(d.imu[i], &s);
      r.max_pos_err = std::max(r.max_pos_err, (s.p_n - d.states[i].p_n).norm());
    }
    r.pos_err = (s.p_n - d.states.back().p_n).norm();
    r.vel_err = (s.v_n - d.states.back().v_n).norm();
    r.att_err = AttitudeError(s.C_n_b(), d.states.back().C_n_b());
    std::printf("[ measured ] smoke %s: distance %.1f m\n", side.c_str(), end.distance);
    ExpectAccurate("smoke " + side, r, 1e-3, 1e-6);
  }
}

}  // namespace
}  // namespace test
}  // namespace wheelins
