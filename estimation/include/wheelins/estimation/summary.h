// The text of a run's summary (summary.txt) and of its wall-clock figures
// (timing.txt), as wheelins_run writes them for every estimator (the EKF,
// apps/wheelins_run.cc; the batch, smoother/batch_outputs.cc; the window,
// smoother/window_run.cc): a title line, then one "  key: value" line per
// figure. The lines every run's summary has are written here once.
#pragma once

#include <cstdint>
#include <sstream>
#include <string>

#include "wheelins/core/config.h"
#include "wheelins/estimation/initialization.h"

namespace wheelins {
namespace estimation {

class SummaryWriter {
 public:
  // The title line, e.g. "wheelins_run timing (wall clock, differs from run to run)".
  explicit SummaryWriter(const std::string& title);
  // A run summary's first lines: "wheelins_run summary", "config" (the
  // path and its layout) and "estimator".
  static SummaryWriter Run(const RunConfig& run, const std::string& estimator);
  // The timing text's title: "wheelins_run timing (wall clock, differs
  // from run to run)".
  static SummaryWriter Timing();

  // "  key: value".
  void Line(const std::string& key, const std::string& value);
  // "imu samples" and "time span [s]".
  void Span(std::int64_t imu_samples, double first_time, double last_time);
  // "initialisation": configured attitude or static alignment.
  void Initialisation(const AlignmentResult& alignment);

  std::string str() const { return os_.str(); }

 private:
  std::ostringstream os_;
};

}  // namespace estimation
}  // namespace wheelins
