// The built-in measurement kinds (measurement.h).
#include "wheelins/frontend/measurement.h"

namespace wheelins {
namespace frontend {

const MeasurementKind& WheelNhcKind() {
  static const MeasurementKind kind{"wheel-speed/NHC", "wheel", true, Inflation::kAllowed,
                                    SmootherLoss::kConfigured};
  return kind;
}

const MeasurementKind& OdoNhcKind() {
  static const MeasurementKind kind{"odometer/NHC", "wheel", true, Inflation::kAllowed,
                                    SmootherLoss::kConfigured};
  return kind;
}

const MeasurementKind& ZuptKind() {
  static const MeasurementKind kind{"ZUPT", "zupt", true, Inflation::kNever,
                                    SmootherLoss::kConfigured};
  return kind;
}

const MeasurementKind& ZihrKind() {
  static const MeasurementKind kind{"ZIHR", "zihr", true, Inflation::kNever,
                                    SmootherLoss::kConfigured};
  return kind;
}

std::string RobustLossName(RobustLoss loss) {
  switch (loss) {
    case RobustLoss::kHuber:
      return "huber";
    case RobustLoss::kCauchy:
      return "cauchy";
    case RobustLoss::kNone:
      break;
  }
  return "none";
}

const std::vector<std::string>& RobustLossNames() {
  static const std::vector<std::string> names{"none", "huber", "cauchy"};
  return names;
}

bool RobustLossFromName(const std::string& name, RobustLoss* loss) {
  for (RobustLoss l : {RobustLoss::kNone, RobustLoss::kHuber, RobustLoss::kCauchy}) {
    if (RobustLossName(l) == name) {
      *loss = l;
      return true;
    }
  }
  return false;
}

}  // namespace frontend
}  // namespace wheelins
