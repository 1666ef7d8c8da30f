// IMU preintegration between two smoother nodes i and j, on the same
// increment algorithm as the strapdown mechanization (three-sample coning
// ConingCorrection3, the Jr^-1 rotation of the specific-force increment and
// SpinScullingCorrection; wheelins/core/mechanization.h), so that the deltas
// reproduce the mechanization exactly on a wheel spinning at 15-25 rad/s,
// where the textbook mid-point preintegration (VINS-Mono, GTSAM) shows a
// spurious specific force of (omega dt)^2 g / 6.
//
// Frames, signs, units: wheelins/core/conventions.h (n local-level NED fixed
// at the start point, b the IMU axes, C_n_b rotates b to n; samples hold the
// rates AVERAGED over (t_{k-1}, t_k]; measured = (1 + s) true + b).
//
// ---------------------------------------------------------------------------
// Deltas (in the i-body frame, i.e. the IMU axes at t_i = t_start)
// ---------------------------------------------------------------------------
// Samples k = 1..N with t_0 = t_i, dt_k = t_k - t_{k-1}, tau_k = t_k - t_i,
// corrected with the LINEARISATION errors e0 = (bg0, ba0, sg0, sa0) and the
// HELD gyro non-orthogonality N = e0.ng (ImuErrors::Correct: omega =
// (I + diag(sg0) + N)^-1 (raw - bg0); N is zero unless the front end
// estimates its spin-axis column, ekf.estimate_gyro_axle_coupling: it is no
// column of the Jacobians below, Reintegrate takes it from its argument and
// ImuFactor passes the held one): dtheta_k = omega_k dt_k, dvel_k = f_k dt_k. Exactly as
// Mechanization::Propagate:
//   phi_k  = dtheta_k + ConingCorrection3(dtheta_{k-2}, dtheta_{k-1}, dtheta_k)
//            (ConingCorrection with one previous sample, nothing with none;
//             the history before t_i, see ImuHistory, counts: a node boundary
//             does not restart the coning terms)
//   u_k    = Jr^-1(dtheta_k) dvel_k + SpinScullingCorrection(dtheta_{k-1}, dtheta_k, dvel_k)
//   a_k    = dR_{k-1} u_k                           (velocity increment in i-body)
//   dR_k   = dR_{k-1} Exp(phi_k),                   dR_0 = I
//   dv_k   = dv_{k-1} + a_k,                        dv_0 = 0
//   dp_k   = dp_{k-1} + dv_{k-1} dt_k + a_k dt_k / 2,  dp_0 = 0
// With R_i = C_n_b(t_i), Dt = t_j - t_i, g^n = [0, 0, g], omega_ie^n = 0
// (Earth rotation off) the end state is exactly the mechanization's:
//   R_j = R_i dR,   v_j = v_i + g^n Dt + R_i dv,
//   p_j = p_i + v_i Dt + g^n Dt^2 / 2 + R_i dp
// (the mechanization's trapezoid integrates g^n tau exactly).
//
// ---------------------------------------------------------------------------
// Earth rotation ("refined" preintegration, Tang et al., IEEE Sensors J.
// 2022), switched by MechanizationOptions::earth_rotation (config key
// mechanization.earth_rotation, the EKF's)
// ---------------------------------------------------------------------------
// The mechanization rotates the attitude by Exp(-omega_ie^n dt_k) each step,
// rotates the specific-force increment by (I - [zeta_k x] / 2) (zeta_k =
// omega_ie^n dt_k) and adds the Coriolis term -2 omega_ie^n x v_{k-1} dt_k.
// With w = omega_ie^n constant (n fixed) the attitude is exact,
//   R_j = Exp(-w Dt) R_i dR,
// and, to first order in w (the neglected terms are O(|w| Dt)^2 ~ 5e-9
// relative for Dt = 1 s), with m_k = tau_{k-1} + dt_k / 2:
//   v_j = v_i + g^n Dt + R_i dv - w x (R_i Yv + 2 v_i Dt + 2 g^n s1)
//   p_j = p_i + v_i Dt + g^n Dt^2/2 + R_i dp - w x (R_i Yp + v_i Dt^2 + 2 g^n S1)
//   Yv = sum_k (m_k a_k + 2 dt_k dv_{k-1})   (i-body, [m])
//   Yp = trapezoid of Yv over the samples     (i-body, [m s])
//   s1 = sum_k dt_k tau_{k-1},  S1 = trapezoid of s1  ([s^2], [s^3])
// Yv, Yp are held at the linearisation point (their bias sensitivity times
// |w| is below 1e-4 of the bias correction itself; Reintegrate refreshes
// them). The transport rate is zero here, as in the mechanization: n is a
// local-level frame FIXED at the start point (conventions.h), not a frame
// that follows the vehicle over the ellipsoid; over a 10 km route this
// ignores a rotation of n of 10 km / 6.4e3 km = 1.6e-3 rad, consistently in
// the EKF, the mechanization and this factor.
//
// ---------------------------------------------------------------------------
// Noise and covariance (9 x 9, white noise only)
// ---------------------------------------------------------------------------
// Error state of the deltas xi = [d_p, d_v, d_phi] (indices kPreintPos,
// kPreintVel, kPreintAtt), with the measured deltas
//   dp~ = dp + d_p,  dv~ = dv + d_v,  dR~ = dR Exp(d_phi)   (right perturbation).
// The sample noise is white: dtheta_k gets n_g with variance arw^2 dt_k per
// axis, dvel_k gets n_a with variance vrw^2 dt_k (ImuNoise; the EKF's Q_d).
// Per sample, xi_k = A_k xi_{k-1} + B_k [n_g; n_a] with
//   A_k: d_phi <- Exp(phi_k)^T d_phi
//        d_v   <- d_v - dR_{k-1} [u_k x] d_phi
//        d_p   <- d_p + d_v dt_k - dR_{k-1} [u_k x] d_phi dt_k / 2
//   B_k: d_phi from n_g: Jr(phi_k);  d_v from n_a: dR_{k-1} Jr^-1(dtheta_k),
//        d_v from n_g: dR_{k-1} d(Jr^-1(dtheta) dvel)/d dtheta;  d_p: dt_k / 2 times d_v's
//   Sigma_k = A_k Sigma_{k-1} A_k^T + B_k Q_k B_k^T,  Q_k = diag(arw^2, vrw^2) dt_k,
//   plus integration_std^2 dt_k on d_p (PreintegrationParams).
// The coning and sculling terms' share of the noise (they are differences of
// consecutive samples, of relative size |omega dt| / 12) is left out of B_k.
// The bias and scale-factor random processes are NOT in Sigma: they are the
// Gauss-Markov factors between nodes (imu_error_factor.h), and within an
// interval the errors are node i's (constant).
//
// ---------------------------------------------------------------------------
// First-order correction for the IMU errors
// ---------------------------------------------------------------------------
// For errors e = e0 + de, de = [d_bg, d_ba, d_sg, d_sa] (12, indices kErrBg,
// kErrBa, kErrSg, kErrSa):
//   dp(e) ~ dp + J_p de,  dv(e) ~ dv + J_v de,  dR(e) ~ dR Exp(J_phi de)
// with J (9 x 12, rows kPreintPos/Vel/Att) propagated per sample as xi above,
// driven by the exact derivatives of phi_k and u_k with respect to the errors
// (d dtheta_j / d bg = -dt_j / (1 + sg), d dtheta_j / d sg = -dt_j omega_j /
// (1 + sg) per axis; with a held N, -M^-1 dt_j and -M^-1 e_a dtheta_j,a,
// M = I + diag(sg) + N; likewise for dvel, ba, sa; d Jr^-1(x) f / dx in closed
// form), the coning and sculling terms included through their dependence on
// dtheta_{k-2..k} (they matter at the 1e-5 level on a turning wheel) by a
// forward difference in the six gyro-error directions (step 1e-8 rad on the
// increments: its error is ~1e-7 of terms that are themselves ~1e-5 of the
// Jacobian; sculling is linear in dvel and is differentiated exactly). Without estimate_scale the sg, sa columns
// are still computed (cheap) but the caller holds sg, sa constant.
//
// ---------------------------------------------------------------------------
// Re-integration rule
// ---------------------------------------------------------------------------
// The first-order correction leaves an error O(|de|^2). ImuFactor
// re-integrates the samples at node i's current errors whenever, on any axis,
//   |bg - bg0| > reintegrate_threshold_bg  or  |ba - ba0| > ..._ba  or
//   |sg - sg0| > ..._sg  or  |sa - sa0| > ..._sa   (a threshold <= 0: never
//   for that error), and Reintegrate(e) may be called at any time.
// docs/smoother.md ("IMU preintegration") measures what this buys on a
// spinning wheel.
//
// ---------------------------------------------------------------------------
// Bad input
// ---------------------------------------------------------------------------
// Add() throws wheelins::InputError naming the sample time for a non-finite
// sample or a time that does not increase (dt <= 0); Predict(), and
// ImuFactor::Create() throw InputError for an interval without samples.
#pragma once

