// Progress reporter (wheelins/core/progress.h).
#include "wheelins/core/progress.h"

#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <iostream>
#include <stdexcept>

namespace wheelins {
namespace {

// Update() checks the clock every this fraction of the work.
constexpr double kCheckFraction = 1e-3;

double SteadySeconds() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

}  // namespace

ProgressReporter::ProgressReporter(std::string label, double total, Style style, std::ostream* out,
                                   Options options, Clock clock)
    : label_(std::move(label)),
      total_(std::max(0.0, total)),
      style_(style),
      out_(out != nullptr ? out : &std::cerr),
      options_(options),
      clock_(clock ? std::move(clock) : Clock(SteadySeconds)) {
  if (style_ == Style::kAuto) {
    style_ = (out_ == &std::cerr && ::isatty(STDERR_FILENO)) ? Style::kBar : Style::kLines;
  }
  start_ = clock_();
  last_report_ = start_;
  check_step_ = total_ > 0.0 ? total_ * kCheckFraction : 1.0;
  next_check_ = style_ == Style::kOff ? INFINITY : 0.0;
}

ProgressReporter::~ProgressReporter() { Finish(); }

std::string ProgressReporter::FormatDuration(double seconds) {
  char buf[64];
  if (!(seconds >= 0.0) || !std::isfinite(seconds)) return "?";
  if (seconds < 10.0) {
    std::snprintf(buf, sizeof(buf), "%.1f s", seconds);
  } else if (seconds < 60.0) {
    std::snprintf(buf, sizeof(buf), "%.0f s", seconds);
  } else if (seconds < 3600.0) {
    const long s = std::lround(seconds);
    std::snprintf(buf, sizeof(buf), "%ld min %02ld s", s / 60, s % 60);
  } else {
    const long m = std::lround(seconds / 60.0);
    std::snprintf(buf, sizeof(buf), "%ld h %02ld min", m / 60, m % 60);
  }
  return buf;
}

ProgressReporter::Style ProgressReporter::ParseStyle(const std::string& word) {
  if (word == "auto") return Style::kAuto;
  if (word == "bar") return Style::kBar;
  if (word == "lines") return Style::kLines;
  if (word == "off") return Style::kOff;
  throw std::invalid_argument("progress style '" + word + "': expected auto, bar, lines or off");
}

std::string ProgressReporter::Line(double done, double elapsed) const {
  const double fraction = total_ > 0.0 ? done / total_ : 0.0;
  const std::string eta = (done > 0.0 && total_ > 0.0)
                              ? FormatDuration(elapsed * (total_ - done) / done)
                              : std::string("?");
  char pct[16];
  std::snprintf(pct, sizeof(pct), "%3.0f %%", 100.0 * fraction);
  if (style_ == Style::kBar) {
    const int width = std::max(1, options_.bar_width);
    const int filled = std::min(width, static_cast<int>(std::floor(fraction * width)));
    std::string s = label_ + " [" + std::string(filled, '#') + std::string(width - filled, '.') + "] " +
                    pct + "  elapsed " + FormatDuration(elapsed);
    if (total_ > 0.0) s += "  ETA " + eta;
    return s;
  }
  char counts[64];
  if (total_ <= 0.0) {
    std::snprintf(counts, sizeof(counts), "%.0f done", done);
    return label_ + ": " + counts + ", elapsed " + FormatDuration(elapsed);
  }
  std::snprintf(counts, sizeof(counts), "%.0f of %.0f", done, total_);
  return label_ + ": " + pct + " (" + counts + "), elapsed " + FormatDuration(elapsed) + ", ETA " +
         eta;
}

void ProgressReporter::Report(double done) {
  if (finished_ || style_ == Style::kOff) return;
  done = std::max(0.0, done);
  if (total_ > 0.0) done = std::min(done, total_);
  done_ = done;
  next_check_ = done + check_step_;
  const double now = clock_();
  const double elapsed = now - start_;
  if (style_ == Style::kBar) {
    if (drawn_ && now - last_report_ < options_.bar_interval) return;
    std::string line = Line(done, elapsed);
    line.resize(std::max<std::size_t>(line.size(), 79), ' ');  // clears a longer previous line
    *out_ << '\r' << line << std::flush;
    drawn_ = true;
    last_report_ = now;
    return;
  }
  if (total_ > 0.0 && done >= total_) return;  // Finish() writes the last line
  const double step = std::max(options_.line_percent, 1e-6) / 100.0;
  const double fraction = total_ > 0.0 ? done / total_ : 0.0;
  const bool next_step = total_ > 0.0 && std::floor(fraction / step + 1e-9) >
                                             std::floor(last_line_fraction_ / step + 1e-9);
  if (next_step || now - last_report_ >= options_.line_seconds) {
    *out_ << Line(done, elapsed) << '\n' << std::flush;
    last_report_ = now;
    last_line_fraction_ = fraction;
  }
}

void ProgressReporter::Finish() {
  if (finished_) return;
  finished_ = true;
  if (style_ == Style::kOff) return;
  done_ = std::max(0.0, latest_);
  if (total_ > 0.0) done_ = std::min(done_, total_);
  const double elapsed = clock_() - start_;
  if (style_ == Style::kBar) {
    *out_ << '\r' << Line(done_, elapsed) << '\n' << std::flush;
    return;
  }
  char counts[64];
  std::snprintf(counts, sizeof(counts), "%.0f", done_);
  *out_ << label_ << ": done, " << counts << " in " << FormatDuration(elapsed) << '\n' << std::flush;
}

}  // namespace wheelins
