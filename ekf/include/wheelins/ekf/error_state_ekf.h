// The Wheel-INS error-state EKF core: nominal-state propagation, covariance
// propagation with the paper's F and G (Appendix), measurement update with
// chi-square gating (Joseph form), closed-loop feedback.
//
// Frames, signs, units: wheelins/core/conventions.h. Error state, layout and
// perturbation: wheelins/factors/error_state.h, i.e.
//   dx = [dr^n, dv^n, phi, d_bg, d_ba, d_sg, d_sa] (indices kPos ... kSa),
//   x_true = x_hat (+) dx  (p += dr, v += dv, C_n_b = Exp(phi) C_n_b_hat,
//                           b += d_b, s += d_s),
// dx is the CORRECTION of the estimate. The paper writes dr, dv as
// "estimate minus truth"; in the correction convention its F becomes
// F_corr = S F_paper S with S = diag(-I, -I, I, I, I, I, I), which only flips
// the signs of the blocks that couple {dr, dv} with the other states:
//
//   d(dr)/dt  = dv
//   d(dv)/dt  = -(f^n x) phi - C_n_b d_ba - C_n_b diag(f^b) d_sa  - C_n_b w_a
//   d(phi)/dt =             - C_n_b d_bg - C_n_b diag(w^b) d_sg  - C_n_b w_g
//   d(d_x)/dt = -d_x / T + w_x   (x = bg, ba, sg, sa: first-order
//                                 Gauss-Markov, paper eq. 8)
// with f^b, w^b the error-corrected sample (ImuErrors::Correct) and f^n =
// C_n_b f^b. C_n_b is the mid-interval attitude (C_n_b(k-1) + C_n_b(k)) / 2
// rather than the original program's C_n_b(k-1): at wheel rates the IMU
// turns 0.08-0.2 rad per sample and the start-of-interval attitude makes an
// O(omega dt) error in every block of Phi (the mean is second-order
// accurate; its departure from orthonormality is O((omega dt)^2)). Earth rotation and the
// transport rate are left out of F as in the paper (eq. 7) even when the
// mechanization includes Earth rotation (a 7e-5 rad/s coupling).
// The bias and scale columns carry the exact factors 1 / (1 + s_hat) of the
// error correction (true = (measured - b) / (1 + s)), which the paper drops;
// they are the same linearisation the measurement models get by autodiff.
// With a gyro non-orthogonality N_hat (ImuErrors::ng) the gyro correction is
// true = M^-1 (measured - b_g), M = I + diag(s_g) + N_hat, and Dg below is
// M^-1 (= diag(1 / (1 + s_g)) for N_hat = 0).
//
// Optional gyro axle-coupling states d_k at kNg (layout 23,
// factors/error_state.h: N = N_hat + sum_k d_k u_k a^T): d(true w)/d d_k =
// -M^-1 u_k (a . w), so
//   d(phi)/dt += - C_n_b M^-1 u_k (a . w^b) d_k,   k = 0, 1,
//   d(d_k)/dt  = 0   (random constants: no driving noise, Phi = 1),
// the axle rate a . w^b (25-40 rad/s on a car) times the two axes it leaks
// into. No noise drives them: a sensor's non-orthogonality is a constant of
// its build (what drifts with temperature is far below what 2 Hz wheel
// updates resolve).
//
// Discretisation over one IMU interval dt (stated as the issue asks):
//   Phi = I + F dt for the navigation rows (first order), except the
//         Gauss-Markov diagonal blocks, which use the exact exp(-dt/T);
//   Q_d = G q G^T dt (first order, rectangular rule), i.e.
//         Q_vv = vrw^2 dt I, Q_phiphi = arw^2 dt I (C q C^T = q for the
//         isotropic densities of ImuNoise), and for each Gauss-Markov
//         process the exact discrete driving variance
//         sigma^2 (1 - exp(-2 dt / T)) (= 2 sigma^2 dt / T to first order,
//         paper eq. 8), which keeps the steady-state variance at sigma^2.
// P <- Phi P Phi^T + Q_d is evaluated block-wise using the sparsity of F
// (row operations P <- Phi P, then column operations P <- P Phi^T; no dense
// 21x21x21 product), about 2.5k multiply-adds per sample.
//
// The IMU-error estimates are held constant between updates (as the
// original program and KF-GINS do); their error decays as Gauss-Markov.
//
// Update, for a model residual r = h(x_hat) - z with H = dr/d dx and noise
// covariance R (m x m, m <= kMaxMeasurementDim):
//   S = H P H^T + R,  NIS = r^T S^-1 r,  gate: reject if NIS > threshold
//   K = P H^T S^-1,   dx = -K r,
//   P <- (I - K H) P (I - K H)^T + K R K^T   (Joseph form), then
//   P <- (P + P^T) / 2, and x <- x (+) dx (factors::ApplyCorrection).
// First-estimate transition (optional, set_first_estimate_jacobians; off by
// default, docs/ekf.md "First-estimate Jacobians"). A rotation of the whole
// navigation solution by theta about the vertical u (the heading, which no
// wheel, NHC, ZUPT or ZIHR update observes) is, in this error state, the
// direction
//   N(x) = [u x p^n; u x v^n; u; 0]   (dr, dv, phi; IMU errors 0),
// and every H of the model layer annihilates N(x_hat) at the estimate it is
// evaluated at (the residuals are invariant to that rotation). Phi maps
// N(x_k) to N(x_k+1) along the nominal trajectory (first order in dt). An
// update moves p and v by dx_p, dx_v, so the transition that follows it
// starts from N(x_k|k), not from the N(x_k|k-1) that H_k annihilated: the
// filter gains information along a direction the data do not observe (the
// EKF inconsistency of Huang, Mourikis and Roumeliotis). The first-estimate
// transition evaluates the transition out of an update epoch at the
// prior estimate x_k|k-1 (what H_k used), which in these coordinates is
// Phi_FEJ = Phi(x_k|k) T_k with
//   T_k = I + E,  E(pos, att) = -[dx_p x],  E(vel, att) = -[dx_v x]
// (T_k N(x_k|k-1) = N(x_k|k) exactly; it is the Jacobian from the
// right-invariant error [dr + p x phi; dv + v x phi; phi] at x_k|k-1 to the
// error at x_k|k). It is applied to P right after the update:
// P <- T_k P T_k^T (the state correction itself is unchanged).
// Cross-covariance link (the stacked several-IMU EKF, vehicle_ekf.h): an
// observer told of every change this filter makes to its P, so that the
// cross-covariances P_ij between its error state x_i and other filters'
// x_j follow the joint filter over [x_i; x_j]:
//   Predict:  P_ij <- Phi_i P_ij              (ApplyTransition)
//   Update of a measurement of x_i alone (H = [H_i 0], S, K_i as above):
//             K_j = P_ji H_i^T S^-1,  x_j <- x_j (+) (-K_j r),
//             P_ij <- (I - K_i H_i) P_ij,  P_jk <- P_jk - K_j S K_k^T
//             (the joint Joseph form with the optimal gain; P_ii is the
//             single filter's, unchanged)
//   ScaleCovariance(lambda): P_ij <- sqrt(lambda) P_ij (x_i scaled)
//   Initialize / ResetNavigation / ResetImuErrors: the re-initialised rows
//             of P_ij become zero (uncorrelated).
// Without a link (the default) nothing else is computed: the single-IMU
// filter's results are unchanged.
// States outside the layout (15: no scale factors; 9: no IMU errors) are
// kept at zero variance and zero driving noise, which is algebraically the
// same as leaving them out: their rows of P, K and dx stay exactly zero.
#pragma once

