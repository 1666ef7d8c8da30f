// Progress of a long single run (an estimator over a route, a batch solve, a
// calibration): a bar with the elapsed time and an ETA on a terminal, plain
// lines otherwise (a log file, a cluster job's output).
// No frames or units beyond seconds; the project's conventions are in
// wheelins/core/conventions.h.
//
//   ProgressReporter progress("ekf", imu.samples.size());   // style from isatty(stderr)
//   for (std::size_t i = 0; i < n; ++i) { ...; progress.Update(i + 1); }
//   progress.Finish();
//
// Bar (Style::kBar), redrawn in place with '\r' at most every
// Options::bar_interval seconds:
//   ekf [##########..........]  50 %  elapsed 2 s  ETA 2 s
// Lines (Style::kLines), one each time another Options::line_percent of the
// work is done or Options::line_seconds have passed since the last line:
//   ekf: 50 % (98355 of 196710), elapsed 2 s, ETA 2 s
// Finish() ends the bar with a newline, or writes "ekf: done, 196710 in 4.1 s".
// ETA = elapsed * (total - done) / done (constant rate). Update() is cheap
// between reports (one comparison), so it can be called per IMU sample.
#pragma once

#include <cstddef>
#include <functional>
#include <ostream>
#include <string>

namespace wheelins {

struct ProgressOptions {
  double line_percent = 10.0;  // lines: a line every this much of the work [%]
  double line_seconds = 30.0;  // lines: and at least every this many seconds [s]
  double bar_interval = 0.2;   // bar: redraw at most this often [s]
  int bar_width = 30;          // bar: characters of the bar
};

class ProgressReporter {
 public:
  enum class Style { kAuto, kBar, kLines, kOff };
  using Options = ProgressOptions;
  using Clock = std::function<double()>;  // seconds, monotonic

  // `total` > 0 units of work (0: only elapsed time is shown). kAuto is kBar
  // when `out` is std::cerr and stderr is a terminal, else kLines. `clock`
  // defaults to std::chrono::steady_clock (tests pass their own).
  ProgressReporter(std::string label, double total, Style style = Style::kAuto,
                   std::ostream* out = nullptr, Options options = Options(), Clock clock = nullptr);
  ProgressReporter(std::string label, double total, Style style, std::ostream* out, Clock clock)
      : ProgressReporter(std::move(label), total, style, out, Options(), std::move(clock)) {}
  ~ProgressReporter();
  ProgressReporter(const ProgressReporter&) = delete;
  ProgressReporter& operator=(const ProgressReporter&) = delete;

  // `done` units of `total` are done (clamped to [0, total]).
  void Update(double done) {
    latest_ = done;
    if (done >= next_check_) Report(done);
  }
  // Ends the report (idempotent; also called by the destructor).
  void Finish();

  Style style() const { return style_; }

  // "0.4 s", "42 s", "3 min 05 s", "2 h 07 min".
  static std::string FormatDuration(double seconds);
  // Parses "auto", "bar", "lines", "off" (command-line flags); throws
  // std::invalid_argument naming the word otherwise.
  static Style ParseStyle(const std::string& word);

 private:
  void Report(double done);
  std::string Line(double done, double elapsed) const;

  std::string label_;
  double total_;
  Style style_;
  std::ostream* out_;
  Options options_;
  Clock clock_;
  double start_ = 0.0;
  double next_check_ = 0.0;  // Update() reports from here on
  double check_step_ = 0.0;  // work between two checks of the clock
  double last_report_ = 0.0;
  double last_line_fraction_ = 0.0;
  double done_ = 0.0;    // at the last report
  double latest_ = 0.0;  // of the last Update()
  bool drawn_ = false;
  bool finished_ = false;
};

}  // namespace wheelins
