// IMU record validation; the rules are stated in wheelins/core/imu_checks.h.
#include "wheelins/core/imu_checks.h"

#include <glog/logging.h>

#include <algorithm>
#include <cmath>
#include <sstream>

#include "wheelins/core/error.h"

namespace wheelins {

namespace {

// Gaps logged one by one; beyond, one summary line.
constexpr std::size_t kMaxGapWarnings = 10;

std::string Num(double v) {
  std::ostringstream os;
  os.precision(17);
  os << v;
  return os.str();
}

}  // namespace

std::string InvalidImuValue(const ImuSample& s, const ImuLimits& limits) {
  static const char* kGyroNames[] = {"gyro x", "gyro y", "gyro z"};
  static const char* kAccelNames[] = {"accel x", "accel y", "accel z"};
  if (!std::isfinite(s.t)) return "non-finite value: t = " + Num(s.t);
  for (int i = 0; i < 3; ++i) {
    if (!std::isfinite(s.gyro[i])) {
      return "non-finite value: " + std::string(kGyroNames[i]) + " = " + Num(s.gyro[i]);
    }
  }
  for (int i = 0; i < 3; ++i) {
    if (!std::isfinite(s.accel[i])) {
      return "non-finite value: " + std::string(kAccelNames[i]) + " = " + Num(s.accel[i]);
    }
  }
  for (int i = 0; i < 3; ++i) {
    if (std::abs(s.gyro[i]) > limits.gyro) {
      return "impossible value: " + std::string(kGyroNames[i]) + " = " + Num(s.gyro[i]) +
             " (beyond any gyro: |rate| > " + Num(limits.gyro) + ")";
    }
  }
  for (int i = 0; i < 3; ++i) {
    if (std::abs(s.accel[i]) > limits.accel) {
      return "impossible value: " + std::string(kAccelNames[i]) + " = " + Num(s.accel[i]) +
             " (beyond any accelerometer: |specific force| > " + Num(limits.accel) + ")";
    }
  }
  return "";
}

bool ImuData::AfterGap(std::size_t i) const {
  auto it = std::lower_bound(gaps.begin(), gaps.end(), i,
                             [](const ImuGap& g, std::size_t idx) { return g.index < idx; });
  return it != gaps.end() && it->index == i;
}

std::string RecordLocator::operator()(std::size_t i) const {
  const std::size_t n = i < numbers.size() ? numbers[i] : i + 1;
  return kind + " " + std::to_string(n);
}

std::size_t CheckFinite(const std::string& file, NonFinitePolicy policy, ImuSeries* samples,
                        RecordLocator* where, const ImuLimits& limits) {
  RecordLocator local;
  RecordLocator& loc = where ? *where : local;
  // Explicit numbers so that the names survive the removal of records.
  if (loc.numbers.size() < samples->size()) {
    for (std::size_t i = loc.numbers.size(); i < samples->size(); ++i) loc.numbers.push_back(i + 1);
  }
  std::size_t kept = 0;
  std::size_t dropped = 0;
  std::string first_dropped;
  for (std::size_t i = 0; i < samples->size(); ++i) {
    const std::string bad = InvalidImuValue((*samples)[i], limits);
    if (!bad.empty()) {
      if (policy == NonFinitePolicy::kError) {
        throw InputError(file, loc(i),
                         bad + " (set the IMU option non_finite: drop to skip such records)");
      }
      if (dropped == 0) first_dropped = loc(i) + " (" + bad + ")";
      ++dropped;
      continue;
    }
    (*samples)[kept] = (*samples)[i];
    loc.numbers[kept] = loc.numbers[i];
    ++kept;
  }
  if (dropped > 0) {
    samples->resize(kept);
    loc.numbers.resize(kept);
    LOG(WARNING) << file << ": dropped " << dropped
                 << " record(s) with NaN, Inf or impossible values (non_finite: drop); first: "
                 << first_dropped;
  }
  return dropped;
}

InputError TimeOrderError(const std::string& file, const std::string& where, double t,
                          const std::string& where_prev, double t_prev) {
  const char* what = t == t_prev ? "repeats" : "goes backwards";
  return InputError(file, where,
                    std::string("timestamp ") + what + ": t = " + Num(t) + " s after t = " +
                        Num(t_prev) + " s at " + where_prev);
}

void LogGap(const std::string& file, const std::string& where, const ImuGap& gap,
            double max_gap, std::size_t gaps_so_far) {
  if (gaps_so_far > kMaxGapWarnings) return;  // summarised by LogGapTotal
  LOG(WARNING) << file << ": " << where << ": gap of " << gap.length() << " s from t = "
               << Num(gap.t_begin) << " s to t = " << Num(gap.t_end) << " s (longer than max_gap "
               << max_gap << " s): prediction only across it";
}

void LogGapTotal(const std::string& file, std::size_t gaps, double max_gap) {
  if (gaps <= kMaxGapWarnings) return;
  LOG(WARNING) << file << ": " << gaps << " gaps longer than max_gap " << max_gap
               << " s in total (the first " << kMaxGapWarnings << " were listed)";
}

void CheckIncreasingTimes(const std::string& file, const std::vector<double>& times,
                          const RecordLocator& where) {
  for (std::size_t i = 1; i < times.size(); ++i) {
    if (!(times[i] > times[i - 1])) {
      throw TimeOrderError(file, where(i), times[i], where(i - 1), times[i - 1]);
    }
  }
}

ImuData ValidateImu(const std::string& file, ImuSeries samples, const ImuCheckOptions& options,
                    RecordLocator where) {
  ImuData data;
  data.file = file;
  if (where.numbers.empty()) {
    where.numbers.resize(samples.size());
    for (std::size_t i = 0; i < samples.size(); ++i) where.numbers[i] = i + 1;
  }
  data.dropped_non_finite =
      CheckFinite(file, options.non_finite, &samples, &where, options.limits);
  std::vector<double> times(samples.size());
  for (std::size_t i = 0; i < samples.size(); ++i) times[i] = samples[i].t;
  CheckIncreasingTimes(file, times, where);
  for (std::size_t i = 0; i < samples.size(); ++i) {
    samples[i].dt = i == 0 ? options.first_dt : samples[i].t - samples[i - 1].t;
    if (i > 0 && samples[i].dt > options.max_gap) {
      ImuGap gap;
      gap.index = i;
      gap.t_begin = samples[i - 1].t;
      gap.t_end = samples[i].t;
      data.gaps.push_back(gap);
      LogGap(file, where(i), gap, options.max_gap, data.gaps.size());
    }
  }
  LogGapTotal(file, data.gaps.size(), options.max_gap);
  data.samples = std::move(samples);
  return data;
}

void IncrementsToRates(ImuData* data, double nominal_dt) {
  ImuSeries& s = data->samples;
  std::size_t removed = 0;
  std::size_t kept = 0;
  for (std::size_t i = 0; i < s.size(); ++i) {
    ImuSample x = s[i];
    if (!(x.dt > 0.0)) {
      if (nominal_dt > 0.0) {
        x.dt = nominal_dt;
      } else {
        ++removed;
        for (ImuGap& g : data->gaps) {
          if (g.index > kept) --g.index;
        }
        continue;
      }
    }
    x.gyro /= x.dt;
    x.accel /= x.dt;
    s[kept++] = x;
  }
  s.resize(kept);
  if (removed > 0) {
    LOG(INFO) << data->file << ": " << removed
              << " increment sample(s) without a known interval removed (no nominal rate)";
  }
}

}  // namespace wheelins
