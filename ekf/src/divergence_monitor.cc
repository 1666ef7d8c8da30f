// Divergence monitor; the criteria are in divergence_monitor.h.
#include "wheelins/ekf/divergence_monitor.h"

#include <cmath>

namespace wheelins {
namespace ekf {

std::string DivergenceReasonName(DivergenceReason reason) {
  switch (reason) {
    case DivergenceReason::kNone:
      return "none";
    case DivergenceReason::kNonFinite:
      return "non-finite state";
    case DivergenceReason::kImpossibleSpeed:
      return "impossible speed";
    case DivergenceReason::kSpeedError:
      return "predicted speed disagrees with the wheel gyro";
    case DivergenceReason::kRejectionStreak:
      return "wheel updates rejected in a row";
  }
  return "unknown";
}

DivergenceReason DivergenceMonitor::CheckState(const NavState& nav, double* value) const {
  if (!options_.enabled) return DivergenceReason::kNone;
  if (!nav.p_n.allFinite() || !nav.v_n.allFinite() || !nav.q_n_b.coeffs().allFinite()) {
    *value = 0.0;
    return DivergenceReason::kNonFinite;
  }
  const double speed = nav.v_n.norm();
  if (speed > options_.max_speed) {
    *value = speed;
    return DivergenceReason::kImpossibleSpeed;
  }
  return DivergenceReason::kNone;
}

DivergenceReason DivergenceMonitor::CheckSpeedError(double speed_error) const {
  if (!options_.enabled) return DivergenceReason::kNone;
  return std::abs(speed_error) > options_.speed_error ? DivergenceReason::kSpeedError
                                                       : DivergenceReason::kNone;
}

DivergenceReason DivergenceMonitor::AfterWheelUpdate(bool accepted_by_gate, double* value) {
  streak_ = accepted_by_gate ? 0 : streak_ + 1;
  if (!options_.enabled || options_.rejection_streak <= 0) return DivergenceReason::kNone;
  if (streak_ >= options_.rejection_streak) {
    *value = static_cast<double>(streak_);
    return DivergenceReason::kRejectionStreak;
  }
  return DivergenceReason::kNone;
}

}  // namespace ekf
}  // namespace wheelins
