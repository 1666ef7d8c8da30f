// Sensor error models: IMU (gyro and accelerometer triads) and odometer.
// Error convention (conventions.h "IMU errors", paper eq. 8), per triad:
//   measured = (I + diag(s(t)) + N) true + b(t) + w,
//   b(t) = b0 + x_b(t),   s(t) = s0 + x_s(t),
// b0, s0 turn-on values (drawn once, N(0, std^2) per axis, or given:
// TriadErrorSpec::bias_turn_on_value, scale_turn_on_value), x_b, x_s
// first-order Gauss-Markov drifts, x_k = e^{-dt/tau} x_{k-1}
// + std sqrt(1 - e^{-2 dt/tau}) n_k, started in steady state (x_0 ~ N(0, std^2));
// N the axis non-orthogonality: zero diagonal, off-diagonal entries
// N(0, nonorth^2) drawn once, or a given matrix (TriadErrorSpec::
// nonorthogonality_value: a worst case, e.g. a strong coupling of a wheel's
// spin axis into the other two gyro axes); w white noise of the sample (a rate averaged
// over dt): std = arw / sqrt(dt) (gyro), vrw / sqrt(dt) (accelerometer).
// Each error source draws from its own stream (random.h), so switching one
// off does not change the others.
//
// Classes: Mems() is the ICM-20602 of the paper's Table 1 (gyro bias
// 200 deg/h, ARW 0.24 deg/sqrt(h), accelerometer bias 0.01 m/s^2 = 1000 mGal,
// VRW 3 m/s/sqrt(h)); Tactical() is the POS320 of the same table (0.5 deg/h,
// 0.05 deg/sqrt(h), 0.00025 m/s^2, 0.1 m/s/sqrt(h)). The turn-on bias takes
// the table's bias; the GM drift, scale factors and non-orthogonality are
// typical values for the class (stated in sensor_model.cc).
//
// Odometer: measured = (1 + scale) v + n, n ~ N(0, noise_std^2), v the
// forward speed of the odometer point averaged over the odometer interval.
#pragma once

#include <cstdint>
#include <optional>

#include "wheelins/core/types.h"
#include "wheelins/simulator/random.h"

namespace wheelins::simulator {

struct TriadErrorSpec {
  double bias_turn_on = 0.0;   // std [rad/s] or [m/s^2]
  // The realised turn-on bias b0 [rad/s] or [m/s^2] instead of a draw of
  // std bias_turn_on (the draw's stream is still consumed, so the other
  // errors of the seed are unchanged).
  std::optional<Vec3> bias_turn_on_value;
  double bias_gm_std = 0.0;    // steady-state std of the drift
  double bias_corr_time = 3600.0;  // [s]
  double scale_turn_on = 0.0;  // std [-]
  std::optional<Vec3> scale_turn_on_value;  // the realised s0 [-] (as bias_turn_on_value)
  double scale_gm_std = 0.0;
  double scale_corr_time = 3600.0;  // [s]
  double nonorthogonality = 0.0;    // std of off-diagonal coupling [rad]
  // A given N [rad] (zero diagonal) instead of one drawn with
  // `nonorthogonality` (as bias_turn_on_value: the other errors unchanged).
  std::optional<Mat3> nonorthogonality_value;
  double white_noise = 0.0;    // ARW [rad/sqrt(s)] or VRW [m/s/sqrt(s)]
  // Which error terms reach the samples (definition keys
  // `gyro_error_terms`, `accel_error_terms`, docs/datasets.md): to study one
  // error type at a time. A term left out is zero in the samples and in the
  // realised errors (sensor_truth.yaml); its random stream is still consumed
  // (the other terms of the seed are unchanged), and the class std above,
  // from which the filter's tuning is written, is unchanged.
  struct Terms {
    bool bias_turn_on = true;
    bool bias_drift = true;
    bool scale_turn_on = true;
    bool scale_drift = true;
    bool nonorthogonality = true;
    bool white_noise = true;
  };
  Terms terms;
};

struct ImuErrorSpec {
  TriadErrorSpec gyro;
  TriadErrorSpec accel;
  static ImuErrorSpec None() { return {}; }
  static ImuErrorSpec Mems();
  static ImuErrorSpec Tactical();
};

// The realised errors of one triad (what a calibration would find).
struct TriadErrors {
  Vec3 bias = Vec3::Zero();    // b(t) at the current sample
  Vec3 scale = Vec3::Zero();   // s(t)
  Mat3 nonorthogonality = Mat3::Zero();  // N
};

class TriadErrorModel {
 public:
  TriadErrorModel(const TriadErrorSpec& spec, std::uint64_t seed, std::uint64_t stream);
  // Advances the drifts by dt (not for the first sample) and returns the
  // measured value of `truth`.
  Vec3 Apply(const Vec3& truth, double dt, bool first);
  const TriadErrors& current() const { return current_; }

 private:
  void UpdateCurrent();  // current_ from the turn-on values and drifts (spec_.terms)
  TriadErrorSpec spec_;
  Rng rng_bias_gm_, rng_scale_gm_, rng_white_;
  Vec3 bias0_ = Vec3::Zero(), scale0_ = Vec3::Zero();
  Vec3 bias_gm_ = Vec3::Zero(), scale_gm_ = Vec3::Zero();
  TriadErrors current_;
};

class ImuErrorModel {
 public:
  ImuErrorModel(const ImuErrorSpec& spec, std::uint64_t seed, std::uint64_t stream);
  // `truth.dt` is the sample interval (the first sample's value is used only
  // for the white noise).
  ImuSample Apply(const ImuSample& truth);
  // Errors at the current sample, in the core's type (bias, scale).
  ImuErrors current() const;
  const TriadErrorModel& gyro() const { return gyro_; }
  const TriadErrorModel& accel() const { return accel_; }

 private:
  TriadErrorModel gyro_, accel_;
  bool first_ = true;
};

struct OdometerSpec {
  double rate = 20.0;        // [Hz], 10 to 50
  double noise_std = 0.0;    // [m/s]
  double scale = 0.0;        // [-]
};

class OdometerErrorModel {
 public:
  OdometerErrorModel(const OdometerSpec& spec, std::uint64_t seed, std::uint64_t stream);
  double Apply(double true_speed);

 private:
  OdometerSpec spec_;
  Rng rng_;
};

}  // namespace wheelins::simulator