#include <Eigen/Core>
#include <vector>

#include "wheelins/core/config.h"
#include "wheelins/core/mechanization.h"
#include "wheelins/core/types.h"

namespace wheelins {
namespace smoother {

// Rows / columns of the 9 x 9 delta covariance and of the Jacobians.
constexpr int kPreintPos = 0;
constexpr int kPreintVel = 3;
constexpr int kPreintAtt = 6;
constexpr int kPreintDim = 9;
// Columns of the error Jacobians (the IMU errors of node i).
constexpr int kErrBg = 0;
constexpr int kErrBa = 3;
constexpr int kErrSg = 6;
constexpr int kErrSa = 9;
constexpr int kErrDim = 12;

using PreintCovariance = Eigen::Matrix<double, kPreintDim, kPreintDim>;
using PreintJacobian = Eigen::Matrix<double, kPreintDim, kErrDim>;
using Mat93 = Eigen::Matrix<double, kPreintDim, 3>;

struct PreintegrationParams {
  // Gravity, Earth rotation (earth_rotation, latitude): as the mechanization.
  MechanizationOptions mechanization;
  // White noise (arw, vrw) for the covariance; the Gauss-Markov part is for
  // imu_error_factor.h.
  ImuNoise noise;
  // Whether the caller estimates sg, sa (else it holds their blocks constant;
  // the factor is the same).
  bool estimate_scale = true;
  // Re-integration thresholds on |e - e0| per axis (a value <= 0 disables
  // automatic re-integration for that error). Defaults: docs/smoother.md.
  double reintegrate_threshold_bg = 1.0e-3;  // [rad/s] (~0.06 deg/s)
  double reintegrate_threshold_ba = 1.0e-2;  // [m/s^2]
  double reintegrate_threshold_sg = 1.0e-3;  // [-] (1000 ppm)
  double reintegrate_threshold_sa = 1.0e-3;  // [-]
  // White-noise density added to the position delta for the integration
  // error of the trapezoid (GTSAM's integrationCovariance); it keeps the
  // covariance of a one-sample interval (where d_p = d_v dt / 2 exactly)
  // positive definite. Far below the VRW's share for any real IMU.
  double integration_std = 1.0e-6;  // [m/sqrt(s)]
};

// The raw samples just before t_start (at most two), so that the first
// samples of an interval get the same coning and sculling terms as the
// continuous mechanization. size = 0 after a gap or at the start.
struct ImuHistory {
  int size = 0;        // 0, 1 or 2
  ImuSample prev2;     // the sample before prev (used when size == 2)
  ImuSample prev;      // the last sample at or before t_start (size >= 1)
  // Append a raw sample (keeps the last two).
  void Push(const ImuSample& raw);
};

class Preintegration {
 public:
  // t_start: the time of node i [s]; lin: node i's IMU errors at which the
  // samples are corrected; history: the raw samples before t_start.
  Preintegration(const PreintegrationParams& params, double t_start, const ImuErrors& lin,
                 const ImuHistory& history = ImuHistory());

