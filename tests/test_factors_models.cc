// Jacobians of every measurement model of the shared layer (factors/):
//  (a) the EKF's H (autodiff, error_state.h) against central differences of
//      the model under the error-state perturbation, written out here
//      independently (x (+) dx with Exp(phi) on the left), and the
//      installation Jacobian against central differences of the
//      installation parameters;
//  (b) the Ceres AutoDiffCostFunction of the same model (cost.h), its block
//      Jacobians mapped through EigenQuaternionManifold to the error state,
//      against sqrt(information) * H;
// on random but realistic states: spinning wheel, non-zero lever arm and
// mounting angles, both axle directions, the axle along b's x or z axis,
// gyro errors, Earth rate on or off.
#include <ceres/manifold.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <memory>
#include <cstdio>
#include <random>
#include <string>
#include <vector>

#include "test_factors_util.h"
#include "wheelins/factors/models.h"

namespace wheelins {
namespace factors {
namespace {

using test::Scenario;

// Required agreement of analytic (autodiff) and numeric Jacobians.
constexpr double kNumericRelTol = 1e-6;
// Agreement of two autodiff paths (EKF H vs. Ceres blocks): same math.
constexpr double kAutodiffRelTol = 1e-10;
// Number of random scenarios per model.
constexpr int kNumScenarios = 24;

// Perturbed state x (+) dx, written independently of PerturbState.
ModelState<double> PerturbedByHand(const Scenario& s, const Eigen::VectorXd& dx) {
  ModelState<double> m;
  m.p_n = s.x.p_n + dx.segment<3>(kPos);
  m.v_n = s.x.v_n + dx.segment<3>(kVel);
  m.C_n_b = ExpSO3<double>(dx.segment<3>(kAtt)) * s.x.C_n_b();
  m.bg = s.e.bg + dx.segment<3>(kBg);
  m.ba = s.e.ba + dx.segment<3>(kBa);
  m.sg = s.e.sg + dx.segment<3>(kSg);
  m.sa = s.e.sa + dx.segment<3>(kSa);
  return m;
}

ModelInstallation<double> InstallationByHand(const WheelInstallation& w, const Eigen::VectorXd& dq) {
  ModelInstallation<double> m = ModelInstallation<double>::FromInstallation(w);
  m.lever_arm_b += dq.segment<3>(kInstLever);
  m.mount_pitch += dq(kInstMountPitch);
  m.mount_heading += dq(kInstMountHeading);
  m.radius_scale += dq(kInstRadiusScale);
  return m;
}

// Numeric Jacobians by the 5-point central stencil (error O(h^4)).
template <class Model>
Eigen::MatrixXd NumericStateJacobian(const Model& model, const Scenario& s) {
  constexpr int kR = Model::kResidualDim;
  const double h = test::kNumericStep;
  const ModelInstallation<double> inst = ModelInstallation<double>::FromInstallation(s.inst);
  Eigen::MatrixXd J(kR, kFull);
  for (int i = 0; i < kFull; ++i) {
    Eigen::Matrix<double, kR, 1> r[4];
    const double steps[4] = {2.0 * h, h, -h, -2.0 * h};
    for (int k = 0; k < 4; ++k) {
      Eigen::VectorXd dx = Eigen::VectorXd::Zero(kFull);
      dx(i) = steps[k];
      EXPECT_TRUE(model(PerturbedByHand(s, dx), inst, r[k].data()));
    }
    J.col(i) = (-r[0] + 8.0 * r[1] - 8.0 * r[2] + r[3]) / (12.0 * h);
  }
  return J;
}

template <class Model>
Eigen::MatrixXd NumericInstallationJacobian(const Model& model, const Scenario& s) {
  constexpr int kR = Model::kResidualDim;
  const double h = test::kNumericStep;
  const Eigen::VectorXd no_dx = Eigen::VectorXd::Zero(kFull);
  const ModelState<double> x = PerturbedByHand(s, no_dx);
  Eigen::MatrixXd J(kR, kInstDim);
  for (int i = 0; i < kInstDim; ++i) {
    Eigen::Matrix<double, kR, 1> r[4];
    const double steps[4] = {2.0 * h, h, -h, -2.0 * h};
    for (int k = 0; k < 4; ++k) {
      Eigen::VectorXd dq = Eigen::VectorXd::Zero(kInstDim);
      dq(i) = steps[k];
      EXPECT_TRUE(model(x, InstallationByHand(s.inst, dq), r[k].data()));
    }
    J.col(i) = (-r[0] + 8.0 * r[1] - 8.0 * r[2] + r[3]) / (12.0 * h);
  }
  return J;
}

// Ceres block Jacobians mapped to the error state (and the installation).
// q block: Plus(q, d) = Exp(2 d) (x) q (left, cost.h), so
// d r / d phi = J_q * PlusJacobian(q) * 1/2.
struct CeresJacobians {
  Eigen::VectorXd residual;
  Eigen::MatrixXd H_x;     // columns dr, dv, phi, d_bg, d_sg (others zero)
  Eigen::MatrixXd H_inst;  // lever arm, mount pitch, mount heading, radius scale
};

using RowMajorMatrix = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;

template <class Model>
CeresJacobians EvaluateCeres(const Model& model, const Scenario& s, bool with_installation) {
  constexpr int kR = Model::kResidualDim;
  std::unique_ptr<ceres::CostFunction> cost(
      with_installation ? ModelCostWithInstallation<Model>::Create(model, s.inst)
                        : Model::Create(model, s.inst));
  Vec3 p = s.x.p_n, v = s.x.v_n, bg = s.e.bg, sg = s.e.sg, lever = s.inst.lever_arm_b;
  Quat q = s.x.q_n_b;
  double mount[kSizeMount];
  mount[kMountPitch] = s.inst.mount_pitch;
  mount[kMountHeading] = s.inst.mount_heading;
  double radius_scale = 1.0;
  std::vector<const double*> params = {p.data(), q.coeffs().data(), v.data(), bg.data(),
                                       sg.data()};
  std::vector<int> sizes = {kSizePos, kSizeQuat, kSizeVel, kSizeBg, kSizeSg};
  if (with_installation) {
    params.push_back(lever.data());
    params.push_back(mount);
    params.push_back(&radius_scale);
    sizes.push_back(kSizeLever);
    sizes.push_back(kSizeMount);
    sizes.push_back(kSizeRadiusScale);
  }
  std::vector<RowMajorMatrix> J;
  std::vector<double*> J_ptr;
  for (int size : sizes) {
    J.emplace_back(kR, size);
  }
  for (auto& m : J) J_ptr.push_back(m.data());
  CeresJacobians out;
  out.residual.resize(kR);
  EXPECT_TRUE(cost->Evaluate(params.data(), out.residual.data(), J_ptr.data()));

  ceres::EigenQuaternionManifold manifold;
  RowMajorMatrix plus_jacobian(kSizeQuat, 3);
  manifold.PlusJacobian(q.coeffs().data(), plus_jacobian.data());
  constexpr double kTangentPerPhi = 0.5;  // d = phi / 2

  out.H_x = Eigen::MatrixXd::Zero(kR, kFull);
  out.H_x.middleCols<3>(kPos) = J[kBlockPos];
  out.H_x.middleCols<3>(kVel) = J[kBlockVel];
  out.H_x.middleCols<3>(kAtt) = J[kBlockQuat] * plus_jacobian * kTangentPerPhi;
  out.H_x.middleCols<3>(kBg) = J[kBlockBg];
  out.H_x.middleCols<3>(kSg) = J[kBlockSg];
  if (with_installation) {
    out.H_inst = Eigen::MatrixXd::Zero(kR, kInstDim);
    out.H_inst.middleCols<3>(kInstLever) = J[kBlockLever];
    out.H_inst.col(kInstMountPitch) = J[kBlockMount].col(kMountPitch);
    out.H_inst.col(kInstMountHeading) = J[kBlockMount].col(kMountHeading);
    out.H_inst.col(kInstRadiusScale) = J[kBlockRadiusScale].col(0);
  }
  return out;
}

// Worst errors seen by CheckModel in the current test, printed at its end.
struct WorstErrors {
  double numeric_state = 0.0;
  double numeric_installation = 0.0;
  double ceres = 0.0;
  void Print(const char* model) const {
    std::printf("[ measured ] %s: worst column-relative error, H vs numeric %.2e, "
                "H_inst vs numeric %.2e, Ceres vs S*H %.2e\n",
                model, numeric_state, numeric_installation, ceres);
  }
};
WorstErrors g_worst;

// Runs (a) and (b) for one model on one scenario.
template <class Model>
void CheckModel(const Model& model, const Scenario& s, const std::string& what) {
  SCOPED_TRACE(what);
  constexpr int kR = Model::kResidualDim;
  Eigen::Matrix<double, kR, 1> r;
  InstallationJacobian<Model> H_inst;
  const Eigen::MatrixXd H =
      ErrorStateJacobian(model, s.x, s.e, s.inst, ErrorStateLayout::Full(), &r, &H_inst);
  ASSERT_EQ(H.rows(), kR);
  ASSERT_EQ(H.cols(), kFull);

  // (a) autodiff H vs numeric, state and installation.
  const Eigen::MatrixXd H_num = NumericStateJacobian(model, s);
  g_worst.numeric_state = std::max(g_worst.numeric_state, test::ColumnwiseRelativeError(H, H_num));
  EXPECT_LT(test::ColumnwiseRelativeError(H, H_num), kNumericRelTol) << "H\n"
                                                                     << H << "\nnumeric\n"
                                                                     << H_num;
  const Eigen::MatrixXd H_inst_num = NumericInstallationJacobian(model, s);
  const Eigen::MatrixXd H_inst_dyn = H_inst;
  g_worst.numeric_installation =
      std::max(g_worst.numeric_installation,
               test::ColumnwiseRelativeError(H_inst_dyn, H_inst_num, H.norm()));
  EXPECT_LT(test::ColumnwiseRelativeError(H_inst_dyn, H_inst_num, H.norm()), kNumericRelTol)
      << "H_inst\n" << H_inst_dyn << "\nnumeric\n" << H_inst_num;

  // Reduced layouts are the prefix columns of the full H.
  for (const ErrorStateLayout& layout : {ErrorStateLayout::NoScale(), ErrorStateLayout::NavOnly()}) {
    Eigen::Matrix<double, kR, 1> r_reduced;
    const Eigen::MatrixXd H_reduced =
        ErrorStateJacobian(model, s.x, s.e, s.inst, layout, &r_reduced);
    ASSERT_EQ(H_reduced.cols(), layout.dim);
    EXPECT_LT((H_reduced - H.leftCols(layout.dim)).norm(), 1e-14 * (1.0 + H.norm()));
    EXPECT_EQ(r_reduced, r);
  }

  // (b) Ceres cost over the blocks == sqrt(information) * H.
  const auto S = model.SqrtInformation();
  for (const bool with_installation : {false, true}) {
    const CeresJacobians c = EvaluateCeres(model, s, with_installation);
    const Eigen::VectorXd r_white = S * r;
    EXPECT_LT((c.residual - r_white).norm(), kAutodiffRelTol * (1.0 + r_white.norm()));
    Eigen::MatrixXd H_white = S * H;
    // The smoother's blocks carry no accelerometer errors.
    H_white.middleCols<3>(kBa).setZero();
    H_white.middleCols<3>(kSa).setZero();
    g_worst.ceres = std::max(g_worst.ceres, test::ColumnwiseRelativeError(c.H_x, H_white));
    EXPECT_LT(test::ColumnwiseRelativeError(c.H_x, H_white), kAutodiffRelTol)
        << "ceres\n" << c.H_x << "\nS*H\n" << H_white;
    if (with_installation) {
      const Eigen::MatrixXd H_inst_white = S * H_inst;
      EXPECT_LT(test::ColumnwiseRelativeError(c.H_inst, H_inst_white, H_white.norm()),
                kAutodiffRelTol);
    }
  }
}

TEST(FactorsManifold, EigenQuaternionPlusIsLeftExpOfTwiceTangent) {
  // The mapping used by EvaluateCeres and stated in cost.h.
  ceres::EigenQuaternionManifold manifold;
  const Quat q = QuatFromEuler(Vec3(0.4, -0.3, 2.0));
  const Vec3 d(2e-3, -1e-3, 3e-3);
  Quat plus;
  ASSERT_TRUE(manifold.Plus(q.coeffs().data(), d.data(), plus.coeffs().data()));
  const Mat3 expected = ExpSO3<double>(2.0 * d) * q.toRotationMatrix();
  EXPECT_LT((plus.toRotationMatrix() - expected).norm(), 1e-14);
}

TEST(FactorsWheelNhc, JacobiansNumericAndCeres) {
  g_worst = WorstErrors{};
  std::mt19937 rng(test::kSeed);
  for (int k = 0; k < kNumScenarios; ++k) {
    const Scenario s = test::RandomWheelScenario(&rng, k);
    WheelNhcModel m;
    m.gyro_raw_b = s.gyro_raw_b;
    m.omega_ie_n = s.omega_ie_n;
    m.sigma_speed = 0.03;
    m.sigma_lateral = 0.05;
    m.sigma_vertical = 0.08;
    CheckModel(m, s, s.label);
    // Speed from the raw gyro (updates.wheel_speed_gyro_compensation false).
    WheelNhcModel raw = m;
    raw.gyro_compensation = false;
    CheckModel(raw, s, s.label + " raw-gyro speed");
    // Speed in the wheel plane (updates.wheel_speed_in_wheel_plane).
    WheelNhcModel plane = m;
    plane.speed_in_wheel_plane = true;
    CheckModel(plane, s, s.label + " wheel-plane speed");
  }
  g_worst.Print("WheelNhcModel");
}

// With the raw-gyro speed the speed row does not depend on the gyro errors;
// with the corrected one it does (the d(-v)/d(d_bg) term of the header).
TEST(FactorsWheelNhc, GyroCompensationSwitchesTheSpeedRowBiasColumns) {
  std::mt19937 rng(test::kSeed + 6);
  const Scenario s = test::RandomWheelScenario(&rng, 0);
  WheelNhcModel m;
  m.gyro_raw_b = s.gyro_raw_b;
  m.omega_ie_n = s.omega_ie_n;
  Eigen::Vector3d r;
  StateJacobian<WheelNhcModel> H_comp, H_raw;
  ASSERT_TRUE(Linearize(m, s.x, s.e, s.inst, ErrorStateLayout::Full(), &r, &H_comp));
  m.gyro_compensation = false;
  ASSERT_TRUE(Linearize(m, s.x, s.e, s.inst, ErrorStateLayout::Full(), &r, &H_raw));
  const int row = WheelNhcModel::kRowSpeed;
  // The lever-arm term still carries a (lever-arm-sized) bias column; the
  // spin term of size r k_r is gone: the difference is that term.
  const Eigen::RowVector3d bg_comp = H_comp.template block<1, 3>(row, kBg);
  const Eigen::RowVector3d bg_raw = H_raw.template block<1, 3>(row, kBg);
  const double spin_term = (bg_comp - bg_raw).norm();
  const Eigen::RowVector3d spin_row =
      s.inst.C_w_b().row(0).cwiseQuotient((Vec3::Ones() + s.e.sg).transpose());
  EXPECT_NEAR(spin_term, s.inst.wheel_radius * spin_row.norm(), 1e-9);
  EXPECT_LT(bg_raw.norm(), 2.0 * s.inst.lever_arm_b.norm());
  // NHC rows are the same model in both cases.
  EXPECT_LT((H_comp.bottomRows(2) - H_raw.bottomRows(2)).norm(), 1e-15);
}

// Road-slope noise: vertical std grows as V sin(s), speed std as V (1 - cos s).
TEST(FactorsWheelNhc, RoadSlopeNoise) {
  WheelNhcModel m;
  m.sigma_speed = 0.03;
  m.sigma_lateral = 0.02;
  m.sigma_vertical = 0.02;
  EXPECT_TRUE(m.Sigmas().isApprox(Vec3(0.03, 0.02, 0.02)));  // no slope: the configured stds
  m.road_slope_std = 5.0 * kDegToRad;
  m.speed_for_noise = -4.0;  // backwards: the magnitude counts
  const double V = 4.0;
  const Vec3 sig = m.Sigmas();
  EXPECT_NEAR(sig.z() * sig.z(), 0.02 * 0.02 + std::pow(V * std::sin(m.road_slope_std), 2), 1e-15);
  EXPECT_NEAR(sig.x() * sig.x(),
              0.03 * 0.03 + std::pow(V * (1.0 - std::cos(m.road_slope_std)), 2), 1e-15);
  EXPECT_DOUBLE_EQ(sig.y(), 0.02);
  EXPECT_TRUE(m.SqrtInformation().diagonal().isApprox(sig.cwiseInverse()));
}

TEST(FactorsOdoNhc, JacobiansNumericAndCeres) {
  g_worst = WorstErrors{};
  std::mt19937 rng(test::kSeed + 1);
  for (int k = 0; k < kNumScenarios; ++k) {
    const Scenario s = test::RandomWheelScenario(&rng, k);
    OdoNhcModel m;
    m.speed = 3.0;
    m.gyro_raw_b = s.gyro_raw_b * test::kBodyRateFraction;  // a chassis does not spin
    m.omega_ie_n = s.omega_ie_n;
    m.body.C_v_b = EulerToMatrix<double>(Vec3(0.02, -0.03, 0.05));
    m.body.lever_arm_b = Vec3(-0.8, 0.3, 0.4);
    CheckModel(m, s, s.label);
  }
  g_worst.Print("OdoNhcModel");
}

TEST(FactorsZupt, JacobiansNumericAndCeres) {
  g_worst = WorstErrors{};
  std::mt19937 rng(test::kSeed + 2);
  for (int k = 0; k < kNumScenarios; ++k) {
    const Scenario s = test::RandomWheelScenario(&rng, k);
    ZuptModel m;
    m.sigma = 0.02;
    CheckModel(m, s, s.label);
  }
  g_worst.Print("ZuptModel");
}

TEST(FactorsZihr, JacobiansNumericAndCeres) {
  g_worst = WorstErrors{};
  std::mt19937 rng(test::kSeed + 3);
  std::uniform_real_distribution<double> offset(-0.2, 0.2);
  for (int k = 0; k < kNumScenarios; ++k) {
    const Scenario s = test::RandomWheelScenario(&rng, k);
    ZihrModel axle;
    axle.direction = ZihrModel::Direction::kAxle;
    axle.heading_held = WrapPi(axle.HeadingOfDirection(s.x, s.inst) + offset(rng));
    CheckModel(axle, s, s.label + " axle");
    ZihrModel fixed;
    fixed.direction = ZihrModel::Direction::kFixed;
    fixed.direction_b = Vec3(0.9, -0.3, 0.2);
    fixed.heading_held = WrapPi(fixed.HeadingOfDirection(s.x, s.inst) + offset(rng));
    CheckModel(fixed, s, s.label + " fixed");
  }
  g_worst.Print("ZihrModel");
}

TEST(FactorsZihrRate, JacobiansNumericAndCeres) {
  g_worst = WorstErrors{};
  std::mt19937 rng(test::kSeed + 7);
  for (int k = 0; k < kNumScenarios; ++k) {
    const Scenario s = test::RandomWheelScenario(&rng, k);
    ZihrRateModel m;
    m.gyro_raw_b = s.gyro_raw_b;  // a spinning wheel: non-zero phi column too
    m.omega_ie_n = s.omega_ie_n;
    m.window = 0.5;
    m.arw = 0.24 * kDegPerSqrtHourToRadPerSqrtSec;
    CheckModel(m, s, s.label);
  }
  g_worst.Print("ZihrRateModel");
}

// At rest the residual is the down component of the gyro error, and its std
// is the white gyro noise averaged over the window.
TEST(FactorsZihrRate, ResidualAndNoiseAtRest) {
  NavState x;
  x.q_n_b = QuatFromEuler(Vec3(0.3, -0.2, 1.1));
  ImuErrors e;
  e.bg = Vec3(1e-4, -2e-4, 3e-4);
  const Vec3 omega_ie_n(4e-5, 0.0, -3e-5);
  const Vec3 true_bias(2e-4, 1e-4, -1e-4);
  ZihrRateModel m;
  m.omega_ie_n = omega_ie_n;
  m.gyro_raw_b = x.C_n_b().transpose() * omega_ie_n + true_bias;  // at rest
  m.window = 0.5;
  m.arw = 0.24 * kDegPerSqrtHourToRadPerSqrtSec;
  m.sigma_extra = 1.0 * kDegPerHourToRadPerSec;
  Eigen::Matrix<double, 1, 1> r;
  ASSERT_TRUE(EvaluateResidual(m, x, e, WheelInstallation{}, &r));
  EXPECT_NEAR(r(0), (x.C_n_b() * (true_bias - e.bg))(ZihrRateModel::kDown), 1e-15);
  e.bg = true_bias;
  ASSERT_TRUE(EvaluateResidual(m, x, e, WheelInstallation{}, &r));
  EXPECT_NEAR(r(0), 0.0, 1e-15);
  const double variance = m.arw * m.arw / m.window + m.sigma_extra * m.sigma_extra;
  EXPECT_NEAR(m.Sigma() * m.Sigma(), variance, 1e-12 * variance);
  m.window = 0.0;
  EXPECT_FALSE(EvaluateResidual(m, x, e, WheelInstallation{}, &r));
}

TEST(FactorsGnssPosition, JacobiansNumericAndCeres) {
  g_worst = WorstErrors{};
  std::mt19937 rng(test::kSeed + 4);
  for (int k = 0; k < kNumScenarios; ++k) {
    const Scenario s = test::RandomWheelScenario(&rng, k);
    GnssPositionModel body;
    body.frame = GnssPositionModel::LeverArmFrame::kBody;
    body.lever_arm = Vec3(0.2, -0.1, -0.6);
    body.p_ant_n = s.x.p_n + Vec3(0.5, -0.3, 0.2);
    body.sigma = Vec3(0.5, 0.6, 1.2);
    body.gyro_raw_b = s.gyro_raw_b;
    body.omega_ie_n = s.omega_ie_n;
    body.dt = 0.003;
    CheckModel(body, s, s.label + " body");
    GnssPositionModel vehicle = body;
    vehicle.frame = GnssPositionModel::LeverArmFrame::kVehicle;
    vehicle.lever_arm = Vec3(-0.4, -0.7, -1.1);
    CheckModel(vehicle, s, s.label + " vehicle");
  }
  g_worst.Print("GnssPositionModel");
}

// GnssLeverArmCost = ModelCostWithInstallation<GnssPositionModel> with the
// block in place of the model's lever arm (both frames); its antenna
// lever-arm block against numeric differentiation (5-point stencil).
TEST(FactorsGnssLeverArmCost, EqualToModelCostAndLeverArmBlockNumeric) {
  std::mt19937 rng(test::kSeed + 10);
  double worst = 0.0;
  for (int k = 0; k < kNumScenarios; ++k) {
    const Scenario s = test::RandomWheelScenario(&rng, k);
    for (const auto frame :
         {GnssPositionModel::LeverArmFrame::kBody, GnssPositionModel::LeverArmFrame::kVehicle}) {
      GnssPositionModel m;
      m.frame = frame;
      m.lever_arm = Vec3(-0.4, -0.7, -1.1);
      m.p_ant_n = s.x.p_n + Vec3(0.5, -0.3, 0.2);
      m.sigma = Vec3(0.02, 0.03, 0.05);
      m.gyro_raw_b = s.gyro_raw_b;
      m.omega_ie_n = s.omega_ie_n;
      m.dt = 0.003;
      std::unique_ptr<ceres::CostFunction> cost(GnssLeverArmCost::Create(m, s.inst));
      std::unique_ptr<ceres::CostFunction> plain(
          ModelCostWithInstallation<GnssPositionModel>::Create(m, s.inst));
      Vec3 p = s.x.p_n, v = s.x.v_n, bg = s.e.bg, sg = s.e.sg, lever = s.inst.lever_arm_b;
      Quat q = s.x.q_n_b;
      double mount[kSizeMount] = {s.inst.mount_pitch, s.inst.mount_heading};
      double radius_scale = 1.0;
      Vec3 antenna = m.lever_arm;
      std::vector<const double*> params = {p.data(),  q.coeffs().data(), v.data(),
                                           bg.data(), sg.data(),         lever.data(),
                                           mount,     &radius_scale,     antenna.data()};
      Eigen::Vector3d r, r_plain;
      Eigen::Matrix<double, 3, kSizeAntennaLever, Eigen::RowMajor> J_ana;
      std::vector<double*> J(params.size(), nullptr);
      J[kBlockAntennaLever] = J_ana.data();
      ASSERT_TRUE(cost->Evaluate(params.data(), r.data(), J.data()));
      ASSERT_TRUE(plain->Evaluate(params.data(), r_plain.data(), nullptr));
      EXPECT_LT((r - r_plain).norm(), 1e-12 * (1.0 + r_plain.norm())) << s.label;
      const double h = test::kNumericStep;
      const double steps[4] = {2.0 * h, h, -h, -2.0 * h};
      Eigen::Matrix<double, 3, kSizeAntennaLever> J_num;
      for (int i = 0; i < kSizeAntennaLever; ++i) {
        Eigen::Vector3d rk[4];
        for (int j = 0; j < 4; ++j) {
          Vec3 a = antenna;
          a(i) += steps[j];
          params[kBlockAntennaLever] = a.data();
          ASSERT_TRUE(cost->Evaluate(params.data(), rk[j].data(), nullptr));
        }
        params[kBlockAntennaLever] = antenna.data();
        J_num.col(i) = (-rk[0] + 8.0 * rk[1] - 8.0 * rk[2] + rk[3]) / (12.0 * h);
      }
      const Eigen::Matrix<double, 3, kSizeAntennaLever> J_a = J_ana;
      worst = std::max(worst, test::ColumnwiseRelativeError(J_a, J_num));
      EXPECT_LT(test::ColumnwiseRelativeError(J_a, J_num), kNumericRelTol) << s.label;
    }
  }
  std::printf("[ measured ] GnssLeverArmCost: worst column-relative error of the antenna "
              "lever-arm Jacobian vs numeric %.2e\n", worst);
}

TEST(FactorsWheelCentrePosition, JacobiansNumericAndCeres) {
  g_worst = WorstErrors{};
  std::mt19937 rng(test::kSeed + 7);
  for (int k = 0; k < kNumScenarios; ++k) {
    const Scenario s = test::RandomWheelScenario(&rng, k);
    WheelCentrePositionModel m;
    m.p_ref_n = s.x.p_n + s.x.C_n_b() * s.inst.lever_arm_b + Vec3(0.03, -0.02, 0.05);
    m.v_ref_n = s.v_wheel_n;
    m.sigma = Vec3(0.02, 0.03, 0.05);
    CheckModel(m, s, s.label);
  }
  g_worst.Print("WheelCentrePositionModel");
}

TEST(FactorsWheelCentrePosition, TrueWheelCentreHasZeroResidual) {
  std::mt19937 rng(test::kSeed + 8);
  for (int k = 0; k < kNumScenarios; ++k) {
    const Scenario s = test::RandomWheelScenario(&rng, k);
    WheelCentrePositionModel m;
    // The wheel centre from the scenario's own kinematics: p_imu = p_wheel - C_n_b l.
    m.p_ref_n = s.x.p_n + s.x.C_n_b() * s.inst.lever_arm_b;
    Eigen::Vector3d r;
    ASSERT_TRUE(EvaluateResidual(m, s.x, s.e, s.inst, &r));
    EXPECT_LT(r.norm(), 1e-12 * (1.0 + m.p_ref_n.norm())) << s.label;
  }
}

// ReferencePositionCost = the whitened model residual + S (zdot t_d + o); its
// two reference blocks are checked against numeric differentiation, and its
// other blocks against ModelCostWithInstallation.
TEST(FactorsReferencePosition, OffsetBlocksNumericAndEqualToModelCost) {
  std::mt19937 rng(test::kSeed + 9);
  double worst = 0.0;
  for (int k = 0; k < kNumScenarios; ++k) {
    const Scenario s = test::RandomWheelScenario(&rng, k);
    WheelCentrePositionModel m;
    m.p_ref_n = s.x.p_n + s.x.C_n_b() * s.inst.lever_arm_b + Vec3(1.5, -2.0, 0.3);
    m.v_ref_n = s.v_wheel_n;
    m.sigma = Vec3(0.02, 0.03, 0.05);
    std::unique_ptr<ceres::CostFunction> ref(ReferencePositionCost::Create(m, s.inst));
    std::unique_ptr<ceres::CostFunction> plain(
        ModelCostWithInstallation<WheelCentrePositionModel>::Create(m, s.inst));
    Vec3 p = s.x.p_n, v = s.x.v_n, bg = s.e.bg, sg = s.e.sg, lever = s.inst.lever_arm_b;
    Quat q = s.x.q_n_b;
    double mount[kSizeMount] = {s.inst.mount_pitch, s.inst.mount_heading};
    double radius_scale = 1.0;
    Vec3 offset(-1.4, 2.1, -0.25);
    double time_offset = 0.037;
    std::vector<const double*> params = {p.data(),     q.coeffs().data(), v.data(), bg.data(),
                                         sg.data(),    lever.data(),      mount,    &radius_scale,
                                         offset.data(), &time_offset};
    Eigen::Vector3d r_ref, r_plain;
    Eigen::Matrix<double, 3, kSizeOriginOffset, Eigen::RowMajor> J_offset;
    Eigen::Matrix<double, 3, kSizeTimeOffset> J_time;
    std::vector<double*> J(params.size(), nullptr);
    J[kBlockOriginOffset] = J_offset.data();
    J[kBlockTimeOffset] = J_time.data();
    ASSERT_TRUE(ref->Evaluate(params.data(), r_ref.data(), J.data()));
    ASSERT_TRUE(plain->Evaluate(params.data(), r_plain.data(), nullptr));
    const Eigen::Matrix3d S = m.SqrtInformation();
    const Eigen::Vector3d expected = r_plain + S * (m.v_ref_n * time_offset + offset);
    EXPECT_LT((r_ref - expected).norm(), 1e-12 * (1.0 + expected.norm()));

    // Numeric derivative of the two reference blocks (5-point stencil).
    const double h = test::kNumericStep;
    const double steps[4] = {2.0 * h, h, -h, -2.0 * h};
    Eigen::Matrix<double, 3, kSizeOriginOffset + kSizeTimeOffset> J_num, J_ana;
    J_ana << J_offset, J_time;
    for (int i = 0; i < kSizeOriginOffset + kSizeTimeOffset; ++i) {
      Eigen::Vector3d rk[4];
      for (int j = 0; j < 4; ++j) {
        Vec3 o = offset;
        double td = time_offset;
        if (i < kSizeOriginOffset) o(i) += steps[j]; else td += steps[j];
        params[kBlockOriginOffset] = o.data();
        params[kBlockTimeOffset] = &td;
        ASSERT_TRUE(ref->Evaluate(params.data(), rk[j].data(), nullptr));
      }
      params[kBlockOriginOffset] = offset.data();
      params[kBlockTimeOffset] = &time_offset;
      J_num.col(i) = (-rk[0] + 8.0 * rk[1] - 8.0 * rk[2] + rk[3]) / (12.0 * h);
    }
    worst = std::max(worst, test::ColumnwiseRelativeError(J_ana, J_num));
    EXPECT_LT(test::ColumnwiseRelativeError(J_ana, J_num), kNumericRelTol) << s.label;
  }
  std::printf("[ measured ] ReferencePositionCost: worst column-relative error of the offset "
              "and time-offset Jacobians vs numeric %.2e\n", worst);
}

TEST(FactorsZihr, ResidualIsWrapped) {
  std::mt19937 rng(test::kSeed + 5);
  const Scenario s = test::RandomWheelScenario(&rng, 0);
  ZihrModel m;
  const double psi = m.HeadingOfDirection(s.x, s.inst);
  constexpr double kSmall = 0.01;
  // Held heading one full turn and a bit away: the residual is the bit.
  m.heading_held = psi - kSmall + 2.0 * kPi;
  Eigen::Matrix<double, 1, 1> r;
  ASSERT_TRUE(EvaluateResidual(m, s.x, s.e, s.inst, &r));
  EXPECT_NEAR(r(0), kSmall, 1e-12);
  m.heading_held = WrapPi(psi + kPi - kSmall);  // just under half a turn behind
  ASSERT_TRUE(EvaluateResidual(m, s.x, s.e, s.inst, &r));
  EXPECT_NEAR(std::abs(r(0)), kPi - kSmall, 1e-12);
}

TEST(FactorsWheelNhc, VerticalAxleIsReportedDegenerate) {
  NavState x;
  WheelInstallation inst;
  inst.wheel_radius = 0.3;
  x.q_n_b = QuatFromEuler(Vec3(0.0, kPi / 2.0, 0.0));  // IMU x (the axle) pointing down
  WheelNhcModel m;
  Eigen::Vector3d r;
  StateJacobian<WheelNhcModel> H;
  EXPECT_FALSE(Linearize(m, x, ImuErrors{}, inst, ErrorStateLayout::Full(), &r, &H));
  EXPECT_THROW(ErrorStateJacobian(m, x, ImuErrors{}, inst, ErrorStateLayout::Full(), &r),
               std::runtime_error);
}

}  // namespace
}  // namespace factors
}  // namespace wheelins
