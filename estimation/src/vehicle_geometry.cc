// Which wheels share an axle (vehicle_geometry.h).
#include "wheelins/estimation/vehicle_geometry.h"

#include <cmath>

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
                         const std::vector<Vec3>& p_v_wheel) {
  constexpr double kSameEpoch = 1e-6;  // [s]
  const auto origin = [](const TrajectoryPoint& w, const Vec3& p_v) {
    return Vec3(w.p_n - w.q_n_x.toRotationMatrix() * p_v);
  };
  Trajectory out;
  std::vector<std::size_t> cursor(wheels.size(), 0);
  for (const TrajectoryPoint& p : *wheels.front()) {
    Vec3 sum = origin(p, p_v_wheel.front());
    int n = 1;
    for (std::size_t i = 1; i < wheels.size(); ++i) {
      const Trajectory& other = *wheels[i];
      std::size_t& k = cursor[i];
      while (k < other.size() && other[k].t < p.t - kSameEpoch) ++k;
      if (k < other.size() && std::abs(other[k].t - p.t) <= kSameEpoch) {
        sum += origin(other[k], p_v_wheel[i]);
        ++n;
      }
    }
    TrajectoryPoint o = p;
    o.p_n = sum / n;
    out.push_back(o);
  }
  return out;
}

}  // namespace estimation
}  // namespace wheelins
