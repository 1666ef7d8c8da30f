// IMU and odometer readers and writers (wheelins/core/io.h,
// docs/formats.md).
#include <glog/logging.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <limits>
#include <sstream>

#include "io_util.h"
#include "wheelins/core/error.h"
#include "wheelins/core/imu_stream.h"
#include "wheelins/core/io.h"

namespace wheelins {

using io_internal::AppendG17;
using io_internal::OpenForWrite;
using io_internal::ReadFloat64Records;
using io_internal::ReadTextTable;
using io_internal::WriteAndClose;

namespace {
// Field order of an IMU record (binary and text): t, gyro xyz, accel xyz.
constexpr std::size_t kImuTime = 0;
constexpr std::size_t kImuGyro = 1;
constexpr std::size_t kImuAccel = 4;
constexpr std::size_t kOdoFields = 2;  // t, speed
constexpr std::size_t kOdoTime = 0;
constexpr std::size_t kOdoSpeed = 1;
// A measured interval that differs from the nominal 1/rate by more than this
// fraction is reported (warning).
constexpr double kRateMismatch = 0.1;

std::string Extension(const std::string& path) {
  std::string ext = std::filesystem::path(path).extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return std::tolower(c); });
  return ext;
}

ImuSample SampleFromFields(const double* v) {
  ImuSample s;
  s.t = v[kImuTime];
  s.gyro = Vec3(v[kImuGyro], v[kImuGyro + 1], v[kImuGyro + 2]);
  s.accel = Vec3(v[kImuAccel], v[kImuAccel + 1], v[kImuAccel + 2]);
  return s;
}

void FieldsFromSample(const ImuSample& s, double* v) {
  v[kImuTime] = s.t;
  for (int i = 0; i < 3; ++i) {
    v[kImuGyro + i] = s.gyro[i];
    v[kImuAccel + i] = s.accel[i];
  }
}
}  // namespace

ImuFileFormat ParseImuFileFormat(const std::string& word, const std::string& file) {
  if (word == "auto") return ImuFileFormat::kAuto;
  if (word == "wheelins_bin") return ImuFileFormat::kWheelInsBinary;
  if (word == "text") return ImuFileFormat::kText;
  throw InputError(file, "key imu.format",
                   "expected one of {auto, wheelins_bin, text}, got '" + word + "'");
}

ImuFileFormat ResolveImuFileFormat(ImuFileFormat format, const std::string& path) {
  if (format != ImuFileFormat::kAuto) return format;
  return Extension(path) == ".bin" ? ImuFileFormat::kWheelInsBinary : ImuFileFormat::kText;
}

ImuSeries ReadWheelInsImuBinaryRaw(const std::string& path, RecordLocator* where) {
  ImuSeries out;
  if (where) {
    where->kind = "record";
    where->numbers.clear();
  }
  ReadFloat64Records(path, kWheelInsImuFields, [&](std::size_t record, const double* v) {
    out.push_back(SampleFromFields(v));
    if (where) where->numbers.push_back(record);
  });
  return out;
}

ImuSeries ReadImuTextRaw(const std::string& path, RecordLocator* where) {
  ImuSeries out;
  if (where) {
    where->kind = "line";
    where->numbers.clear();
  }
  ReadTextTable(path, {kWheelInsImuFields}, /*allow_header=*/true,
                [&](std::size_t line, const double* v, std::size_t) {
                  out.push_back(SampleFromFields(v));
                  if (where) where->numbers.push_back(line);
                });
  return out;
}

// ---------------------------------------------------------------------------
// ImuStream (imu_stream.h) and ReadImu on top of it
// ---------------------------------------------------------------------------
struct ImuStream::Raw {
  std::unique_ptr<io_internal::Float64RecordReader> binary;
  std::unique_ptr<io_internal::TextTableReader> text;
};

ImuStream::ImuStream(const ImuSource& source) : source_(source), raw_(std::make_unique<Raw>()) {
  const std::string& path = source_.path;
  if (path.empty()) throw InputError(source_.config_file, "key imu.path", "no IMU file given");
  const ImuFileFormat format =
      ResolveImuFileFormat(ParseImuFileFormat(source_.format, source_.config_file), path);
  if (format == ImuFileFormat::kWheelInsBinary) {
    kind_ = "record";
    raw_->binary = std::make_unique<io_internal::Float64RecordReader>(path, kWheelInsImuFields);
  } else {
    kind_ = "line";
    raw_->text = std::make_unique<io_internal::TextTableReader>(
        path, std::vector<std::size_t>{kWheelInsImuFields}, /*allow_header=*/true);
  }
  // Increments: the limits of a rate over one nominal interval, with room
  // for timing jitter; without a nominal rate they are not checked.
  constexpr double kIncrementIntervalSlack = 2.0;
  constexpr double kUnchecked = std::numeric_limits<double>::infinity();
  if (source_.increments) {
    const double interval = source_.rate > 0.0 ? kIncrementIntervalSlack / source_.rate : kUnchecked;
    limits_.gyro *= interval;
    limits_.accel *= interval;
  }
}

