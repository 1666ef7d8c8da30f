// Issue 12, item 1: a gap while driving. Across a gap (ImuSource::max_gap)
// the wheel's rotation angle is lost; the filter re-acquires it from gravity
// in the wheel plane and re-seeds the speed from the wheel gyro
// (wheel_reacquisition.h). Cut 0.5, 1.5 and 3 s while moving out of the
// simulated smoke route (data/smoke/simulation.yaml, in memory, MEMS errors,
// Earth rotation sensed) and compare each run with the same run without the
// gap: right after the gap the extra horizontal error must be a small
// fraction of the distance d driven during it (kMaxExtraAfterGap: the
// position is interpolated from the velocities before and after it), and at
// the end of the run within d (kMaxExtraFinal: the heading across the gap is
// interpolated from the yaw rates before and after it, and a heading error
// grows into a cross-track error over the rest of the route; in a clothoid
// of the figure eight a 3 s gap leaves 8 deg); no run may be reported as
// diverged.
// The divergence monitor (divergence_monitor.h): a burst of corrupt
// accelerometer data while driving must be detected, reported with its time,
// and recovered from.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

#include "support/gap_datasets.h"
#include "support/gap_runs.h"
#include "wheelins/core/config.h"
#include "wheelins/ekf/wheel_ins_filter.h"

namespace wheelins {
namespace ekf {
namespace {

// Issue: "the extra error stays within what the distance driven during the
// gap implies" (measured: at most 13 % right after, 50 % at the end).
constexpr double kMaxExtraAfterGap = 0.2;   // of the gap distance
constexpr double kMaxExtraFinal = 1.0;      // of the gap distance
constexpr double kExtraFloor = 0.05;        // [m]
constexpr double kSettle = 1.0;             // [s] after the re-acquisition window
constexpr double kGapDurations[] = {0.5, 1.5, 3.0};  // [s]
// Searches for the gap starts from these times after the start of the data
// [s]: the 1.5 m/s and the 2 m/s phases of the smoke route (static 10 s,
// 15 s at 1.5 m/s, a stop, 15 s at 2 m/s), on a clothoid and on a lobe.
constexpr double kGapSearch[] = {16.0, 21.0, 38.0, 43.0};
constexpr double kMinSpeedAtGap = 1.0;  // [m/s] the cut is "while moving"
// The corrupt burst: accelerometer values replaced by this constant.
constexpr double kBurstStart = 18.0;     // [s] after the start
constexpr double kBurstDuration = 2.0;   // [s]
constexpr double kBurstAccel = 60.0;     // [m/s^2] on every axis

using SmokeRun = test::SimulatedRun;

const SmokeRun& Smoke() {
  static const SmokeRun run = test::SimulateSmoke("wheelins_test_ekf_gaps");
  return run;
}

TEST(EkfGaps, GapWhileDrivingCostsLittleMoreThanTheGapDistanceImplies) {
  const SmokeRun& s = Smoke();
  const EkfOptions options;
  const ImuSeries& imu = s.data.wheel.samples;
  const test::RunTrack reference = test::RunFilter(s.config, options, test::Unflagged(imu));
  ASSERT_FALSE(reference.stats.Diverged());
  const double t0 = imu.front().t;
  for (double search : kGapSearch) {
    for (double duration : kGapDurations) {
      const double t_gap = test::FindMovingStart(imu, s.config.installation, t0 + search,
                                                 kMinSpeedAtGap, duration + kSettle);
      ASSERT_FALSE(std::isnan(t_gap)) << "no drive to cut after +" << search << " s";
      const double d_gap = test::DistanceDriven(imu, s.config.installation, t_gap, duration);
      const test::RunTrack run =
          test::RunFilter(s.config, options, test::CutGap(imu, t_gap, duration));
      const double t_after = t_gap + duration + options.reacquisition.window + kSettle;
      const double after = test::HorizontalDifferenceAt(run, reference, t_after);
      const double extra = test::FinalHorizontalDifference(run, reference);
      std::printf("gap %.1f s at +%.1f s (%.2f m driven): extra error %.3f m after it (%.1f %%), "
                  "%.3f m at the end (%.1f %%), heading %.2f deg after it; re-acquisitions %lld\n",
                  duration, t_gap - t0, d_gap, after, 100.0 * after / d_gap, extra,
                  100.0 * extra / d_gap,
                  test::HeadingDifferenceAt(run, reference, t_after) * kRadToDeg,
                  static_cast<long long>(run.stats.reacquisitions));
      EXPECT_EQ(run.stats.gaps, 1);
      EXPECT_EQ(run.stats.reacquisitions, 1);
      EXPECT_FALSE(run.stats.Diverged()) << "gap " << duration << " s at +" << t_gap - t0;
      EXPECT_LE(after, kMaxExtraAfterGap * d_gap + kExtraFloor)
          << "gap " << duration << " s at +" << t_gap - t0 << " s, " << d_gap << " m driven";
      EXPECT_LE(extra, kMaxExtraFinal * d_gap + kExtraFloor)
          << "gap " << duration << " s at +" << t_gap - t0 << " s, " << d_gap << " m driven";
    }
  }
}

TEST(EkfGaps, CorruptBurstIsDetectedReportedAndRecovered) {
  const SmokeRun& s = Smoke();
  const EkfOptions options;
  const ImuSeries& imu = s.data.wheel.samples;
  const test::RunTrack reference = test::RunFilter(s.config, options, test::Unflagged(imu));
  const double t_burst = imu.front().t + kBurstStart;
  ImuSeries bad = imu;
  for (ImuSample& x : bad) {
    if (x.t > t_burst && x.t <= t_burst + kBurstDuration) x.accel = Vec3::Constant(kBurstAccel);
  }
  const test::RunTrack run = test::RunFilter(s.config, options, test::Unflagged(bad));
  ASSERT_TRUE(run.stats.Diverged()) << "the monitor must see the corrupt burst";
  const DivergenceEvent& e = run.stats.divergences.front();
  std::printf("divergence at +%.2f s (%s, %.2f), %zu event(s), extra final error %.2f m\n",
              e.t - imu.front().t, DivergenceReasonName(e.reason).c_str(), e.value,
              run.stats.divergences.size(), test::FinalHorizontalDifference(run, reference));
  EXPECT_GE(e.t, t_burst);
  EXPECT_LE(e.t, t_burst + kBurstDuration + 5.0) << "reported within seconds of the burst";
  EXPECT_GE(run.stats.reacquisitions, 1);
  // Recovered: after the burst the run ends close to the clean one (what
  // the burst costs is at most the distance driven in it and the recovery).
  const double d_burst =
      test::DistanceDriven(imu, s.config.installation, t_burst, kBurstDuration + 5.0);
  EXPECT_LE(test::FinalHorizontalDifference(run, reference), d_burst);
}

}  // namespace
}  // namespace ekf
}  // namespace wheelins
