// Rolling and steering of one wheel; the math is in wheel_track.h.
#include "wheelins/simulator/wheel_track.h"

#include <cmath>

#include "wheelins/simulator/imu_kinematics.h"
#include "wheelins/simulator/motion.h"

namespace wheelins::simulator {

namespace {
constexpr int kQuadratureSubsteps = 1;  // one 3-node Gauss-Legendre rule per step
}  // namespace

double WheelTrack::RollingRate(const Local& l) {
  return std::cos(l.steer) * l.w.x() + std::sin(l.steer) * l.w.y();
}

WheelTrack::WheelTrack(const Route& route, const Vec3& p_v, bool steered, double max_distance)
    : route_(route), p_v_(p_v), steered_(steered) {
  const std::size_t n = static_cast<std::size_t>(std::ceil(std::max(max_distance, 0.0) / kTableStep)) + 1;
  table_.resize(n, 0.0);
  for (std::size_t i = 1; i < n; ++i) {
    table_[i] = table_[i - 1] + Integrate((i - 1) * kTableStep, i * kTableStep);
  }
}

WheelTrack::Local WheelTrack::LocalAt(double s) const {
  Vec3 omega, domega;
  VehicleAngularRates(route_.Heading(s), route_.pitch().Evaluate(s), route_.roll().Evaluate(s),
                      1.0, 0.0, &omega, &domega);
  Local l;
  l.w = Vec3::UnitX() + omega.cross(p_v_);
  l.dw = domega.cross(p_v_);
  if (steered_) {
    l.steer = std::atan2(l.w.y(), l.w.x());
    l.steer_d1 = (l.w.x() * l.dw.y() - l.w.y() * l.dw.x()) / l.w.head<2>().squaredNorm();
  }
  return l;
}

double WheelTrack::Rate(double s) const { return RollingRate(LocalAt(s)); }

double WheelTrack::Integrate(double s0, double s1) const {
  static const Quadrature quad(kQuadratureSubsteps);
  double sum = 0.0;
  for (std::size_t q = 0; q < quad.nodes.size(); ++q) {
    sum += quad.weights[q] * Rate(s0 + quad.nodes[q] * (s1 - s0));
  }
  return sum * (s1 - s0);
}

WheelTrackState WheelTrack::Evaluate(double s) const {
  const Local l = LocalAt(s);
  WheelTrackState st;
  const double c = std::cos(l.steer), sn = std::sin(l.steer);
  st.rate = RollingRate(l);
  st.rate_d1 = c * l.dw.x() + sn * l.dw.y() + l.steer_d1 * (c * l.w.y() - sn * l.w.x());
  st.steer = l.steer;
  st.steer_d1 = l.steer_d1;
  if (steered_) {
    st.steer_d2 = (LocalAt(s + kSteerStep).steer_d1 - LocalAt(s - kSteerStep).steer_d1) /
                  (2.0 * kSteerStep);
  }
  const double clamped = std::max(s, 0.0);
  const std::size_t i =
      std::min(static_cast<std::size_t>(clamped / kTableStep), table_.size() - 1);
  st.distance = table_[i] + Integrate(i * kTableStep, s);
  return st;
}

}  // namespace wheelins::simulator
