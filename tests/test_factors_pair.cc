// The pair models (factors/rigid_axle.h: two wheel IMUs on one axle):
//  (a) the Ceres Jacobians of PairModelCost (autodiff) against central
//      differences of the same cost in every block's ambient coordinates,
//      on random two-wheel scenarios (both axle directions, mounting
//      angles, lever arms, spinning wheels, a node lag dt);
//  (b) two wheels of one rigid vehicle, built here from the conventions'
//      chain C_n_b = C_n_v C_v_w Rx(alpha) C_w_b, give a zero residual,
//      and a heading or track-width error shows in the rows it should;
//  (c) the EKF's H of a pair model (LinearizePair, error_state.h: autodiff
//      over both error states at once) against central differences of the
//      model under the error-state perturbation x (+) dx of each IMU, for
//      the full layout and the axle-coupling one.
#include <gtest/gtest.h>

#include <random>
#include <vector>

#include "wheelins/core/rotation.h"
#include "wheelins/factors/error_state.h"
#include "wheelins/factors/rigid_axle.h"

namespace wheelins {
namespace factors {
namespace {

constexpr double kNumericRelTol = 1e-6;

struct Wheel {
  WheelInstallation inst;
  double p[3], q[4], v[3], bg[3], sg[3];
};

// Wheel i of a rigid vehicle at C_n_v, its centre at c_n, moving with
// vehicle velocity u_n, spun to alpha.
Wheel MakeWheel(const Mat3& C_n_v, const Vec3& c_n, const Vec3& u_n, AxleDirection axle,
                double alpha, std::mt19937* rng) {
  std::uniform_real_distribution<double> small(-0.03, 0.03);
  Wheel w;
  w.inst.axle = axle;
  w.inst.C_w0_b = Mat3::Identity();
  w.inst.mount_pitch = small(*rng);
  w.inst.mount_heading = small(*rng);
  w.inst.lever_arm_b = Vec3(small(*rng), small(*rng), small(*rng));
  w.inst.wheel_radius = 0.3;
  const Mat3 C_n_b = C_n_v * Rz(AxleYaw(axle)) * Rx(alpha) * w.inst.C_w_b();
  const Vec3 p = c_n - C_n_b * w.inst.lever_arm_b;
  Eigen::Map<Vec3>(w.p) = p;
  Eigen::Map<Eigen::Vector4d>(w.q) = Quat(C_n_b).coeffs();
  Eigen::Map<Vec3>(w.v) = u_n;
  for (int i = 0; i < 3; ++i) w.bg[i] = 1e-4 * small(*rng), w.sg[i] = 1e-2 * small(*rng);
  return w;
}

std::vector<double> Residual(const ceres::CostFunction& cost, Wheel& a, Wheel& b,
                             std::vector<std::vector<double>>* jacobians = nullptr) {
  double* blocks[] = {a.p, a.q, a.v, a.bg, a.sg, b.p, b.q, b.v, b.bg, b.sg};
  std::vector<double> r(static_cast<std::size_t>(cost.num_residuals()));
  std::vector<double*> J;
  if (jacobians != nullptr) {
    jacobians->clear();
    for (int k : cost.parameter_block_sizes()) {
      jacobians->emplace_back(static_cast<std::size_t>(k * cost.num_residuals()));
    }
    for (auto& j : *jacobians) J.push_back(j.data());
  }
  EXPECT_TRUE(cost.Evaluate(blocks, r.data(), jacobians ? J.data() : nullptr));
  return r;
}

// Two wheels of a random vehicle (scenario k): A and B with the axle
// directions of k, B's centre `track` along the vehicle's y from A's plus
// `b_error_n` (in n), both moving with one velocity.
struct WheelPair {
  Wheel a, b;
};
WheelPair RandomPair(int k, double track, const Vec3& b_error_n, std::mt19937* rng) {
  std::uniform_real_distribution<double> angle(-kPi, kPi), tilt(-0.15, 0.15), speed(-5, 15);
  const Mat3 C_n_v = Rz(angle(*rng)) * Ry(tilt(*rng)) * Rx(tilt(*rng));
  const Vec3 u = C_n_v * Vec3(speed(*rng), 0.0, 0.0);
  // A left, B right, or mirrored; either axle direction on either side.
  const AxleDirection ax_a = (k % 2) ? AxleDirection::kLeft : AxleDirection::kRight;
  const AxleDirection ax_b = (k % 3) ? AxleDirection::kRight : AxleDirection::kLeft;
  const Vec3 c_a(10.0 * tilt(*rng), 5.0, -1.0);
  WheelPair w;
  w.a = MakeWheel(C_n_v, c_a, u, ax_a, angle(*rng), rng);
  w.b = MakeWheel(C_n_v, c_a + C_n_v * Vec3(0, track, 0) + b_error_n, u, ax_b, angle(*rng), rng);
  return w;
}

TEST(FactorsRigidAxle, CeresJacobiansAgainstCentralDifferences) {
  std::mt19937 rng(20261222);
  double worst = 0.0;
  for (int k = 0; k < 24; ++k) {
    const double track = 1.6;
    WheelPair w = RandomPair(k, track, Vec3(0.01, -0.02, 0.005), &rng);
    Wheel& a = w.a;
    Wheel& b = w.b;
    RigidAxleModel model;
    model.d = track;
    model.dt = 0.004 * ((k % 5) - 2);
    model.sigma_p = 0.02;
    model.sigma_a = 0.01;
    std::unique_ptr<ceres::CostFunction> cost(PairModelCost<RigidAxleModel>::Create(model, a.inst, b.inst));
    std::vector<std::vector<double>> J;
    Residual(*cost, a, b, &J);
    double* blocks[] = {a.p, a.q, a.v, a.bg, a.sg, b.p, b.q, b.v, b.bg, b.sg};
    const int m = cost->num_residuals();
    for (std::size_t blk = 0; blk < 10; ++blk) {
      const int n = cost->parameter_block_sizes()[blk];
      for (int j = 0; j < n; ++j) {
        const double h = 1e-6;
        const double x0 = blocks[blk][j];
        blocks[blk][j] = x0 + h;
        const std::vector<double> rp = Residual(*cost, a, b);
        blocks[blk][j] = x0 - h;
        const std::vector<double> rm = Residual(*cost, a, b);
        blocks[blk][j] = x0;
        double col_norm = 0.0, err = 0.0;
        for (int i = 0; i < m; ++i) {
          const double numeric = (rp[i] - rm[i]) / (2 * h);
          const double analytic = J[blk][static_cast<std::size_t>(i * n + j)];
          col_norm = std::max(col_norm, std::abs(numeric));
          err = std::max(err, std::abs(numeric - analytic));
        }
        const double rel = err / std::max(1.0, col_norm);
        worst = std::max(worst, rel);
        EXPECT_LT(rel, kNumericRelTol) << "scenario " << k << " block " << blk << " column " << j;
      }
    }
  }
  std::printf("RigidAxle: worst column error relative to max(1, |column|) %.2e\n", worst);
}

TEST(FactorsRigidAxle, RigidVehicleHasZeroResidualAndErrorsShowWhereExpected) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> angle(-kPi, kPi), tilt(-0.15, 0.15);
  for (int k = 0; k < 12; ++k) {
    const Mat3 C_n_v = Rz(angle(rng)) * Ry(tilt(rng)) * Rx(tilt(rng));
    const Vec3 u = C_n_v * Vec3(8.0, 0.0, 0.0);
    const double track = 1.55, dt = 0.005;
    const Vec3 c_left(3.0, -2.0, 0.5);
    const AxleDirection ax_left = (k % 2) ? AxleDirection::kLeft : AxleDirection::kRight;
    Wheel left = MakeWheel(C_n_v, c_left, u, ax_left, angle(rng), &rng);
    // B's node dt later: its centre has moved on by u dt.
    Wheel right = MakeWheel(C_n_v, c_left + C_n_v * Vec3(0, track, 0) + u * dt,
                            u, AxleDirection::kRight, angle(rng), &rng);
    RigidAxleModel model;
    model.d = track;
    model.dt = dt;
    std::unique_ptr<ceres::CostFunction> cost(
        PairModelCost<RigidAxleModel>::Create(model, left.inst, right.inst));
    for (double r : Residual(*cost, left, right)) EXPECT_NEAR(r, 0.0, 1e-9) << "scenario " << k;
    // The track width 5 cm too short: 5 cm along the axle, nothing in r_a.
    RigidAxleModel shorter = model;
    shorter.d = track - 0.05;
    std::unique_ptr<ceres::CostFunction> cost2(
        PairModelCost<RigidAxleModel>::Create(shorter, left.inst, right.inst));
    const std::vector<double> r2 = Residual(*cost2, left, right);
    const Vec3 y_n = C_n_v.col(1);
    EXPECT_NEAR(Eigen::Map<const Vec3>(r2.data()).dot(y_n) * shorter.sigma_p, 0.05, 1e-9);
    EXPECT_NEAR(Eigen::Map<const Vec3>(r2.data() + 3).norm(), 0.0, 1e-9);
    // B's heading 1 deg off: |r_a| = 2 sin(0.5 deg) / sigma_a.
    Wheel turned = right;
    const Mat3 C = Eigen::Map<const Quat>(right.q).toRotationMatrix();
    Eigen::Map<Eigen::Vector4d>(turned.q) = Quat(Rz(kDegToRad) * C).coeffs();
    const std::vector<double> r3 = Residual(*cost, left, turned);
    const double y_tilt = std::hypot(y_n.x(), y_n.y());  // the part of y that turns with Rz
    EXPECT_NEAR(Eigen::Map<const Vec3>(r3.data() + 3).norm() * model.sigma_a,
                2.0 * std::sin(0.5 * kDegToRad) * y_tilt, 1e-9);
  }
}

// The track-width cost equals the pair cost at track = |d| and its track
// column is -side (y_A + y_B) / 2 whitened.
TEST(FactorsRigidAxle, TrackWidthBlockMatchesThePairCost) {
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> angle(-kPi, kPi), tilt(-0.15, 0.15);
  for (int k = 0; k < 8; ++k) {
    const Mat3 C_n_v = Rz(angle(rng)) * Ry(tilt(rng)) * Rx(tilt(rng));
    const Vec3 u = C_n_v * Vec3(6.0, 0.0, 0.0);
    const double side = (k % 2) ? 1.0 : -1.0, track = 1.4;
    Wheel a = MakeWheel(C_n_v, Vec3(1, 2, 3), u, AxleDirection::kLeft, angle(rng), &rng);
    Wheel b = MakeWheel(C_n_v, Vec3(1, 2, 3) + C_n_v * Vec3(0, side * track + 0.03, 0), u,
                        AxleDirection::kRight, angle(rng), &rng);
    RigidAxleModel model;
    model.d = side * track;
    model.dt = 0.003;
    std::unique_ptr<ceres::CostFunction> pair(PairModelCost<RigidAxleModel>::Create(model, a.inst, b.inst));
    std::unique_ptr<ceres::CostFunction> with_track(
        RigidAxleTrackCost::Create(model, side, a.inst, b.inst));
    const std::vector<double> r_pair = Residual(*pair, a, b);
    double t[1] = {track};
    const double* blocks[] = {a.p, a.q, a.v, b.p, b.q, b.v, t};
    std::vector<double> r(6), J_track(6);
    std::vector<double*> J(7, nullptr);
    J[6] = J_track.data();
    ASSERT_TRUE(with_track->Evaluate(blocks, r.data(), J.data()));
    for (int i = 0; i < 6; ++i) EXPECT_NEAR(r[i], r_pair[i], 1e-12);
    const Vec3 y_a = -AxleSign(a.inst.axle) * (Eigen::Map<const Quat>(a.q).toRotationMatrix() * a.inst.axle_b());
    const Vec3 y_b = -AxleSign(b.inst.axle) * (Eigen::Map<const Quat>(b.q).toRotationMatrix() * b.inst.axle_b());
    const Vec3 expected = -side * 0.5 * (y_a + y_b) / model.sigma_p;
    for (int i = 0; i < 3; ++i) EXPECT_NEAR(J_track[i], expected(i), 1e-9);
    for (int i = 3; i < 6; ++i) EXPECT_NEAR(J_track[i], 0.0, 1e-12);
  }
}

NavState NavOf(const Wheel& w) {
  NavState x;
  x.p_n = Eigen::Map<const Vec3>(w.p);
  x.v_n = Eigen::Map<const Vec3>(w.v);
  x.q_n_b = Quat(Eigen::Map<const Eigen::Vector4d>(w.q)).normalized();
  return x;
}

ImuErrors ErrorsOf(const Wheel& w) {
  ImuErrors e;
  e.bg = Eigen::Map<const Vec3>(w.bg);
  e.sg = Eigen::Map<const Vec3>(w.sg);
  return e;
}

// Central differences of the pair model in dx_a (side 0) or dx_b (side 1),
// each perturbed by PerturbState (x_hat (+) dx).
Eigen::MatrixXd NumericPairJacobian(const RigidAxleModel& model, const PairSide& a,
                                    const PairSide& b, int side) {
  constexpr int kR = RigidAxleModel::kResidualDim;
  const ErrorStateLayout& layout = side == 0 ? a.layout : b.layout;
  const double h = 1e-6;
  Eigen::MatrixXd J(kR, layout.dim);
  for (int i = 0; i < layout.dim; ++i) {
    Eigen::Matrix<double, kR, 1> r[2];
    for (int k = 0; k < 2; ++k) {
      Eigen::VectorXd da = Eigen::VectorXd::Zero(a.layout.dim);
      Eigen::VectorXd db = Eigen::VectorXd::Zero(b.layout.dim);
      (side == 0 ? da : db)(i) = k == 0 ? h : -h;
      EXPECT_TRUE(model(PerturbState(a.nav, a.errors, da.data(), a.layout),
                        ModelInstallation<double>::FromInstallation(a.installation),
                        PerturbState(b.nav, b.errors, db.data(), b.layout),
                        ModelInstallation<double>::FromInstallation(b.installation), r[k].data()));
    }
    J.col(i) = (r[0] - r[1]) / (2.0 * h);
  }
  return J;
}

TEST(FactorsRigidAxle, LinearizePairAgainstCentralDifferencesOfTheErrorState) {
  std::mt19937 rng(20261223);
  double worst = 0.0;
  for (int k = 0; k < 16; ++k) {
    const double track = (k % 4 == 0) ? -0.33 : 1.6;
    const WheelPair w = RandomPair(k, track, Vec3(0.02, 0.03, -0.01), &rng);
    const Wheel& wa = w.a;
    const Wheel& wb = w.b;
    RigidAxleModel model;
    model.d = track;
    model.dt = 0.004 * ((k % 5) - 2);
    const NavState xa = NavOf(wa), xb = NavOf(wb);
    const ImuErrors ea = ErrorsOf(wa), eb = ErrorsOf(wb);
    const ErrorStateLayout la = ErrorStateLayout::Full();
    const ErrorStateLayout lb =
        (k % 2) ? ErrorStateLayout::WithAxleCoupling(wb.inst.C_w0_b.transpose() * Vec3::UnitX())
                : ErrorStateLayout::NoScale();
    const PairSide a{xa, ea, wa.inst, la}, b{xb, eb, wb.inst, lb};
    ResidualVector<RigidAxleModel> r;
    StateJacobian<RigidAxleModel> H_a, H_b;
    ASSERT_TRUE(LinearizePair(model, a, b, &r, &H_a, &H_b));
    ASSERT_EQ(H_a.cols(), la.dim);
    ASSERT_EQ(H_b.cols(), lb.dim);
    ResidualVector<RigidAxleModel> r_direct;
    model(ModelState<double>::FromNav(xa, ea), ModelInstallation<double>::FromInstallation(wa.inst),
          ModelState<double>::FromNav(xb, eb), ModelInstallation<double>::FromInstallation(wb.inst),
          r_direct.data());
    EXPECT_LT((r - r_direct).cwiseAbs().maxCoeff(), 1e-12) << "scenario " << k;
    const Eigen::MatrixXd N_a = NumericPairJacobian(model, a, b, 0);
    const Eigen::MatrixXd N_b = NumericPairJacobian(model, a, b, 1);
    const double err = std::max((H_a - N_a).cwiseAbs().maxCoeff(), (H_b - N_b).cwiseAbs().maxCoeff());
    const double scale = std::max({1.0, N_a.cwiseAbs().maxCoeff(), N_b.cwiseAbs().maxCoeff()});
    worst = std::max(worst, err / scale);
    EXPECT_LT(err / scale, kNumericRelTol) << "scenario " << k;
    // The position rows see each wheel's position with +-I.
    EXPECT_NEAR((H_a.block<3, 3>(0, kPos).trace()), -3.0, 1e-12);
    EXPECT_NEAR((H_b.block<3, 3>(0, kPos).trace()), 3.0, 1e-12);
  }
  std::printf("LinearizePair: worst error relative to max(1, |H|) %.2e\n", worst);
}

}  // namespace
}  // namespace factors
}  // namespace wheelins
