// A consumer of the installed wheelins package (tests/consumer/CMakeLists.txt):
// runs the Wheel-INS EKF (wheelins::ekf) on 5 s of a wheel standing still
// with a configured attitude, and checks that the vehicle stays where it
// started. Frames and units: wheelins/core/conventions.h.
#include <cmath>
#include <cstdio>

#include "wheelins/core/config.h"
#include "wheelins/core/conventions.h"
#include "wheelins/core/types.h"
#include "wheelins/ekf/ekf_options.h"
#include "wheelins/ekf/wheel_ins_filter.h"

int main() {
  constexpr double kRate = 200.0;         // [Hz]
  constexpr double kDuration = 5.0;       // [s]
  constexpr double kMaxDrift = 0.05;      // [m] a standing wheel barely moves
  wheelins::RunConfig run;
  run.imu.rate = kRate;
  run.initial.attitude_rpy = wheelins::Vec3::Zero();  // level, heading north
  // A MEMS (ICM-20602 class) IMU, as the bundled datasets.
  run.imu_noise.arw = 0.24 * wheelins::kDegPerSqrtHourToRadPerSqrtSec;
  run.imu_noise.vrw = 3.0 / 60.0;                                  // 3 m/s/sqrt(h)
  run.imu_noise.gb_std = 200.0 * wheelins::kDegPerHourToRadPerSec;
  run.imu_noise.ab_std = 1000.0 * 1e-5;                            // 1000 mGal
  run.imu_noise.gs_std = 1000.0 * 1e-6;                            // 1000 ppm
  run.imu_noise.as_std = 1000.0 * 1e-6;
  wheelins::ekf::EkfOptions options;
  options.mode_auto = false;
  wheelins::ekf::WheelInsFilter filter(run, options);

  // Standing still, level: no rotation, specific force f^b = -g^n (NED, z down).
  const double gravity = run.mechanization.gravity;
  int epochs = 0;
  filter.SetEpochCallback([&](const wheelins::ekf::WheelInsFilter&) { ++epochs; });
  const int samples = static_cast<int>(kDuration * kRate);
  for (int k = 0; k < samples; ++k) {
    wheelins::ImuSample s;
    s.t = 100.0 + k / kRate;
    s.dt = 1.0 / kRate;
    s.accel = wheelins::Vec3(0.0, 0.0, -gravity);
    filter.AddImu(s);
  }
  filter.Finish();

  const wheelins::Vec3 p_n = filter.VehiclePosition();
  const double moved = (p_n - run.initial.position_n).norm();
  std::printf("consumer: %d epochs, moved %.6f m\n", epochs, moved);
  if (!filter.initialized() || epochs == 0 || !std::isfinite(moved) || moved > kMaxDrift) {
    std::fprintf(stderr, "consumer: unexpected result\n");
    return 1;
  }
  return 0;
}
