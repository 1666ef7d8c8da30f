// Divergence monitor of the Wheel-INS EKF (wheel_ins_filter.h): decides
// from the filter's own quantities that the estimate has lost lock, so that
// the filter re-initialises (wheel_reacquisition.h) and the run reports it.
//
// Frames, signs, units: wheelins/core/conventions.h.
//
// A divergence is declared, at the time of the sample that shows it, when
//   - the navigation state is not finite (kNonFinite);
//   - |v^n| of the IMU exceeds max_speed (kImpossibleSpeed): no wheeled
//     vehicle of this toolkit's users drives at 100 m/s, while a prediction
//     through a gap of a spinning wheel reaches hundreds;
//   - at a wheel update, the predicted forward speed of the wheel centre
//     differs from the wheel gyro's speed by more than speed_error
//     (kSpeedError): the measurement is direct and accurate to a few cm/s,
//     so a 3 m/s disagreement means the state is wrong, not the wheel;
//   - rejection_streak wheel updates in a row were rejected by the gate or
//     only accepted by force after a rejection streak (kRejectionStreak): the
//     filter keeps disagreeing with its main measurement.
// After a recovery the counters restart (Reset).
#pragma once

#include <string>

#include "wheelins/core/types.h"

namespace wheelins {
namespace ekf {

struct DivergenceOptions {
  bool enabled = true;
  int rejection_streak = 15;  // wheel updates in a row rejected (or forced)
  double speed_error = 3.0;   // [m/s] predicted - measured forward speed
  double max_speed = 100.0;   // [m/s] |v^n|
};

enum class DivergenceReason { kNone, kNonFinite, kImpossibleSpeed, kSpeedError, kRejectionStreak };

std::string DivergenceReasonName(DivergenceReason reason);

struct DivergenceEvent {
  double t = 0.0;  // [s] time of the sample that showed it
  DivergenceReason reason = DivergenceReason::kNone;
  double value = 0.0;  // the offending |v| [m/s], speed error [m/s] or streak length
};

class DivergenceMonitor {
 public:
  explicit DivergenceMonitor(const DivergenceOptions& options) : options_(options) {}

  // After every IMU sample.
  DivergenceReason CheckState(const NavState& nav, double* value) const;
  // At a wheel update: the speed disagreement before it [m/s] (checked
  // against speed_error), then, after it, whether the gate accepted it.
  DivergenceReason CheckSpeedError(double speed_error) const;
  DivergenceReason AfterWheelUpdate(bool accepted_by_gate, double* value);
  void Reset() { streak_ = 0; }

 private:
  DivergenceOptions options_;
  int streak_ = 0;
};

}  // namespace ekf
}  // namespace wheelins