  // A raw sample with t > t_end() (rates over (t_end(), t]). Throws
  // InputError naming the time for a non-finite value or dt <= 0.
  void Add(const ImuSample& raw);

  // Re-integrate every sample at new linearisation errors.
  void Reintegrate(const ImuErrors& new_lin);
  // True if `current` is past a re-integration threshold from lin().
  bool NeedsReintegration(const ImuErrors& current) const;

  double t_start() const { return t_start_; }
  double t_end() const { return t_end_; }
  double dt() const { return t_end_ - t_start_; }
  int num_samples() const { return static_cast<int>(samples_.size()); }
  const ImuErrors& lin() const { return lin_; }
  const PreintegrationParams& params() const { return params_; }

  // Deltas at the linearisation point, in the i-body frame (header comment).
  const Vec3& delta_p() const { return dp_; }   // [m]
  const Vec3& delta_v() const { return dv_; }   // [m/s]
  const Mat3& delta_R() const { return dR_; }   // rotates j-body to i-body
  Quat delta_q() const { return Quat(dR_).normalized(); }
  // First-order corrected deltas at errors e (header comment).
  Vec3 CorrectedDeltaP(const ImuErrors& e) const;
  Vec3 CorrectedDeltaV(const ImuErrors& e) const;
  Mat3 CorrectedDeltaR(const ImuErrors& e) const;
  // de = e - lin() stacked [bg, ba, sg, sa].
  Eigen::Matrix<double, kErrDim, 1> ErrorDifference(const ImuErrors& e) const;

