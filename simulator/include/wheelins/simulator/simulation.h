// Simulation: motion (route + speed) -> exact IMU samples (rates averaged
// over each interval, imu_kinematics.h) -> sensor errors (sensor_model.h),
// plus truth, the odometer and the GNSS receiver (gnss_model.h). Frames and signs: wheelins/core/conventions.h.
//
// Sample k is at t_k = t_0 + k / imu_rate, k = 0..N, and holds the rates
// averaged over (t_k - dt, t_k], dt = 1 / imu_rate (also for k = 0, whose
// interval starts before t_0; the vehicle stands still then). The truth
// record k is the state at t_k. Random numbers: one seed, one stream per
// error source (random.h): identical seeds give identical datasets.
#pragma once

#include <memory>
#include <optional>

#include "wheelins/simulator/imu_kinematics.h"
#include "wheelins/simulator/simulation_config.h"

namespace wheelins::simulator {

// Builds the route of a definition (reads the KML and the speed record when
// the definition names them) and its speed profile.
VehicleMotion BuildMotion(const SimulationConfig& config);

// Truth of one sensor and its samples.
struct SimulatedImu {
  ImuMount mount;
  ImuSeries samples;       // measured (with the configured errors)
  TruthSeries truth;       // at every sample time (memory); the truth file
                           // holds every (imu_rate / truth_rate)-th record; p_wheel_n / v_wheel_n hold
                           // the reference point (wheel centre, or the
                           // odometer point for the body IMU)
  TriadErrors gyro_errors;   // realised errors at the first sample
  TriadErrors accel_errors;
};

struct Dataset {
  SimulatedImu wheel;       // the single wheel (empty with wheel_imus)
  // With wheel_imus (several-wheel vehicle): one per SimulationConfig::
  // wheel_imus entry, and the truth of the v origin (rear axle centre; the
  // IMU columns repeat it).
  std::vector<SimulatedImu> wheels;
  TruthSeries vehicle_truth;
  std::optional<SimulatedImu> body;
  OdoSeries odometer;       // measured forward speed of the odometer point
  std::vector<GnssEpoch> gnss;  // written fixes (gnss_model.h), if enabled
  double duration = 0.0;    // [s]
  double distance = 0.0;    // travelled by the wheel centre (wheel_imus: the v origin) [m]
  double t_begin = 0.0;     // time of the first sample [s]
};

struct SimulationOptions {
  bool keep_truth = true;   // fill the truth series
};

Dataset Simulate(const SimulationConfig& config, const SimulationOptions& options = {});

// Exact navigation state (position, velocity, attitude) of an IMU at time t
// (for initialising an estimator exactly in tests and tools).
NavState ExactImuState(const VehicleMotion& motion, const ImuMount& mount, double t,
                       double gravity);

// Exact sample of an IMU over (t - dt, t] (no sensor errors).
ImuSample ExactImuSample(const VehicleMotion& motion, const ImuMount& mount,
                         const SensedEnvironment& env, double t, double dt, int substeps,
                         double gravity);

}  // namespace wheelins::simulator
