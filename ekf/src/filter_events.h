// Internal to the Wheel-INS filter (not installed): the run-event text
// helpers of wheel_ins_filter.cc and wheel_ins_reacquisition.cc.
#pragma once

#include <cstdio>
#include <string>

namespace wheelins {
namespace ekf {
namespace filter_internal {

// Run-event details (wheelins/core/run_events.h), times to the microsecond.
inline std::string Fixed(double v, int decimals) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.*f", decimals, v);
  return buf;
}
constexpr int kEventDecimals = 6;

}  // namespace filter_internal
}  // namespace ekf
}  // namespace wheelins
