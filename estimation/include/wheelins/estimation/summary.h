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
#include "wheelins/factors/error_state.h"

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

// The spin-axis column of a gyro non-orthogonality N (factors/error_state.h,
// AxleCoupling: d_k = u_k^T N a, the element N(i, j) itself for an axle
// along IMU axis j), e.g. "N(y,x) = -0.1493 deg (std 0.0051), N(z,x) = ...";
// std_rad: the two stds [rad], or nullptr (then none is printed).
std::string AxleCouplingText(const factors::AxleCoupling& c, const Mat3& ng,
                             const double* std_rad = nullptr);

}  // namespace estimation
}  // namespace wheelins
