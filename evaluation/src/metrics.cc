// Metrics of an association (see wheelins/evaluation/metrics.h).
#include "wheelins/evaluation/metrics.h"

#include <algorithm>
#include <cmath>
#include <iterator>

#include "wheelins/core/error.h"

namespace wheelins {
namespace evaluation {
double HorizontalError(const AssociatedEpoch& e) {
  return (e.p_est_n - e.p_ref_n).head<2>().norm();
}

namespace {

void CheckNotEmpty(const Association& a, const char* what) {
  if (a.epochs.empty()) throw InputError("", "", std::string(what) + ": no associated epochs");
}

}  // namespace

DriftRate PaperDriftRate(const Association& association, double increment) {
  CheckNotEmpty(association, "drift rate");
  if (!(increment > 0.0))
    throw InputError("", "key drift increment", "must be > 0, got " + std::to_string(increment));
  DriftRate out;
  out.increment = increment;
  const double D = association.epochs.back().distance_ref;
  const int K = static_cast<int>(std::floor(D / increment + kDistanceTolerance));
  if (K <= 0) return out;
  out.rates.assign(K, 0.0);
  // Running maximum of e over the epochs with d <= k l, in distance order
  // (distances are non-decreasing along the association).
  double running_max = 0.0;
  std::size_t i = 0;
  for (int k = 1; k <= K; ++k) {
    const double limit = k * increment * (1.0 + kDistanceTolerance);
    while (i < association.epochs.size() && association.epochs[i].distance_ref <= limit) {
      running_max = std::max(running_max, HorizontalError(association.epochs[i]));
      ++i;
    }
    out.rates[k - 1] = running_max / (k * increment);
  }
  double sum = 0.0;
  for (double r : out.rates) sum += r;
  out.mean = sum / K;
  double var = 0.0;
  for (double r : out.rates) var += (r - out.mean) * (r - out.mean);
  out.std = std::sqrt(var / K);
  return out;
}

HorizontalErrors HorizontalPositionErrors(const Association& association) {
  CheckNotEmpty(association, "horizontal errors");
  HorizontalErrors out;
  double sum2 = 0.0, sum2_vertical = 0.0;
  for (const AssociatedEpoch& e : association.epochs) {
    const double err = HorizontalError(e);
    sum2 += err * err;
    out.max = std::max(out.max, err);
    const double dz = e.p_est_n.z() - e.p_ref_n.z();
    sum2_vertical += dz * dz;
  }
  const double n = static_cast<double>(association.epochs.size());
  out.rms = std::sqrt(sum2 / n);
  out.vertical_rms = std::sqrt(sum2_vertical / n);
  out.final = HorizontalError(association.epochs.back());
  out.distance = association.epochs.back().distance_ref;
  out.final_fraction = out.distance > 0.0 ? out.final / out.distance : 0.0;
  return out;
}

HeadingErrors VehicleHeadingErrors(const Association& association) {
  CheckNotEmpty(association, "heading errors");
  HeadingErrors out;
  double sum2 = 0.0;
  for (const AssociatedEpoch& e : association.epochs) {
    const double err = std::abs(WrapPi(e.heading_est - e.heading_ref));
    sum2 += err * err;
    out.max = std::max(out.max, err);
  }
  out.rms = std::sqrt(sum2 / static_cast<double>(association.epochs.size()));
  return out;
}

KittiDrift KittiSegmentDrift(const Association& association, const KittiOptions& options) {
  CheckNotEmpty(association, "KITTI drift");
  const std::vector<AssociatedEpoch>& ep = association.epochs;
  std::vector<double> d(ep.size());
  for (std::size_t i = 0; i < ep.size(); ++i) d[i] = ep[i].distance_ref;

  // Start epochs.
  std::vector<std::size_t> starts;
  if (options.step_frames > 0) {
    for (std::size_t i = 0; i < ep.size(); i += static_cast<std::size_t>(options.step_frames))
      starts.push_back(i);
  } else {
    if (!(options.step_distance > 0.0))
      throw InputError("", "key KITTI step distance", "must be > 0");
    // One pass: an epoch starts a segment when its distance reaches the next
    // multiple of the step; the multiple then advances past that distance.
    double next = 0.0;
    for (std::size_t i = 0; i < d.size(); ++i) {
      if (d[i] < next - kDistanceTolerance * std::max(1.0, next)) continue;
      starts.push_back(i);
      next = std::max(next + options.step_distance,
                      (std::floor(d[i] / options.step_distance + kDistanceTolerance) + 1.0) *
                          options.step_distance);
    }
  }

  KittiDrift out;
  double sum_t = 0.0, sum_r = 0.0;
  for (double L : options.lengths) {
    if (!(L > 0.0)) throw InputError("", "key KITTI segment length", "must be > 0");
    KittiLengthError le;
    le.length = L;
    double len_sum_t = 0.0, len_sum_r = 0.0;
    for (std::size_t f : starts) {
      const auto it = std::upper_bound(d.begin(), d.end(), d[f] + L);
      if (it == d.end()) continue;
      const std::size_t j = static_cast<std::size_t>(std::distance(d.begin(), it));
      const AssociatedEpoch& a = ep[f];
      const AssociatedEpoch& b = ep[j];
      const Vec3 dp_est = Rz(-a.heading_est) * (b.p_est_n - a.p_est_n);
      const Vec3 dp_ref = Rz(-a.heading_ref) * (b.p_ref_n - a.p_ref_n);
      const double t_err = (dp_est - dp_ref).norm() / L;
      const double r_err =
          std::abs(WrapPi((b.heading_est - a.heading_est) - (b.heading_ref - a.heading_ref))) / L;
      ++le.segments;
      len_sum_t += t_err;
      len_sum_r += r_err;
    }
    if (le.segments > 0) {
      le.translation = len_sum_t / le.segments;
      le.rotation = len_sum_r / le.segments;
    }
    out.segments += le.segments;
    sum_t += len_sum_t;
    sum_r += len_sum_r;
    out.per_length.push_back(le);
  }
  if (out.segments > 0) {
    out.translation = sum_t / out.segments;
    out.rotation = sum_r / out.segments;
  }
  return out;
}

}  // namespace evaluation
}  // namespace wheelins
