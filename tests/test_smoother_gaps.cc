// Issue 21, item 1: both smoothers bridge every gap the EKF bridges
// (docs/smoother.md "Gaps"). Cut 0.5, 1.5 and 3 s while driving out of the
// simulated smoke route (data/smoke/simulation.yaml, in memory, MEMS errors)
// and run the batch and the sliding window over it: no run may stop or
// write a non-finite epoch (on a public WID file the IMU factor across a
// 1.58 s gap once gave 202 m/s), each must report the gap and the split
// with its time, and the extra horizontal error against the same
// estimator's run without the gap must stay within the EKF's bounds of
// tests/test_ekf_gaps.cc (right after the gap 0.2 x the distance d driven
// in it, at the end 1.0 x d); the EKF's own figures are printed beside.
// The gap factor (gap_factor.h, smoother.max_bridged_gap > 0): its
// Jacobian against numeric differentiation, its free rotation about the
// axle, and a run that bridges with it.
#include <gtest/gtest.h>

#include <ceres/numeric_diff_cost_function.h>

#include <cmath>
#include <cstdio>
#include <random>

#include "support/gap_datasets.h"
#include "support/gap_runs.h"
#include "support/smoother_gap_runs.h"
#include "wheelins/core/config.h"
#include "wheelins/core/rotation.h"
#include "wheelins/smoother/gap_factor.h"

