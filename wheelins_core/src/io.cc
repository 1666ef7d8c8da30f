// IMU and odometer readers and writers (wheelins/core/io.h,
// docs/formats.md).
#include <glog/logging.h>

#include <algorithm>
#include <cmath>
#include <filesystem>

#include "io_util.h"
#include "wheelins/core/error.h"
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

ImuData ReadImu(const ImuSource& source) {
  const std::string& path = source.path;
  if (path.empty()) throw InputError(source.config_file, "key imu.path", "no IMU file given");
  const ImuFileFormat format =
      ResolveImuFileFormat(ParseImuFileFormat(source.format, source.config_file), path);
  RecordLocator where;
  ImuSeries raw = format == ImuFileFormat::kWheelInsBinary ? ReadWheelInsImuBinaryRaw(path, &where)
                                                           : ReadImuTextRaw(path, &where);
  const NonFinitePolicy policy =
      source.drop_non_finite ? NonFinitePolicy::kDrop : NonFinitePolicy::kError;
  const std::size_t dropped = CheckFinite(path, policy, &raw, &where);
  for (ImuSample& s : raw) s.t += source.time_offset;
  std::vector<double> times(raw.size());
  for (std::size_t i = 0; i < raw.size(); ++i) times[i] = raw[i].t;
  CheckIncreasingTimes(path, times, where);

  // Selection [start_time, end_time] (end_time < 0: to the end).
  const auto first = std::lower_bound(times.begin(), times.end(), source.start_time);
  const auto last = source.end_time < 0.0
                        ? times.end()
                        : std::upper_bound(times.begin(), times.end(), source.end_time);
  if (first >= last) {
    const std::string span = times.empty() ? std::string("no samples")
                                           : "samples from t = " + std::to_string(times.front()) +
                                                 " to " + std::to_string(times.back()) + " s";
    throw InputError(path, "",
                     "no IMU samples between start_time " + std::to_string(source.start_time) +
                         " and end_time " + std::to_string(source.end_time) + " s (file has " +
                         span + ", after time_offset " + std::to_string(source.time_offset) + ")");
  }
  const std::size_t i0 = static_cast<std::size_t>(first - times.begin());
  const std::size_t i1 = static_cast<std::size_t>(last - times.begin());
  ImuSeries selected(raw.begin() + i0, raw.begin() + i1);
  RecordLocator sel_where;
  sel_where.kind = where.kind;
  sel_where.numbers.assign(where.numbers.begin() + i0, where.numbers.begin() + i1);

  ImuCheckOptions options;
  options.max_gap = source.max_gap;
  options.non_finite = NonFinitePolicy::kError;  // already handled above
  // The first kept sample's interval is known if a record precedes it (and
  // is not itself a gap).
  if (i0 > 0 && times[i0] - times[i0 - 1] <= source.max_gap) {
    options.first_dt = times[i0] - times[i0 - 1];
  }
  ImuData data = ValidateImu(path, std::move(selected), options, std::move(sel_where));
  data.dropped_non_finite = dropped;

  const double nominal_dt = source.rate > 0.0 ? 1.0 / source.rate : 0.0;
  if (source.increments) IncrementsToRates(&data, nominal_dt);

  if (nominal_dt > 0.0 && data.samples.size() > 2) {
    std::vector<double> dts;
    dts.reserve(data.samples.size());
    for (std::size_t i = 1; i < data.samples.size(); ++i) dts.push_back(data.samples[i].dt);
    std::nth_element(dts.begin(), dts.begin() + dts.size() / 2, dts.end());
    const double median = dts[dts.size() / 2];
    if (std::abs(median - nominal_dt) > kRateMismatch * nominal_dt) {
      LOG(WARNING) << path << ": median sample interval " << median << " s does not match the "
                   << "configured rate " << source.rate << " Hz (" << nominal_dt << " s)";
    }
  }
  LOG(INFO) << path << ": " << data.samples.size() << " IMU samples from t = "
            << data.samples.front().t << " to " << data.samples.back().t << " s, "
            << data.gaps.size() << " gap(s), " << data.dropped_non_finite
            << " non-finite record(s) dropped";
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
