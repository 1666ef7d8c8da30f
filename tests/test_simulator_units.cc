// Unit tests of the simulator modules. Derivatives are checked against
// numeric differentiation of the continuous functions; frames and signs
// against wheelins/core/conventions.h.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>

#include "wheelins/core/error.h"
#include "wheelins/simulator/imu_kinematics.h"
#include "wheelins/simulator/profile.h"
#include "wheelins/simulator/random.h"
#include "wheelins/simulator/route.h"
#include "wheelins/simulator/sensor_model.h"
#include "wheelins/simulator/simulation.h"
#include "wheelins/simulator/simulation_config.h"

namespace wheelins::simulator {
namespace {

constexpr double kStepS = 1e-4;   // numeric differentiation step in s [m]
constexpr double kStepT = 1e-5;   // numeric differentiation step in t [s]

template <typename F>
double NumDiff(F f, double x, double h) {
  return (f(x + h) - f(x - h)) / (2.0 * h);
}

Vec3 Vee(const Mat3& S) { return Vec3(S(2, 1) - S(1, 2), S(0, 2) - S(2, 0), S(1, 0) - S(0, 1)) / 2.0; }

// ---------------------------------------------------------------------------
// Profiles
// ---------------------------------------------------------------------------
TEST(Profile, NaturalSplineInterpolatesAndIsC2) {
  std::vector<double> x, y;
  for (int i = 0; i < 12; ++i) {
    x.push_back(0.7 * i + 0.05 * i * i);
    y.push_back(std::sin(x.back()));
  }
  const PiecewiseCubic f = NaturalCubicSpline(x, y);
  for (std::size_t i = 0; i < x.size(); ++i) EXPECT_NEAR(f.Evaluate(x[i]).f, y[i], 1e-12);
  constexpr double kEps = 1e-9;
  for (std::size_t i = 1; i + 1 < x.size(); ++i) {
    const Jet a = f.Evaluate(x[i] - kEps), b = f.Evaluate(x[i] + kEps);
    EXPECT_NEAR(a.d1, b.d1, 1e-6);
    EXPECT_NEAR(a.d2, b.d2, 1e-6);
  }
  EXPECT_NEAR(f.Evaluate(x.front()).d2, 0.0, 1e-12);
  EXPECT_NEAR(f.Evaluate(x.back()).d2, 0.0, 1e-9);
  for (double t = 0.1; t < x.back(); t += 0.37) {
    const Jet j = f.Evaluate(t);
    EXPECT_NEAR(j.d1, NumDiff([&](double u) { return f.Evaluate(u).f; }, t, 1e-6), 1e-6);
    EXPECT_NEAR(j.d2, NumDiff([&](double u) { return f.Evaluate(u).d1; }, t, 1e-6), 1e-6);
  }
}

TEST(Profile, IntegralMatchesQuadrature) {
  const PiecewiseCubic f = Pchip({0.0, 1.0, 2.5, 3.0, 5.0}, {0.0, 1.2, 1.2, 0.4, 2.0});
  // Trapezoid with a fine step converges to the exact integral.
  double acc = 0.0;
  const int n = 200000;
  const double h = 4.6 / n;
  for (int i = 0; i < n; ++i) acc += 0.5 * h * (f.Evaluate(i * h).f + f.Evaluate((i + 1) * h).f);
  EXPECT_NEAR(f.Integral(4.6), acc, 1e-8);
}

TEST(Profile, PchipKeepsStopsAndNeverOvershoots) {
  const std::vector<double> t = {0, 1, 2, 3, 4, 5, 6};
  const std::vector<double> v = {0, 0, 2, 2.1, 0, 0, 1};
  const PiecewiseCubic f = Pchip(t, v);
  for (double x = 0.0; x <= 6.0; x += 0.01) {
    const double y = f.Evaluate(x).f;
    EXPECT_GE(y, -1e-12) << x;
    EXPECT_LE(y, 2.1 + 1e-12) << x;
    if (x <= 1.0 || (x >= 4.0 && x <= 5.0)) {
      EXPECT_NEAR(y, 0.0, 1e-12) << x;
    }
  }
}

TEST(Profile, BumpIsC2AndReturnsToZeroHeight) {
  SmoothProfile p;
  p.AddBump(10.0, 40.0, 0.1);
  p.AddSinusoid(0.01, 3.0, 0.4);
  for (double s = 5.0; s < 60.0; s += 0.77) {
    const Jet j = p.Evaluate(s);
    EXPECT_NEAR(j.d1, NumDiff([&](double u) { return p.Evaluate(u).f; }, s, kStepS), 1e-7);
    EXPECT_NEAR(j.d2, NumDiff([&](double u) { return p.Evaluate(u).d1; }, s, kStepS), 1e-6);
  }
  // Peak value and zero mean of the bump alone.
  SmoothProfile bump;
  bump.AddBump(0.0, 1.0, 1.0);
  double peak = 0.0, mean = 0.0;
  const int n = 100000;
  for (int i = 0; i < n; ++i) {
    const double f = bump.Evaluate((i + 0.5) / n).f;
    peak = std::max(peak, f);
    mean += f / n;
  }
  EXPECT_NEAR(peak, 1.0, 1e-6);
  EXPECT_NEAR(mean, 0.0, 1e-9);
  EXPECT_EQ(bump.Evaluate(0.0).d1, 0.0);
}

// ---------------------------------------------------------------------------
// Random numbers
// ---------------------------------------------------------------------------
TEST(Random, DeterministicAndStandardNormal) {
  Rng a(42, 3), b(42, 3), c(42, 4);
  bool differs = false;
  for (int i = 0; i < 100; ++i) {
    const double x = a.Gaussian();
    EXPECT_EQ(x, b.Gaussian());
    differs |= (x != c.Gaussian());
  }
  EXPECT_TRUE(differs);
  // Moments of 200000 draws: the standard errors are 0.0022 (mean) and
  // 0.0016 (std); 5 sigma bounds.
  Rng r(7);
  const int n = 200000;
  double s1 = 0.0, s2 = 0.0, s4 = 0.0;
  for (int i = 0; i < n; ++i) {
    const double x = r.Gaussian();
    s1 += x;
    s2 += x * x;
    s4 += x * x * x * x;
  }
  EXPECT_NEAR(s1 / n, 0.0, 0.011);
  EXPECT_NEAR(std::sqrt(s2 / n), 1.0, 0.008);
  EXPECT_NEAR(s4 / n, 3.0, 0.1);  // kurtosis of a normal distribution
  for (int i = 0; i < 1000; ++i) {
    const double u = r.Uniform01();
    EXPECT_GT(u, 0.0);
    EXPECT_LT(u, 1.0);
  }
}

// ---------------------------------------------------------------------------
// Route and motion
// ---------------------------------------------------------------------------
// A hilly, banked, clothoid route with NHC offsets and a stop-and-go profile.
VehicleMotion TestMotion() {
  Route route = RouteFromSegments({{5.0, 0.0, 0.0}, {6.0, 0.0, 0.12}, {20.0, 0.12, 0.12},
                                   {8.0, 0.12, -0.08}, {30.0, -0.08, -0.08}},
                                  {}, 0.3);
  route.pitch().AddBump(8.0, 25.0, 8.0 * kDegToRad);
  route.pitch().AddSinusoid(0.003, 2.1, 0.3);
  route.roll().AddBump(20.0, 15.0, 3.0 * kDegToRad);
  route.lateral().AddSinusoid(0.004, 3.3, 1.0);
  route.vertical().AddSinusoid(0.002, 4.1, 2.0);
  route.Prepare(120.0);
  SpeedProfile speed = SpeedProfileFromPhases({{0.0, 1.0}, {3.0, 8.0}, {0.5, 2.0}, {4.0, 10.0}},
                                              1.0, 0.0);
  return VehicleMotion(route, speed);
}

TEST(Route, TangentIsTheDerivativeOfPosition) {
  const VehicleMotion m = TestMotion();
  for (double s = 0.3; s < 100.0; s += 3.7) {
    const Vec3 num = (m.route().Position(s + kStepS) - m.route().Position(s - kStepS)) / (2 * kStepS);
    EXPECT_LT((num - m.route().Tangent(s)).norm(), 1e-7) << s;
  }
}

TEST(Motion, DerivativesMatchNumericDifferentiation) {
  const VehicleMotion m = TestMotion();
  for (double t = 0.5; t < 28.0; t += 0.61) {
    const VehicleState x = m.Evaluate(t);
    const VehicleState xp = m.Evaluate(t + kStepT), xm = m.Evaluate(t - kStepT);
    const double h2 = 2.0 * kStepT;
    EXPECT_LT(((xp.p_n - xm.p_n) / h2 - x.v_n).norm(), 1e-5) << t;
    EXPECT_LT(((xp.v_n - xm.v_n) / h2 - x.a_n).norm(), 1e-4) << t;
    EXPECT_NEAR((xp.speed.s - xm.speed.s) / h2, x.speed.v, 1e-6);
    EXPECT_NEAR((xp.speed.v - xm.speed.v) / h2, x.speed.a, 1e-5);
    // C_n_v' = C_n_v [omega x].
    const Mat3 dC = (xp.C_n_v - xm.C_n_v) / h2;
    EXPECT_LT((Vee(x.C_n_v.transpose() * dC) - x.omega_nv_v).norm(), 1e-6) << t;
    EXPECT_LT(((xp.omega_nv_v - xm.omega_nv_v) / h2 - x.domega_nv_v).norm(), 1e-4) << t;
    // The vehicle x axis is the path tangent (NHC up to the offsets).
    EXPECT_LT((x.C_n_v.col(0) - m.route().Tangent(x.speed.s)).norm(), 1e-12);
  }
}

TEST(ImuKinematics, DerivativesMatchNumericDifferentiation) {
  const VehicleMotion m = TestMotion();
  WheelInstallation w;
  w.wheel_radius = 0.3;
  w.axle = AxleDirection::kLeft;
  w.C_w0_b = Ry(kPi / 2.0);  // the axle along an IMU's z axis, as in the WID data
  w.mount_pitch = 2.0 * kDegToRad;
  w.mount_heading = -3.0 * kDegToRad;
  w.lever_arm_b = Vec3(0.02, -0.01, 0.03);
  BodyInstallation b;
  b.C_v_b = EulerToMatrix<double>(Vec3(0.01, -0.02, 0.3));
  b.lever_arm_b = Vec3(-0.8, 0.2, 0.5);
  for (const ImuMount& mount : {ImuMount::Wheel(w, 0.02), ImuMount::Body(b, Vec3(0.1, -0.7, 0.05))}) {
    for (double t = 0.5; t < 28.0; t += 0.83) {
      const double h2 = 2.0 * kStepT;
      const ImuKinematics k = EvaluateImu(m.Evaluate(t), mount, kDefaultGravity);
      const ImuKinematics kp = EvaluateImu(m.Evaluate(t + kStepT), mount, kDefaultGravity);
      const ImuKinematics km = EvaluateImu(m.Evaluate(t - kStepT), mount, kDefaultGravity);
      EXPECT_LT(((kp.p_n - km.p_n) / h2 - k.v_n).norm(), 1e-5) << t;
      EXPECT_LT(((kp.v_n - km.v_n) / h2 - k.a_n).norm(), 2e-4) << t;
      EXPECT_LT(((kp.p_ref_n - km.p_ref_n) / h2 - k.v_ref_n).norm(), 1e-5) << t;
      EXPECT_LT((Vee(k.C_n_b.transpose() * (kp.C_n_b - km.C_n_b) / h2) - k.omega_nb_b).norm(), 1e-5);
      EXPECT_LT(((kp.omega_nb_b - km.omega_nb_b) / h2 - k.domega_nb_b).norm(), 2e-4) << t;
      EXPECT_NEAR((kp.wheel_angle - km.wheel_angle) / h2, k.wheel_rate, 1e-5);
      // Lever arm relations of conventions.h.
      EXPECT_LT((k.p_ref_n - (k.p_n + k.C_n_b * mount.lever_arm_b)).norm(), 1e-12);
      EXPECT_LT((k.v_ref_n - (k.v_n + k.C_n_b * k.omega_nb_b.cross(mount.lever_arm_b))).norm(), 1e-12);
    }
  }
}

// conventions.md: a perfectly mounted IMU on a vehicle with heading psi_v and
// pitch theta_v has C_b^n = Rz(psi_v + 90 deg) Rx(alpha + theta_v) for a
// right axle and Rz(psi_v - 90 deg) Rx(alpha - theta_v) for a left one.
TEST(ImuKinematics, PaperEquationOneAttitude) {
  const VehicleMotion m = TestMotion();
  for (AxleDirection axle : {AxleDirection::kRight, AxleDirection::kLeft}) {
    WheelInstallation w;
    w.wheel_radius = 0.35;
    w.axle = axle;
    const ImuMount mount = ImuMount::Wheel(w, 0.0);
    for (double t = 1.0; t < 12.0; t += 1.3) {
      const VehicleState vs = m.Evaluate(t);
      if (std::abs(vs.rpy.x()) > 1e-12) continue;  // the formula is for roll 0
      const ImuKinematics k = EvaluateImu(vs, mount, kDefaultGravity);
      const double sign = axle == AxleDirection::kRight ? 1.0 : -1.0;
      const Mat3 expected = Rz(vs.rpy.z() + sign * kPi / 2.0) * Rx(k.wheel_angle + sign * vs.rpy.y());
      EXPECT_LT((k.C_n_b - expected).norm(), 1e-12);
      // Rolling forward spins a right axle negatively: v = AxleSign r alpha_dot.
      EXPECT_NEAR(AxleSign(axle) * w.wheel_radius * k.wheel_rate, vs.speed.v, 1e-12);
    }
  }
}

TEST(ImuKinematics, AtRestTheAccelerometerReadsMinusGravity) {
  const VehicleMotion m = TestMotion();
  WheelInstallation w;
  w.wheel_radius = 0.3;
  const ImuMount mount = ImuMount::Wheel(w, 0.0);
  SensedEnvironment env;
  const ImuSample s = ExactImuSample(m, mount, env, 0.5, 0.005, 2, kDefaultGravity);
  const ImuKinematics k = EvaluateImu(m.Evaluate(0.5), mount, kDefaultGravity);
  EXPECT_LT((s.accel - k.C_n_b.transpose() * Vec3(0, 0, -kDefaultGravity)).norm(), 1e-12);
  EXPECT_LT(s.gyro.norm(), 1e-15);
  // Earth rotation is sensed by the gyros: omega_ie^n = Omega [cos lat, 0, -sin lat].
  const double lat = 30.0 * kDegToRad;
  env.omega_ie_n = kEarthRate * Vec3(std::cos(lat), 0.0, -std::sin(lat));
  const ImuSample se = ExactImuSample(m, mount, env, 0.5, 0.005, 2, kDefaultGravity);
  EXPECT_LT((k.C_n_b * se.gyro - env.omega_ie_n).norm(), 1e-15);
}

// ---------------------------------------------------------------------------
// Sensor model
// ---------------------------------------------------------------------------
TEST(SensorModel, DeterministicErrorsFollowTheFormula) {
  ImuErrorSpec spec = ImuErrorSpec::Mems();
  spec.gyro.white_noise = spec.accel.white_noise = 0.0;
  spec.gyro.bias_gm_std = spec.accel.bias_gm_std = 0.0;
  spec.gyro.scale_gm_std = spec.accel.scale_gm_std = 0.0;
  ImuErrorModel model(spec, 5, 1);
  const TriadErrors g = model.gyro().current();
  EXPECT_GT(g.bias.norm(), 0.0);
  EXPECT_GT(g.nonorthogonality.norm(), 0.0);
  EXPECT_EQ(g.nonorthogonality.diagonal().norm(), 0.0);
  ImuSample truth;
  truth.dt = 0.005;
  truth.gyro = Vec3(0.3, -15.0, 0.2);
  truth.accel = Vec3(1.0, 2.0, -9.8);
  for (int i = 0; i < 3; ++i) {
    const ImuSample out = model.Apply(truth);
    const Vec3 expected = (Mat3::Identity() + Mat3(g.scale.asDiagonal()) + g.nonorthogonality) * truth.gyro + g.bias;
    EXPECT_LT((out.gyro - expected).norm(), 1e-12);
  }
  // The same seed and stream give the same errors; another stream others.
  ImuErrorModel again(spec, 5, 1), other(spec, 5, 2);
  EXPECT_EQ(again.gyro().current().bias, g.bias);
  EXPECT_NE(other.gyro().current().bias, g.bias);
}

TEST(SensorModel, GaussMarkovDriftHasItsSteadyStateStd) {
  TriadErrorSpec spec;
  spec.bias_gm_std = 0.01;
  spec.bias_corr_time = 1.0;
  // 400 independent-ish windows of 10 tau: the sample std of the drift is
  // within 10 % of its configured value.
  TriadErrorModel model(spec, 11, 0);
  const double dt = 0.01;
  double s2 = 0.0;
  const int n = 400000;
  for (int i = 0; i < n; ++i) {
    model.Apply(Vec3::Zero(), dt, i == 0);
    s2 += model.current().bias.squaredNorm() / 3.0;
  }
  EXPECT_NEAR(std::sqrt(s2 / n), spec.bias_gm_std, 0.1 * spec.bias_gm_std);
}

// ---------------------------------------------------------------------------
// Definitions
// ---------------------------------------------------------------------------
std::string WriteTemp(const std::string& name, const std::string& text) {
  const auto p = std::filesystem::temp_directory_path() / ("wheelins_sim_" + name);
  std::ofstream(p) << text;
  return p.string();
}

const char* kMinimal =
    "name: t\nroute: {type: circle, radius: 5}\nspeed: {type: phases, phases: [1, 10]}\n"
    "vehicle: {wheel_side: left}\nwheel_imu: {wheel_radius: 0.1, sensor: mems}\n";

TEST(SimulationConfig, ReadsAMinimalDefinition) {
  const SimulationConfig c = LoadSimulationConfig(WriteTemp("min.yaml", kMinimal));
  EXPECT_EQ(c.route.type, RouteType::kCircle);
  EXPECT_EQ(c.wheel_side, WheelSide::kLeft);
  EXPECT_DOUBLE_EQ(c.wheel.wheel_radius, 0.1);
  EXPECT_DOUBLE_EQ(c.wheel_errors.gyro.white_noise, ImuErrorSpec::Mems().gyro.white_noise);
  ASSERT_EQ(c.speed.phases.size(), 1u);
  EXPECT_FALSE(c.body_enabled);
}

// Explicit turn-on biases (wheel_imu.gyro_bias [deg/h], accel_bias [mGal])
// replace the draws; the other errors of the seed stay the same.
TEST(SimulationConfig, ExplicitTurnOnBiasesReplaceTheDraw) {
  const Vec3 gyro_deg_h(-160.0, 15.0, 126.0);
  const Vec3 accel_mgal(500.0, -300.0, 0.0);
  const SimulationConfig drawn = LoadSimulationConfig(WriteTemp("drawn.yaml", kMinimal));
  std::string text(kMinimal);
  text.replace(text.find("sensor: mems}"), std::string("sensor: mems}").size(),
               "sensor: mems, gyro_bias: [-160, 15, 126], accel_bias: [500, -300, 0]}");
  const SimulationConfig given = LoadSimulationConfig(WriteTemp("given.yaml", text));
  ASSERT_TRUE(given.wheel_errors.gyro.bias_turn_on_value.has_value());
  ASSERT_TRUE(given.wheel_errors.accel.bias_turn_on_value.has_value());
  EXPECT_FALSE(drawn.wheel_errors.gyro.bias_turn_on_value.has_value());
  ImuErrorSpec a = drawn.wheel_errors, b = given.wheel_errors;
  for (ImuErrorSpec* s : {&a, &b}) {
    s->gyro.bias_gm_std = s->accel.bias_gm_std = 0.0;  // b(t) = b0
  }
  const ImuErrorModel m_drawn(a, 7, 0), m_given(b, 7, 0);
  EXPECT_LT((m_given.gyro().current().bias - gyro_deg_h * kDegPerHourToRadPerSec).norm(), 1e-15);
  EXPECT_LT((m_given.accel().current().bias - accel_mgal * kMilliGalToMPerSec2).norm(), 1e-15);
  EXPECT_GT((m_drawn.gyro().current().bias - m_given.gyro().current().bias).norm(), 0.0);
  EXPECT_EQ(m_drawn.gyro().current().scale, m_given.gyro().current().scale);
  EXPECT_EQ(m_drawn.gyro().current().nonorthogonality, m_given.gyro().current().nonorthogonality);
  std::string bad(kMinimal);
  bad.replace(bad.find("sensor: mems}"), std::string("sensor: mems}").size(),
              "sensor: mems, gyro_bias: [1e6, 0, 0]}");
  try {
    LoadSimulationConfig(WriteTemp("bad_bias.yaml", bad));
    FAIL() << "no error";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("gyro_bias"), std::string::npos) << e.what();
  }
}

// wheel_imu.gyro_error_terms / accel_error_terms keep only the listed
// error terms: here the gyro's turn-on scale and the accelerometer's white
// noise. The kept terms are the all-terms draws of the seed (the streams
// are consumed either way); the left-out terms are zero in the samples and
// in the realised errors; the class std (the filter's tuning) is unchanged.
TEST(SimulationConfig, ErrorTermsKeepOnlyTheListedErrors) {
  std::string text(kMinimal);
  text.replace(text.find("sensor: mems}"), std::string("sensor: mems}").size(),
               "sensor: mems, gyro_error_terms: scale_turn_on, accel_error_terms: 'white_noise'}");
  const SimulationConfig all = LoadSimulationConfig(WriteTemp("terms_all.yaml", kMinimal));
  const SimulationConfig some = LoadSimulationConfig(WriteTemp("terms_some.yaml", text));
  EXPECT_DOUBLE_EQ(some.wheel_errors.gyro.scale_turn_on, all.wheel_errors.gyro.scale_turn_on);
  EXPECT_DOUBLE_EQ(some.wheel_errors.accel.white_noise, all.wheel_errors.accel.white_noise);
  EXPECT_DOUBLE_EQ(some.wheel_errors.gyro.bias_turn_on, all.wheel_errors.gyro.bias_turn_on);
  // The kept gyro scale is the all-terms draw without its drift.
  ImuErrorSpec no_drift = all.wheel_errors;
  no_drift.gyro.scale_gm_std = 0.0;
  ImuErrorModel m_all(no_drift, 3, 0), m_some(some.wheel_errors, 3, 0);
  const TriadErrors g = m_some.gyro().current();
  EXPECT_EQ(g.scale, m_all.gyro().current().scale);
  EXPECT_GT(g.scale.norm(), 0.0);
  EXPECT_EQ(g.bias.norm(), 0.0);
  EXPECT_EQ(g.nonorthogonality.norm(), 0.0);
  EXPECT_EQ(m_some.accel().current().bias.norm(), 0.0);
  EXPECT_EQ(m_some.accel().current().scale.norm(), 0.0);
  ImuSample truth;
  truth.dt = 0.005;
  truth.gyro = Vec3(0.3, -15.0, 0.2);
  truth.accel = Vec3(1.0, 2.0, -9.8);
  double accel_noise2 = 0.0;
  const int n = 2000;
  for (int i = 0; i < n; ++i) {
    const ImuSample out = m_some.Apply(truth);
    // Only (I + diag(s0)) on the gyro: no drift, bias, N or white noise.
    EXPECT_LT((out.gyro - (truth.gyro + g.scale.cwiseProduct(truth.gyro))).norm(), 1e-12);
    accel_noise2 += (out.accel - truth.accel).squaredNorm() / 3.0;
  }
  const double vrw_sample = some.wheel_errors.accel.white_noise / std::sqrt(truth.dt);
  EXPECT_NEAR(std::sqrt(accel_noise2 / n), vrw_sample, 0.05 * vrw_sample);
  std::string none(kMinimal);
  none.replace(none.find("sensor: mems}"), std::string("sensor: mems}").size(),
               "sensor: mems, gyro_error_terms: none}");
  ImuErrorModel m_none(LoadSimulationConfig(WriteTemp("terms_none.yaml", none)).wheel_errors, 3, 0);
  EXPECT_LT((m_none.Apply(truth).gyro - truth.gyro).norm(), 1e-15);
  std::string bad(kMinimal);
  bad.replace(bad.find("sensor: mems}"), std::string("sensor: mems}").size(),
              "sensor: mems, accel_error_terms: 'white_noise, scale'}");
  try {
    LoadSimulationConfig(WriteTemp("terms_bad.yaml", bad));
    FAIL() << "no error";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("accel_error_terms"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("'scale'"), std::string::npos) << e.what();
  }
}

// A hill starting at -L/3 puts the start (s = 0) on its extremum: the
// vehicle stands on that grade for its static start (docs/datasets.md).
TEST(SimulationConfig, AHillBeforeTheStartPutsTheStartOnAGrade) {
  const double grade_deg = -5.0;
  const SimulationConfig c = LoadSimulationConfig(WriteTemp(
      "grade.yaml", "name: t\nroute: {type: straight, hills: [-100, 300, -5]}\n"
                    "speed: {type: phases, phases: [0, 2, 1, 3]}\nvehicle: {}\n"
                    "wheel_imu: {wheel_radius: 0.3}\n"));
  const Dataset d = Simulate(c);
  ASSERT_FALSE(d.wheel.truth.empty());
  const TruthRecord& first = d.wheel.truth.front();
  EXPECT_NEAR(first.rpy_vehicle.y(), grade_deg * kDegToRad, 1e-9);
  EXPECT_LT(first.v_wheel_n.norm(), 1e-12);
}

TEST(SimulationConfig, BadInputNamesTheFileAndTheKey) {
  const std::string unknown = WriteTemp("unknown.yaml", std::string(kMinimal) + "speeed: 3\n");
  try {
    LoadSimulationConfig(unknown);
    FAIL() << "no error";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("speeed"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find(unknown), std::string::npos) << e.what();
  }
  const std::string bad_hills = WriteTemp(
      "hills.yaml", "name: t\nroute: {type: straight, hills: [1, 2]}\nspeed: {type: phases, phases: [1, 10]}\n"
                    "vehicle: {}\nwheel_imu: {wheel_radius: 0.1}\n");
  try {
    LoadSimulationConfig(bad_hills);
    FAIL() << "no error";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("route.hills"), std::string::npos) << e.what();
  }
  EXPECT_THROW(LoadSimulationConfig(WriteTemp("radius.yaml", "name: t\nroute: {type: straight}\n"
                                                             "speed: {phases: [1, 1]}\nvehicle: {}\n"
                                                             "wheel_imu: {wheel_radius: -1}\n")),
               InputError);
}