namespace wheelins {
namespace smoother {
namespace {

constexpr double kMaxExtraAfterGap = 0.2;  // of the gap distance (as the EKF's test)
constexpr double kMaxExtraFinal = 1.0;     // of the gap distance (as the EKF's test)
constexpr double kExtraFloor = 0.05;       // [m]
constexpr double kSettle = 1.0;            // [s] after the re-acquisition window
constexpr double kGapDurations[] = {0.5, 1.5, 3.0};  // [s]
// The 1.5 m/s and the 2 m/s phases of the smoke route (test_ekf_gaps.cc).
constexpr double kGapSearch[] = {21.0, 43.0};
constexpr double kMinSpeedAtGap = 1.0;  // [m/s]
constexpr double kEventTimeTolerance = 1e-6;  // [s]

using SmokeRun = test::SimulatedRun;

const SmokeRun& Smoke() {
  static const SmokeRun run = test::SimulateSmoke("wheelins_test_smoother_gaps");
  return run;
}

// One gap through one estimator: the checks of the file comment.
void CheckBridged(const char* name, const test::SmootherTrack& run,
                  const test::SmootherTrack& reference, const test::RunTrack& ekf_run,
                  const test::RunTrack& ekf_reference, double t_gap, double duration,
                  double d_gap, double t_after, bool split) {
  ASSERT_TRUE(run.finite) << name << ": a non-finite epoch";
  const double after = test::HorizontalDifferenceAt(run.track, reference.track, t_after);
  const double extra = test::FinalHorizontalDifference(run.track, reference.track);
  std::printf("%s: gap %.1f s at %.2f s (%.2f m driven): extra error %.3f m after it, %.3f m at "
              "the end (EKF %.3f m, %.3f m)\n",
              name, duration, t_gap, d_gap, after, extra,
              test::HorizontalDifferenceAt(ekf_run, ekf_reference, t_after),
              test::FinalHorizontalDifference(ekf_run, ekf_reference));
  EXPECT_LE(after, kMaxExtraAfterGap * d_gap + kExtraFloor) << name << " gap " << duration;
  EXPECT_LE(extra, kMaxExtraFinal * d_gap + kExtraFloor) << name << " gap " << duration;
  EXPECT_EQ(test::CountEvents(run.events, RunEventKind::kGap), 1u) << name;
  EXPECT_EQ(test::CountEvents(run.events, RunEventKind::kSplit), split ? 1u : 0u) << name;
  for (const RunEvent& e : run.events) {
    if (e.kind == RunEventKind::kSplit || e.kind == RunEventKind::kGap) {
      EXPECT_GT(e.t, t_gap + duration - kEventTimeTolerance) << name << ": " << e.detail;
      EXPECT_LT(e.t, t_gap + duration + 0.1) << name << ": " << e.detail;
    }
  }
}

TEST(SmootherGaps, GapWhileDrivingIsBridgedByBothSmoothers) {
  const SmokeRun& s = Smoke();
  const ekf::EkfOptions ekf_options;
  const SmootherOptions options;  // max_bridged_gap 0: every gap splits
  const WindowOptions window;
  const ImuSeries& imu = s.data.wheel.samples;
  const test::FlaggedImu whole = test::Unflagged(imu);
  const test::RunTrack ekf_reference = test::RunFilter(s.config, ekf_options, whole);
  const test::SmootherTrack batch_reference =
      test::RunBatchTrack(s.config, ekf_options, options, whole);
  const test::SmootherTrack window_reference =
      test::RunWindowTrack(s.config, ekf_options, options, window, whole);
  const double t0 = imu.front().t;
  for (double search : kGapSearch) {
    for (double duration : kGapDurations) {
      const double t_gap = test::FindMovingStart(imu, s.config.installation, t0 + search,
                                                 kMinSpeedAtGap, duration + kSettle);
      ASSERT_FALSE(std::isnan(t_gap)) << "no drive to cut after +" << search << " s";
      const double d_gap = test::DistanceDriven(imu, s.config.installation, t_gap, duration);
      const test::FlaggedImu cut = test::CutGap(imu, t_gap, duration);
      const double t_after = t_gap + duration + ekf_options.reacquisition.window + kSettle;
      const test::RunTrack ekf_run = test::RunFilter(s.config, ekf_options, cut);
      CheckBridged("batch", test::RunBatchTrack(s.config, ekf_options, options, cut),
                   batch_reference, ekf_run, ekf_reference, t_gap, duration, d_gap, t_after,
                   /*split=*/true);
      CheckBridged("window", test::RunWindowTrack(s.config, ekf_options, options, window, cut),
                   window_reference, ekf_run, ekf_reference, t_gap, duration, d_gap, t_after,
                   /*split=*/true);
    }
  }
}

// smoother.max_bridged_gap above the gap: the gap factor links the two
// sides; no split, and within the same bounds.
TEST(SmootherGaps, GapFactorBridgesWithoutSplit) {
  const SmokeRun& s = Smoke();
  const ekf::EkfOptions ekf_options;
  SmootherOptions options;
  options.max_bridged_gap = 10.0;
  const WindowOptions window;
  const ImuSeries& imu = s.data.wheel.samples;
  const test::FlaggedImu whole = test::Unflagged(imu);
  const test::RunTrack ekf_reference = test::RunFilter(s.config, ekf_options, whole);
  constexpr double kDuration = 1.5;  // [s]
  const double t_gap = test::FindMovingStart(imu, s.config.installation,
                                             imu.front().t + kGapSearch[0], kMinSpeedAtGap,
                                             kDuration + kSettle);
  ASSERT_FALSE(std::isnan(t_gap));
  const double d_gap = test::DistanceDriven(imu, s.config.installation, t_gap, kDuration);
  const test::FlaggedImu cut = test::CutGap(imu, t_gap, kDuration);
  const double t_after = t_gap + kDuration + ekf_options.reacquisition.window + kSettle;
  const test::RunTrack ekf_run = test::RunFilter(s.config, ekf_options, cut);
  CheckBridged("batch (gap factor)", test::RunBatchTrack(s.config, ekf_options, options, cut),
               test::RunBatchTrack(s.config, ekf_options, options, whole), ekf_run,
               ekf_reference, t_gap, kDuration, d_gap, t_after, /*split=*/false);
  CheckBridged("window (gap factor)",
               test::RunWindowTrack(s.config, ekf_options, options, window, cut),
               test::RunWindowTrack(s.config, ekf_options, options, window, whole), ekf_run,
               ekf_reference, t_gap, kDuration, d_gap, t_after, /*split=*/false);
}

// A random rotation.
Quat RandomQuat(std::mt19937* rng) {
  std::normal_distribution<double> n(0.0, 1.0);
  return Quat(n(*rng), n(*rng), n(*rng), n(*rng)).normalized();
}

GapFactor::Data SomeData(bool body) {
  GapFactor::Data d;
  d.dt = 1.6;
  d.lever_arm_b = Vec3(0.01, -0.02, 0.03);
  d.omega_a_b = Vec3(0.1, -14.0, 0.2);
  d.omega_b_b = Vec3(-0.2, -13.5, 0.1);
  d.d1_b = Vec3(0.1, 1.0, -0.05).normalized();
  d.d2_b = Vec3(1.0, -0.1, 0.0).normalized();
  d.use_d2 = body;
  d.heading_change = 0.12;
  d.distance = 6.0;
  return d;
}

// The automatic Jacobian against central differences, on the ambient
// parameters (quaternions in Eigen storage), wheel and body directions.
TEST(GapFactor, JacobianMatchesNumericDifferentiation) {
  std::mt19937 rng(5);
  std::normal_distribution<double> n(0.0, 1.0);
  for (bool body : {false, true}) {
    const GapFactor::Data data = SomeData(body);
    std::unique_ptr<ceres::CostFunction> automatic(GapFactor::Create(data, GapMotion()));
    ceres::NumericDiffOptions nd;
    std::unique_ptr<ceres::CostFunction> numeric(
        new ceres::NumericDiffCostFunction<GapFactor, ceres::CENTRAL, GapFactor::kResidualDim, 3,
                                           4, 3, 3, 4, 3>(new GapFactor(data, GapMotion()),
                                                          ceres::TAKE_OWNERSHIP,
                                                          GapFactor::kResidualDim, nd));
    for (int trial = 0; trial < 5; ++trial) {
      double pa[3], va[3], pb[3], vb[3], qa[4], qb[4];
      for (double* x : {pa, va, pb, vb}) {
        for (int k = 0; k < 3; ++k) x[k] = 3.0 * n(rng);
      }
      Eigen::Map<Eigen::Vector4d>{qa} = RandomQuat(&rng).coeffs();
      Eigen::Map<Eigen::Vector4d>{qb} = RandomQuat(&rng).coeffs();
      const double* params[] = {pa, qa, va, pb, qb, vb};
      const int sizes[] = {3, 4, 3, 3, 4, 3};
      double r_auto[GapFactor::kResidualDim], r_num[GapFactor::kResidualDim];
      std::vector<std::vector<double>> J_auto(6), J_num(6);
      double* ja[6];
      double* jn[6];
      for (int b = 0; b < 6; ++b) {
        J_auto[b].resize(GapFactor::kResidualDim * sizes[b]);
        J_num[b].resize(GapFactor::kResidualDim * sizes[b]);
        ja[b] = J_auto[b].data();
        jn[b] = J_num[b].data();
      }
      ASSERT_TRUE(automatic->Evaluate(params, r_auto, ja));
      ASSERT_TRUE(numeric->Evaluate(params, r_num, jn));
      for (int i = 0; i < GapFactor::kResidualDim; ++i) EXPECT_NEAR(r_auto[i], r_num[i], 1e-12);
      for (int b = 0; b < 6; ++b) {
        for (std::size_t k = 0; k < J_auto[b].size(); ++k) {
          EXPECT_NEAR(J_auto[b][k], J_num[b][k], 1e-6 * (1.0 + std::abs(J_auto[b][k])))
              << "body " << body << " block " << b << " entry " << k;
        }
      }
    }
  }
}

// A wheel IMU's rotation about its axle across the gap is free (the wheel
// angle is lost); a body IMU's is not. A motion that matches the model
// (constant velocity turned by the heading change, position by the mean
// velocity) has a zero residual.
TEST(GapFactor, WheelAngleIsFreeAndAConsistentMotionHasZeroResidual) {
  for (bool body : {false, true}) {
    GapFactor::Data data = SomeData(body);
    data.lever_arm_b = Vec3::Zero();
    const std::unique_ptr<ceres::CostFunction> cost(GapFactor::Create(data, GapMotion()));
    const Mat3 R_a = EulerToMatrix<double>(Vec3(0.02, -0.03, 0.7));
    const Mat3 Z = Rz<double>(data.heading_change);
    const Vec3 v_a(3.0, 1.0, 0.1), v_b = Z * v_a;
    const Vec3 p_a(1.0, 2.0, 3.0), p_b = p_a + 0.5 * (v_a + v_b) * data.dt;
    const auto residual = [&](const Mat3& R_b) {
      double qa[4], qb[4], r[GapFactor::kResidualDim];
      Eigen::Map<Eigen::Vector4d>{qa} = Quat(R_a).coeffs();
      Eigen::Map<Eigen::Vector4d>{qb} = Quat(R_b).coeffs();
      const double* params[] = {p_a.data(), qa, v_a.data(), p_b.data(), qb, v_b.data()};
      EXPECT_TRUE(cost->Evaluate(params, r, nullptr));
      return Eigen::Map<Eigen::Matrix<double, GapFactor::kResidualDim, 1>>(r).eval();
    };
    const Mat3 R_b = Z * R_a;
    EXPECT_LT(residual(R_b).norm(), 1e-12) << "body " << body;
    // The wheel turned by 2 rad about its axle meanwhile.
    const Mat3 R_b_spun = R_b * ExpSO3<double>(Vec3(2.0 * data.d1_b));
    if (body) {
      EXPECT_GT(residual(R_b_spun).norm(), 1.0) << "a body IMU's attitude continues";
    } else {
      EXPECT_LT(residual(R_b_spun).norm(), 1e-12) << "the wheel angle is free";
    }
    // A heading 5 deg off the prediction costs about 5 deg / s_h.
    const GapFactor f(data, GapMotion());
    const Mat3 R_b_off = Rz<double>(5.0 * kDegToRad) * R_b;
    const Vec3 u = R_b * data.d1_b;
    EXPECT_NEAR(residual(R_b_off).segment<2>(6).norm(),
                2.0 * std::sin(2.5 * kDegToRad) * std::hypot(u.x(), u.y()) / f.heading_std(),
                1e-9);
  }
}

}  // namespace
}  // namespace smoother
}  // namespace wheelins
