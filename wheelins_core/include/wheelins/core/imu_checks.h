// Validation of IMU (and other timed) records, shared by every reader: the
// binary and text IMU readers of io.h and the importers of other datasets.
//
// Rules (docs/formats.md, "Bad input"):
//  - NaN or Inf in any field, or a physically impossible value (a gyro
//    component beyond ImuLimits::gyro, an accelerometer component beyond
//    ImuLimits::accel): InputError naming the file, the record or line, the
//    field and the value (NonFinitePolicy::kError, the default), or, with
//    NonFinitePolicy::kDrop, the record is dropped and the number of dropped
//    records is logged (glog WARNING) and returned.
//  - A timestamp that goes backwards or repeats (t_k <= t_{k-1}): InputError
//    naming both records and both times. Never reordered, never dropped.
//  - An interval t_k - t_{k-1} longer than max_gap: NOT an error. The samples
//    are kept, the gap is returned in ImuData::gaps and logged (glog WARNING
//    naming the file, the time and the length). Sample k (the first after the
//    gap) keeps dt = t_k - t_{k-1}; its rates are NOT an average over that
//    interval, so an estimator must only predict across the gap (no update
//    inside it, Mechanization::Reset() for the coning memory); see
//    ImuData::AfterGap().
//  - dt of each sample: t_k - t_{k-1} (conventions.h, "IMU samples"); for the
//    first sample of the series, `first_dt` (0 unless the caller knows the
//    interval, e.g. the sample before a start-time cut).
#pragma once

#include <cstddef>
#include <string>
#include <vector>

#include "wheelins/core/error.h"
#include "wheelins/core/types.h"

namespace wheelins {

// What to do with a record that holds NaN, Inf or an impossible value.
enum class NonFinitePolicy { kError, kDrop };

// Largest plausible |component| of an IMU sample (docs/formats.md, "Bad
// input"). A value beyond cannot come from a working sensor, only from a
// corrupt record:
//  - gyro 1000 rad/s (57 300 deg/s): about 3x the widest MEMS gyro range
//    (+-20 000 deg/s = 349 rad/s; ordinary ones, e.g. the Xsens DOT,
//    2000 deg/s = 35 rad/s), and 300 m/s on a 0.3 m wheel, while a wheel IMU
//    spins at up to ~40-100 rad/s;
//  - accelerometer 1e4 m/s^2 (1020 g): about 2.5x the widest MEMS range
//    (+-400 g = 3924 m/s^2; the DOT has 16 g), while the centripetal force of
//    a wheel IMU 0.2 m off the hub at 100 rad/s is 2000 m/s^2.
// A sensor saturates at its range, so a real recording never exceeds these.
constexpr double kMaxPlausibleGyro = 1000.0;   // [rad/s]
constexpr double kMaxPlausibleAccel = 1.0e4;   // [m/s^2]
struct ImuLimits {
  double gyro = kMaxPlausibleGyro;    // [rad/s] (or rad per sample for increments)
  double accel = kMaxPlausibleAccel;  // [m/s^2] (or m/s per sample)
};

// A gap: the interval between samples[index - 1] and samples[index] is longer
// than the configured limit.
struct ImuGap {
  std::size_t index = 0;  // first sample after the gap (in ImuData::samples)
  double t_begin = 0.0;   // time of the sample before the gap [s]
  double t_end = 0.0;     // time of the sample after the gap [s]
  double length() const { return t_end - t_begin; }
};

// A validated IMU series and what the validation found.
struct ImuData {
  ImuSeries samples;
  std::vector<ImuGap> gaps;           // in increasing order of index
  std::size_t dropped_non_finite = 0;  // records dropped (NonFinitePolicy::kDrop):
                                       // NaN, Inf or impossible values
  std::string file;                    // where the data came from

  // True if samples[i] is the first sample after a gap (predict only across
  // the interval (t_{i-1}, t_i]).
  bool AfterGap(std::size_t i) const;
};

// How each record is named in messages: "<kind> <number>", e.g. "line 17" or
// "record 5". numbers[i] is the number of record i; empty = i + 1.
struct RecordLocator {
  std::string kind = "record";
  std::vector<std::size_t> numbers;
  std::string operator()(std::size_t i) const;
};

struct ImuCheckOptions {
  double max_gap = 0.1;  // [s] an interval longer than this is a gap
  NonFinitePolicy non_finite = NonFinitePolicy::kError;
  ImuLimits limits;      // impossible values, handled as non_finite says
  double first_dt = 0.0;  // dt of the first sample [s]
};

// What is wrong with the first bad field of one record ("non-finite value:
// gyro y = nan", "impossible value: accel x = 1e+50 (...)"), or empty when
// it is valid.
std::string InvalidImuValue(const ImuSample& sample, const ImuLimits& limits = ImuLimits());

// Removes (kDrop) or rejects (kError) the records of `samples` that hold a
// non-finite value or a value beyond `limits`, keeping `where` in step with
// the removed records. Returns the number dropped. Throws InputError naming
// file, record, field and value.
std::size_t CheckFinite(const std::string& file, NonFinitePolicy policy,
                        ImuSeries* samples, RecordLocator* where,
                        const ImuLimits& limits = ImuLimits());

// The InputError of a timestamp t at `where` that does not increase
// strictly after t_prev at `where_prev` (names both records and times).
InputError TimeOrderError(const std::string& file, const std::string& where, double t,
                          const std::string& where_prev, double t_prev);

// Logs (glog WARNING) the gap that ends at record `where`, unless
// `gaps_so_far` (this one included) exceeds the per-file limit of listed
// gaps; LogGapTotal logs the total when it does.
void LogGap(const std::string& file, const std::string& where, const ImuGap& gap,
            double max_gap, std::size_t gaps_so_far);
void LogGapTotal(const std::string& file, std::size_t gaps, double max_gap);

// Throws InputError if a timestamp does not increase strictly (names both
// records and times). `times[i]` belongs to record where(i).
void CheckIncreasingTimes(const std::string& file, const std::vector<double>& times,
                          const RecordLocator& where);

// Full check of an IMU series in file order: non-finite records, strictly
// increasing times, dt filled in, gaps detected and logged. `where` names
// the records (default: "record i+1").
ImuData ValidateImu(const std::string& file, ImuSeries samples,
                    const ImuCheckOptions& options, RecordLocator where = {});

// Converts increments (angle [rad], velocity [m/s] over (t - dt, t]) to
// rates in place: rate = increment / dt. A sample with dt <= 0 (the first
// one, unless its interval is known) is divided by nominal_dt when
// nominal_dt > 0 (its dt set to nominal_dt); otherwise it has no interval: it
// is removed and the gaps' indices are shifted (logged at INFO).
void IncrementsToRates(ImuData* data, double nominal_dt);

}  // namespace wheelins
