// A run's summary and timing texts (summary.h).
#include "wheelins/estimation/summary.h"

namespace wheelins {
namespace estimation {

SummaryWriter::SummaryWriter(const std::string& title) { os_ << title << "\n"; }

SummaryWriter SummaryWriter::Run(const RunConfig& run, const std::string& estimator) {
  SummaryWriter w("wheelins_run summary");
  w.Line("config", run.config_path + (run.original_layout ? " (original Wheel-INS layout)" : ""));
  w.Line("estimator", estimator);
  return w;
}

SummaryWriter SummaryWriter::Timing() {
  return SummaryWriter("wheelins_run timing (wall clock, differs from run to run)");
}

void SummaryWriter::Line(const std::string& key, const std::string& value) {
  os_ << "  " << key << ": " << value << "\n";
}

void SummaryWriter::Span(std::int64_t imu_samples, double first_time, double last_time) {
  Line("imu samples", std::to_string(imu_samples));
  Line("time span [s]", std::to_string(first_time) + " .. " + std::to_string(last_time));
}

void SummaryWriter::Initialisation(const AlignmentResult& alignment) {
  Line("initialisation",
       alignment.attitude_from_config ? "configured attitude" : "static alignment");
}

std::string AxleCouplingText(const factors::AxleCoupling& c, const Mat3& ng, const double* std_rad) {
  static const char* const kAxis = "xyz";
  std::ostringstream os;
  for (int k = 0; k < factors::kNgDim; ++k) {
    const double d = c.across_b[k].dot(ng * c.axle_b);
    os << (k > 0 ? ", " : "") << "N(" << kAxis[c.across_axis[k]] << "," << kAxis[c.axle_axis]
       << ") = " << d * kRadToDeg << " deg";
    if (std_rad != nullptr) os << " (std " << std_rad[k] * kRadToDeg << ")";
  }
  return os.str();
}

}  // namespace estimation
}  // namespace wheelins
