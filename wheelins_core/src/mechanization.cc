// Strapdown mechanization; the equations are in mechanization.h.
#include "wheelins/core/mechanization.h"

#include <complex>

namespace wheelins {

namespace {
// Below this increment angle [rad] the coefficients of ConingCorrection use
// their series (error O(theta^4), avoids the cancellation in s1 - 1/s1).
constexpr double kConingSeriesAngle = 1e-2;
// Coefficient of the second-order axial term of ConingCorrection (1/180,
// mechanization.h).
constexpr double kSecondOrderAxialCoeff = 1.0 / 180.0;
// ConingCorrection3 uses its closed-form coefficients between these spin
// angles [rad] (below: their series, error O(theta^3) relative; at and
// above pi: the two-sample ConingCorrection, the 2x2 system degenerates
// towards 2 pi).
constexpr double kThreeSampleSeriesAngle = 1e-2;
constexpr double kThreeSampleMaxAngle = kPi;
// Series coefficients of c1, c2 (mechanization.h): c1 = kC1Re theta^2 + i
// theta / 8, c2 = -kC1Re theta^2 - i theta / 24.
constexpr double kC1Re = 37.0 / 720.0;
constexpr double kC1Im = 1.0 / 8.0;
constexpr double kC2Im = -1.0 / 24.0;

using Complex = std::complex<double>;

// Antiderivatives of exp(-i theta tau) and tau exp(-i theta tau) in tau.
Complex F0(double theta, double tau) {
  return std::exp(Complex(0.0, -theta * tau)) / Complex(0.0, -theta);
}
Complex F1(double theta, double tau) {
  return std::exp(Complex(0.0, -theta * tau)) * Complex(1.0 / (theta * theta), tau / theta);
}

// The complex number c acting on a vector x perpendicular to the unit axis
// e: Re(c) x + Im(c) e x x (i is the quarter turn about e).
Vec3 ApplyComplex(const Complex& c, const Vec3& e, const Vec3& x) {
  return c.real() * x + c.imag() * e.cross(x);
}
}  // namespace

Vec3 ConingCorrection(const Vec3& dtheta_prev, const Vec3& dtheta) {
  const double theta = dtheta.norm();
  double a, b;  // correction = a K d + b K^2 d (mechanization.h)
  if (theta < kConingSeriesAngle) {
    const double theta2 = theta * theta;
    a = 1.0 / 12.0 - theta2 / 360.0;
    b = -(1.0 / 24.0 + theta2 / 480.0);
  } else {
    const double x = 0.5 * theta;
    const double sin_x = std::sin(x);
    const double s1 = x / sin_x;
    const double g = theta * (s1 - 1.0 / s1) / (4.0 * sin_x * sin_x);
    a = g * std::cos(x) / theta;
    b = -g * sin_x / (theta * theta);
  }
  const Vec3 d = dtheta - dtheta_prev;
  const Vec3 Kd = dtheta.cross(d);
  // Second-order (in the turn) term along the spin axis (mechanization.h):
  // -|d_perp|^2 dtheta / 180, d_perp the part of d perpendicular to dtheta.
  const double theta2 = theta * theta;
  const Vec3 d_perp = theta2 > 0.0 ? Vec3(d - dtheta * (dtheta.dot(d) / theta2)) : d;
  return a * Kd + b * dtheta.cross(Kd) - (d_perp.squaredNorm() * kSecondOrderAxialCoeff) * dtheta;
}

Vec3 ConingCorrection3(const Vec3& dtheta_prev2, const Vec3& dtheta_prev, const Vec3& dtheta) {
  const double theta = dtheta.norm();
  if (!(theta > 0.0) || theta >= kThreeSampleMaxAngle) {
    return ConingCorrection(dtheta_prev, dtheta);
  }
  const Vec3 e = dtheta / theta;
  auto perp = [&e](const Vec3& x) { return Vec3(x - e * e.dot(x)); };
  const Vec3 d1 = perp(dtheta - dtheta_prev);
  const Vec3 d2 = perp(dtheta_prev - dtheta_prev2);
  Complex c1, c2;
  if (theta < kThreeSampleSeriesAngle) {
    const double theta2 = theta * theta;
    c1 = Complex(kC1Re * theta2, kC1Im * theta);
    c2 = Complex(-kC1Re * theta2, kC2Im * theta);
  } else {
    // Intervals k: tau in [0, 1], k-1: [-1, 0], k-2: [-2, -1] (mechanization.h).
    const Complex I0k = F0(theta, 1.0) - F0(theta, 0.0);
    const Complex I0k1 = F0(theta, 0.0) - F0(theta, -1.0);
    const Complex I0k2 = F0(theta, -1.0) - F0(theta, -2.0);
    const Complex I1k = F1(theta, 1.0) - F1(theta, 0.0);
    const Complex I1k1 = F1(theta, 0.0) - F1(theta, -1.0);
    const Complex I1k2 = F1(theta, -1.0) - F1(theta, -2.0);
    const Complex jl_inv = Complex(0.0, theta) / (std::exp(Complex(0.0, theta)) - 1.0);
    const Complex a11 = I0k - I0k1, a12 = I1k - I1k1, a21 = I0k1 - I0k2, a22 = I1k1 - I1k2;
    const Complex det = a11 * a22 - a12 * a21;
    const Complex cA = jl_inv - I0k, cB = 0.5 * jl_inv - I1k;
    c1 = (cA * a22 - cB * a21) / det;
    c2 = (cB * a11 - cA * a12) / det;
  }
  const Vec3 d = dtheta - dtheta_prev;
  const Vec3 d_perp = perp(d);
  return ApplyComplex(c1, e, d1) + ApplyComplex(c2, e, d2) -
         (d_perp.squaredNorm() * kSecondOrderAxialCoeff) * dtheta;
}

Vec3 SpinScullingCorrection(const Vec3& dtheta_prev, const Vec3& dtheta, const Vec3& dvel) {
  const Vec3 d = dtheta - dtheta_prev;
  const double theta2 = dtheta.squaredNorm();
  // Split d into the change of the spin rate (along dtheta_k) and the turn
  // of the rate axis (perpendicular to it).
  const Vec3 d_axial = theta2 > 0.0 ? Vec3(dtheta * (dtheta.dot(d) / theta2)) : d;
  const Vec3 d_perp = d - d_axial;
  const Vec3 e_perp = d_perp.cross(dvel);
  const Vec3 e_perp_axial =
      theta2 > 0.0 ? Vec3(dtheta * (dtheta.dot(e_perp) / theta2)) : Vec3::Zero();
  return -d_axial.cross(dvel) / 12.0 + e_perp_axial / 12.0 - e_perp / 6.0;
}

Vec3 MechanizationOptions::omega_ie_n() const {
  if (!earth_rotation) return Vec3::Zero();
  return kEarthRate * Vec3(std::cos(latitude), 0.0, -std::sin(latitude));
}

Mechanization::Mechanization(const MechanizationOptions& options)
    : options_(options), omega_ie_n_(options.omega_ie_n()) {}

void Mechanization::Propagate(const ImuSample& sample, NavState* state) {
  const double dt = sample.t - state->t;
  if (!(dt > 0.0)) {  // nothing to integrate (repeated or first sample)
    state->t = sample.t;
    return;
  }
  const Vec3 dtheta = sample.gyro * dt;
  const Vec3 dvel = sample.accel * dt;

  Vec3 phi = dtheta;
  if (have_prev2_) {
    phi += ConingCorrection3(prev2_dtheta_, prev_dtheta_, dtheta);
  } else if (have_prev_) {
    phi += ConingCorrection(prev_dtheta_, dtheta);
  }

  const Mat3 C_n_b_prev = state->C_n_b();
  Vec3 dv_b = RightJacobianInverseSO3<double>(dtheta) * dvel;
  if (have_prev_) dv_b += SpinScullingCorrection(prev_dtheta_, dtheta, dvel);
  Vec3 dv_f_n = C_n_b_prev * dv_b;

  Quat q_new = state->q_n_b * QuatFromRotVec(phi);
  if (options_.earth_rotation) {
    const Vec3 zeta = omega_ie_n_ * dt;
    q_new = QuatFromRotVec(-zeta) * q_new;
    dv_f_n -= 0.5 * zeta.cross(dv_f_n);
  }

  const Vec3 v_prev = state->v_n;
  const Vec3 coriolis = -2.0 * omega_ie_n_.cross(v_prev);
  state->v_n = v_prev + dv_f_n + (options_.g_n() + coriolis) * dt;
  state->p_n += 0.5 * (v_prev + state->v_n) * dt;
  state->q_n_b = q_new.normalized();
  state->t = sample.t;

  prev2_dtheta_ = prev_dtheta_;
  have_prev2_ = have_prev_;
  prev_dtheta_ = dtheta;
  have_prev_ = true;
}

}  // namespace wheelins
