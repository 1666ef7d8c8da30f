// IMU kinematics; the math is in imu_kinematics.h.
#include "wheelins/simulator/imu_kinematics.h"

#include <array>

namespace wheelins::simulator {

namespace {
// 3-point Gauss-Legendre on [0, 1].
const std::array<double, kGaussNodes> kGl3Nodes = {0.5 - 0.3872983346207417, 0.5,
                                                   0.5 + 0.3872983346207417};
constexpr std::array<double, kGaussNodes> kGl3Weights = {5.0 / 18.0, 8.0 / 18.0, 5.0 / 18.0};
}  // namespace

ImuMount ImuMount::Wheel(const WheelInstallation& inst, double slip_gain) {
  ImuMount m;
  m.spinning = true;
  m.C_v_m = Rz(AxleYaw(inst.axle));
  m.C_m_b = inst.C_w_b();
  m.lever_arm_b = inst.lever_arm_b;
  m.wheel_radius = inst.wheel_radius;
  m.axle = inst.axle;
  m.slip_gain = slip_gain;
  return m;
}

ImuMount ImuMount::WheelOnTrack(const WheelInstallation& inst, double slip_gain,
                                std::shared_ptr<const WheelTrack> track) {
  ImuMount m = Wheel(inst, slip_gain);
  m.reference_offset_v = track->position_v();
  m.track = std::move(track);
  return m;
}

ImuMount ImuMount::Body(const BodyInstallation& inst, const Vec3& odometer_point_v) {
  ImuMount m;
  m.spinning = false;
  m.C_v_m = inst.C_v_b;
  m.lever_arm_b = inst.lever_arm_b;
  m.reference_offset_v = odometer_point_v;
  return m;
}

ImuKinematics EvaluateImu(const VehicleState& vs, const ImuMount& m, double gravity) {
  ImuKinematics k;
  double alpha = 0.0, alpha_dot = 0.0, alpha_ddot = 0.0;
  k.distance = vs.speed.s;
  WheelTrackState track;  // delta = 0 unless the mount rolls on a track
  if (m.spinning) {
    const double sigma = AxleSign(m.axle) / m.wheel_radius;
    const double kg = m.slip_gain / gravity;
    const SpeedState& sp = vs.speed;
    if (m.track) {
      track = m.track->Evaluate(sp.s);
      k.distance = track.distance;
      alpha = sigma * (track.distance + 0.5 * kg * sp.v * sp.v);
      alpha_dot = sigma * sp.v * (track.rate + kg * sp.a);
      alpha_ddot = sigma * (sp.a * track.rate + sp.v * sp.v * track.rate_d1 +
                            kg * (sp.a * sp.a + sp.v * sp.jerk));
    } else {
      alpha = sigma * (sp.s + 0.5 * kg * sp.v * sp.v);
      alpha_dot = sigma * sp.v * (1.0 + kg * sp.a);
      alpha_ddot = sigma * (sp.a + kg * (sp.a * sp.a + sp.v * sp.jerk));
    }
  }
  k.steer = track.steer;
  const Mat3 C_v_b = (m.track ? Rz(track.steer) * m.C_v_m : m.C_v_m) * Rx(alpha) * m.C_m_b;
  const Mat3 C_b_v = C_v_b.transpose();
  const Vec3 e_b = m.C_m_b.transpose() * Vec3::UnitX();
  k.C_n_b = vs.C_n_v * C_v_b;
  if (m.track) {
    // Steering rate about z_v: omega_vb^b = C_b_v delta_dot e_z + e_b alpha_dot.
    const double v = vs.speed.v;
    const Vec3 steer_rate_v = Vec3::UnitZ() * (track.steer_d1 * v);
    const Vec3 steer_accel_v = Vec3::UnitZ() * (track.steer_d2 * v * v + track.steer_d1 * vs.speed.a);
    const Vec3 w_nm_b = C_b_v * (vs.omega_nv_v + steer_rate_v);
    const Vec3 w_vb_b = C_b_v * steer_rate_v + e_b * alpha_dot;
    k.omega_nb_b = C_b_v * vs.omega_nv_v + w_vb_b;
    k.domega_nb_b = -w_vb_b.cross(w_nm_b) + C_b_v * (vs.domega_nv_v + steer_accel_v) + e_b * alpha_ddot;
  } else {
    const Vec3 w_nv_b = C_b_v * vs.omega_nv_v;
    const Vec3 w_vb_b = e_b * alpha_dot;
    k.omega_nb_b = w_nv_b + w_vb_b;
    k.domega_nb_b = -w_vb_b.cross(w_nv_b) + C_b_v * vs.domega_nv_v + e_b * alpha_ddot;
  }
  k.wheel_angle = alpha;
  k.wheel_rate = alpha_dot;

  const Vec3& d = m.reference_offset_v;
  const Vec3& w = vs.omega_nv_v;
  k.p_ref_n = vs.p_n + vs.C_n_v * d;
  k.v_ref_n = vs.v_n + vs.C_n_v * w.cross(d);
  const Vec3 a_ref = vs.a_n + vs.C_n_v * (vs.domega_nv_v.cross(d) + w.cross(w.cross(d)));

  const Vec3& l = m.lever_arm_b;
  const Vec3& wb = k.omega_nb_b;
  k.p_n = k.p_ref_n - k.C_n_b * l;
  k.v_n = k.v_ref_n - k.C_n_b * wb.cross(l);
  k.a_n = a_ref - k.C_n_b * (k.domega_nb_b.cross(l) + wb.cross(wb.cross(l)));
  return k;
}

void SensedRates(const ImuKinematics& k, const SensedEnvironment& env, Vec3* gyro, Vec3* accel) {
  const Mat3 C_b_n = k.C_n_b.transpose();
  *gyro = k.omega_nb_b + C_b_n * env.omega_ie_n;
  *accel = C_b_n * (k.a_n + 2.0 * env.omega_ie_n.cross(k.v_n) - env.g_n);
}

Quadrature::Quadrature(int substeps) {
  const int n = substeps < 1 ? 1 : substeps;
  for (int j = 0; j < n; ++j) {
    for (int i = 0; i < kGaussNodes; ++i) {
      nodes.push_back((j + kGl3Nodes[i]) / n);
      weights.push_back(kGl3Weights[i] / n);
    }
  }
}

}  // namespace wheelins::simulator
