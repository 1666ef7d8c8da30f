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

}  // namespace estimation
}  // namespace wheelins
