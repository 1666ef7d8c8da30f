// The measurement models on noise-free kinematics built by hand
// (test_factors_util.h, BuildRolling), and the wheel model against the
// paper's hand-derived observation matrix (Section III-B, delta z_v).
#include <gtest/gtest.h>

#include <random>

#include "test_factors_util.h"
#include "wheelins/factors/models.h"

namespace wheelins {
namespace factors {
namespace {

constexpr int kNumCases = 16;
// Residual of the true state: round-off only.
constexpr double kZeroResidualTol = 1e-10;

// A level vehicle (roll = pitch = 0) turning and rolling; the vehicle rate
// has no component along the axle (vehicle y), so the gyro speed is exact.
test::Motion LevelMotion(std::mt19937* rng) {
  std::uniform_real_distribution<double> unit(-1.0, 1.0);
  test::Motion m;
  m.rpy_vehicle = Vec3(0.0, 0.0, kPi * unit(*rng));
  m.omega_nv_v = Vec3(0.05 * unit(*rng), 0.0, 0.5 * unit(*rng));
  m.speed = 8.0 + 7.0 * unit(*rng);
  m.wheel_angle = kPi * unit(*rng);
  m.p_wheel_n = 50.0 * Vec3(unit(*rng), unit(*rng), 0.0);
  return m;
}

// Installation k: both axle directions, three nominal axes, random mounting
// angles and lever arm.
WheelInstallation Installation(std::mt19937* rng, int k) {
  std::uniform_real_distribution<double> unit(-1.0, 1.0);
  WheelInstallation inst;
  inst.axle = (k % 2 == 0) ? AxleDirection::kRight : AxleDirection::kLeft;
  inst.C_w0_b = test::NominalAxes(k / 2);
  inst.mount_pitch = 5.0 * kDegToRad * unit(*rng);
  inst.mount_heading = 5.0 * kDegToRad * unit(*rng);
  inst.lever_arm_b = 0.08 * Vec3(unit(*rng), unit(*rng), unit(*rng));
  inst.wheel_radius = 0.3 + 0.05 * unit(*rng);
  return inst;
}

ImuErrors Errors(std::mt19937* rng) {
  std::uniform_real_distribution<double> unit(-1.0, 1.0);
  ImuErrors e;
  e.bg = 2e-3 * Vec3(unit(*rng), unit(*rng), unit(*rng));
  e.sg = 3e-3 * Vec3(unit(*rng), unit(*rng), unit(*rng));
  return e;
}

TEST(FactorsKinematics, WheelNhcZeroOnTrueState) {
  std::mt19937 rng(test::kSeed + 10);
  for (int k = 0; k < kNumCases; ++k) {
    test::Motion motion = LevelMotion(&rng);
    motion.earth_rotation = (k / 6) % 2 == 1;
    const test::Scenario s = test::BuildRolling(motion, Installation(&rng, k), Errors(&rng));
    WheelNhcModel m;
    m.gyro_raw_b = s.gyro_raw_b;
    m.omega_ie_n = s.omega_ie_n;
    Eigen::Vector3d r;
    ASSERT_TRUE(EvaluateResidual(m, s.x, s.e, s.inst, &r));
    EXPECT_LT(r.norm(), kZeroResidualTol * motion.speed) << "case " << k << " r " << r.transpose();
  }
}

TEST(FactorsKinematics, WheelNhcLevelAssumptionOnASlope) {
  // On a slope theta the level vehicle frame sees the wheel-centre velocity
  // V [cos theta, 0, -sin theta]: residual [V (cos theta - 1), 0, -V sin theta].
  std::mt19937 rng(test::kSeed + 11);
  const double pitches[] = {-0.1, 0.05, 0.2};
  for (int k = 0; k < kNumCases; ++k) {
    test::Motion motion = LevelMotion(&rng);
    const double theta = pitches[k % 3];
    motion.rpy_vehicle.y() = theta;
    const test::Scenario s = test::BuildRolling(motion, Installation(&rng, k), Errors(&rng));
    WheelNhcModel m;
    m.gyro_raw_b = s.gyro_raw_b;
    Eigen::Vector3d r;
    ASSERT_TRUE(EvaluateResidual(m, s.x, s.e, s.inst, &r));
    const Vec3 expected(motion.speed * (std::cos(theta) - 1.0), 0.0,
                        -motion.speed * std::sin(theta));
    EXPECT_LT((r - expected).norm(), kZeroResidualTol * motion.speed) << "case " << k;
    // In the wheel plane the speed row is exact on the slope.
    m.speed_in_wheel_plane = true;
    ASSERT_TRUE(EvaluateResidual(m, s.x, s.e, s.inst, &r));
    EXPECT_LT(std::abs(r[WheelNhcModel::kRowSpeed]), kZeroResidualTol * motion.speed) << "case " << k;
    EXPECT_NEAR(r[WheelNhcModel::kRowVertical], expected.z(), kZeroResidualTol * motion.speed);
  }
}

TEST(FactorsKinematics, WheelNhcGeneralVehicleFrameBeatsPaperFrameWithMounting) {
  // With a mounting heading the paper's psi_v = psi_b - 90 deg is off by
  // about the mounting angle (and varies with the wheel angle); the axle
  // projection is exact.
  std::mt19937 rng(test::kSeed + 12);
  WheelInstallation inst;
  inst.axle = AxleDirection::kRight;
  inst.mount_heading = -4.5 * kDegToRad;
  inst.mount_pitch = 2.5 * kDegToRad;
  inst.lever_arm_b = Vec3(0.01, -0.02, 0.03);
  inst.wheel_radius = 0.3;
  const test::Scenario s = test::BuildRolling(LevelMotion(&rng), inst, ImuErrors{});
  WheelNhcModel m;
  m.gyro_raw_b = s.gyro_raw_b;
  Eigen::Vector3d r;
  ASSERT_TRUE(EvaluateResidual(m, s.x, s.e, s.inst, &r));
  EXPECT_LT(r.norm(), kZeroResidualTol * 15.0);
  const double psi_paper = Heading(s.x.C_n_b()) - kPi / 2.0;
  const Vec3 v_paper = Rz(psi_paper).transpose() * s.v_wheel_n;
  const double speed = s.v_wheel_n.norm();
  // Lateral velocity in the paper's frame: |V sin(error)|, error ~ degrees.
  EXPECT_GT(std::abs(v_paper.y()), 0.01 * speed);
}

TEST(FactorsKinematics, OdoNhcZeroOnTrueState) {
  std::mt19937 rng(test::kSeed + 13);
  std::uniform_real_distribution<double> unit(-1.0, 1.0);
  for (int k = 0; k < kNumCases; ++k) {
    // Body IMU on a vehicle with pitch and roll (the ODO model uses the full
    // body attitude).
    const Mat3 C_n_v = EulerToMatrix<double>(Vec3(0.05 * unit(rng), 0.1 * unit(rng), kPi * unit(rng)));
    OdoNhcModel m;
    m.body.C_v_b = EulerToMatrix<double>(Vec3(0.03 * unit(rng), 0.03 * unit(rng), 0.05 * unit(rng)));
    m.body.lever_arm_b = Vec3(-1.2, 0.1, 0.5) + 0.1 * Vec3(unit(rng), unit(rng), unit(rng));
    const Vec3 omega_nv_v(0.05 * unit(rng), 0.05 * unit(rng), 0.5 * unit(rng));
    const double speed = 10.0 + 5.0 * unit(rng);
    const ImuErrors e = Errors(&rng);
    const Mat3 C_n_b = C_n_v * m.body.C_v_b;
    const Vec3 omega_nb_b = m.body.C_v_b.transpose() * omega_nv_v;
    const Vec3 v_odo_n = C_n_v * Vec3(speed, 0.0, 0.0);
    NavState x;
    x.q_n_b = Quat(C_n_b).normalized();
    x.v_n = v_odo_n - C_n_b * omega_nb_b.cross(m.body.lever_arm_b);
    m.speed = speed;
    m.gyro_raw_b = (Vec3::Ones() + e.sg).cwiseProduct(omega_nb_b) + e.bg;
    Eigen::Vector3d r;
    ASSERT_TRUE(EvaluateResidual(m, x, e, WheelInstallation{}, &r));
    EXPECT_LT(r.norm(), kZeroResidualTol * speed) << "case " << k;
  }
}

TEST(FactorsKinematics, GnssVehicleLeverArmZeroOnTrueState) {
  // Level, on a slope and banked, both axles: the vehicle frame from the
  // axle and the direction of travel is the true one, so the antenna is
  // exact; the epoch lag dt is predicted back with the wheel centre's
  // velocity.
  std::mt19937 rng(test::kSeed + 14);
  const double pitches[] = {0.0, 0.15, -0.2};
  const double rolls[] = {0.0, -0.05, 0.08};
  for (int k = 0; k < kNumCases; ++k) {
    test::Motion motion = LevelMotion(&rng);
    motion.rpy_vehicle.y() = pitches[k % 3];
    motion.rpy_vehicle.x() = rolls[(k / 3) % 3];
    motion.earth_rotation = (k / 6) % 2 == 1;
    const test::Scenario s = test::BuildRolling(motion, Installation(&rng, k), Errors(&rng));
    GnssPositionModel m;
    m.frame = GnssPositionModel::LeverArmFrame::kVehicle;
    m.lever_arm = Vec3(-0.5, -0.8, -1.2);  // wheel centre -> antenna, in v
    m.gyro_raw_b = s.gyro_raw_b;
    m.omega_ie_n = s.omega_ie_n;
    m.dt = 0.004;
    m.p_ant_n = motion.p_wheel_n + s.C_n_v * m.lever_arm - s.v_wheel_n * m.dt;
    Eigen::Vector3d r;
    ASSERT_TRUE(EvaluateResidual(m, s.x, s.e, s.inst, &r));
    EXPECT_LT(r.norm(), kZeroResidualTol * motion.p_wheel_n.norm()) << "case " << k;
    // Standing, the level forward axis: the slope's pitch times the lever
    // arm shows (the header's limitation), the roll does not.
    if (std::abs(motion.rpy_vehicle.y()) > 0.0) {
      test::Motion standing = motion;
      standing.speed = 0.0;
      standing.omega_nv_v.setZero();
      const test::Scenario t = test::BuildRolling(standing, s.inst, s.e);
      m.gyro_raw_b = t.gyro_raw_b;
      m.p_ant_n = standing.p_wheel_n + t.C_n_v * m.lever_arm;
      ASSERT_TRUE(EvaluateResidual(m, t.x, t.e, t.inst, &r));
      EXPECT_GT(r.norm(), 0.5 * std::abs(std::sin(standing.rpy_vehicle.y())) * 0.5) << k;
    }
  }
}

TEST(FactorsKinematics, ZuptAndZihrAtRest) {
  std::mt19937 rng(test::kSeed + 15);
  for (int k = 0; k < kNumCases; ++k) {
    test::Motion motion = LevelMotion(&rng);
    motion.speed = 0.0;
    motion.omega_nv_v.setZero();
    const test::Scenario s = test::BuildRolling(motion, Installation(&rng, k), Errors(&rng));
    Eigen::Vector3d r;
    ASSERT_TRUE(EvaluateResidual(ZuptModel{}, s.x, s.e, s.inst, &r));
    EXPECT_LT(r.norm(), kZeroResidualTol);
    // The axle's heading is the vehicle heading + AxleYaw, whatever the
    // mounting angles and nominal axes.
    ZihrModel z;
    const double psi_axle = WrapPi(motion.rpy_vehicle.z() + AxleYaw(s.inst.axle));
    EXPECT_NEAR(WrapPi(z.HeadingOfDirection(s.x, s.inst) - psi_axle), 0.0, 1e-12);
    z.heading_held = psi_axle;
    Eigen::Matrix<double, 1, 1> rz;
    ASSERT_TRUE(EvaluateResidual(z, s.x, s.e, s.inst, &rz));
    EXPECT_NEAR(rz(0), 0.0, 1e-12);
  }
}

// (c) The paper's delta z_v, in this layer's convention (error_state.h:
// dx = truth - estimate for dr, dv, d_bg; phi with the paper's sign, so
// H = +paper in dv and -paper in phi and bg), where the paper's
// approximations hold: IMU x along a right axle, no mounting angles, level
// vehicle, s_g = 0, no Earth rate.
//   u = v^n + C_n_b (omega_nb^b x l^b),  C_v_n = Rz(psi_b - pi/2)^T (paper)
//   H_dv  = C_v_n
//   H_phi = -C_v_n [(C_n_b (omega x) l) x] + C_v_n [u x] e_z e_z^T
//           (the paper's phi term and its delta psi = [0 0 phi_z] term)
//   H_bg  = C_v_n C_n_b [l x]  - r e_x e_x^T
//           (the paper's lever-arm term; -r e_x e_x^T is the paper's
//            r delta omega_x of the measured speed)
TEST(FactorsWheelNhc, HandDerivedPaperJacobianMatchesAutodiff) {
  std::mt19937 rng(test::kSeed + 16);
  std::uniform_real_distribution<double> unit(-1.0, 1.0);
  for (int k = 0; k < kNumCases; ++k) {
    WheelInstallation inst;
    inst.axle = AxleDirection::kRight;
    inst.lever_arm_b = 0.08 * Vec3(unit(rng), unit(rng), unit(rng));
    inst.wheel_radius = 0.3 + 0.05 * unit(rng);
    ImuErrors e;
    e.bg = 2e-3 * Vec3(unit(rng), unit(rng), unit(rng));
    const test::Scenario s = test::BuildRolling(LevelMotion(&rng), inst, e);
    WheelNhcModel m;
    m.gyro_raw_b = s.gyro_raw_b;
    Eigen::Vector3d r;
    const Eigen::MatrixXd H = ErrorStateJacobian(m, s.x, s.e, s.inst, ErrorStateLayout::Full(), &r);

    const Mat3 C_n_b = s.x.C_n_b();
    const Vec3 omega_nb_b = s.gyro_raw_b - e.bg;
    const Vec3 w_n = C_n_b * omega_nb_b.cross(inst.lever_arm_b);
    const Vec3 u_n = s.x.v_n + w_n;
    const Mat3 C_v_n = Rz(Heading(C_n_b) - kPi / 2.0).transpose();
    const Mat3 E_z = Vec3::UnitZ() * Vec3::UnitZ().transpose();
    const Mat3 H_dv = C_v_n;
    const Mat3 H_phi = -C_v_n * Skew(w_n) + C_v_n * Skew(u_n) * E_z;
    const Mat3 H_bg = C_v_n * C_n_b * Skew(inst.lever_arm_b) -
                      inst.wheel_radius * Vec3::UnitX() * Vec3::UnitX().transpose();
    const double scale = H.norm();
    EXPECT_LT(((H.block<3, 3>(0, kVel) - H_dv).norm()), 1e-12 * scale) << "case " << k;
    EXPECT_LT(((H.block<3, 3>(0, kAtt) - H_phi).norm()), 1e-12 * scale) << "case " << k;
    EXPECT_LT(((H.block<3, 3>(0, kBg) - H_bg).norm()), 1e-12 * scale) << "case " << k;
    EXPECT_LT((H.block<3, 3>(0, kPos).norm()), 1e-15);
    EXPECT_LT((H.block<3, 3>(0, kBa).norm()), 1e-15);
  }
}

}  // namespace
}  // namespace factors
}  // namespace wheelins