#include <Eigen/Core>
#include <cstdint>

#include "wheelins/core/config.h"
#include "wheelins/core/mechanization.h"
#include "wheelins/core/types.h"
#include "wheelins/factors/error_state.h"
#include "wheelins/frontend/measurement.h"

namespace wheelins {
namespace ekf {

constexpr int kStateMax = factors::kMaxDim;
constexpr int kMaxMeasurementDim = frontend::kMaxMeasurementDim;
using StateVector = Eigen::Matrix<double, kStateMax, 1>;
using Covariance = Eigen::Matrix<double, kStateMax, kStateMax>;
// m x kStateMax with m <= kMaxMeasurementDim, no heap allocation
// (frontend/measurement.h: what a measurement's Linearize fills).
using frontend::MeasCovariance;
using frontend::MeasJacobian;
using frontend::MeasVector;
// A gain: kStateMax x m, m <= kMaxMeasurementDim.
using MeasGain = Eigen::Matrix<double, kStateMax, Eigen::Dynamic, 0, kStateMax, kMaxMeasurementDim>;

// Initial standard deviations of the error state (SI).
struct InitialStd {
  Vec3 position = Vec3::Constant(0.1);                // [m]
  Vec3 velocity = Vec3::Constant(0.1);                // [m/s]
  Vec3 attitude = Vec3::Constant(1.0 * kDegToRad);    // phi, n axes [rad]
  Vec3 gyro_bias = Vec3::Zero();                      // [rad/s]
  Vec3 accel_bias = Vec3::Zero();                     // [m/s^2]
  Vec3 gyro_scale = Vec3::Zero();                     // [-]
  Vec3 accel_scale = Vec3::Zero();                    // [-]
  double gyro_axle_coupling = 0.0;                    // each d_k at kNg [rad]
};

struct UpdateResult {
  bool accepted = false;
  double nis = 0.0;        // normalised innovation squared r^T S^-1 r
  double threshold = 0.0;  // gate used (<= 0: no gate)
};

class ErrorStateEkf;

// The observer of the header comment ("Cross-covariance link").
class CovarianceLink {
 public:
  virtual ~CovarianceLink() = default;
  // After Predict's propagation of P (ekf.ApplyTransition gives Phi_i).
  virtual void Propagated(const ErrorStateEkf& ekf) = 0;
  // After an accepted Update (P_ii and x_i already updated): the
  // measurement's r, H (m x kStateMax, zero outside the layout), S and
  // this filter's gain K_i.
  virtual void Updated(const ErrorStateEkf& ekf, const MeasVector& r, const MeasJacobian& H,
                       const MeasCovariance& S, const MeasGain& K) = 0;
  // P_ii <- factor P_ii.
  virtual void Scaled(const ErrorStateEkf& ekf, double factor) = 0;
  // The rows [first, first + count) of x_i became uncorrelated with the rest.
  virtual void Decorrelated(const ErrorStateEkf& ekf, int first, int count) = 0;
};

// Phi of one IMU interval (the non-zero blocks of F, header comment).
struct Transition {
  double dt = 0.0;
  double gm_decay = 1.0;  // exp(-dt / T)
  Mat3 F_va = Mat3::Zero(), F_vba = Mat3::Zero(), F_vsa = Mat3::Zero();
  Mat3 F_abg = Mat3::Zero(), F_asg = Mat3::Zero();
  Eigen::Matrix<double, 3, factors::kNgDim> F_ang = Eigen::Matrix<double, 3, factors::kNgDim>::Zero();
};

class ErrorStateEkf {
 public:
  ErrorStateEkf(const MechanizationOptions& mechanization, const ImuNoise& noise,
                const factors::ErrorStateLayout& layout);

