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

// Name and value of the first non-finite field of a sample, or empty.
std::string FirstNonFinite(const ImuSample& s) {
  static const char* kGyroNames[] = {"gyro x", "gyro y", "gyro z"};
  static const char* kAccelNames[] = {"accel x", "accel y", "accel z"};
  if (!std::isfinite(s.t)) return "t = " + Num(s.t);
  for (int i = 0; i < 3; ++i) {
    if (!std::isfinite(s.gyro[i])) return std::string(kGyroNames[i]) + " = " + Num(s.gyro[i]);
  }
  for (int i = 0; i < 3; ++i) {
    if (!std::isfinite(s.accel[i])) return std::string(kAccelNames[i]) + " = " + Num(s.accel[i]);
  }
  return "";
}

}  // namespace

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
                        RecordLocator* where) {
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
    const std::string bad = FirstNonFinite((*samples)[i]);
    if (!bad.empty()) {
      if (policy == NonFinitePolicy::kError) {
        throw InputError(file, loc(i),
                         "non-finite value: " + bad +
                             " (set the IMU option non_finite: drop to skip such records)");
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
                 << " record(s) with NaN or Inf (non_finite: drop); first: " << first_dropped;
  }
  return dropped;
}

void CheckIncreasingTimes(const std::string& file, const std::vector<double>& times,
                          const RecordLocator& where) {
  for (std::size_t i = 1; i < times.size(); ++i) {
    if (!(times[i] > times[i - 1])) {
      const char* what = times[i] == times[i - 1] ? "repeats" : "goes backwards";
      throw InputError(file, where(i),
                       std::string("timestamp ") + what + ": t = " + Num(times[i]) + " s after t = " +
                           Num(times[i - 1]) + " s at " + where(i - 1));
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
  data.dropped_non_finite = CheckFinite(file, options.non_finite, &samples, &where);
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
      if (data.gaps.size() > kMaxGapWarnings) continue;  // summarised below
      LOG(WARNING) << file << ": " << where(i) << ": gap of " << gap.length() << " s from t = "
                   << Num(gap.t_begin) << " s to t = " << Num(gap.t_end)
                   << " s (longer than max_gap " << options.max_gap
                   << " s): prediction only across it";
    }
  }
  if (data.gaps.size() > kMaxGapWarnings) {
    LOG(WARNING) << file << ": " << data.gaps.size() << " gaps longer than max_gap "
                 << options.max_gap << " s in total (the first " << kMaxGapWarnings
                 << " were listed)";
  }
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