ImuStream::~ImuStream() = default;

std::string ImuStream::Where(std::size_t number) const {
  return kind_ + " " + std::to_string(number);
}

bool ImuStream::NextRaw(ImuSample* s, std::size_t* number) {
  const double* v = nullptr;
  std::size_t count = 0;
  const bool ok = raw_->binary ? raw_->binary->Next(number, &v)
                               : raw_->text->Next(number, &v, &count);
  if (ok) *s = SampleFromFields(v);
  return ok;
}

bool ImuStream::Next(ImuSample* out, bool* after_gap) {
  if (finished_) return false;
  const bool drop = source_.drop_non_finite;
  const double nominal_dt = source_.rate > 0.0 ? 1.0 / source_.rate : 0.0;
  ImuSample s;
  std::size_t number = 0;
  while (NextRaw(&s, &number)) {
    const std::string bad = InvalidImuValue(s, limits_);
    if (!bad.empty()) {
      if (!drop) {
        throw InputError(source_.path, Where(number),
                         bad + " (set the IMU option non_finite: drop to skip such records)");
      }
      if (dropped_ == 0) first_dropped_ = Where(number) + " (" + bad + ")";
      ++dropped_;
      continue;
    }
    s.t += source_.time_offset;
    if (have_prev_ && !(s.t > prev_t_)) {
      throw TimeOrderError(source_.path, Where(number), s.t, Where(prev_number_), prev_t_);
    }
    if (!have_span_) first_t_ = s.t;
    have_span_ = true;
    last_t_ = s.t;
    const bool had_prev = have_prev_;
    const double before_t = prev_t_;
    have_prev_ = true;
    prev_t_ = s.t;
    prev_number_ = number;
    if (s.t < source_.start_time) continue;
    if (source_.end_time >= 0.0 && s.t > source_.end_time) continue;  // checked to the end

    bool gap = false;
    const double selected_before_t = prev_selected_t_;
    if (!have_selected_) {
      // The first kept sample's interval is known if a record precedes it
      // (and is not itself a gap).
      s.dt = had_prev && s.t - before_t <= source_.max_gap ? s.t - before_t : 0.0;
    } else {
      s.dt = s.t - prev_selected_t_;
      gap = s.dt > source_.max_gap;
    }
    have_selected_ = true;
    prev_selected_t_ = s.t;
    if (source_.increments) {
      if (!(s.dt > 0.0)) {
        if (!(nominal_dt > 0.0)) {
          ++removed_increments_;  // no interval: cannot be a rate
          continue;
        }
        s.dt = nominal_dt;
      }
      s.gyro /= s.dt;
      s.accel /= s.dt;
    }
    if (gap) {
      ImuGap g;
      g.index = yielded_;
      g.t_begin = selected_before_t;
      g.t_end = s.t;
      gaps_.push_back(g);
      LogGap(source_.path, Where(number), g, source_.max_gap, gaps_.size());
    }
    if (yielded_ > 0 && rate_dts_.size() < kRateCheckIntervals) {
      rate_dts_.push_back(s.dt);
      if (rate_dts_.size() == kRateCheckIntervals) CheckRate(false);
    }
    ++yielded_;
    *out = s;
    if (after_gap) *after_gap = gap;
    return true;
  }
  Finish();
  return false;
}

void ImuStream::CheckRate(bool final) {
  if (rate_checked_) return;
  rate_checked_ = true;
  const double nominal_dt = source_.rate > 0.0 ? 1.0 / source_.rate : 0.0;
  // As ReadImu did: more than 2 samples, median interval against 1 / rate.
  if (!(nominal_dt > 0.0) || (final && yielded_ <= 2) || rate_dts_.empty()) return;
  std::vector<double> dts = rate_dts_;
  std::nth_element(dts.begin(), dts.begin() + dts.size() / 2, dts.end());
  const double median = dts[dts.size() / 2];
  if (std::abs(median - nominal_dt) > kRateMismatch * nominal_dt) {
    LOG(WARNING) << source_.path << ": median sample interval " << median
                 << " s does not match the configured rate " << source_.rate << " Hz ("
                 << nominal_dt << " s)";
  }
  rate_dts_.clear();
  rate_dts_.shrink_to_fit();
}