  // Sets the nominal state, the IMU-error estimates and P0 = diag(std^2)
  // (the entries of states outside the layout are set to zero).
  void Initialize(const NavState& nav, const ImuErrors& errors, const InitialStd& std);
  // Same with a full covariance (entries outside the layout are zeroed).
  void Initialize(const NavState& nav, const ImuErrors& errors, const Covariance& P0);

  // One IMU interval (t_nav, raw.t]: corrects `raw` with the current IMU
  // errors, advances the nominal state with Mechanization and propagates P.
  // after_gap: forget the coning memory first (a gap in the data).
  void Predict(const ImuSample& raw, bool after_gap = false);

  // Measurement update (see the header comment). H has layout().dim or
  // kStateMax columns (extra columns are ignored). gate <= 0: no gating.
  UpdateResult Update(const MeasVector& r, const MeasJacobian& H, const MeasCovariance& R,
                      double gate);

  const NavState& nav() const { return nav_; }
  const ImuErrors& errors() const { return errors_; }
  const Covariance& P() const { return P_; }
  // The last error-corrected IMU sample (what the mechanization used).
  const ImuSample& corrected() const { return corrected_; }
  const factors::ErrorStateLayout& layout() const { return layout_; }
  const Mechanization& mechanization() const { return mech_; }
  // Number of updates after which P had a non-positive diagonal entry of a
  // carried state (repaired by symmetrisation and a floor); 0 in a healthy run.
  std::int64_t covariance_repairs() const { return covariance_repairs_; }

