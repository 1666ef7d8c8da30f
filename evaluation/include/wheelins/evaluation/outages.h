// GNSS-outage statistics of an estimate against the truth (the i2Nav /
// KF-GINS outage protocol; issue 19 item 4), SI inside (m, rad, fractions).
//
// Frames and units: wheelins/core/conventions.h (n = NED, SI, rad). The
// association is used AS GIVEN, not aligned (evaluation::Score passes the
// association before its alignment): with GNSS the estimate is in the
// truth's absolute n frame, and an alignment fitted to the truth (start
// position and heading, or a fit over the whole run) would move the very
// errors an outage is scored for.
//
// Notation (metrics.h): e_i = |H (p_est,i - p_ref,i)| the horizontal error
// of associated epoch i at time t_i, dpsi_i = WrapPi(psi_est,i - psi_ref,i)
// its vehicle-heading error, d(t) the reference travelled distance at t,
// linearly interpolated between the associated epochs (clamped to their
// span). Outages are half-open [s_k, u_k) (wheelins/core/outage_schedule.h:
// an aid epoch at u_k is used again), so the epochs inside outage k are
// I_k = { i : s_k <= t_i < u_k }, and per outage
//   largest_k  = max_{i in I_k} e_i                 (largest horizontal error)
//   end_k      = e_j, j = max I_k                   (error at its end: the last
//                estimate epoch before u_k; the epoch at u_k itself already
//                has the aid back, so it is not an outage error)
//   distance_k = d(u_k) - d(s_k)                    (driven inside it, truth)
// An outage with I_k empty (no estimate epoch inside, e.g. it lies outside
// the truth's span or in a truth gap) is skipped: logged as a warning naming
// the interval and listed in OutageStats::skipped. Over the K scored
// outages:
//   largest_rms = sqrt(1/K sum largest_k^2),  largest_max = max largest_k,
//   end_rms     = sqrt(1/K sum end_k^2),
//   largest_over_distance = sum largest_k / sum distance_k  (a fraction;
//                 the i2Nav percentage is 100 times it; NaN when sum
//                 distance_k = 0),
// and over the epochs outside every outage, O = { i : t_i in no outage },
//   outside_horizontal_rms = sqrt(1/|O| sum_{i in O} e_i^2),
//   outside_heading_rms    = sqrt(1/|O| sum_{i in O} dpsi_i^2)
//                            (NaN when the heading is not scored).
// Figures of an empty set are NaN (K = 0, |O| = 0).
#pragma once

#include <cstddef>
#include <vector>

#include "wheelins/core/outage_schedule.h"
#include "wheelins/evaluation/association.h"

namespace wheelins {
namespace evaluation {

struct OutageError {
  TimeInterval interval;       // [s]
  std::size_t epochs = 0;      // |I_k|
  double largest = 0.0;        // largest_k [m]
  double largest_t = 0.0;      // its epoch's time [s]
  double end = 0.0;            // end_k [m]
  double end_t = 0.0;          // time of the last epoch inside [s]
  double distance = 0.0;       // distance_k [m]
};

struct OutageStats {
  std::vector<OutageError> outages;    // the scored ones, in time order
  std::vector<TimeInterval> skipped;   // no estimate epoch inside
  double largest_rms = 0.0;            // [m]
  double largest_max = 0.0;            // [m]
  double end_rms = 0.0;                // [m]
  double largest_over_distance = 0.0;  // [-]
  double distance = 0.0;               // sum distance_k [m]
  std::size_t outside_epochs = 0;      // |O|
  double outside_horizontal_rms = 0.0; // [m]
  double outside_heading_rms = 0.0;    // [rad]
};

// The statistics above of `association` (used as given, see the header
// comment) for `outages` (sorted, not overlapping, as ReadOutageFile
// returns them). score_heading false: outside_heading_rms is NaN.
OutageStats OutageStatistics(const Association& association,
                             const std::vector<TimeInterval>& outages, bool score_heading);

}  // namespace evaluation
}  // namespace wheelins