void ImuStream::Finish() {
  finished_ = true;
  if (yielded_ == 0) {
    const std::string span = !have_span_ ? std::string("no samples")
                                         : "samples from t = " + std::to_string(first_t_) +
                                               " to " + std::to_string(last_t_) + " s";
    throw InputError(source_.path, "",
                     "no IMU samples between start_time " + std::to_string(source_.start_time) +
                         " and end_time " + std::to_string(source_.end_time) + " s (file has " +
                         span + ", after time_offset " + std::to_string(source_.time_offset) + ")");
  }
  if (dropped_ > 0) {
    LOG(WARNING) << source_.path << ": dropped " << dropped_
                 << " record(s) with NaN, Inf or impossible values (non_finite: drop); first: "
                 << first_dropped_;
  }
  LogGapTotal(source_.path, gaps_.size(), source_.max_gap);
  if (removed_increments_ > 0) {
    LOG(INFO) << source_.path << ": " << removed_increments_
              << " increment sample(s) without a known interval removed (no nominal rate)";
  }
  CheckRate(true);
  LOG(INFO) << source_.path << ": " << yielded_ << " IMU samples from t = " << first_t_
            << " to " << last_t_ << " s, " << gaps_.size() << " gap(s), " << dropped_
            << " non-finite or impossible record(s) dropped";
}

ImuData ReadImu(const ImuSource& source) {
  ImuStream stream(source);
  ImuData data;
  data.file = source.path;
  ImuSample s;
  while (stream.Next(&s)) data.samples.push_back(s);
  data.gaps = stream.gaps();
  data.dropped_non_finite = stream.dropped();
  return data;
}

void WriteWheelInsImuBinary(const std::string& path, const ImuSeries& samples) {
  std::string bytes;
  bytes.reserve(samples.size() * kWheelInsImuRecordBytes);
  double v[kWheelInsImuFields];
  for (const ImuSample& s : samples) {
    FieldsFromSample(s, v);
    io_internal::EncodeFloat64LE(v, kWheelInsImuFields, &bytes);
  }
  WriteAndClose(OpenForWrite(path, true), path, bytes);
}

void WriteImuText(const std::string& path, const ImuSeries& samples) {
  std::string text = "# t gx gy gz ax ay az  (s, rad/s, m/s^2; rates averaged over (t - dt, t])\n";
  double v[kWheelInsImuFields];
  for (const ImuSample& s : samples) {
    FieldsFromSample(s, v);
    for (std::size_t i = 0; i < kWheelInsImuFields; ++i) {
      if (i > 0) text += ' ';
      AppendG17(&text, v[i]);
    }
    text += '\n';
  }
  WriteAndClose(OpenForWrite(path, false), path, text);
}

// ---------------------------------------------------------------------------
// Odometer
// ---------------------------------------------------------------------------
namespace {
OdoFileFormat ResolveOdo(OdoFileFormat f, const std::string& path) {
  if (f != OdoFileFormat::kAuto) return f;
  return Extension(path) == ".bin" ? OdoFileFormat::kBinary : OdoFileFormat::kText;
}
}  // namespace

OdoSeries ReadOdometer(const std::string& path, OdoFileFormat format) {
  static const char* const kNames[] = {"t", "speed"};
  OdoSeries out;
  RecordLocator where;
  auto add = [&](std::size_t number, const double* v) {
    io_internal::RequireFinite(path, where.kind + " " + std::to_string(number), v, kOdoFields,
                               kNames);
    OdoSample s;
    s.t = v[kOdoTime];
    s.speed = v[kOdoSpeed];
    out.push_back(s);
    where.numbers.push_back(number);
  };
  if (ResolveOdo(format, path) == OdoFileFormat::kBinary) {
    where.kind = "record";
    ReadFloat64Records(path, kOdoFields, add);
  } else {
    where.kind = "line";
    ReadTextTable(path, {kOdoFields}, true,
                  [&](std::size_t line, const double* v, std::size_t) { add(line, v); });
  }
  std::vector<double> times(out.size());
  for (std::size_t i = 0; i < out.size(); ++i) times[i] = out[i].t;
  CheckIncreasingTimes(path, times, where);
  return out;
}

void WriteOdometer(const std::string& path, const OdoSeries& odo, OdoFileFormat format) {
  if (ResolveOdo(format, path) == OdoFileFormat::kBinary) {
    std::string bytes;
    for (const OdoSample& s : odo) {
      const double v[kOdoFields] = {s.t, s.speed};
      io_internal::EncodeFloat64LE(v, kOdoFields, &bytes);
    }
    WriteAndClose(OpenForWrite(path, true), path, bytes);
    return;
  }
  std::string text = "# t speed  (s, m/s forward)\n";
  for (const OdoSample& s : odo) {
    AppendG17(&text, s.t);
    text += ' ';
    AppendG17(&text, s.speed);
    text += '\n';
  }
  WriteAndClose(OpenForWrite(path, false), path, text);
}

}  // namespace wheelins
