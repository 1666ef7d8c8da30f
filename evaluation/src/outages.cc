// GNSS-outage statistics (see wheelins/evaluation/outages.h).
#include "wheelins/evaluation/outages.h"

#include <glog/logging.h>

#include <algorithm>
#include <cmath>
#include <limits>

#include "wheelins/core/rotation.h"
#include "wheelins/evaluation/metrics.h"

namespace wheelins {
namespace evaluation {
namespace {

const double kNaN = std::numeric_limits<double>::quiet_NaN();

// d(t): the reference distance linearly interpolated between the associated
// epochs, clamped to their span (outages.h).
double DistanceAt(const std::vector<AssociatedEpoch>& epochs, double t) {
  if (t <= epochs.front().t) return epochs.front().distance_ref;
  if (t >= epochs.back().t) return epochs.back().distance_ref;
  const auto b = std::lower_bound(epochs.begin(), epochs.end(), t,
                                  [](const AssociatedEpoch& e, double v) { return e.t < v; });
  const auto a = b - 1;
  const double s = (t - a->t) / (b->t - a->t);
  return a->distance_ref + s * (b->distance_ref - a->distance_ref);
}

double Rms(double sum2, std::size_t n) { return n > 0 ? std::sqrt(sum2 / n) : kNaN; }

}  // namespace

OutageStats OutageStatistics(const Association& association,
                             const std::vector<TimeInterval>& outages, bool score_heading) {
  OutageStats out;
  const std::vector<AssociatedEpoch>& epochs = association.epochs;
  double sum_largest = 0.0, sum2_largest = 0.0, sum2_end = 0.0;
  out.largest_max = kNaN;
  for (const TimeInterval& outage : outages) {
    auto it = std::lower_bound(epochs.begin(), epochs.end(), outage.start,
                               [](const AssociatedEpoch& e, double v) { return e.t < v; });
    OutageError k;
    k.interval = outage;
    for (; it != epochs.end() && it->t < outage.end; ++it) {
      const double e = HorizontalError(*it);
      if (k.epochs == 0 || e > k.largest) {
        k.largest = e;
        k.largest_t = it->t;
      }
      k.end = e;
      k.end_t = it->t;
      ++k.epochs;
    }
    if (k.epochs == 0) {
      LOG(WARNING) << "outage scoring: outage [" << outage.start << ", " << outage.end
                   << ") s has no estimate epoch inside (outside the scored span or in a truth "
                      "gap): skipped";
      out.skipped.push_back(outage);
      continue;
    }
    k.distance = DistanceAt(epochs, outage.end) - DistanceAt(epochs, outage.start);
    sum_largest += k.largest;
    sum2_largest += k.largest * k.largest;
    sum2_end += k.end * k.end;
    out.distance += k.distance;
    out.largest_max = out.outages.empty() ? k.largest : std::max(out.largest_max, k.largest);
    out.outages.push_back(k);
  }
  out.largest_rms = Rms(sum2_largest, out.outages.size());
  out.end_rms = Rms(sum2_end, out.outages.size());
  out.largest_over_distance = out.distance > 0.0 ? sum_largest / out.distance : kNaN;

  double sum2_h = 0.0, sum2_psi = 0.0;
  for (const AssociatedEpoch& e : epochs) {
    if (InOutage(outages, e.t)) continue;
    const double h = HorizontalError(e);
    const double psi = WrapPi(e.heading_est - e.heading_ref);
    sum2_h += h * h;
    sum2_psi += psi * psi;
    ++out.outside_epochs;
  }
  out.outside_horizontal_rms = Rms(sum2_h, out.outside_epochs);
  out.outside_heading_rms = score_heading ? Rms(sum2_psi, out.outside_epochs) : kNaN;
  return out;
}

}  // namespace evaluation
}  // namespace wheelins
