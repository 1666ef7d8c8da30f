// Issue 12, item 1 on the real WID recordings (tests/support/wid_dir.h:
// ../shared/data/wid, or the folder named by WHEELINS_WID_DIR; skipped with a
// message when absent): cut 0.5, 1.5 and 3 s while driving out of the
// rear hubs (IMU2, IMU4) of trials 02, 04 and 08, imported as
// wheelins_import_wid does (config written by the importer, nothing tuned),
// and compare each run with the same run without the cut. The extra
// horizontal error right after the gap must stay within a fraction of the
// distance d driven during the gap, at the end of the run within d and a
// half (a heading error left by the gap grows into a cross-track error over
// the 200-300 m that follow: 0.6 deg after a 0.5 s gap is 3 m), and no run
// may be reported as diverged (before the
// re-acquisition a 1.58 s gap at 4 m/s left 202 m/s of velocity and 51 % of
// final error on a public WID file).
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <string>

#include "support/gap_datasets.h"
#include "support/gap_runs.h"
#include "support/wid_dir.h"
#include "wheelins/core/config.h"
#include "wheelins/core/io.h"
#include "wheelins/ekf/ekf_options.h"

namespace wheelins {
namespace ekf {
namespace {

// Bounds (measured at most 1.1 d at the end; a car's hub: tyre, road
// roughness and the turns of a real drive make the interpolation across the
// gap coarser than on the simulated route).
constexpr double kMaxExtraAfterGap = 0.3;  // of the gap distance
constexpr double kMaxExtraFinal = 1.5;     // of the gap distance
constexpr double kExtraFloor = 0.5;        // [m]
constexpr double kSettle = 1.0;            // [s] after the re-acquisition window
constexpr double kGapDurations[] = {0.5, 1.5, 3.0};  // [s]
constexpr double kMinSpeed = 2.0;   // [m/s] the cut is while driving
constexpr double kSearchFrom = 0.4; // fraction of the record where the search starts

TEST(EkfGapsWid, GapInRearHubCostsLittleMoreThanTheGapDistanceImplies) {
  SKIP_WITHOUT_WID();
  for (const char* trial : {"trial02", "trial04", "trial08"}) {
    for (const char* imu_name : {"IMU2", "IMU4"}) {
      const test::WidHub hub =
          test::ImportWidHub(trial, imu_name, "wheelins_test_ekf_gaps_wid_", {"ekf"});
      const RunConfig& config = hub.config;
      const EkfOptions& run_options = hub.ekf;
      const ImuData data = ReadImu(config.imu);
      ASSERT_TRUE(data.gaps.empty()) << trial << " " << imu_name << " has no gap of its own";
      const ImuSeries& imu = data.samples;
      const test::RunTrack reference = test::RunFilter(config, run_options, test::Unflagged(imu));
      ASSERT_FALSE(reference.stats.Diverged()) << trial << " " << imu_name;
      const double t_from = imu.front().t + kSearchFrom * (imu.back().t - imu.front().t);
      for (double duration : kGapDurations) {
        const double t_gap = test::FindMovingStart(imu, config.installation, t_from, kMinSpeed,
                                                   duration + kSettle);
        ASSERT_FALSE(std::isnan(t_gap)) << trial << " " << imu_name << ": no drive to cut";
        const double d_gap = test::DistanceDriven(imu, config.installation, t_gap, duration);
        const test::RunTrack run =
            test::RunFilter(config, run_options, test::CutGap(imu, t_gap, duration));
        const double extra = test::FinalHorizontalDifference(run, reference);
        const double t_after = t_gap + duration + run_options.reacquisition.window + kSettle;
        const double after = test::HorizontalDifferenceAt(run, reference, t_after);
        std::printf("%s %s: gap %.1f s at t = %.1f s (%.2f m driven): extra error %.3f m after it "
                    "(%.1f %%), %.3f m at the end (%.1f %%), heading %.2f deg after it\n",
                    trial, imu_name, duration, t_gap, d_gap, after, 100.0 * after / d_gap, extra,
                    100.0 * extra / d_gap,
                    test::HeadingDifferenceAt(run, reference, t_after) * kRadToDeg);
        EXPECT_EQ(run.stats.gaps, 1);
        EXPECT_FALSE(run.stats.Diverged()) << trial << " " << imu_name << " gap " << duration;
        EXPECT_LE(after, kMaxExtraAfterGap * d_gap + kExtraFloor)
            << trial << " " << imu_name << " gap " << duration << " s, " << d_gap << " m";
        EXPECT_LE(extra, kMaxExtraFinal * d_gap + kExtraFloor)
            << trial << " " << imu_name << " gap " << duration << " s, " << d_gap << " m";
      }
    }
  }
}

}  // namespace
}  // namespace ekf
}  // namespace wheelins