  // P(index + i, index + i) += variance(i), i = 0..2 (a block of the layout).
  void AddVariance(int index, const Vec3& variance);
  // P <- factor P (factor >= 1: covariance inflation, wheel_ins_filter.h
  // "consistency inflation").
  void ScaleCovariance(double factor) {
    P_ *= factor;
    if (link_ != nullptr) link_->Scaled(*this, factor);
  }
  // The link of the header comment (null: none, the default; not owned).
  void set_covariance_link(CovarianceLink* link) { link_ = link; }
  // X <- Phi X with Phi of the last Predict's interval (X has this filter's
  // layout in its rows; any columns): the cross-covariance propagation.
  void ApplyTransition(Covariance* X) const;
  // A correction of the state from outside (the joint update of several
  // filters, vehicle_ekf.h): x <- x (+) dx; P is not changed.
  void Correct(const StateVector& dx);
  // Replaces P (symmetrised; entries outside the layout zeroed). The link is
  // not told (its owner sets P).
  void SetCovariance(const Covariance& P);
  // The first-estimate transition of the header comment (default false).
  void set_first_estimate_jacobians(bool on) { first_estimate_jacobians_ = on; }
  // P <- T P T^T with T of the header comment for the corrections dp^n, dv^n
  // (public for its test).
  void TransportAfterCorrection(const Vec3& dp_n, const Vec3& dv_n);

  // Replaces the nominal state (e.g. for tests); P is kept.
  void SetNav(const NavState& nav) { nav_ = nav; }

  // Re-initialisation of the navigation state (after a gap or a divergence,
  // wheel_ins_filter.h): nav replaces the nominal state, the mechanization's
  // coning memory is cleared, and the position, velocity and attitude blocks
  // of P become P_pp, P_vv, P_att, uncorrelated with each other and with the
  // IMU-error states (whose blocks are kept).
  void ResetNavigation(const NavState& nav, const Mat3& P_pp, const Mat3& P_vv, const Mat3& P_att);
  // Re-initialisation of the IMU-error estimates (after a divergence): the
  // estimates become `errors`, their blocks of P diag(std^2) of the
  // IMU-error members of `std` (the axle coupling included), uncorrelated
  // with every other state.
  void ResetImuErrors(const ImuErrors& errors, const InitialStd& std);

 private:
  void PropagateCovariance(const Mat3& C_n_b, const Vec3& f_b, const Vec3& w_b, double dt);
  // X <- Phi X over the first `cols` columns (row operations of Phi).
  void TransitionRows(const Transition& t, int cols, Covariance* X) const;
  // M^-1 of the header (d true gyro / d measured).
  Mat3 GyroCorrectionInverse() const;
  void ZeroOutsideLayout();

  Mechanization mech_;
  ImuNoise noise_;
  factors::ErrorStateLayout layout_;
  NavState nav_;
  ImuErrors errors_;
  Covariance P_ = Covariance::Zero();
  ImuSample corrected_;
  std::int64_t covariance_repairs_ = 0;
  bool first_estimate_jacobians_ = false;
  Transition transition_;  // of the last propagated interval
  CovarianceLink* link_ = nullptr;
};

}  // namespace ekf
}  // namespace wheelins
