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

}  // namespace frontend
}  // namespace wheelins
