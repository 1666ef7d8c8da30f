// The barometer's reader, source and registration (baro_source.h).
#include "baro_source.h"

#include <cmath>
#include <fstream>
#include <memory>
#include <sstream>

#include "baro_height.h"
#include "wheelins/core/error.h"

namespace wheelins {
namespace extension {

std::vector<BaroRecord> ReadBaroFile(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw InputError(path, "", "cannot open the barometer file");
  std::vector<BaroRecord> records;
  std::string line;
  int number = 0;
  while (std::getline(in, line)) {
    ++number;
    if (line.empty() || line[0] == '#') continue;
    std::istringstream fields(line);
    BaroRecord r;
    if (!(fields >> r.t >> r.height) || !std::isfinite(r.t) || !std::isfinite(r.height)) {
      throw InputError(path, "line " + std::to_string(number), "expected \"t height\" (numbers)");
    }
    if (!records.empty() && !(r.t > records.back().t)) {
      throw InputError(path, "line " + std::to_string(number), "time not increasing");
    }
    records.push_back(r);
  }
  return records;
}

namespace {

// [docs:source]
// Polled at every IMU sample: the records in (previous t, t] become
// measurements at t.
class BaroSource final : public frontend::MeasurementSource {
 public:
  BaroSource(std::vector<BaroRecord> records, double sigma, const frontend::MeasurementKind& kind)
      : records_(std::move(records)), sigma_(sigma), kind_(kind) {}

  void Poll(const ImuSample& raw,
            std::vector<std::shared_ptr<const frontend::Measurement>>* out) override {
    for (; next_ < records_.size() && records_[next_].t <= raw.t; ++next_) {
      BaroHeightModel m;
      m.height = records_[next_].height;
      m.sigma = sigma_;
      out->push_back(frontend::MakeMeasurement(kind_, raw.t, m));
    }
  }
  const frontend::MeasurementKind& kind() const override { return kind_; }

 private:
  std::vector<BaroRecord> records_;
  double sigma_;
  const frontend::MeasurementKind& kind_;
  std::size_t next_ = 0;
};
// [docs:source]

}  // namespace

// [docs:registration]
frontend::MeasurementRegistration BaroRegistration() {
  frontend::MeasurementRegistration r;
  r.kind.name = "barometric height";  // messages, factor labels, summary lines
  r.kind.count_key = "baro";
  r.kind.gated = true;                            // the EKF's chi-square gate
  r.kind.inflation = frontend::Inflation::kNever;  // a gate streak does not inflate P
  r.kind.loss = frontend::SmootherLoss::kConfigured;  // smoother.loss applies
  r.section = "baro";
  r.keys = {"path", "std"};
  r.open = [](const ConfigReader& section, const RunConfig& /*run*/,
              const frontend::MeasurementKind& kind) -> std::shared_ptr<frontend::MeasurementSource> {
    const std::string path = section.Path("path");
    const double sigma = section.Number("std", 0.1, 1e-6, 1e3);
    return std::make_unique<BaroSource>(ReadBaroFile(path), sigma, kind);
  };
  return r;
}

const frontend::MeasurementKind& kBaroKind =
    frontend::MeasurementRegistry::Global().Register(BaroRegistration());
// [docs:registration]

const frontend::MeasurementKind& BaroKind() { return kBaroKind; }

}  // namespace extension
}  // namespace wheelins