  // Earth-rotation terms (header comment; zero when earth_rotation is off).
  const Vec3& earth_Yv() const { return Yv_; }  // [m]
  const Vec3& earth_Yp() const { return Yp_; }  // [m s]
  double earth_s1() const { return s1_; }       // [s^2]
  double earth_S1() const { return S1_; }       // [s^3]

  // 9 x 9 covariance of [d_p, d_v, d_phi].
  const PreintCovariance& covariance() const { return cov_; }
  // 9 x 12 Jacobian of [dp, dv, phi] with respect to [bg, ba, sg, sa].
  const PreintJacobian& jacobian() const { return jac_; }
  Mat93 d_delta_d_bg() const { return jac_.middleCols<3>(kErrBg); }
  Mat93 d_delta_d_ba() const { return jac_.middleCols<3>(kErrBa); }
  Mat93 d_delta_d_sg() const { return jac_.middleCols<3>(kErrSg); }
  Mat93 d_delta_d_sa() const { return jac_.middleCols<3>(kErrSa); }

  // The end state at t_end from node i's state, with the first-order error
  // correction (initial guesses, tests). Throws InputError without samples.
  NavState Predict(const NavState& start_i, const ImuErrors& errors) const;

  // The history for the next interval (the last two raw samples).
  ImuHistory EndHistory() const;

 private:
  void Reset();
  void Integrate(const ImuSample& raw);

  PreintegrationParams params_;
  double t_start_ = 0.0;
  double t_end_ = 0.0;
  ImuErrors lin_;
  ImuHistory history_;
  std::vector<ImuSample> samples_;  // raw, for Reintegrate

  // Running state (header comment).
  Mat3 dR_ = Mat3::Identity();
  Vec3 dv_ = Vec3::Zero();
  Vec3 dp_ = Vec3::Zero();
  Vec3 Yv_ = Vec3::Zero();
  Vec3 Yp_ = Vec3::Zero();
  double s1_ = 0.0;
  double S1_ = 0.0;
  PreintCovariance cov_ = PreintCovariance::Zero();
  PreintJacobian jac_ = PreintJacobian::Zero();
  // Corrected increments of the two previous samples (coning / sculling).
  Vec3 prev_dtheta_ = Vec3::Zero();
  Vec3 prev2_dtheta_ = Vec3::Zero();
  Eigen::Matrix<double, 3, kErrDim> d_prev_dtheta_ = Eigen::Matrix<double, 3, kErrDim>::Zero();
  Eigen::Matrix<double, 3, kErrDim> d_prev2_dtheta_ = Eigen::Matrix<double, 3, kErrDim>::Zero();
  int have_prev_ = 0;  // how many previous increments are known (0..2)
  double t_prev_ = 0.0;  // time of the last integrated sample
};

}  // namespace smoother
}  // namespace wheelins
