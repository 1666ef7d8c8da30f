// IMU preintegration; the equations are in preintegration.h.
#include "wheelins/smoother/preintegration.h"

#include <algorithm>
#include <cmath>
#include <sstream>

#include "wheelins/core/error.h"

namespace wheelins {
namespace smoother {

namespace {

using Mat3x12 = Eigen::Matrix<double, 3, kErrDim>;

// Below this angle [rad] the derivative of the Jr^-1 coefficient c uses its
// series (the closed form cancels as 1/theta^3).
constexpr double kJrInvSeriesAngle = 0.05;
// Forward-difference step of the coning/sculling derivatives, as the largest
// change of a sample's angular increment [rad] (preintegration.h: the terms
// are smooth on the scale of the increment; error ~ step / |dtheta|).
constexpr double kCorrectionStep = 1e-8;

std::string SampleWhere(double t) {
  std::ostringstream s;
  s.precision(12);
  s << "IMU sample t = " << t << " s";
  return s.str();
}

// d(Jr^-1(theta) f) / d theta (3 x 3), with Jr^-1 = I + K/2 + c K^2 (rotation.h).
Mat3 DJrInvTimesVec(const Vec3& theta, const Vec3& f) {
  const double x = theta.norm();
  double c, dc;  // c(x) and dc/dx
  if (x < kJrInvSeriesAngle) {
    const double x2 = x * x;
    c = 1.0 / 12.0 + x2 / 720.0 + x2 * x2 / 30240.0;
    dc = x / 360.0 + x2 * x / 7560.0;
  } else {
    const double half = 0.5 * x;
    const double cot = std::cos(half) / std::sin(half);
    const double csc2 = 1.0 / (std::sin(half) * std::sin(half));
    c = 1.0 / (x * x) - cot / (2.0 * x);
    dc = -2.0 / (x * x * x) + (x * csc2 + 2.0 * cot) / (4.0 * x * x);
  }
  const Vec3 kkf = theta * theta.dot(f) - f * (x * x);  // theta x (theta x f)
  Mat3 d = -0.5 * Skew<double>(f) +
           c * (theta.dot(f) * Mat3::Identity() + theta * f.transpose() - 2.0 * f * theta.transpose());
  if (x > 0.0) d += kkf * (dc / x) * theta.transpose();
  return d;
}

// Derivatives of a corrected increment x = (raw - b) / (1 + s) dt with
// respect to the error's bias and scale (diagonal, returned as vectors).
void IncrementDerivatives(const Vec3& corrected_increment, const Vec3& scale, double dt,
                          Vec3* d_d_bias, Vec3* d_d_scale) {
  const Vec3 inv = (Vec3::Ones() + scale).cwiseInverse();
  *d_d_bias = -dt * inv;
  *d_d_scale = -corrected_increment.cwiseProduct(inv);
}

// The gyro columns (kErrBg, kErrSg) of d dtheta / d e for a corrected
// increment dtheta = M^-1 (raw - bg) dt, M = I + diag(sg) + ng (ng held,
// preintegration.h): d / d bg = -M^-1 dt, d / d sg_j = -M^-1 e_j dtheta_j;
// with ng = 0 the diagonal IncrementDerivatives.
void GyroIncrementDerivatives(const ImuErrors& lin, const Vec3& dtheta, double dt, Mat3x12* d) {
  if (lin.ng.isZero(0.0)) {
    Vec3 d_bias, d_scale;
    IncrementDerivatives(dtheta, lin.sg, dt, &d_bias, &d_scale);
    d->middleCols<3>(kErrBg) = d_bias.asDiagonal();
    d->middleCols<3>(kErrSg) = d_scale.asDiagonal();
    return;
  }
  Mat3 M = lin.ng;
  M.diagonal() += Vec3::Ones() + lin.sg;
  const Mat3 M_inv = M.inverse();
  d->middleCols<3>(kErrBg) = -dt * M_inv;
  d->middleCols<3>(kErrSg) = -M_inv * dtheta.asDiagonal();
}

}  // namespace

void ImuHistory::Push(const ImuSample& raw) {
  if (size >= 1) prev2 = prev;
  prev = raw;
  size = std::min(size + 1, 2);
}

Preintegration::Preintegration(const PreintegrationParams& params, double t_start,
                               const ImuErrors& lin, const ImuHistory& history)
    : params_(params), t_start_(t_start), t_end_(t_start), lin_(lin), history_(history) {
  if (!std::isfinite(t_start)) {
    throw InputError("", SampleWhere(t_start), "the preintegration start time is not finite");
  }
  Reset();
}

void Preintegration::Reset() {
  dR_ = Mat3::Identity();
  dv_ = dp_ = Yv_ = Yp_ = Vec3::Zero();
  s1_ = S1_ = 0.0;
  cov_.setZero();
  jac_.setZero();
  have_prev_ = 0;
  prev_dtheta_ = prev2_dtheta_ = Vec3::Zero();
  d_prev_dtheta_.setZero();
  d_prev2_dtheta_.setZero();
  t_prev_ = t_start_;
  // The history's increments, corrected at the linearisation point (samples
  // with dt <= 0 are skipped, as Mechanization::Propagate skips them).
  const ImuSample* hist[2] = {nullptr, nullptr};
  if (history_.size >= 2) hist[0] = &history_.prev2;
  if (history_.size >= 1) hist[1] = &history_.prev;
  for (const ImuSample* h : hist) {
    if (h == nullptr || !(h->dt > 0.0) || !h->gyro.allFinite()) continue;
    const ImuSample c = lin_.Correct(*h);
    const Vec3 dtheta = c.gyro * h->dt;
    prev2_dtheta_ = prev_dtheta_;
    d_prev2_dtheta_ = d_prev_dtheta_;
    prev_dtheta_ = dtheta;
    d_prev_dtheta_.setZero();
    GyroIncrementDerivatives(lin_, dtheta, h->dt, &d_prev_dtheta_);
    have_prev_ = std::min(have_prev_ + 1, 2);
  }
}

void Preintegration::Add(const ImuSample& raw) {
  if (!std::isfinite(raw.t) || !raw.gyro.allFinite() || !raw.accel.allFinite()) {
    throw InputError("", SampleWhere(raw.t), "non-finite IMU sample in a preintegration interval");
  }
  const double dt = raw.t - t_end_;
  if (!(dt > 0.0)) {
    std::ostringstream what;
    what.precision(12);
    what << "IMU sample time does not increase (previous t = " << t_end_ << " s)";
    throw InputError("", SampleWhere(raw.t), what.str());
  }
  ImuSample s = raw;
  s.dt = dt;
  samples_.push_back(s);
  Integrate(s);
  t_end_ = s.t;
}

void Preintegration::Integrate(const ImuSample& raw) {
  const double dt = raw.t - t_prev_;
  const ImuSample c = lin_.Correct(raw);
  const Vec3 dtheta = c.gyro * dt;
  const Vec3 dvel = c.accel * dt;

  // Derivatives of the corrected increments with respect to the errors.
  Vec3 dvel_d_ba, dvel_d_sa;
  IncrementDerivatives(dvel, lin_.sa, dt, &dvel_d_ba, &dvel_d_sa);
  Mat3x12 d_dtheta = Mat3x12::Zero();
  GyroIncrementDerivatives(lin_, dtheta, dt, &d_dtheta);
  Mat3x12 d_dvel = Mat3x12::Zero();
  d_dvel.middleCols<3>(kErrBa) = dvel_d_ba.asDiagonal();
  d_dvel.middleCols<3>(kErrSa) = dvel_d_sa.asDiagonal();

  // The increment algorithm of Mechanization::Propagate.
  auto coning = [&](const Vec3& p2, const Vec3& p1, const Vec3& th) -> Vec3 {
    if (have_prev_ >= 2) return ConingCorrection3(p2, p1, th);
    if (have_prev_ == 1) return ConingCorrection(p1, th);
    return Vec3::Zero();
  };
  auto sculling = [&](const Vec3& p1, const Vec3& th, const Vec3& dv) -> Vec3 {
    if (have_prev_ >= 1) return SpinScullingCorrection(p1, th, dv);
    return Vec3::Zero();
  };
  const Vec3 cone = coning(prev2_dtheta_, prev_dtheta_, dtheta);
  const Vec3 scull = sculling(prev_dtheta_, dtheta, dvel);
  const Vec3 phi = dtheta + cone;
  const Mat3 jr_inv = RightJacobianInverseSO3<double>(dtheta);
  const Vec3 u = jr_inv * dvel + scull;

  // d phi / d e and d u / d e (preintegration.h, "First-order correction").
  const Mat3 d_jrinv_f = DJrInvTimesVec(dtheta, dvel);
  Mat3x12 d_phi = d_dtheta;
  Mat3x12 d_u = d_jrinv_f * d_dtheta + jr_inv * d_dvel;
  // Sculling is linear in dvel: its matrix from unit vectors.
  Mat3 scull_dvel = Mat3::Zero();
  if (have_prev_ >= 1) {
    for (int a = 0; a < 3; ++a) scull_dvel.col(a) = SpinScullingCorrection(prev_dtheta_, dtheta, Vec3::Unit(a));
    d_u += scull_dvel * d_dvel;
  }
  // Gyro-error directions (bg, sg): forward differences of the coning and
  // sculling terms through dtheta_{k-2..k}.
  if (have_prev_ >= 1) {
    for (int col : {kErrBg, kErrBg + 1, kErrBg + 2, kErrSg, kErrSg + 1, kErrSg + 2}) {
      const Vec3 v0 = d_dtheta.col(col), v1 = d_prev_dtheta_.col(col), v2 = d_prev2_dtheta_.col(col);
      const double scale = std::max({v0.norm(), v1.norm(), v2.norm()});
      if (!(scale > 0.0)) continue;
      const double h = kCorrectionStep / scale;
      const Vec3 th_h = dtheta + h * v0, p1_h = prev_dtheta_ + h * v1, p2_h = prev2_dtheta_ + h * v2;
      d_phi.col(col) += (coning(p2_h, p1_h, th_h) - cone) / h;
      d_u.col(col) += (sculling(p1_h, th_h, dvel) - scull) / h;
    }
  }

  // Earth-rotation accumulators (preintegration.h), before the deltas move.
  const double tau_prev = t_prev_ - t_start_;
  const Vec3 a = dR_ * u;
  if (params_.mechanization.earth_rotation) {
    const Vec3 Yv_old = Yv_;
    const double s1_old = s1_;
    Yv_ += (tau_prev + 0.5 * dt) * a + 2.0 * dt * dv_;
    s1_ += dt * tau_prev;
    Yp_ += 0.5 * dt * (Yv_old + Yv_);
    S1_ += 0.5 * dt * (s1_old + s1_);
  }

  // Error-state transition A and noise input B (preintegration.h).
  const Mat3 exp_phi = ExpSO3<double>(phi);
  const Mat3 dR_u_x = dR_ * Skew<double>(u);
  const Mat3 jr_phi = RightJacobianSO3<double>(phi);

  // Bias Jacobians (p first: it uses the old v and phi rows).
  const Mat3x12 J_phi_old = jac_.middleRows<3>(kPreintAtt);
  const Mat3x12 d_a = -dR_u_x * J_phi_old + dR_ * d_u;
  jac_.middleRows<3>(kPreintPos) += jac_.middleRows<3>(kPreintVel) * dt + 0.5 * dt * d_a;
  jac_.middleRows<3>(kPreintVel) += d_a;
  jac_.middleRows<3>(kPreintAtt) = exp_phi.transpose() * J_phi_old + jr_phi * d_phi;

  // Covariance, block-wise (A is sparse; B Q B^T is two rank-3 terms):
  // T = A Sigma (rows), Sigma = T A^T (columns).
  {
    using Rows = Eigen::Matrix<double, 3, kPreintDim>;
    using Cols = Eigen::Matrix<double, kPreintDim, 3>;
    const Rows S_p = cov_.middleRows<3>(kPreintPos), S_v = cov_.middleRows<3>(kPreintVel),
               S_a = cov_.middleRows<3>(kPreintAtt);
    const Rows M_Sa = dR_u_x.lazyProduct(S_a);
    cov_.middleRows<3>(kPreintPos) = S_p + dt * S_v - (0.5 * dt) * M_Sa;
    cov_.middleRows<3>(kPreintVel) = S_v - M_Sa;
    cov_.middleRows<3>(kPreintAtt) = exp_phi.transpose().lazyProduct(S_a);
    const Cols T_p = cov_.middleCols<3>(kPreintPos), T_v = cov_.middleCols<3>(kPreintVel),
               T_a = cov_.middleCols<3>(kPreintAtt);
    const Cols Ta_Mt = T_a.lazyProduct(dR_u_x.transpose());
    cov_.middleCols<3>(kPreintPos) = T_p + dt * T_v - (0.5 * dt) * Ta_Mt;
    cov_.middleCols<3>(kPreintVel) = T_v - Ta_Mt;
    cov_.middleCols<3>(kPreintAtt) = T_a.lazyProduct(exp_phi);
    Cols Bg, Ba;  // noise inputs of n_g and n_a (preintegration.h)
    const Mat3 dv_dg = dR_ * d_jrinv_f;
    const Mat3 dv_da = dR_ * (jr_inv + scull_dvel);
    Bg << 0.5 * dt * dv_dg, dv_dg, jr_phi;
    Ba << 0.5 * dt * dv_da, dv_da, Mat3::Zero();
    const double qg = params_.noise.arw * params_.noise.arw * dt;
    const double qa = params_.noise.vrw * params_.noise.vrw * dt;
    cov_.noalias() += qg * Bg.lazyProduct(Bg.transpose());
    cov_.noalias() += qa * Ba.lazyProduct(Ba.transpose());
  }
  cov_.block<3, 3>(kPreintPos, kPreintPos).diagonal().array() +=
      params_.integration_std * params_.integration_std * dt;
  cov_ = 0.5 * (cov_ + cov_.transpose()).eval();

  // Deltas.
  dp_ += dv_ * dt + 0.5 * dt * a;
  dv_ += a;
  dR_ = Orthonormalize(dR_ * exp_phi);

  // History for the next sample.
  prev2_dtheta_ = prev_dtheta_;
  d_prev2_dtheta_ = d_prev_dtheta_;
  prev_dtheta_ = dtheta;
  d_prev_dtheta_ = d_dtheta;
  have_prev_ = std::min(have_prev_ + 1, 2);
  t_prev_ = raw.t;
}

void Preintegration::Reintegrate(const ImuErrors& new_lin) {
  lin_ = new_lin;
  Reset();
  for (const ImuSample& s : samples_) Integrate(s);
}

bool Preintegration::NeedsReintegration(const ImuErrors& current) const {
  auto past = [](const Vec3& a, const Vec3& b, double threshold) {
    return threshold > 0.0 && (a - b).cwiseAbs().maxCoeff() > threshold;
  };
  return past(current.bg, lin_.bg, params_.reintegrate_threshold_bg) ||
         past(current.ba, lin_.ba, params_.reintegrate_threshold_ba) ||
         past(current.sg, lin_.sg, params_.reintegrate_threshold_sg) ||
         past(current.sa, lin_.sa, params_.reintegrate_threshold_sa);
}

Eigen::Matrix<double, kErrDim, 1> Preintegration::ErrorDifference(const ImuErrors& e) const {
  Eigen::Matrix<double, kErrDim, 1> de;
  de.segment<3>(kErrBg) = e.bg - lin_.bg;
  de.segment<3>(kErrBa) = e.ba - lin_.ba;
  de.segment<3>(kErrSg) = e.sg - lin_.sg;
  de.segment<3>(kErrSa) = e.sa - lin_.sa;
  return de;
}

Vec3 Preintegration::CorrectedDeltaP(const ImuErrors& e) const {
  return dp_ + jac_.middleRows<3>(kPreintPos) * ErrorDifference(e);
}
Vec3 Preintegration::CorrectedDeltaV(const ImuErrors& e) const {
  return dv_ + jac_.middleRows<3>(kPreintVel) * ErrorDifference(e);
}
Mat3 Preintegration::CorrectedDeltaR(const ImuErrors& e) const {
  return dR_ * ExpSO3<double>(Vec3(jac_.middleRows<3>(kPreintAtt) * ErrorDifference(e)));
}

NavState Preintegration::Predict(const NavState& start_i, const ImuErrors& errors) const {
  if (samples_.empty()) {
    std::ostringstream where;
    where.precision(12);
    where << "preintegration t = " << t_start_ << " s";
    throw InputError("", where.str(), "interval without IMU samples");
  }
  const double Dt = dt();
  const Vec3 g_n = params_.mechanization.g_n();
  const Vec3 w = params_.mechanization.omega_ie_n();
  const Mat3 R_i = start_i.C_n_b();
  NavState end;
  end.t = t_end_;
  end.p_n = start_i.p_n + start_i.v_n * Dt + 0.5 * g_n * Dt * Dt + R_i * CorrectedDeltaP(errors) -
            w.cross(R_i * Yp_ + start_i.v_n * Dt * Dt + 2.0 * g_n * S1_);
  end.v_n = start_i.v_n + g_n * Dt + R_i * CorrectedDeltaV(errors) -
            w.cross(R_i * Yv_ + 2.0 * start_i.v_n * Dt + 2.0 * g_n * s1_);
  const Mat3 E = ExpSO3<double>(Vec3(-w * Dt));
  end.q_n_b = Quat(Orthonormalize(E * R_i * CorrectedDeltaR(errors)));
  return end;
}

ImuHistory Preintegration::EndHistory() const {
  ImuHistory h = history_;
  for (const ImuSample& s : samples_) h.Push(s);
  return h;
}

}  // namespace smoother
}  // namespace wheelins
