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
  for (const ErrorStateLayout layout : {ErrorStateLayout::NoScale(), ErrorStateLayout::NavOnly()}) {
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
  }
  g_worst.Print("WheelNhcModel");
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
    CheckModel(body, s, s.label + " body");
    GnssPositionModel vehicle = body;
    vehicle.frame = GnssPositionModel::LeverArmFrame::kVehicle;
    vehicle.lever_arm = Vec3(-0.4, -0.7, -1.1);
    CheckModel(vehicle, s, s.label + " vehicle");
  }
  g_worst.Print("GnssPositionModel");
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
