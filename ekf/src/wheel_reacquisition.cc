// Re-acquisition of a Wheel-IMU's attitude from gravity in the wheel plane;
// the method is in wheel_reacquisition.h.
#include "wheelins/ekf/wheel_reacquisition.h"

#include <Eigen/Cholesky>
#include <cmath>
#include <vector>

#include "wheelins/core/rotation.h"
#include "wheelins/factors/model_util.h"

namespace wheelins {
namespace ekf {
namespace {

constexpr int kFixIterations = 3;
constexpr int kUnknowns = 6;  // u (3), c (3)
constexpr double kMinVectorNorm = 1e-9;

// The rotation of least angle taking the direction of a onto that of b.
Mat3 MinimalRotation(const Vec3& a, const Vec3& b) {
  const Vec3 axis = a.cross(b);
  const double s = axis.norm();
  const double c = a.dot(b);
  if (s < kMinVectorNorm) return Mat3::Identity();  // parallel (antiparallel: never here)
  return ExpSO3<double>(Vec3(axis / s * std::atan2(s, c)));
}

double AxleHeading(const Mat3& C_n_b, const Vec3& axle_b) {
  const Vec3 a = C_n_b * axle_b;
  return std::atan2(a.y(), a.x());
}

}  // namespace

WheelAttitudeFix ReacquireWheelAttitude(const ImuSeries& corrected, const WheelInstallation& inst,
                                        const Mat3& C_n_b_predicted, const Vec3& omega_ie_n,
                                        double gravity, const ReacquisitionOptions& options) {
  WheelAttitudeFix fix;
  fix.C_n_b = C_n_b_predicted;
  const std::size_t n = corrected.size();
  if (n < 2) return fix;
  const Vec3 axle_b = inst.axle_b();
  const Vec3& l_b = inst.lever_arm_b;
  const double t0 = corrected.front().t;

  // Relative attitudes R_k = C_b0_bk, the least-squares normal equations of
  // f_c,k = R_k^T u + c, and the straight-line fit of the wheel speed.
  Eigen::Matrix<double, kUnknowns, kUnknowns> A = Eigen::Matrix<double, kUnknowns, kUnknowns>::Zero();
  Eigen::Matrix<double, kUnknowns, 1> b = Eigen::Matrix<double, kUnknowns, 1>::Zero();
  Mat3 R = Mat3::Identity();
  double sw = 0.0, st = 0.0, sv = 0.0, stt = 0.0, stv = 0.0;
  double angle = 0.0;
  std::vector<Mat3> rotations(n);
  std::vector<Vec3> f_centre(n);
  // Sample 0 only marks the epoch (its interval may be a gap); each later
  // sample is an average over (t_{k-1}, t_k], i.e. about the value at the
  // middle of the interval, where the attitude is R_{k-1} Exp(omega_k dt_k / 2)
  // (the end-of-interval R_k would lag the wheel by half a sample: 2 deg at
  // 15 rad/s and 200 Hz).
  rotations[0] = R;
  for (std::size_t k = 1; k < n; ++k) {
    const ImuSample& s = corrected[k];
    const Mat3 R_mid = R * ExpSO3<double>(Vec3(0.5 * s.gyro * s.dt));
    R = R * ExpSO3<double>(Vec3(s.gyro * s.dt));
    angle += axle_b.dot(s.gyro) * s.dt;
    rotations[k] = R_mid;
    const Vec3& w = s.gyro;
    f_centre[k] = s.accel + w.cross(w.cross(l_b));
    Eigen::Matrix<double, 3, kUnknowns> J;
    J.leftCols<3>() = R_mid.transpose();
    J.rightCols<3>() = Mat3::Identity();
    A.noalias() += J.transpose() * J;
    b.noalias() += J.transpose() * f_centre[k];
    // Speed fit at the middle of the sample's interval (rates are averages).
    const double t = s.t - 0.5 * s.dt - t0;
    const double v = inst.WheelSpeed(w);
    sw += 1.0;
    st += t;
    sv += v;
    stt += t * t;
    stv += t * v;
  }
  fix.wheel_angle = std::abs(angle);
  const double ratio = options.specific_force_std / options.offset_prior_std;
  A.bottomRightCorner<3, 3>() += ratio * ratio * Mat3::Identity();
  const Eigen::Matrix<double, kUnknowns, 1> x = A.ldlt().solve(b);
  fix.u_b0 = x.head<3>();
  fix.offset_b = x.tail<3>();
  double ss = 0.0;
  for (std::size_t k = 1; k < n; ++k) {
    ss += (f_centre[k] - rotations[k].transpose() * fix.u_b0 - fix.offset_b).squaredNorm();
  }
  fix.residual_rms = std::sqrt(ss / (3.0 * static_cast<double>(n - 1)));
  const Mat3 R_end = R;
  const double denom = sw * stt - st * st;
  fix.accel = denom > kMinVectorNorm ? (sw * stv - st * sv) / denom : 0.0;
  fix.speed = (sv - fix.accel * st) / sw;
  const double span = corrected.back().t - t0;

  // The fixed-point iterations of the header: a_c^n from the heading and the
  // yaw rate of the current fix.
  const double heading_target = AxleHeading(C_n_b_predicted, axle_b);
  const Vec3 g_n(0.0, 0.0, gravity);
  Mat3 C = C_n_b_predicted;
  for (int it = 0; it < kFixIterations; ++it) {
    Mat3 C_n_v;
    if (!factors::LevelVehicleFromAxle<double>(C, inst.C_w_b(), inst.axle, &C_n_v)) return fix;
    const Vec3 fwd_n = C_n_v.col(0);
    // Yaw rate from the axle's heading change over the window (the rotation
    // about the axle does not move it; robust to a wrong wheel angle of C),
    // less the Earth rate's vertical part.
    const double yaw_rate =
        span > 0.0 ? WrapPi(AxleHeading(C * R_end, axle_b) - AxleHeading(C, axle_b)) / span -
                         omega_ie_n.z()
                   : 0.0;
    fix.yaw_rate = yaw_rate;
    const Vec3 a_n = fix.accel * fwd_n + yaw_rate * fix.speed * Vec3::UnitZ().cross(fwd_n);
    const Vec3 w_n = a_n - g_n;
    // First about the axle (the lost wheel angle: the phase of gravity in the
    // wheel plane), then the remaining small tilt by the minimal rotation.
    const Vec3 w_b = C.transpose() * w_n;
    const Vec3 u_p = fix.u_b0 - axle_b * axle_b.dot(fix.u_b0);
    const Vec3 w_p = w_b - axle_b * axle_b.dot(w_b);
    const double alpha = std::atan2(axle_b.dot(u_p.cross(w_p)), u_p.dot(w_p));
    C = C * ExpSO3<double>(Vec3(axle_b * alpha));
    C = MinimalRotation(C * fix.u_b0, w_n) * C;
    // Restore the axle's heading by a rotation about the gravity vector
    // (-w_n points down, about +z of NED: a positive angle raises the heading).
    const Vec3 down = -w_n.normalized();
    for (int h = 0; h < kFixIterations; ++h) {
      const double d = WrapPi(heading_target - AxleHeading(C, axle_b));
      C = ExpSO3<double>(Vec3(down * d)) * C;
    }
  }
  fix.C_n_b = Orthonormalize(C);
  fix.ok = true;
  return fix;
}

}  // namespace ekf
}  // namespace wheelins
