// Streaming reader of the project's truth file (layout: wheelins/core/io.h
// "Truth", docs/formats.md): the records one at a time, with the checks of
// ReadTruth, and memory independent of the file's length. ReadTruth itself
// collects this stream. Frames and units: wheelins/core/conventions.h
// (positions in local NED [m], angles converted to rad).
//
// Per line, in file order: every column but the IMU ones (rpy_imu, p_imu_n,
// which may be NaN, "not available") must be finite, else an InputError
// naming the line and the column; a time that does not increase strictly is
// an InputError naming both lines. The first line must be the magic line
// "# wheelins-truth v1" (InputError naming line 1).
#pragma once

#include <cstddef>
#include <memory>
#include <string>

#include "wheelins/core/types.h"

namespace wheelins {

class TruthStream {
 public:
  // Opens the file; InputError when it cannot be opened, is a folder, or
  // does not start with the magic line.
  explicit TruthStream(const std::string& path);
  ~TruthStream();
  TruthStream(const TruthStream&) = delete;
  TruthStream& operator=(const TruthStream&) = delete;

  // The next record; false at the end of the file.
  bool Next(TruthRecord* record);

  const std::string& path() const { return path_; }
  std::size_t records() const { return records_; }  // returned so far
  std::size_t line() const { return line_; }        // file line of the last record

 private:
  struct Table;
  std::string path_;
  std::unique_ptr<Table> table_;
  std::size_t records_ = 0;
  std::size_t line_ = 0;
  double prev_t_ = 0.0;
};

}  // namespace wheelins