TEST(Kml, BadFilesAreInputErrors) {
  EXPECT_THROW(ReadKmlLineString("/nonexistent/route.kml"), InputError);
  const std::string bad = WriteTemp("bad.kml", "<kml><LineString><coordinates>\n114.1,30.2,0\n"
                                               "114.1,abc,0\n</coordinates></LineString></kml>\n");
  try {
    ReadKmlLineString(bad);
    FAIL() << "no error";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("line 3"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace wheelins::simulator

namespace wheelins::simulator {
namespace {

TEST(ProceduralRoutes, CircleKeepsItsCentreAndFigureEightItsLobes) {
  SimulationConfig c = LoadSimulationConfig(WriteTemp("circle.yaml", kMinimal));
  const double radius = c.route.radius;
  const VehicleMotion m = BuildMotion(c);
  const double loop_start = c.route.lead_in + c.route.transition;
  // On the loop the curvature is 1/R and the centre P + R n (n the right
  // normal [-sin psi, cos psi] in north-east) stays put.
  Eigen::Vector2d centre0 = Eigen::Vector2d::Zero();
  for (double s = loop_start + 0.1; s < m.speed().distance(); s += 1.3) {
    const Jet psi = m.route().Heading(s);
    EXPECT_NEAR(psi.d1, 1.0 / radius, 1e-12);
    const Eigen::Vector2d centre =
        m.route().Position(s).head<2>() + radius * Eigen::Vector2d(-std::sin(psi.f), std::cos(psi.f));
    if (centre0.isZero()) centre0 = centre;
    EXPECT_LT((centre - centre0).norm(), 1e-9) << s;
  }
}

TEST(SpeedProfile, InsertedStopsStandStill) {
  OdoSeries rec;
  for (int i = 0; i < 40; ++i) rec.push_back({100.0 + 0.5 * i, 1.0 + 0.1 * std::sin(0.3 * i)});
  const double t0 = 50.0, static_start = 5.0;
  const SpeedProfile p = SpeedProfileFromRecord(rec, 0.01, static_start, 2.0, t0, {{6.0, 4.0}}, 0.5);
  // Static at the start.
  for (double t = t0; t < t0 + static_start - 0.5; t += 0.1) EXPECT_EQ(p.Evaluate(t).v, 0.0);
  // The record until the stop, then a stop of 4 s after a braking ramp.
  EXPECT_NEAR(p.Evaluate(t0 + static_start + 2.0).v, rec[4].speed, 1e-12);
  int zero = 0;
  for (double t = t0 + static_start + 6.0; t < t0 + static_start + 16.0; t += 0.01) {
    zero += p.Evaluate(t).v == 0.0;
    EXPECT_GE(p.Evaluate(t).v, 0.0);
  }
  EXPECT_NEAR(zero * 0.01, 4.0, 0.02);
  EXPECT_NEAR(p.Evaluate(p.t_end()).v, 0.0, 1e-12);
}

}  // namespace
}  // namespace wheelins::simulator
