// What happened during an estimator run, with its time (issue 21, item 5):
// an IMU gap, a divergence of the EKF (ekf/divergence_monitor.h), a
// re-acquisition (ekf/wheel_reacquisition.h), a restart of the sliding
// window (smoother/sliding_window.h) and a split of a smoother's graph (a gap
// it cannot bridge: two chains). Every estimator of wheelins_run collects
// them (ekf::FilterStats::events, smoother::BatchSmoother::events(),
// smoother::SlidingWindowSmoother::events()); wheelins_run lists them in
// summary.txt and writes them to events.csv in the output folder, and
// scores.json (wheelins_run, wheelins_score) holds their counts by kind and
// their list (docs/formats.md, "Run events").
//
// events.csv: a header line `t_s,kind,detail`, then one row per event in
// time order: t [s] (9 decimals, the data's time), the kind's name
// (RunEventKindName) and a short detail (gap length, reason); the detail is
// the rest of the line (it may hold commas; never a newline).
#pragma once

#include <array>
#include <cstddef>
#include <string>
#include <vector>

namespace wheelins {

enum class RunEventKind { kGap, kDivergence, kReacquisition, kRestart, kSplit };
constexpr std::size_t kRunEventKinds = 5;

// "gap", "divergence", "reacquisition", "restart", "split".
const char* RunEventKindName(RunEventKind kind);

struct RunEvent {
  double t = 0.0;  // [s] time of the sample (node) at which it happened
  RunEventKind kind = RunEventKind::kGap;
  std::string detail;  // e.g. "IMU gap of 1.600 s (10.000 .. 11.600 s)"
};
using RunEvents = std::vector<RunEvent>;

// The name of the events file in an output folder.
constexpr const char* kRunEventsFile = "events.csv";
// The summary and scores.json list at most this many events (the counts
// and events.csv hold all).
constexpr std::size_t kMaxListedRunEvents = 50;

// Counts by kind (index: the kind's value).
std::array<std::size_t, kRunEventKinds> CountRunEvents(const RunEvents& events);
// "none", or e.g. "1 gap, 1 reacquisition".
std::string RunEventCountsText(const RunEvents& events);
// `a` and `b` together, stably sorted by time.
RunEvents MergeRunEvents(const RunEvents& a, const RunEvents& b);

// Summary lines (two-space indent, as wheelins_run's summary):
//   events: 2 (1 gap, 1 reacquisition; events.csv)
//   event: t = 21.005000 s, gap: IMU gap of 1.600 s (...)
// at most kMaxListedRunEvents event lines (then "... N more in events.csv").
std::string FormatRunEvents(const RunEvents& events);
// The JSON object of scores.json's "events" key:
//   {"total": 2, "counts": {"gap": 1, "divergence": 0, ...},
//    "list": [{"t_s": 21.005, "kind": "gap", "detail": "..."}, ...],
//    "listed": 2}
std::string RunEventsJson(const RunEvents& events);

// Writes events.csv (checked write: InputError naming the file).
void WriteRunEvents(const std::string& path, const RunEvents& events);
// Reads it back. InputError naming the file and the line: a missing file,
// a wrong header, a row without three fields, a time that is not a finite
// number, an unknown kind.
RunEvents ReadRunEvents(const std::string& path);

}  // namespace wheelins
