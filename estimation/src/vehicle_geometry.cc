// Which wheels share an axle (vehicle_geometry.h).
#include "wheelins/estimation/vehicle_geometry.h"

#include <algorithm>
#include <cmath>
#include <iomanip>
#include <limits>
#include <sstream>

namespace wheelins {
namespace estimation {

std::vector<std::pair<std::size_t, std::size_t>> AxlePairs(const std::vector<Vec3>& p_v_wheel,
                                                           const std::vector<bool>& steered) {
  std::vector<std::pair<std::size_t, std::size_t>> pairs;
  for (std::size_t a = 0; a < p_v_wheel.size(); ++a) {
    for (std::size_t b = a + 1; b < p_v_wheel.size(); ++b) {
      if (steered[a] || steered[b]) continue;
      const Vec3 d = p_v_wheel[b] - p_v_wheel[a];
      if (std::abs(d.x()) > kAxleTolerance || std::abs(d.z()) > kAxleTolerance) continue;
      if (std::abs(d.y()) < kAxleTolerance) continue;
      pairs.emplace_back(a, b);
    }
  }
  return pairs;
}

Trajectory VehicleOrigin(const std::vector<const Trajectory*>& wheels,
                         const std::vector<Vec3>& p_v_wheel, double max_spacing) {
  constexpr double kSameEpoch = 1e-6;  // [s]
  const auto origin = [](const TrajectoryPoint& w, const Vec3& p_v) {
    return Vec3(w.p_n - w.q_n_x.toRotationMatrix() * p_v);
  };
  const auto at_or_after = [](const Trajectory& w, double t) {
    return std::lower_bound(w.begin(), w.end(), t,
                            [](const TrajectoryPoint& x, double s) { return x.t < s; });
  };
  // Wheel i has epochs at t: one at t, or two around it max_spacing apart.
  const auto covers = [&](std::size_t i, double t) {
    const Trajectory& w = *wheels[i];
    const auto k = at_or_after(w, t - kSameEpoch);
    if (k == w.end()) return false;
    if (std::abs(k->t - t) <= kSameEpoch) return true;
    return k != w.begin() && k->t - (k - 1)->t <= max_spacing;
  };
  Trajectory out;
  for (std::size_t lead = 0; lead < wheels.size(); ++lead) {
    for (const TrajectoryPoint& p : *wheels[lead]) {
      bool earlier = false;
      for (std::size_t j = 0; j < lead && !earlier; ++j) earlier = covers(j, p.t);
      if (earlier) continue;
      Vec3 sum = origin(p, p_v_wheel[lead]);
      int n = 1;
      for (std::size_t i = 0; i < wheels.size(); ++i) {
        if (i == lead) continue;
        const Trajectory& other = *wheels[i];
        const auto k = at_or_after(other, p.t - kSameEpoch);
        if (k != other.end() && std::abs(k->t - p.t) <= kSameEpoch) {
          sum += origin(*k, p_v_wheel[i]);
          ++n;
        }
      }
      TrajectoryPoint o = p;
      o.p_n = sum / n;
      out.push_back(o);
    }
  }
  std::stable_sort(out.begin(), out.end(),
                   [](const TrajectoryPoint& a, const TrajectoryPoint& b) { return a.t < b.t; });
  return out;
}

namespace {

std::string Seconds(double t, int decimals) {
  std::ostringstream os;
  os << std::fixed << std::setprecision(decimals) << t;
  return os.str();
}

}  // namespace

std::string SpanNotes(const std::vector<ChainSpan>& spans) {
  constexpr int kTimeDecimals = 3;  // [s] (1 ms)
  constexpr int kLengthDecimals = 1;  // [s]
  std::string notes;
  for (std::size_t i = 0; i < spans.size(); ++i) {
    double last_other = -std::numeric_limits<double>::infinity();
    double first_other = std::numeric_limits<double>::infinity();
    std::string going_on, starting;
    for (std::size_t j = 0; j < spans.size(); ++j) {
      if (j == i) continue;
      last_other = std::max(last_other, spans[j].last);
      first_other = std::min(first_other, spans[j].first);
      if (spans[j].last > spans[i].last + kSpanNoteTolerance)
        going_on += (going_on.empty() ? "" : ", ") + spans[j].name;
      if (spans[j].first < spans[i].first - kSpanNoteTolerance)
        starting += (starting.empty() ? "" : ", ") + spans[j].name;
    }
    if (!going_on.empty()) {
      notes += "  " + spans[i].name + ": IMU ends at t = " + Seconds(spans[i].last, kTimeDecimals) +
               " s (" + Seconds(last_other - spans[i].last, kLengthDecimals) +
               " s before the others); the run goes on with " + going_on + "\n";
    }
    if (!starting.empty()) {
      notes += "  " + spans[i].name + ": IMU starts at t = " +
               Seconds(spans[i].first, kTimeDecimals) + " s (" +
               Seconds(spans[i].first - first_other, kLengthDecimals) +
               " s after the others); the run starts with " + starting + "\n";
    }
  }
  return notes;
}

}  // namespace estimation
}  // namespace wheelins
