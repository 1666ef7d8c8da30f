// Streaming IMU reader: the samples of an ImuSource one at a time, validated
// and selected by the rules of ReadImu (wheelins/core/io.h, docs/formats.md
// "What ReadImu does"), with memory independent of the file's length. ReadImu
// itself collects this stream. Frames, signs and units:
// wheelins/core/conventions.h (samples are rates averaged over (t - dt, t]).
//
// Per record, in file order: NaN/Inf or impossible values (ImuLimits,
// imu_checks.h) are an InputError naming the record, or dropped and counted
// (ImuSource::drop_non_finite); time_offset is added; a timestamp that does
// not increase strictly is an InputError naming both records; records
// outside [start_time, end_time] are skipped (the rest of the file is still
// checked); dt is set (the first selected sample gets its interval to the
// record before it unless that is a gap, else 0); a gap (dt > max_gap) is
// flagged and logged; increments are converted to rates. At the end of the
// file, an empty selection is an InputError naming both bounds and the
// file's span, and a summary is logged (INFO), as ReadImu does. The rate
// check (median interval against ImuSource::rate) uses the first
// kRateCheckIntervals intervals.
#pragma once

#include <cstddef>
#include <memory>
#include <string>
#include <vector>

#include "wheelins/core/config.h"
#include "wheelins/core/imu_checks.h"
#include "wheelins/core/types.h"

namespace wheelins {

class ImuStream {
 public:
  // Opens the file (format from ImuSource::format or the extension).
  // InputError when it cannot be opened, is a folder, or (binary) ends in a
  // truncated record.
  explicit ImuStream(const ImuSource& source);
  ~ImuStream();
  ImuStream(const ImuStream&) = delete;
  ImuStream& operator=(const ImuStream&) = delete;

  // The next selected sample; `after_gap` (optional) tells whether it is the
  // first after a gap (predict only across its interval). False at the end.
  bool Next(ImuSample* sample, bool* after_gap = nullptr);

  const std::string& path() const { return source_.path; }
  std::size_t samples() const { return yielded_; }      // returned so far
  std::size_t dropped() const { return dropped_; }      // non-finite / impossible records
  const std::vector<ImuGap>& gaps() const { return gaps_; }  // index = sample number

  static constexpr std::size_t kRateCheckIntervals = 10000;

 private:
  struct Raw;
  bool NextRaw(ImuSample* s, std::size_t* number);
  std::string Where(std::size_t number) const;
  void Finish();
  void CheckRate(bool final);

  ImuSource source_;
  std::unique_ptr<Raw> raw_;
  std::string kind_;  // "record" or "line"
  ImuLimits limits_;
  std::size_t dropped_ = 0;
  std::string first_dropped_;
  bool have_prev_ = false;   // a valid record before (any, selected or not)
  double prev_t_ = 0.0;
  std::size_t prev_number_ = 0;
  bool have_span_ = false;
  double first_t_ = 0.0, last_t_ = 0.0;
  bool have_selected_ = false;  // a selected record was seen (even if removed)
  double prev_selected_t_ = 0.0;
  std::size_t yielded_ = 0;
  std::size_t removed_increments_ = 0;
  std::vector<ImuGap> gaps_;
  std::vector<double> rate_dts_;
  bool rate_checked_ = false;
  bool finished_ = false;
};

}  // namespace wheelins
