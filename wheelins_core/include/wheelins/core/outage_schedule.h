// GNSS outages of a run: the epochs of an aid inside an outage are not used,
// so an outage protocol needs no second file (docs/config.md, `gnss.outages`).
//
// Config (the value of one key, e.g. gnss.outages), either
//   a schedule, a mapping {length, period, first[, count]} [s]: outage k
//       (k = 0, 1, ...; count of them, default as many as fit) is
//       [t0 + first + k period, t0 + first + k period + length), with t0 the
//       time of the run's first IMU sample; e.g. the KF-GINS protocol,
//       {length: 60, period: 180, first: 60}, repeated with first 120, 180;
//   or a list of [start, end] pairs: absolute times on the IMU's clock [s]
//       (start < end; sorted, overlapping ones merged).
// Intervals are half-open [start, end): an epoch at `end` is used.
//
// The outage file (written by a run, read by the scorer): '#' comment
// lines, then one outage a line, "start end" [s] on the IMU's clock.
#pragma once

#include <string>
#include <vector>

#include "wheelins/core/config.h"

namespace wheelins {

struct TimeInterval {
  double start = 0.0;  // [s]
  double end = 0.0;    // [s], > start
};

struct OutageSchedule {
  bool periodic = false;
  // periodic
  double length = 0.0;  // [s] > 0
  double period = 0.0;  // [s] > length
  double first = 0.0;   // [s] after the run's first IMU sample, >= 0
  int count = -1;       // < 0: as many as fit
  // a list (absolute times)
  std::vector<TimeInterval> list;

  bool empty() const { return !periodic && list.empty(); }
  // The outages as absolute intervals, clipped to [t_begin, t_end) and
  // dropped where nothing is left; t_begin is the run's first IMU sample
  // (the schedule's t0); t_end must be finite (a schedule has no end).
  std::vector<TimeInterval> Resolve(double t_begin, double t_end) const;
};

// Reads `key` of `parent` (absent: no outages). Throws InputError naming the
// file, line and key for a malformed value.
OutageSchedule ReadOutageSchedule(const ConfigReader& parent, const std::string& key);

// The intervals sorted by start, overlapping ones merged.
std::vector<TimeInterval> SortedMerged(std::vector<TimeInterval> intervals);

// True if t is inside one of the (sorted) intervals.
bool InOutage(const std::vector<TimeInterval>& outages, double t);

// The outage file (header comment above).
void WriteOutageFile(const std::string& path, const std::vector<TimeInterval>& outages);
std::vector<TimeInterval> ReadOutageFile(const std::string& path);

}  // namespace wheelins
