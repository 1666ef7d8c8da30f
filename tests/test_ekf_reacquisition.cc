// ReacquireWheelAttitude (ekf/wheel_reacquisition.h) against simulated truth:
// on the smoke route (data/smoke/simulation.yaml, in memory), at epochs
// while driving, a prediction whose wheel angle is wrong by up to 180 deg
// (the wheel angle lost in a gap) is corrected to the true attitude from the
// next window of samples, and the speed is the true wheel-centre speed.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

#include "wheelins/core/rotation.h"
#include "wheelins/ekf/wheel_reacquisition.h"
#include "wheelins/simulator/simulation.h"
#include "wheelins/simulator/simulation_config.h"

namespace wheelins {
namespace ekf {
namespace {

constexpr double kEpochs[] = {14.0, 17.3, 21.9, 34.1, 38.6, 44.2};  // [s] after the start
constexpr double kWrongAngles[] = {-3.0, -1.2, 0.7, 2.0, 3.1};       // [rad] about the axle
// Noise-free: errors from the unmodelled acceleration change over the window.
constexpr double kMaxAttitudeErrorExact = 0.5 * kDegToRad;
constexpr double kMaxSpeedErrorExact = 0.03;  // [m/s]
// MEMS errors (uncorrected biases of 200 deg/h, 1000 mGal; noise).
constexpr double kMaxAttitudeErrorMems = 1.5 * kDegToRad;
constexpr double kMaxSpeedErrorMems = 0.05;  // [m/s]

simulator::Dataset Smoke(bool errors) {
  simulator::SimulationConfig sim = simulator::LoadSimulationConfig(
      std::string(WHEELINS_SOURCE_DIR) + "/data/smoke/simulation.yaml");
  if (!errors) sim.DisableErrors();
  return simulator::Simulate(sim);
}

void Check(const simulator::Dataset& d, const WheelInstallation& inst, double max_att,
           double max_speed) {
  const ImuSeries& imu = d.wheel.samples;
  const TruthSeries& truth = d.wheel.truth;
  ASSERT_EQ(imu.size(), truth.size());
  const Vec3 omega_ie_n = Vec3::Zero();  // the fix ignores it beyond the yaw rate
  const ReacquisitionOptions options;
  for (double epoch : kEpochs) {
    std::size_t k = 0;
    while (k < imu.size() && imu[k].t < imu.front().t + epoch) ++k;
    ASSERT_LT(k, imu.size());
    ImuSeries window;
    for (std::size_t j = k; j < imu.size() && imu[j].t <= imu[k].t + options.window; ++j) {
      window.push_back(imu[j]);
    }
    const Mat3 C_true = EulerToMatrix<double>(truth[k].rpy_imu);
    for (double wrong : kWrongAngles) {
      const Mat3 C_pred = C_true * ExpSO3<double>(Vec3(inst.axle_b() * wrong));
      const WheelAttitudeFix fix =
          ReacquireWheelAttitude(window, inst, C_pred, omega_ie_n, kDefaultGravity, options);
      ASSERT_TRUE(fix.ok);
      const double att_error = LogSO3(Mat3(fix.C_n_b * C_true.transpose())).norm();
      const double speed_true = truth[k].v_wheel_n.norm();
      EXPECT_LT(att_error, max_att) << "epoch +" << epoch << " s, wrong angle " << wrong;
      EXPECT_NEAR(fix.speed, speed_true, max_speed) << "epoch +" << epoch << " s";
      if (wrong == kWrongAngles[0]) {
        std::printf("+%.1f s: attitude error %.3f deg, speed %.3f (true %.3f) m/s, wheel angle "
                    "%.1f rad, fit rms %.3f m/s^2\n",
                    epoch, att_error * kRadToDeg, fix.speed, speed_true, fix.wheel_angle,
                    fix.residual_rms);
      }
    }
  }
}

WheelInstallation SmokeInstallation() {
  const simulator::SimulationConfig sim = simulator::LoadSimulationConfig(
      std::string(WHEELINS_SOURCE_DIR) + "/data/smoke/simulation.yaml");
  return sim.wheel;
}

TEST(WheelReacquisition, RecoversTheWheelAngleFromGravityOnExactData) {
  Check(Smoke(false), SmokeInstallation(), kMaxAttitudeErrorExact, kMaxSpeedErrorExact);
}

TEST(WheelReacquisition, RecoversTheWheelAngleWithMemsErrors) {
  Check(Smoke(true), SmokeInstallation(), kMaxAttitudeErrorMems, kMaxSpeedErrorMems);
}

TEST(WheelReacquisition, TooFewSamplesIsNotAFix) {
  const WheelInstallation inst = SmokeInstallation();
  ImuSeries one(1);
  const WheelAttitudeFix fix = ReacquireWheelAttitude(one, inst, Mat3::Identity(), Vec3::Zero(),
                                                      kDefaultGravity, ReacquisitionOptions());
  EXPECT_FALSE(fix.ok);
}

}  // namespace
}  // namespace ekf
}  // namespace wheelins
