// Vehicle motion; the math is in motion.h.
#include "wheelins/simulator/motion.h"

#include <cmath>
#include <stdexcept>

namespace wheelins::simulator {

namespace {
// Peak/mean acceleration ratio of a zero-slope cubic Hermite transition.
constexpr double kSmoothstepPeakRatio = 1.5;
}  // namespace

SpeedState SpeedProfile::Evaluate(double t) const {
  SpeedState st;
  if (speed_.empty()) return st;
  if (t <= speed_.x_begin()) {
    st.v = speed_.Evaluate(speed_.x_begin()).f;
    st.s = st.v * (t - speed_.x_begin());
    return st;
  }
  if (t >= speed_.x_end()) {
    st.v = speed_.Evaluate(speed_.x_end()).f;
    st.s = speed_.Integral(speed_.x_end()) + st.v * (t - speed_.x_end());
    return st;
  }
  const Jet j = speed_.Evaluate(t);
  st.s = speed_.Integral(t);
  st.v = j.f;
  st.a = j.d1;
  st.jerk = j.d2;
  return st;
}

SpeedProfile SpeedProfileFromPhases(const std::vector<SpeedPhase>& phases, double max_accel,
                                    double t0) {
  if (phases.empty()) throw std::invalid_argument("speed profile: no phase");
  if (!(max_accel > 0.0)) throw std::invalid_argument("speed profile: max_accel must be > 0");
  std::vector<double> t, v;
  double now = t0;
  for (std::size_t i = 0; i < phases.size(); ++i) {
    const SpeedPhase& p = phases[i];
    if (i > 0) {
      const double dv = std::abs(p.speed - v.back());
      if (dv > 0.0) {
        now += kSmoothstepPeakRatio * dv / max_accel;
        t.push_back(now);
        v.push_back(p.speed);
      }
    } else {
      t.push_back(now);
      v.push_back(p.speed);
    }
    if (p.duration > 0.0) {
      now += p.duration;
      t.push_back(now);
      v.push_back(p.speed);
    }
  }
  if (t.size() < 2) throw std::invalid_argument("speed profile: total duration must be > 0");
  return SpeedProfile(HermiteWithSlopes(t, v, std::vector<double>(t.size(), 0.0)));
}

SpeedProfile SpeedProfileFromRecord(const OdoSeries& record, double stop_threshold,
                                    double static_start, double static_end, double t0,
                                    const std::vector<InsertedStop>& stops, double max_accel) {
  if (record.size() < 3) throw std::invalid_argument("speed record: fewer than 3 rows");
  std::vector<double> t, v;
  const double shift = t0 + static_start - record.front().t;
  const double interval = record[1].t - record[0].t;
  auto speed_of = [stop_threshold](double x) { return x < stop_threshold ? 0.0 : x; };
  if (static_start > 0.0) {
    t.push_back(t0);
    v.push_back(0.0);
    if (static_start > interval) {
      t.push_back(t0 + static_start - interval);
      v.push_back(0.0);
    }
  }
  // Record index of each inserted stop (nearest record to its time).
  std::vector<std::size_t> stop_at(stops.size());
  for (std::size_t j = 0; j < stops.size(); ++j) {
    std::size_t best = 0;
    for (std::size_t i = 0; i < record.size(); ++i) {
      if (std::abs(record[i].t - record.front().t - stops[j].time) <
          std::abs(record[best].t - record.front().t - stops[j].time)) {
        best = i;
      }
    }
    stop_at[j] = best;
  }
  double delay = 0.0;
  for (std::size_t i = 0; i < record.size(); ++i) {
    const double vi = speed_of(record[i].speed);
    t.push_back(record[i].t + shift + delay);
    v.push_back(vi);
    for (std::size_t j = 0; j < stops.size(); ++j) {
      if (stop_at[j] != i || !(stops[j].duration > 0.0) || i + 1 == record.size()) continue;
      const double ramp = std::max(kSmoothstepPeakRatio * vi / max_accel, 0.5 * interval);
      const double here = t.back();
      t.push_back(here + ramp);
      v.push_back(0.0);
      t.push_back(here + ramp + stops[j].duration);
      v.push_back(0.0);
      t.push_back(here + 2.0 * ramp + stops[j].duration);
      v.push_back(vi);
      delay += 2.0 * ramp + stops[j].duration;
    }
  }
  if (static_end > 0.0) {
    const double last = t.back();
    if (static_end > interval) {
      t.push_back(last + interval);
      v.push_back(0.0);
    }
    t.push_back(last + static_end);
    v.push_back(0.0);
  }
  return SpeedProfile(Pchip(t, v));
}

VehicleMotion::VehicleMotion(Route route, SpeedProfile speed)
    : route_(std::move(route)), speed_(std::move(speed)) {
  if (route_.prepared_distance() < speed_.distance()) route_.Prepare(speed_.distance() + 1.0);
}

void VehicleAngularRates(const Jet& psi, const Jet& theta, const Jet& phi, double v, double a,
                         Vec3* omega_nv_v, Vec3* domega_nv_v) {
  // Time derivatives of the Euler angles.
  const double dpsi = psi.d1 * v, ddpsi = psi.d2 * v * v + psi.d1 * a;
  const double dth = theta.d1 * v, ddth = theta.d2 * v * v + theta.d1 * a;
  const double dphi = phi.d1 * v, ddphi = phi.d2 * v * v + phi.d1 * a;
  const double sth = std::sin(theta.f), cth = std::cos(theta.f);
  const double sph = std::sin(phi.f), cph = std::cos(phi.f);
  *omega_nv_v = Vec3(dphi - dpsi * sth, dth * cph + dpsi * cth * sph,
                     -dth * sph + dpsi * cth * cph);
  *domega_nv_v = Vec3(
      ddphi - ddpsi * sth - dpsi * dth * cth,
      ddth * cph - dth * dphi * sph + ddpsi * cth * sph - dpsi * dth * sth * sph +
          dpsi * dphi * cth * cph,
      -ddth * sph - dth * dphi * cph + ddpsi * cth * cph - dpsi * dth * sth * cph -
          dpsi * dphi * cth * sph);
}

VehicleState VehicleMotion::Evaluate(double t, bool with_position) const {
  VehicleState vs;
  vs.t = t;
  vs.speed = speed_.Evaluate(t);
  const double s = vs.speed.s, v = vs.speed.v, a = vs.speed.a;
  const Jet psi = route_.Heading(s);
  const Jet theta = route_.pitch().Evaluate(s);
  const Jet phi = route_.roll().Evaluate(s);
  const Jet lat = route_.lateral().Evaluate(s);
  const Jet ver = route_.vertical().Evaluate(s);

  const double sps = std::sin(psi.f), cps = std::cos(psi.f);
  const double sth = std::sin(theta.f), cth = std::cos(theta.f);

  vs.rpy = Vec3(phi.f, theta.f, psi.f);
  vs.C_n_v = Rz(psi.f) * Ry(theta.f) * Rx(phi.f);
  VehicleAngularRates(psi, theta, phi, v, a, &vs.omega_nv_v, &vs.domega_nv_v);

  const Vec3 tangent(cth * cps, cth * sps, -sth);
  const Vec3 dtangent_ds = psi.d1 * Vec3(-cth * sps, cth * cps, 0.0) +
                           theta.d1 * Vec3(-sth * cps, -sth * sps, -cth);
  const Vec3 d_v(0.0, lat.f, ver.f);
  const Vec3 dd_v(0.0, lat.d1 * v, ver.d1 * v);
  const Vec3 ddd_v(0.0, lat.d2 * v * v + lat.d1 * a, ver.d2 * v * v + ver.d1 * a);
  const Vec3& w = vs.omega_nv_v;
  const Vec3& dw = vs.domega_nv_v;
  vs.v_n = v * tangent + vs.C_n_v * (w.cross(d_v) + dd_v);
  vs.a_n = a * tangent + v * v * dtangent_ds +
           vs.C_n_v * (dw.cross(d_v) + w.cross(w.cross(d_v)) + 2.0 * w.cross(dd_v) + ddd_v);
  if (with_position) vs.p_n = route_.Position(s) + vs.C_n_v * d_v;
  return vs;
}

}  // namespace wheelins::simulator
