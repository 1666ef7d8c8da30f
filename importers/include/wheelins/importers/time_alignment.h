// Time alignment of a sensor recording against a reference by
// cross-correlation of two scalar signals that should agree up to a scale
// (e.g. the wheel speed from the gyro and the reference speed; docs/wid.md).
//
// Offset convention (the WID README's): with each file's own clock,
//     t_ref = t_sensor - L,
// so a sensor sample at t_sensor describes the reference instant t_sensor - L.
// A run that reads the sensor file applies ImuSource::time_offset = -L
// (added to every sensor timestamp on load) to be in the reference clock.
//
// Method: both signals are resampled by linear interpolation onto one grid of
// step h (grid_step) in their own clocks (only inside their time ranges); the
// sensor signal is smoothed by a centred moving average of `smoothing`
// seconds (the reference speed is itself a difference over a few update
// periods). For each integer lag m in [-max_lag/h, max_lag/h] the normalised
// (Pearson) correlation
//     rho(m) = corr_k( s(k h), r(k h - m h) )
// is taken over the overlapping grid points (lags whose overlap is below
// min_overlap_fraction of the shorter signal are not considered). The peak
// m* is refined by fitting a parabola through rho(m*-1), rho(m*), rho(m*+1):
//     L = h (m* + (rho(m*-1) - rho(m*+1)) / (2 (rho(m*-1) - 2 rho(m*) + rho(m*+1)))).
// Confidence: the peak correlation (1 = perfect), and the offsets fitted on
// the first and the second half of the overlap separately (searched within
// +-half_search of L): their difference shows clock drift or a poor fit.
#pragma once

#include <vector>

#include "wheelins/core/types.h"

namespace wheelins {
namespace importers {

// A scalar signal sampled at increasing times (any spacing).
struct ScalarSeries {
  std::vector<double> t;      // [s]
  std::vector<double> value;
};

struct AlignmentOptions {
  double grid_step = 0.01;            // h [s]
  double max_lag = 30.0;              // [s] search range of |L|
  double smoothing = 0.2;             // [s] moving average of the sensor signal
  double min_overlap_fraction = 0.5;  // of the shorter signal
  double half_search = 2.0;           // [s] search range of the half fits about L
  // A peak correlation below this means the two signals do not describe the
  // same motion (corrupt rows, a wrong file): the importer refuses the
  // offset (ImportWidImu throws InputError). Every real WID file peaks at
  // 0.84 (CAR) to 0.9998 (hubs), docs/wid.md; corrupt ones at ~0.1.
  double min_peak_correlation = 0.5;
};

struct AlignmentResult {
  double offset = 0.0;            // L [s], t_ref = t_sensor - L
  double peak_correlation = 0.0;  // rho at the peak
  double offset_first_half = 0.0;
  double offset_second_half = 0.0;
  double peak_first_half = 0.0;
  double peak_second_half = 0.0;
  double overlap = 0.0;           // [s] overlap at the peak
  double HalfDifference() const { return offset_second_half - offset_first_half; }
};

// Estimates L (see the header comment). Throws std::invalid_argument if a
// signal is too short to correlate or the options are not positive.
AlignmentResult EstimateTimeOffset(const ScalarSeries& sensor, const ScalarSeries& reference,
                                   const AlignmentOptions& options = {});

// Wheel speed magnitude from the gyro: |axle_b . omega^b| * radius [m/s]
// (conventions.h, "Wheel speed from the gyro"; the sign is dropped so that
// the axle direction need not be known to align).
ScalarSeries WheelSpeedMagnitude(const ImuSeries& imu, const Vec3& axle_b, double radius);

// Horizontal speed |v_n(north, east)| of the reference records [m/s].
ScalarSeries ReferenceHorizontalSpeed(const TruthSeries& reference);

// Magnitude of the angular rate |omega^b| of an IMU [rad/s] (for aligning a
// body IMU with another gyro, whatever the axes of either).
ScalarSeries AngularRateMagnitude(const ImuSeries& imu);

}  // namespace importers
}  // namespace wheelins
