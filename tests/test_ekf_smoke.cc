// End-to-end: the EKF on the analytic smoke motion (tests/support), noise-free
// samples, against the exact truth. Done-when of issue 4: on noise-free
// simulated data the EKF tracks the truth to within 0.1 % of the distance.
#include <gtest/gtest.h>

#include <cmath>

#include "smoke_motion.h"
#include "wheelins/ekf/wheel_ins_filter.h"

namespace wheelins {
namespace ekf {
namespace {

constexpr double kStaticUsed = 4.5;  // of the 5 s static start [s]
constexpr double kMaxDriftFraction = 1e-3;  // 0.1 % of the distance

RunConfig SmokeConfig(const test::SmokeDataset& d) {
  RunConfig c;
  c.config_path = "<smoke>";
  c.installation = d.options.installation;
  c.mechanization = d.options.env;
  // A MEMS-grade noise model although the samples are exact: the filter
  // must not diverge because its model is pessimistic.
  c.imu_noise.arw = 0.24 * kDegPerSqrtHourToRadPerSqrtSec;
  c.imu_noise.vrw = 3.0 * kMPerSecPerSqrtHourToMPerSecPerSqrtSec;
  c.imu_noise.gb_std = 50.0 * kDegPerHourToRadPerSec;
  c.imu_noise.ab_std = 2000.0 * kMilliGalToMPerSec2;
  c.imu_noise.gs_std = 50.0 * kPpm;
  c.imu_noise.as_std = 500.0 * kPpm;
  c.imu_noise.corr_time = 3600.0;
  c.initial.position_n = d.truth.front().p_imu_n;
  c.initial.static_duration = kStaticUsed;
  c.initial.vehicle_heading = d.truth.front().rpy_vehicle.z();
  c.initial.attitude_std = Vec3(1.0, 1.0, 0.1) * kDegToRad;
  return c;
}

struct RunResult {
  double max_horizontal_error = 0.0;
  double max_heading_error = 0.0;
  double distance = 0.0;
  FilterStats stats;
};

RunResult RunSmoke(const test::SmokeDataset& d, const EkfOptions& options,
                   const RunConfig& config) {
  RunResult out;
  WheelInsFilter filter(config, options);
  const double rate = d.options.rate;
  filter.SetEpochCallback([&](const WheelInsFilter& f) {
    const TrajectoryPoint v = f.Vehicle();
    const auto k = static_cast<std::size_t>(std::llround((v.t - d.imu.front().t) * rate));
    ASSERT_LT(k, d.truth.size());
    const TruthRecord& tr = d.truth[k];
    ASSERT_NEAR(tr.t, v.t, 1e-9);
    const Vec3 e = v.p_n - tr.p_wheel_n;
    out.max_horizontal_error = std::max(out.max_horizontal_error, std::hypot(e.x(), e.y()));
    const double dpsi = WrapPi(Heading<double>(v.q_n_x.toRotationMatrix()) - tr.rpy_vehicle.z());
    out.max_heading_error = std::max(out.max_heading_error, std::abs(dpsi));
    out.distance = tr.distance;
  });
  for (const ImuSample& s : d.imu) filter.AddImu(s);
  filter.Finish();
  out.stats = filter.stats();
  return out;
}

TEST(EkfSmoke, NoiseFreeTracksTruthWithinTenthOfAPercent) {
  const test::SmokeDataset d = test::MakeSmokeDataset();
  const RunConfig config = SmokeConfig(d);
  for (int dim : {factors::kFull, factors::kDimNoScale, factors::kDimNav}) {
    EkfOptions options;
    options.state_dim = dim;
    const RunResult r = RunSmoke(d, options, config);
    ASSERT_GT(r.distance, 100.0);
    EXPECT_LT(r.max_horizontal_error, kMaxDriftFraction * r.distance)
        << "state dim " << dim << ": " << r.max_horizontal_error << " m over " << r.distance << " m";
    EXPECT_LT(r.max_heading_error, 0.2 * kDegToRad) << "state dim " << dim;
    EXPECT_GT(r.stats.wheel.accepted, 50);
    EXPECT_EQ(r.stats.wheel.rejected, 0) << "noise-free data must pass the gate";
    EXPECT_GT(r.stats.zupt.accepted, 0) << "the static start and the stop trigger ZUPTs";
    RecordProperty("max_horizontal_error_m_dim" + std::to_string(dim), std::to_string(r.max_horizontal_error));
    std::printf("state dim %d: max horizontal error %.4f m over %.1f m (%.4f %%), max heading error %.4f deg, "
                "wheel updates %lld, ZUPT %lld, ZIHR %lld\n",
                dim, r.max_horizontal_error, r.distance, 100.0 * r.max_horizontal_error / r.distance,
                r.max_heading_error * kRadToDeg, static_cast<long long>(r.stats.wheel.accepted),
                static_cast<long long>(r.stats.zupt.accepted), static_cast<long long>(r.stats.zihr.accepted));
  }
}

// The original program compares the window-averaged wheel speed with the
// velocity at the update time: a lag of window/2, visible after every
// acceleration (wheel_ins_filter.h).
TEST(EkfSmoke, SpeedWindowLagCompensationRemovesTheAlongTrackLag) {
  const test::SmokeDataset d = test::MakeSmokeDataset();
  const RunConfig config = SmokeConfig(d);
  EkfOptions with;
  EkfOptions without;
  without.speed_lag_compensation = false;
  const RunResult a = RunSmoke(d, with, config);
  const RunResult b = RunSmoke(d, without, config);
  // Lag of window/2 at the cruise speed: the along-track error it leaves.
  const double lag_error = 0.5 * config.speed_window * d.options.profile.cruise_speed;
  EXPECT_GT(b.max_horizontal_error, 0.5 * lag_error);
  EXPECT_LT(a.max_horizontal_error, 0.1 * lag_error);
}

TEST(EkfSmoke, LeftAxleAndMountingAnglesAreCompensatedFromTheConfig) {
  test::SmokeOptions o;
  o.installation.axle = AxleDirection::kLeft;
  o.installation.mount_heading = -4.5 * kDegToRad;
  o.installation.mount_pitch = 2.5 * kDegToRad;
  o.installation.lever_arm_b = Vec3(-0.015, 0.005, 0.005);
  const test::SmokeDataset d = test::MakeSmokeDataset(o);
  const RunConfig config = SmokeConfig(d);
  const RunResult r = RunSmoke(d, EkfOptions(), config);
  EXPECT_LT(r.max_horizontal_error, kMaxDriftFraction * r.distance)
      << r.max_horizontal_error << " m over " << r.distance << " m";

  // The same data with the mounting angles left out of the config.
  RunConfig wrong = config;
  wrong.installation.mount_heading = 0.0;
  wrong.installation.mount_pitch = 0.0;
  const RunResult bad = RunSmoke(d, EkfOptions(), wrong);
  EXPECT_GT(bad.max_horizontal_error, 3.0 * r.max_horizontal_error)
      << "uncompensated " << bad.max_horizontal_error << " m vs compensated " << r.max_horizontal_error;
}

// A stationarity detector that calls slow rolling "at rest" (thresholds far
// too loose, as a creeping car or a steered wheel turning at a standstill
// make a real one do): ZUPT/ZIHR then fail the gate in streaks. Those
// failures say the decision is wrong, not that P is too small, so they must
// never inflate P (wheel_ins_filter.h, consistency inflation): WID trial04's
// front hubs lost their heading that way (yaw-fit final 1.4 -> 5.4 % and
// 1.6 -> 9.5 %). The run stays as good as with the inflation switched off.
TEST(EkfSmoke, WrongStationaryDecisionsNeverInflateP) {
  const test::SmokeDataset d = test::MakeSmokeDataset();
  const RunConfig config = SmokeConfig(d);
  EkfOptions loose;
  loose.stationary.speed_max = 1.0;       // [m/s]
  loose.stationary.gyro_rms_max = 10.0;   // [rad/s]
  loose.stationary.accel_std_max = 50.0;  // [m/s^2]
  EkfOptions loose_no_inflation = loose;
  loose_no_inflation.inflation_after_rejections = 0;
  const RunResult r = RunSmoke(d, loose, config);
  const RunResult reference = RunSmoke(d, loose_no_inflation, config);
  std::printf("loose detector: ZUPT %lld accepted / %lld rejected / %lld inflated, ZIHR %lld / %lld / "
              "%lld, max horizontal error %.4f m, heading %.4f deg (inflation off: %.4f m, %.4f deg)\n",
              static_cast<long long>(r.stats.zupt.accepted), static_cast<long long>(r.stats.zupt.rejected),
              static_cast<long long>(r.stats.zupt.inflated), static_cast<long long>(r.stats.zihr.accepted),
              static_cast<long long>(r.stats.zihr.rejected), static_cast<long long>(r.stats.zihr.inflated),
              r.max_horizontal_error, r.max_heading_error * kRadToDeg, reference.max_horizontal_error,
              reference.max_heading_error * kRadToDeg);
  ASSERT_GT(r.stats.zupt.rejected + r.stats.zihr.rejected, 1) << "the wrong decisions must occur";
  EXPECT_EQ(r.stats.zupt.inflated, 0);
  EXPECT_EQ(r.stats.zihr.inflated, 0);
  EXPECT_EQ(r.stats.zupt.max_inflation, 1.0);
  EXPECT_EQ(r.stats.zihr.max_inflation, 1.0);
  EXPECT_LE(r.max_horizontal_error, 1.05 * reference.max_horizontal_error + 1e-3);
  EXPECT_LE(r.max_heading_error, 1.05 * reference.max_heading_error + 1e-4);
}

}  // namespace
}  // namespace ekf
}  // namespace wheelins
