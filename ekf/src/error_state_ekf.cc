// The EKF core; the equations and the discretisation are in error_state_ekf.h.
#include "wheelins/ekf/error_state_ekf.h"

#include <Eigen/Cholesky>
#include <Eigen/LU>
#include <cmath>

namespace wheelins {
namespace ekf {

using factors::kAtt;
using factors::kBa;
using factors::kBg;
using factors::kNg;
using factors::kNgDim;
using factors::kPos;
using factors::kSa;
using factors::kSg;
using factors::kVel;

namespace {
constexpr int kBlock = 3;
// Floor for a variance that rounding drove to <= 0 after an update.
constexpr double kVarianceFloor = 1e-30;
}  // namespace

ErrorStateEkf::ErrorStateEkf(const MechanizationOptions& mechanization, const ImuNoise& noise,
                             const factors::ErrorStateLayout& layout)
    : mech_(mechanization), noise_(noise), layout_(layout) {}

void ErrorStateEkf::Initialize(const NavState& nav, const ImuErrors& errors,
                               const InitialStd& std) {
  Covariance P0 = Covariance::Zero();
  auto set = [&P0](int index, const Vec3& sigma) {
    P0.block<kBlock, kBlock>(index, index) = sigma.cwiseAbs2().asDiagonal();
  };
  set(kPos, std.position);
  set(kVel, std.velocity);
  set(kAtt, std.attitude);
  set(kBg, std.gyro_bias);
  set(kBa, std.accel_bias);
  set(kSg, std.gyro_scale);
  set(kSa, std.accel_scale);
  for (int k = 0; k < kNgDim; ++k) P0(kNg + k, kNg + k) = std.gyro_axle_coupling * std.gyro_axle_coupling;
  Initialize(nav, errors, P0);
}

void ErrorStateEkf::Initialize(const NavState& nav, const ImuErrors& errors,
                               const Covariance& P0) {
  nav_ = nav;
  errors_ = errors;
  P_ = 0.5 * (P0 + P0.transpose());
  ZeroOutsideLayout();
  mech_.Reset();
  corrected_ = ImuSample();
  corrected_.t = nav.t;
  if (link_ != nullptr) link_->Decorrelated(*this, 0, kStateMax);
}

void ErrorStateEkf::ZeroOutsideLayout() {
  const int n = layout_.dim;
  if (n >= kStateMax) return;
  P_.bottomRows(kStateMax - n).setZero();
  P_.rightCols(kStateMax - n).setZero();
}

void ErrorStateEkf::Predict(const ImuSample& raw, bool after_gap) {
  if (after_gap) mech_.Reset();
  const double dt = raw.t - nav_.t;
  corrected_ = errors_.Correct(raw);
  const Mat3 C_n_b_prev = nav_.C_n_b();  // start of the interval
  mech_.Propagate(corrected_, &nav_);
  if (!(dt > 0.0)) return;
  // Mid-interval attitude (header): a wheel turns 0.08-0.2 rad per sample.
  const Mat3 C_n_b_mid = 0.5 * (C_n_b_prev + nav_.C_n_b());
  PropagateCovariance(C_n_b_mid, corrected_.accel, corrected_.gyro, dt);
  if (link_ != nullptr) link_->Propagated(*this);
}

Mat3 ErrorStateEkf::GyroCorrectionInverse() const {
  if (errors_.ng.isZero(0.0)) return (Vec3::Ones() + errors_.sg).cwiseInverse().asDiagonal();
  Mat3 M = errors_.ng;
  M.diagonal() += Vec3::Ones() + errors_.sg;
  return M.inverse();
}

namespace {
// The Gauss-Markov states (bg, ba, sg, sa) are contiguous, so each decay is
// one block of rows and one of columns: [first, end).
struct GmRange {
  int first = 0, end = 0;
  bool any = false;
};
GmRange GmBlocks(const factors::ErrorStateLayout& layout) {
  static_assert(kBa == kBg + kBlock && kSg == kBa + kBlock && kSa == kSg + kBlock,
                "the Gauss-Markov blocks are contiguous (factors/error_state.h)");
  GmRange r;
  r.first = layout.has_bias ? kBg : kSg;
  r.end = layout.has_scale ? kSa + kBlock : kBa + kBlock;
  r.any = layout.has_bias || layout.has_scale;
  return r;
}
}  // namespace

void ErrorStateEkf::TransitionRows(const Transition& t, int cols, Covariance* X) const {
  // Each new row block uses only old rows below it, so the order pos, vel,
  // att, then the GM rows is safe in place.
  const bool bias = layout_.has_bias;
  const bool scale = layout_.has_scale;
  const bool coupling = layout_.has_axle_coupling;
  const double dt = t.dt;
  auto rows = [X, cols](int index) { return X->block(index, 0, kBlock, cols); };
  rows(kPos) += dt * rows(kVel);
  {
    Eigen::Matrix<double, kBlock, Eigen::Dynamic, 0, kBlock, kStateMax> d = t.F_va * rows(kAtt);
    if (bias) d.noalias() += t.F_vba * rows(kBa);
    if (scale) d.noalias() += t.F_vsa * rows(kSa);
    rows(kVel) += dt * d;
  }
  if (bias) {
    Eigen::Matrix<double, kBlock, Eigen::Dynamic, 0, kBlock, kStateMax> d = t.F_abg * rows(kBg);
    if (scale) d.noalias() += t.F_asg * rows(kSg);
    if (coupling) d.noalias() += t.F_ang * X->block(kNg, 0, kNgDim, cols);
    rows(kAtt) += dt * d;
  }
  const GmRange gm = GmBlocks(layout_);
  if (gm.any) X->block(gm.first, 0, gm.end - gm.first, cols) *= t.gm_decay;
}

void ErrorStateEkf::ApplyTransition(Covariance* X) const { TransitionRows(transition_, kStateMax, X); }

void ErrorStateEkf::Correct(const StateVector& dx) {
  const Eigen::VectorXd dx_layout = dx.head(layout_.dim);
  factors::ApplyCorrection(dx_layout, layout_, &nav_, &errors_);
}

void ErrorStateEkf::SetCovariance(const Covariance& P) {
  P_ = 0.5 * (P + P.transpose());
  ZeroOutsideLayout();
}

void ErrorStateEkf::PropagateCovariance(const Mat3& C_n_b, const Vec3& f_b, const Vec3& w_b,
                                        double dt) {
  // Non-zero blocks of F (correction convention, header comment):
  //   F(pos,vel) = I
  //   F(vel,att) = -(f^n x)      F(vel,ba) = -C Da   F(vel,sa) = -C diag(f^b) Da
  //   F(att,bg)  = -C Dg         F(att,sg) = -C Dg diag(w^b)
  //   F(att,ng)  = -C Dg [u_0 u_1] (a . w^b)      (axle coupling, 3 x 2)
  //   (Dg = M^-1 = diag(1 / (1 + s_g_hat)) without N_hat,
  //    Da = diag(1 / (1 + s_a_hat)))
  //   F(x,x)     = -I / T        for x in bg, ba, sg, sa; 0 for ng.
  const bool bias = layout_.has_bias;
  const bool scale = layout_.has_scale;
  const bool coupling = layout_.has_axle_coupling;
  // The 1 / (1 + s_hat) factors: d(corrected)/d(b) = -1/(1+s), d/d(s) =
  // -corrected/(1+s) (ImuErrors::Correct), dropped by the paper (s ~ 1e-3).
  const Mat3 Dg = GyroCorrectionInverse();
  const Vec3 inv_sa = (Vec3::Ones() + errors_.sa).cwiseInverse();
  Transition& t = transition_;
  t.dt = dt;
  t.F_va = -Skew<double>(C_n_b * f_b);
  t.F_vba = -C_n_b * inv_sa.asDiagonal();
  t.F_vsa = -C_n_b * f_b.cwiseProduct(inv_sa).asDiagonal();
  t.F_abg = -C_n_b * Dg;
  t.F_asg = t.F_abg * w_b.asDiagonal();
  t.F_ang.setZero();
  if (coupling) {
    const factors::AxleCoupling& c = layout_.coupling;
    const double spin = c.axle_b.dot(w_b);
    for (int k = 0; k < kNgDim; ++k) t.F_ang.col(k) = t.F_abg * c.across_b[k] * spin;
  }
  const double T = noise_.corr_time;
  t.gm_decay = std::exp(-dt / T);  // exact Phi of each GM block
  const int n = layout_.dim;
  // Row operations: P <- Phi P.
  TransitionRows(t, n, &P_);

  // Column operations: P <- P Phi^T (the transposed blocks).
  auto cols = [this, n](int index) { return P_.block(0, index, n, kBlock); };
  cols(kPos) += dt * cols(kVel);
  {
    Eigen::Matrix<double, Eigen::Dynamic, kBlock, 0, kStateMax, kBlock> d =
        cols(kAtt) * t.F_va.transpose();
    if (bias) d.noalias() += cols(kBa) * t.F_vba.transpose();
    if (scale) d.noalias() += cols(kSa) * t.F_vsa.transpose();
    cols(kVel) += dt * d;
  }
  if (bias) {
    Eigen::Matrix<double, Eigen::Dynamic, kBlock, 0, kStateMax, kBlock> d =
        cols(kBg) * t.F_abg.transpose();
    if (scale) d.noalias() += cols(kSg) * t.F_asg.transpose();
    if (coupling) d.noalias() += P_.block(0, kNg, n, kNgDim) * t.F_ang.transpose();
    cols(kAtt) += dt * d;
  }
  const GmRange gm = GmBlocks(layout_);
  if (gm.any) P_.block(0, gm.first, n, gm.end - gm.first) *= t.gm_decay;

  // Q_d = G q G^T dt (diagonal blocks only, see the header).
  const double q_vel = noise_.vrw * noise_.vrw * dt;
  const double q_att = noise_.arw * noise_.arw * dt;
  const double gm_factor = 1.0 - std::exp(-2.0 * dt / T);
  for (int i = 0; i < kBlock; ++i) {
    P_(kVel + i, kVel + i) += q_vel;
    P_(kAtt + i, kAtt + i) += q_att;
    if (bias) {
      P_(kBg + i, kBg + i) += noise_.gb_std * noise_.gb_std * gm_factor;
      P_(kBa + i, kBa + i) += noise_.ab_std * noise_.ab_std * gm_factor;
    }
    if (scale) {
      P_(kSg + i, kSg + i) += noise_.gs_std * noise_.gs_std * gm_factor;
      P_(kSa + i, kSa + i) += noise_.as_std * noise_.as_std * gm_factor;
    }
  }
}

void ErrorStateEkf::ResetNavigation(const NavState& nav, const Mat3& P_pp, const Mat3& P_vv,
                                    const Mat3& P_att) {
  nav_ = nav;
  mech_.Reset();
  corrected_.t = nav.t;
  P_.middleRows(kPos, kAtt + kBlock - kPos).setZero();
  P_.middleCols(kPos, kAtt + kBlock - kPos).setZero();
  P_.block<kBlock, kBlock>(kPos, kPos) = 0.5 * (P_pp + P_pp.transpose());
  P_.block<kBlock, kBlock>(kVel, kVel) = 0.5 * (P_vv + P_vv.transpose());
  P_.block<kBlock, kBlock>(kAtt, kAtt) = 0.5 * (P_att + P_att.transpose());
  if (link_ != nullptr) link_->Decorrelated(*this, kPos, kAtt + kBlock - kPos);
}

void ErrorStateEkf::ResetImuErrors(const ImuErrors& errors, const InitialStd& std) {
  errors_ = errors;
  const int first = kBg;
  P_.middleRows(first, kStateMax - first).setZero();
  P_.middleCols(first, kStateMax - first).setZero();
  auto set = [this](int index, const Vec3& sigma) {
    P_.block<kBlock, kBlock>(index, index) = sigma.cwiseAbs2().asDiagonal();
  };
  set(kBg, std.gyro_bias);
  set(kBa, std.accel_bias);
  set(kSg, std.gyro_scale);
  set(kSa, std.accel_scale);
  for (int k = 0; k < kNgDim; ++k) P_(kNg + k, kNg + k) = std.gyro_axle_coupling * std.gyro_axle_coupling;
  ZeroOutsideLayout();
  if (link_ != nullptr) link_->Decorrelated(*this, first, kStateMax - first);
}

void ErrorStateEkf::TransportAfterCorrection(const Vec3& dp_n, const Vec3& dv_n) {
  // T = I + E, E(pos, att) = -[dp x], E(vel, att) = -[dv x] (header).
  // Row operations P <- T P (the attitude rows are unchanged), then column
  // operations P <- P T^T.
  const int n = layout_.dim;
  const Mat3 E_pa = -Skew<double>(dp_n);
  const Mat3 E_va = -Skew<double>(dv_n);
  const Eigen::Matrix<double, kBlock, Eigen::Dynamic, 0, kBlock, kStateMax> att_rows =
      P_.block(kAtt, 0, kBlock, n);
  P_.block(kPos, 0, kBlock, n).noalias() += E_pa * att_rows;
  P_.block(kVel, 0, kBlock, n).noalias() += E_va * att_rows;
  const Eigen::Matrix<double, Eigen::Dynamic, kBlock, 0, kStateMax, kBlock> att_cols =
      P_.block(0, kAtt, n, kBlock);
  P_.block(0, kPos, n, kBlock).noalias() += att_cols * E_pa.transpose();
  P_.block(0, kVel, n, kBlock).noalias() += att_cols * E_va.transpose();
  P_ = (0.5 * (P_ + P_.transpose())).eval();
}

void ErrorStateEkf::AddVariance(int index, const Vec3& variance) {
  if (index + kBlock > layout_.dim) return;
  for (int i = 0; i < kBlock; ++i) P_(index + i, index + i) += variance(i);
}

UpdateResult ErrorStateEkf::Update(const MeasVector& r, const MeasJacobian& H_in,
                                   const MeasCovariance& R, double gate) {
  UpdateResult result;
  result.threshold = gate;
  const int m = static_cast<int>(r.size());
  const int n = layout_.dim;
  MeasJacobian H = MeasJacobian::Zero(m, kStateMax);
  H.leftCols(n) = H_in.leftCols(n);

  const Eigen::Matrix<double, kStateMax, Eigen::Dynamic, 0, kStateMax, kMaxMeasurementDim> PHt =
      P_ * H.transpose();
  MeasCovariance S = H * PHt + R;
  S = 0.5 * (S + S.transpose()).eval();
  const Eigen::LLT<MeasCovariance> llt(S);
  if (llt.info() != Eigen::Success) return result;  // not positive definite: reject
  result.nis = r.dot(llt.solve(r));
  if (gate > 0.0 && !(result.nis <= gate)) return result;

  // K = P H^T S^-1 (S symmetric: K^T = S^-1 H P).
  const MeasGain K = llt.solve(PHt.transpose()).transpose();
  const StateVector dx = -K * r;
  Covariance IKH = Covariance::Identity();
  IKH.noalias() -= K * H;
  Covariance P_new = IKH * P_ * IKH.transpose();
  P_new.noalias() += K * R * K.transpose();
  P_ = 0.5 * (P_new + P_new.transpose());
  ZeroOutsideLayout();
  bool repaired = false;
  for (int i = 0; i < n; ++i) {
    if (!(P_(i, i) > 0.0)) {
      P_(i, i) = kVarianceFloor;
      repaired = true;
    }
  }
  if (repaired) ++covariance_repairs_;

  const Eigen::VectorXd dx_layout = dx.head(n);
  factors::ApplyCorrection(dx_layout, layout_, &nav_, &errors_);
  if (first_estimate_jacobians_) {
    TransportAfterCorrection(dx.segment<kBlock>(kPos), dx.segment<kBlock>(kVel));
  }
  if (link_ != nullptr) link_->Updated(*this, r, H, S, K);
  result.accepted = true;
  return result;
}

}  // namespace ekf
}  // namespace wheelins
