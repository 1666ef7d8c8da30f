// Analytic motions and averaged IMU samples; the equations are in
// analytic_motion.h.
#include "analytic_motion.h"
#include "gauss_legendre.h"

#include <algorithm>

#include <cmath>

namespace wheelins {
namespace test {
namespace {

// Panels of the composite rule per sample interval.
constexpr int kGaussPanels = 4;

}  // namespace

void SensedAt(const Kinematics& k, const MechanizationOptions& env, Vec3* omega_ib_b,
              Vec3* f_b) {
  const Vec3 omega_ie_n = env.omega_ie_n();
  const Mat3 C_b_n = k.C_n_b.transpose();
  *omega_ib_b = k.omega_nb_b + C_b_n * omega_ie_n;
  *f_b = C_b_n * (k.a_n + 2.0 * omega_ie_n.cross(k.v_n) - env.g_n());
}

ImuSample AveragedSample(const AnalyticMotion& motion, double t0, double t1,
                         const MechanizationOptions& env) {
  ImuSample s;
  s.t = t1;
  s.dt = t1 - t0;
  const double panel = (t1 - t0) / kGaussPanels;
  Vec3 sum_w = Vec3::Zero(), sum_f = Vec3::Zero();
  for (int p = 0; p < kGaussPanels; ++p) {
    const double mid = t0 + (p + 0.5) * panel;
    for (int i = 0; i < kGaussNodes; ++i) {
      Vec3 w, f;
      SensedAt(motion.At(mid + 0.5 * panel * kGaussX[i]), env, &w, &f);
      sum_w += kGaussW[i] * w;
      sum_f += kGaussW[i] * f;
    }
  }
  // Each panel's rule integrates with weight panel/2; the average divides by
  // (t1 - t0) = kGaussPanels * panel.
  const double scale = 0.5 / kGaussPanels;
  s.gyro = scale * sum_w;
  s.accel = scale * sum_f;
  return s;
}

ImuSeries SynthesizeImu(const AnalyticMotion& motion, double t_start, double duration,
                        double rate, const MechanizationOptions& env) {
  const long n = std::lround(duration * rate);
  ImuSeries out;
  out.reserve(n + 1);
  ImuSample first;
  first.t = t_start;
  first.dt = 0.0;
  SensedAt(motion.At(t_start), env, &first.gyro, &first.accel);
  out.push_back(first);
  for (long k = 1; k <= n; ++k) {
    const double t0 = t_start + static_cast<double>(k - 1) / rate;
    const double t1 = t_start + static_cast<double>(k) / rate;
    out.push_back(AveragedSample(motion, t0, t1, env));
  }
  return out;
}

NavState TruthState(const AnalyticMotion& motion, double t) {
  const Kinematics k = motion.At(t);
  NavState s;
  s.t = t;
  s.p_n = k.p_n;
  s.v_n = k.v_n;
  s.q_n_b = Quat(k.C_n_b).normalized();
  return s;
}

Kinematics StaticMotion::At(double /*t*/) const {
  Kinematics k;
  k.p_n = p_n_;
  k.C_n_b = C_n_b_;
  return k;
}

Kinematics ConstantVelocityMotion::At(double t) const {
  Kinematics k;
  k.p_n = p0_n_ + v_n_ * t;
  k.v_n = v_n_;
  k.C_n_b = C_n_b_;
  return k;
}

Kinematics SpinInPlaceMotion::At(double t) const {
  Kinematics k;
  k.p_n = p_n_;
  k.C_n_b = C_n_b0_ * Rx(spin_rate_ * t);
  k.omega_nb_b = Vec3(spin_rate_, 0.0, 0.0);
  return k;
}

Kinematics WobbleMotion::At(double t) const {
  const double wt = p_.freq * t;
  const double roll = p_.roll_rate * t + p_.roll_amp * std::sin(wt);
  const double pitch = p_.pitch_amp * std::sin(wt + p_.pitch_phase);
  const double yaw = p_.yaw0 + p_.yaw_amp * std::sin(wt);
  const double roll_d = p_.roll_rate + p_.roll_amp * p_.freq * std::cos(wt);
  const double pitch_d = p_.pitch_amp * p_.freq * std::cos(wt + p_.pitch_phase);
  const double yaw_d = p_.yaw_amp * p_.freq * std::cos(wt);
  const double sr = std::sin(roll), cr = std::cos(roll);
  const double sp = std::sin(pitch), cp = std::cos(pitch);
  Kinematics k;
  k.C_n_b = EulerToMatrix<double>(Vec3(roll, pitch, yaw));
  k.omega_nb_b = Vec3(roll_d - yaw_d * sp, pitch_d * cr + yaw_d * sr * cp,
                      -pitch_d * sr + yaw_d * cr * cp);
  const double wp = p_.trans_freq;
  const double s = std::sin(wp * t), c = std::cos(wp * t);
  k.p_n = p_.p0_n + p_.trans_amp * s;
  k.v_n = p_.trans_amp * (wp * c);
  k.a_n = p_.trans_amp * (-wp * wp * s);
  return k;
}

Vec3 PlanarState::v_n() const {
  return speed * Vec3(std::cos(psi), std::sin(psi), 0.0);
}

Vec3 PlanarState::a_n() const {
  const Vec3 forward(std::cos(psi), std::sin(psi), 0.0);
  const Vec3 right(-std::sin(psi), std::cos(psi), 0.0);
  return accel * forward + speed * psi_rate * right;
}

PlanarState StraightPath::At(double t) const {
  PlanarState s;
  s.distance = speed_ * t;
  s.speed = speed_;
  s.psi = psi_;
  s.p_n = p0_n_ + s.v_n() * t;
  return s;
}

PlanarState CirclePath::At(double t) const {
  PlanarState s;
  s.distance = speed_ * t;
  s.speed = speed_;
  s.psi = psi0_ + psi_rate_ * t;
  s.psi_rate = psi_rate_;
  const double radius_signed = speed_ / psi_rate_;
  s.p_n = p0_n_ + radius_signed * Vec3(std::sin(s.psi) - std::sin(psi0_),
                                       -(std::cos(s.psi) - std::cos(psi0_)), 0.0);
  return s;
}

namespace {
constexpr double kSlalomTableStep = 0.05;  // [s]
constexpr int kSlalomGaussNodes = 10;
}  // namespace

SlalomPath::SlalomPath(const Vec3& p0_n, double psi0, double speed, double amp, double freq,
                       double duration)
    : p0_n_(p0_n), psi0_(psi0), speed_(speed), amp_(amp), freq_(freq) {
  const int n = static_cast<int>(std::ceil(std::max(duration, 0.0) / kSlalomTableStep)) + 1;
  table_.reserve(n + 1);
  table_.push_back(p0_n_);
  for (int k = 0; k < n; ++k) {
    table_.push_back(table_.back() + speed_ * Integral(k * kSlalomTableStep,
                                                       (k + 1) * kSlalomTableStep));
  }
}

Vec3 SlalomPath::Integral(double t0, double t1) const {
  // 10-node Gauss-Legendre on [-1, 1].
  static const double kX[kSlalomGaussNodes / 2] = {0.1488743389816312, 0.4333953941292472,
                                                   0.6794095682990244, 0.8650633666889845,
                                                   0.9739065285171717};
  static const double kW[kSlalomGaussNodes / 2] = {0.2955242247147529, 0.2692667193099963,
                                                   0.2190863625159820, 0.1494513491505806,
                                                   0.0666713443086881};
  const double half = 0.5 * (t1 - t0), mid = 0.5 * (t1 + t0);
  Vec3 sum = Vec3::Zero();
  for (int i = 0; i < kSlalomGaussNodes / 2; ++i) {
    for (double sign : {-1.0, 1.0}) {
      const double psi = psi0_ + amp_ * std::sin(freq_ * (mid + sign * half * kX[i]));
      sum += kW[i] * Vec3(std::cos(psi), std::sin(psi), 0.0);
    }
  }
  return half * sum;
}

PlanarState SlalomPath::At(double t) const {
  PlanarState s;
  s.distance = speed_ * t;
  s.speed = speed_;
  s.psi = psi0_ + amp_ * std::sin(freq_ * t);
  s.psi_rate = amp_ * freq_ * std::cos(freq_ * t);
  s.psi_acc = -amp_ * freq_ * freq_ * std::sin(freq_ * t);
  const int max_knot = static_cast<int>(table_.size()) - 1;
  const int j = std::clamp(static_cast<int>(std::floor(t / kSlalomTableStep)), 0, max_knot);
  s.p_n = table_[j] + speed_ * Integral(j * kSlalomTableStep, t);
  return s;
}

Kinematics ImuFromReferencePoint(const Vec3& p_P_n, const Vec3& v_P_n, const Vec3& a_P_n,
                                 const Mat3& C_n_b, const Vec3& omega_nb_b,
                                 const Vec3& omega_dot_b, const Vec3& lever_arm_b) {
  Kinematics k;
  k.C_n_b = C_n_b;
  k.omega_nb_b = omega_nb_b;
  k.p_n = p_P_n - C_n_b * lever_arm_b;
  k.v_n = v_P_n - C_n_b * omega_nb_b.cross(lever_arm_b);
  k.a_n = a_P_n - C_n_b * (omega_dot_b.cross(lever_arm_b) +
                           omega_nb_b.cross(omega_nb_b.cross(lever_arm_b)));
  return k;
}

double WheelImuMotion::WheelAngle(double t) const {
  return alpha0_ + AxleSign(inst_.axle) * path_->At(t).distance / inst_.wheel_radius;
}

TruthRecord WheelImuMotion::Truth(double t) const {
  const PlanarState s = path_->At(t);
  const Kinematics k = At(t);
  TruthRecord r;
  r.t = t;
  r.p_wheel_n = s.p_n;
  r.v_wheel_n = s.v_n();
  r.rpy_vehicle = Vec3(0.0, 0.0, WrapPi(s.psi));
  r.rpy_imu = MatrixToEuler<double>(k.C_n_b);
  r.p_imu_n = k.p_n;
  r.distance = s.distance;
  return r;
}

Kinematics WheelImuMotion::At(double t) const {
  const PlanarState s = path_->At(t);
  const double sign = AxleSign(inst_.axle);
  const double alpha = alpha0_ + sign * s.distance / inst_.wheel_radius;
  const double alpha_d = sign * s.speed / inst_.wheel_radius;
  const double alpha_dd = sign * s.accel / inst_.wheel_radius;
  const Mat3 C_w_b = inst_.C_w_b();
  const Mat3 C_n_b = Rz(s.psi) * Rz(AxleYaw(inst_.axle)) * Rx(alpha) * C_w_b;
  const Mat3 C_b_n = C_n_b.transpose();
  const Mat3 C_b_w = C_w_b.transpose();
  const Vec3 yaw_rate_b = C_b_n * Vec3(0.0, 0.0, s.psi_rate);
  const Vec3 omega = yaw_rate_b + C_b_w * Vec3(alpha_d, 0.0, 0.0);
  const Vec3 omega_dot = -omega.cross(yaw_rate_b) + C_b_n * Vec3(0.0, 0.0, s.psi_acc) +
                         C_b_w * Vec3(alpha_dd, 0.0, 0.0);
  return ImuFromReferencePoint(s.p_n, s.v_n(), s.a_n(), C_n_b, omega, omega_dot,
                               inst_.lever_arm_b);
}

Kinematics VehicleImuMotion::At(double t) const {
  const PlanarState s = path_->At(t);
  const Mat3 C_n_b = Rz(s.psi) * inst_.C_v_b;
  const Mat3 C_b_v = inst_.C_v_b.transpose();
  const Vec3 omega = C_b_v * Vec3(0.0, 0.0, s.psi_rate);
  const Vec3 omega_dot = C_b_v * Vec3(0.0, 0.0, s.psi_acc);
  return ImuFromReferencePoint(s.p_n, s.v_n(), s.a_n(), C_n_b, omega, omega_dot,
                               inst_.lever_arm_b);
}

}  // namespace test
}  // namespace wheelins
