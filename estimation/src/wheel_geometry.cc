// Installation read from the data; the math is in wheel_geometry.h.
#include "wheelins/estimation/wheel_geometry.h"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>

#include "wheelins/core/rotation.h"

namespace wheelins {
namespace estimation {
namespace {

constexpr int kAxes = 3;

// Linear interpolation of a reference quantity at time t (clamped).
template <typename F>
double InterpolateAt(const TruthSeries& ref, double t, F value) {
  if (ref.empty()) return 0.0;
  if (t <= ref.front().t) return value(ref.front());
  if (t >= ref.back().t) return value(ref.back());
  const auto it = std::upper_bound(ref.begin(), ref.end(), t,
                                   [](double x, const TruthRecord& r) { return x < r.t; });
  const TruthRecord& b = *it;
  const TruthRecord& a = *(it - 1);
  const double w = (t - a.t) / (b.t - a.t);
  return (1.0 - w) * value(a) + w * value(b);
}

}  // namespace

Mat3 AxleAxisRotation(int axis) {
  Mat3 C = Mat3::Zero();
  for (int row = 0; row < kAxes; ++row) C(row, (axis + row) % kAxes) = 1.0;
  return C;
}

AxleEstimate DetectAxle(const ImuSeries& imu) {
  AxleEstimate a;
  Vec3 energy = Vec3::Zero(), angle = Vec3::Zero();
  for (const ImuSample& s : imu) {
    energy += s.gyro.cwiseAbs2();
    angle += s.gyro * s.dt;
  }
  energy.maxCoeff(&a.axis);
  const double total = energy.sum();
  a.energy_fraction = total > 0.0 ? energy[a.axis] / total : 0.0;
  a.net_angle = angle[a.axis];
  // Forward rolling spins at -v/r about an axle pointing right.
  a.direction = a.net_angle < 0.0 ? AxleDirection::kRight : AxleDirection::kLeft;
  a.C_w0_b = AxleAxisRotation(a.axis);
  a.axle_b = a.C_w0_b.transpose() * Vec3::UnitX();
  return a;
}

double FirstMotionTime(const TruthSeries& ref, double min_distance) {
  if (ref.empty()) return 0.0;
  for (const TruthRecord& r : ref)
    if ((r.p_wheel_n - ref.front().p_wheel_n).head<2>().norm() > min_distance) return r.t;
  return ref.back().t;
}

namespace {

struct WindowStats {
  int samples = 0;
  double span = 0.0;
  Vec3 mean_gyro = Vec3::Zero();
  Vec3 mean_accel = Vec3::Zero();
  Vec3 accel_std = Vec3::Zero();
  double gyro_rms_about = 0.0;  // rms |omega - b| for the b given
};

// Samples with t0 <= t < t0 + window (dt-weighted; the first sample of a
// series, dt = 0, counts as one nominal interval of its neighbour).
WindowStats Window(const ImuSeries& imu, std::size_t first, double t0, double window,
                   const Vec3& b) {
  WindowStats w;
  Vec3 sum_f2 = Vec3::Zero();
  double sum_dev2 = 0.0;
  for (std::size_t i = first; i < imu.size() && imu[i].t < t0 + window; ++i) {
    const ImuSample& s = imu[i];
    double dt = s.dt;
    if (!(dt > 0.0)) dt = i + 1 < imu.size() ? imu[i + 1].t - s.t : 0.0;
    if (!(dt > 0.0)) continue;
    ++w.samples;
    w.span += dt;
    w.mean_gyro += s.gyro * dt;
    w.mean_accel += s.accel * dt;
    sum_f2 += s.accel.cwiseAbs2() * dt;
    sum_dev2 += (s.gyro - b).squaredNorm() * dt;
  }
  if (!(w.span > 0.0)) return w;
  w.mean_gyro /= w.span;
  w.mean_accel /= w.span;
  w.accel_std = (sum_f2 / w.span - w.mean_accel.cwiseAbs2()).cwiseMax(0.0).cwiseSqrt();
  w.gyro_rms_about = std::sqrt(sum_dev2 / w.span);
  return w;
}

}  // namespace

ImuStandstill ImuStandstillAtStart(const ImuSeries& imu) {
  ImuStandstill out;
  if (imu.size() < 2) return out;
  const double t_first = imu.front().t;
  if (imu.back().t - t_first < kStandstillWindow) return out;
  const WindowStats w0 = Window(imu, 0, t_first, kStandstillWindow, Vec3::Zero());
  if (!(w0.span > 0.0)) return out;
  out.gyro_bias = w0.mean_gyro;
  out.gyro_rms = Window(imu, 0, t_first, kStandstillWindow, out.gyro_bias).gyro_rms_about;
  out.end = t_first;
  if (out.gyro_bias.norm() >= kStandstillMaxRate || out.gyro_rms >= kStandstillMaxGyroStd ||
      w0.accel_std.maxCoeff() >= kStandstillMaxAccelStd)
    return out;
  out.found = true;
  out.gyro_threshold = std::max(kStandstillGyroFactor * out.gyro_rms, kStandstillGyroFloor);
  const double accel_threshold =
      std::max(kStandstillAccelShift,
               kStandstillGyroFactor * w0.accel_std.maxCoeff() / std::sqrt(std::max(w0.samples, 1)));
  const double step = 0.5 * kStandstillWindow;
  std::size_t first = 0;
  for (double ws = t_first + step;; ws += step) {
    if (ws + kStandstillWindow > imu.back().t) {
      out.end = imu.back().t;
      return out;
    }
    while (first < imu.size() && imu[first].t < ws) ++first;
    const WindowStats w = Window(imu, first, ws, kStandstillWindow, out.gyro_bias);
    if (!(w.span > 0.0)) continue;
    if (w.gyro_rms_about >= out.gyro_threshold ||
        (w.mean_accel - w0.mean_accel).norm() >= accel_threshold) {
      out.end = ws;
      return out;
    }
  }
}

RadiusEstimate ImpliedRadius(const ImuSeries& imu, const Vec3& axle_b, double offset,
                             const TruthSeries& ref, double static_end) {
  RadiusEstimate e;
  if (imu.empty() || ref.size() < 2) return e;
  // Spin bias over the initial standstill (sensor clock).
  double sum = 0.0;
  int n = 0;
  for (const ImuSample& s : imu) {
    if (s.t > static_end) break;
    sum += axle_b.dot(s.gyro);
    ++n;
  }
  e.spin_bias = n > 0 ? sum / n : 0.0;
  // Common span in the reference clock.
  const double t_begin = std::max(ref.front().t, imu.front().t - offset);
  const double t_end = std::min(ref.back().t, imu.back().t - offset);
  if (!(t_end > t_begin)) return e;
  auto dist = [](const TruthRecord& r) { return r.distance; };
  e.reference_distance = InterpolateAt(ref, t_end, dist) - InterpolateAt(ref, t_begin, dist);
  double theta = 0.0;
  for (const ImuSample& s : imu) {
    const double t_ref = s.t - offset;
    if (t_ref <= t_begin || t_ref > t_end) continue;
    theta += (axle_b.dot(s.gyro) - e.spin_bias) * s.dt;
  }
  e.wheel_angle = std::abs(theta);
  e.radius = e.wheel_angle > 0.0 ? e.reference_distance / e.wheel_angle : 0.0;
  return e;
}

HeadingEstimate InitialHeading(const TruthSeries& ref, double distance) {
  HeadingEstimate h;
  if (ref.empty()) return h;
  const Vec3& p0 = ref.front().p_wheel_n;
  for (const TruthRecord& r : ref) {
    const Vec3 d = r.p_wheel_n - p0;
    const double dh = d.head<2>().norm();
    if (dh >= distance) {
      h.heading = std::atan2(d.y(), d.x());  // NED: x north, y east
      h.t = r.t;
      h.distance = dh;
      h.found = true;
      break;
    }
  }
  return h;
}

LeverArmEstimate EstimateLeverArm(const ImuSeries& imu, const Vec3& axle_b, double min_rate) {
  constexpr int kPlane = 2;
  constexpr int kUnknowns = kAxes + kPlane;  // c (3), l in the wheel plane (2)
  using MatU = Eigen::Matrix<double, kUnknowns, kUnknowns>;
  using VecU = Eigen::Matrix<double, kUnknowns, 1>;
  LeverArmEstimate e;
  // Orthonormal basis P of the wheel plane.
  const Vec3 a = axle_b.normalized();
  const Vec3 helper = std::abs(a.x()) < 0.9 ? Vec3::UnitX() : Vec3::UnitY();
  Eigen::Matrix<double, kAxes, kPlane> P;
  P.col(0) = a.cross(helper).normalized();
  P.col(1) = a.cross(P.col(0));
  MatU AtA = MatU::Zero();
  VecU Atb = VecU::Zero();
  double btb = 0.0;
  for (std::size_t k = 1; k + 1 < imu.size(); ++k) {
    const ImuSample& s = imu[k];
    const double span = imu[k + 1].t - imu[k - 1].t;
    if (!(span > 0.0) || std::abs(a.dot(s.gyro)) < min_rate) continue;
    const Vec3 omega_dot = (imu[k + 1].gyro - imu[k - 1].gyro) / span;
    const Mat3 W = Skew<double>(s.gyro);
    const Mat3 M = Skew<double>(omega_dot) + W * W;
    Eigen::Matrix<double, kAxes, kUnknowns> A;
    A.leftCols<kAxes>() = Mat3::Identity();
    A.rightCols<kPlane>() = -M * P;
    AtA += A.transpose() * A;
    Atb += A.transpose() * s.accel;
    btb += s.accel.squaredNorm();
    ++e.samples;
  }
  if (e.samples < kUnknowns) return e;
  const VecU x = AtA.ldlt().solve(Atb);
  e.constant_b = x.head<kAxes>();
  e.lever_arm_b = P * x.tail<kPlane>();
  const double sse = btb - 2.0 * x.dot(Atb) + x.dot(AtA * x);
  e.rms_residual = std::sqrt(std::max(0.0, sse) / (kAxes * e.samples));
  e.valid = x.allFinite();
  return e;
}

BodyMountEstimate EstimateBodyMount(const ImuSeries& imu, double offset, const TruthSeries& ref,
                                    double static_end, double smoothing_window) {
  BodyMountEstimate e;
  Vec3 f0 = Vec3::Zero();
  int n = 0;
  for (const ImuSample& s : imu) {
    if (s.t > static_end) break;
    f0 += s.accel;
    ++n;
  }
  if (n == 0 || ref.size() < 3 || f0.norm() == 0.0) return e;
  const Vec3 z_v = -f0.normalized();  // down, in b
  // Forward acceleration of the reference, d|v_h|/dt at each epoch.
  TruthSeries acc = ref;
  for (std::size_t i = 0; i < ref.size(); ++i) {
    const std::size_t a = i == 0 ? 0 : i - 1, b = i + 1 < ref.size() ? i + 1 : i;
    const double dt = ref[b].t - ref[a].t;
    acc[i].distance =
        dt > 0.0 ? (ref[b].v_wheel_n.head<2>().norm() - ref[a].v_wheel_n.head<2>().norm()) / dt : 0.0;
  }
  auto val = [](const TruthRecord& r) { return r.distance; };
  std::vector<std::pair<double, Vec3>> raw;
  for (const ImuSample& s : imu) {
    const double t_ref = s.t - offset;
    if (t_ref < ref.front().t || t_ref > ref.back().t) continue;
    raw.emplace_back(InterpolateAt(acc, t_ref, val), s.accel - s.accel.dot(z_v) * z_v);
  }
  if (raw.empty()) return e;
  // Centred moving average of both over smoothing_window (sample count from
  // the median interval): the double-differenced reference is noisy and the
  // chassis vibrates.
  std::vector<double> dts;
  for (const ImuSample& s : imu)
    if (s.dt > 0.0) dts.push_back(s.dt);
  std::nth_element(dts.begin(), dts.begin() + dts.size() / 2, dts.end());
  const long half = dts.empty() ? 0 : std::lround(0.5 * smoothing_window / dts[dts.size() / 2]);
  const long n_raw = static_cast<long>(raw.size());
  std::vector<double> pa(n_raw + 1, 0.0);
  std::vector<Vec3> pf(n_raw + 1, Vec3::Zero());
  for (long i = 0; i < n_raw; ++i) {
    pa[i + 1] = pa[i] + raw[i].first;
    pf[i + 1] = pf[i] + raw[i].second;
  }
  std::vector<std::pair<double, Vec3>> pairs;
  Vec3 u = Vec3::Zero();
  for (long i = 0; i < n_raw; ++i) {
    const long lo = std::max(0L, i - half), hi = std::min(n_raw, i + half + 1);
    const double m = static_cast<double>(hi - lo);
    const double a = (pa[hi] - pa[lo]) / m;
    const Vec3 f_h = (pf[hi] - pf[lo]) / m;
    u += a * f_h;
    pairs.emplace_back(a, f_h);
  }
  if (u.norm() == 0.0) return e;
  const Vec3 x_v = u.normalized();
  const Vec3 y_v = z_v.cross(x_v);
  e.C_v_b.row(0) = x_v.transpose();
  e.C_v_b.row(1) = y_v.transpose();
  e.C_v_b.row(2) = z_v.transpose();
  e.rpy_b_in_v = MatrixToEuler<double>(e.C_v_b);
  double sa = 0, sf = 0, saa = 0, sff = 0, saf = 0;
  for (const auto& p : pairs) {
    const double f = p.second.dot(x_v);
    sa += p.first;
    sf += f;
    saa += p.first * p.first;
    sff += f * f;
    saf += p.first * f;
  }
  const double m = static_cast<double>(pairs.size());
  const double va = saa - sa * sa / m, vf = sff - sf * sf / m;
  e.fit_correlation = va > 0.0 && vf > 0.0 ? (saf - sa * sf / m) / std::sqrt(va * vf) : 0.0;
  e.valid = true;
  return e;
}

MountEstimate EstimateMountAngles(const ImuSeries& imu, const AxleEstimate& axle,
                                  double static_end, double min_rate) {
  MountEstimate out;
  out.spin_axis_b = axle.axle_b;
  Vec3 bias = Vec3::Zero();
  int n_static = 0;
  for (const ImuSample& s : imu) {
    if (s.t >= static_end) break;
    bias += s.gyro;
    ++n_static;
  }
  if (n_static > 0) bias /= n_static;
  Mat3 S = Mat3::Zero();
  for (const ImuSample& s : imu) {
    const Vec3 w = s.gyro - bias;
    if (w.norm() <= min_rate) continue;
    S += w * w.transpose();
    ++out.samples;
  }
  if (out.samples < kMinMountSamples) return out;
  const Eigen::SelfAdjointEigenSolver<Mat3> eig(S);
  Vec3 a = eig.eigenvectors().col(2).normalized();  // largest eigenvalue last
  if (a.dot(axle.axle_b) < 0.0) a = -a;
  const Vec3 a0 = axle.C_w0_b * a;
  out.spin_axis_b = a;
  out.mount_heading = -std::asin(std::clamp(a0.y(), -1.0, 1.0));
  out.mount_pitch = std::atan2(a0.z(), a0.x());
  out.tilt = std::acos(std::clamp(a.dot(axle.axle_b), -1.0, 1.0));
  out.valid = true;
  return out;
}

}  // namespace estimation
}  // namespace wheelins
