// Tests of the EKF core (ekf/error_state_ekf.h): the block-wise covariance
// propagation equals the dense Phi P Phi^T + Q_d built from the paper's
// Appendix F and G; F matches numeric differentiation of the mechanization;
// the update keeps P symmetric positive definite, gates outliers, and
// leaves the states outside a reduced layout untouched.
#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>
#include <random>

#include "support/ekf_core_inputs.h"
#include "wheelins/ekf/chi_square.h"
#include "wheelins/ekf/error_state_ekf.h"

namespace wheelins {
namespace ekf {
namespace {

using factors::kAtt;
using factors::kBa;
using factors::kBg;
using factors::kPos;
using factors::kSa;
using factors::kSg;
using factors::kVel;

constexpr double kDt = 0.005;  // 200 Hz

using testsupport::RandomCovariance;
using testsupport::TestNoise;

NavState MovingState() {
  NavState s;
  s.t = 10.0;
  s.p_n = Vec3(3.0, -2.0, 0.1);
  s.v_n = Vec3(1.2, 0.7, -0.05);
  s.q_n_b = QuatFromEuler(Vec3(0.7, 0.1, 2.0));
  return s;
}

ImuSample WheelSample(double t) {
  ImuSample s;
  s.t = t;
  s.dt = kDt;
  s.gyro = Vec3(-15.0, 0.2, -0.3);  // a wheel spinning about x
  s.accel = Vec3(0.3, -6.1, -7.4);
  return s;
}

// The paper's F (Appendix), "estimate minus truth" for dr, dv, dense.
Eigen::Matrix<double, kStateMax, kStateMax> PaperF(const Mat3& C, const Vec3& f_b,
                                                    const Vec3& w_b, double T) {
  Eigen::Matrix<double, kStateMax, kStateMax> F = Eigen::Matrix<double, kStateMax, kStateMax>::Zero();
  F.block<3, 3>(kPos, kVel) = Mat3::Identity();
  F.block<3, 3>(kVel, kAtt) = Skew<double>(C * f_b);  // A
  F.block<3, 3>(kVel, kBa) = C;
  F.block<3, 3>(kVel, kSa) = C * f_b.asDiagonal();    // B
  F.block<3, 3>(kAtt, kBg) = -C;
  F.block<3, 3>(kAtt, kSg) = -C * w_b.asDiagonal();   // D
  for (int k : {kBg, kBa, kSg, kSa}) F.block<3, 3>(k, k) = -Mat3::Identity() / T;
  return F;
}

TEST(EkfCore, BlockPropagationEqualsDensePaperForm) {
  std::mt19937 rng(7);
  const ImuNoise noise = TestNoise();
  MechanizationOptions mech;
  ErrorStateEkf ekf(mech, noise, factors::ErrorStateLayout::Full());
  const NavState x0 = MovingState();
  ImuErrors e0;
  e0.bg = Vec3(1e-3, -2e-3, 5e-4);
  e0.sa = Vec3(1e-3, 0.0, -1e-3);
  ekf.Initialize(x0, e0, RandomCovariance(&rng));
  const Covariance P0 = ekf.P();  // zero outside the 21 states of the layout
  const ImuSample raw = WheelSample(x0.t + kDt);
  ekf.Predict(raw);

  // Dense reference: Phi = I + F_corr dt with F_corr = S F_paper S, the GM
  // blocks exp(-dt/T); G from the Appendix (S G for the correction sign).
  const ImuSample c = e0.Correct(raw);
  NavState x1 = x0;
  Mechanization(mech).Propagate(c, &x1);
  const Mat3 C = 0.5 * (x0.C_n_b() + x1.C_n_b());  // mid-interval attitude
  Eigen::Matrix<double, kStateMax, kStateMax> S = Eigen::Matrix<double, kStateMax, kStateMax>::Identity();
  S.block<6, 6>(kPos, kPos) *= -1.0;
  Eigen::Matrix<double, kStateMax, kStateMax> F =
      S * PaperF(C, c.accel, c.gyro, noise.corr_time) * S;
  // The exact 1 / (1 + s_hat) factors of the bias and scale columns.
  const Mat3 Dg = (Vec3::Ones() + e0.sg).cwiseInverse().asDiagonal();
  const Mat3 Da = (Vec3::Ones() + e0.sa).cwiseInverse().asDiagonal();
  F.block<3, 3>(kVel, kBa) *= Da;
  F.block<3, 3>(kVel, kSa) *= Da;
  F.block<3, 3>(kAtt, kBg) *= Dg;
  F.block<3, 3>(kAtt, kSg) *= Dg;
  Eigen::Matrix<double, kStateMax, kStateMax> Phi =
      Eigen::Matrix<double, kStateMax, kStateMax>::Identity() + F * kDt;
  for (int k : {kBg, kBa, kSg, kSa})
    Phi.block<3, 3>(k, k) = Mat3::Identity() * std::exp(-kDt / noise.corr_time);
  constexpr int kNoise = 18;
  Eigen::Matrix<double, kStateMax, kNoise> G = Eigen::Matrix<double, kStateMax, kNoise>::Zero();
  // Paper: C_b^n w_a in the dv row, -C_b^n w_g in the phi row; any
  // rotation gives C q C^T = q for isotropic densities.
  const Mat3 C_noise = x0.C_n_b();
  G.block<3, 3>(kVel, 0) = C_noise;
  G.block<3, 3>(kAtt, 3) = -C_noise;
  for (int i = 0; i < 4; ++i) G.block<3, 3>(kBg + 3 * i, 6 + 3 * i) = Mat3::Identity();
  G = S * G;
  Eigen::Matrix<double, kNoise, 1> q;
  const double gm = (1.0 - std::exp(-2.0 * kDt / noise.corr_time)) / kDt;
  q << Vec3::Constant(noise.vrw * noise.vrw), Vec3::Constant(noise.arw * noise.arw),
      Vec3::Constant(noise.gb_std * noise.gb_std * gm), Vec3::Constant(noise.ab_std * noise.ab_std * gm),
      Vec3::Constant(noise.gs_std * noise.gs_std * gm), Vec3::Constant(noise.as_std * noise.as_std * gm);
  const Covariance Qd = G * q.asDiagonal() * G.transpose() * kDt;
  const Covariance P_ref = Phi * P0 * Phi.transpose() + Qd;
  EXPECT_LT((ekf.P() - P_ref).cwiseAbs().maxCoeff(), 1e-12 * P_ref.cwiseAbs().maxCoeff());
  EXPECT_LT((ekf.P() - ekf.P().transpose()).cwiseAbs().maxCoeff(), 1e-15);
}

// F against numeric differentiation of the error dynamics: over a very
// short interval dt (so that Phi = I + F dt to within (|F| dt)^2), the
// filter's Phi column j must equal the central difference of the
// mechanization propagated from x_hat (+) (+-h e_j), measured by (-) (the
// correction convention of factors/error_state.h).
// The same with the gyro axle-coupling states (23, factors/error_state.h)
// and a non-zero non-orthogonality estimate (the M^-1 of every gyro column):
// run for the axle along x, y and z, either sign.
void CheckTransitionAgainstMechanization(const factors::ErrorStateLayout& layout,
                                         const ImuErrors& e_hat, const ImuSample& raw_in) {
  const ImuNoise noise = TestNoise();
  MechanizationOptions mech;
  const NavState x_hat = MovingState();
  constexpr double kShortDt = 1e-4;
  ImuSample raw = raw_in;
  raw.t = x_hat.t + kShortDt;
  raw.dt = kShortDt;

  ImuNoise quiet = noise;
  quiet.arw = quiet.vrw = quiet.gb_std = quiet.ab_std = quiet.gs_std = quiet.as_std = 0.0;
  const double h = 1e-5;
  const auto propagate = [&](const StateVector& dx, NavState* x, ImuErrors* e) {
    *x = x_hat;
    *e = e_hat;
    factors::ApplyCorrection(dx.head(layout.dim), layout, x, e);
    Mechanization m(mech);
    m.Propagate(e->Correct(raw), x);
  };
  for (int j = 0; j < layout.dim; ++j) {
    // With P0 = e_j e_j^T and no noise, P1 = phi_j phi_j^T (phi_j = Phi e_j).
    ErrorStateEkf ekf(mech, quiet, layout);
    Covariance P0 = Covariance::Zero();
    P0(j, j) = 1.0;
    ekf.Initialize(x_hat, e_hat, P0);
    ekf.Predict(raw);
    const StateVector phi_j = ekf.P().col(j) / std::sqrt(ekf.P()(j, j));

    StateVector dx = StateVector::Zero();
    dx(j) = h;
    NavState xp, xm;
    ImuErrors ep, em;
    propagate(dx, &xp, &ep);
    propagate(-dx, &xm, &em);
    StateVector num = StateVector::Zero();
    num.segment<3>(kPos) = (xp.p_n - xm.p_n) / (2 * h);
    num.segment<3>(kVel) = (xp.v_n - xm.v_n) / (2 * h);
    num.segment<3>(kAtt) = LogSO3(xp.C_n_b() * xm.C_n_b().transpose()) / (2 * h);
    // The nominal propagation holds the IMU errors; their error decays as
    // Gauss-Markov, Phi = exp(-dt/T).
    const double decay = std::exp(-kShortDt / noise.corr_time);
    num.segment<3>(kBg) = (ep.bg - em.bg) / (2 * h) * decay;
    num.segment<3>(kBa) = (ep.ba - em.ba) / (2 * h) * decay;
    num.segment<3>(kSg) = (ep.sg - em.sg) / (2 * h) * decay;
    num.segment<3>(kSa) = (ep.sa - em.sa) / (2 * h) * decay;
    // The coupling states are random constants (Phi = 1): their value d_k
    // is u_k^T N a.
    const factors::AxleCoupling& c = layout.coupling;
    for (int k = 0; k < factors::kNgDim; ++k) {
      num(factors::kNg + k) = c.across_b[k].dot((ep.ng - em.ng) * c.axle_b) / (2 * h);
    }
    // Compare F columns: (Phi - I) / dt.
    StateVector unit = StateVector::Zero();
    unit(j) = 1.0;
    const StateVector F_filter = (phi_j - unit) / kShortDt;
    const StateVector F_numeric = (num - unit) / kShortDt;
    const double scale = std::max(1.0, F_numeric.cwiseAbs().maxCoeff());
    EXPECT_LT((F_filter.head(layout.dim) - F_numeric.head(layout.dim)).cwiseAbs().maxCoeff(),
              2e-3 * scale)
        << "column " << j << "\nfilter  " << F_filter.transpose() << "\nnumeric "
        << F_numeric.transpose();
  }
}

// Non-zero bias and scale estimates (the 1 / (1 + s) factors of F).
ImuErrors TransitionTestErrors() {
  ImuErrors e;
  e.bg = Vec3(1e-3, -2e-3, 5e-4);
  e.ba = Vec3(0.01, 0.02, -0.01);
  e.sg = Vec3(2e-3, -1e-3, 1e-3);
  e.sa = Vec3(-1e-3, 2e-3, 1e-3);
  return e;
}

TEST(EkfCore, TransitionMatchesNumericDifferentiationOfMechanization) {
  CheckTransitionAgainstMechanization(factors::ErrorStateLayout::Full(), TransitionTestErrors(),
                                      WheelSample(0.0));
}

TEST(EkfCore, AxleCouplingTransitionMatchesNumericDifferentiation) {
  const ImuErrors e_hat = TransitionTestErrors();
  const ImuSample spin_x = WheelSample(0.0);  // -15 rad/s about x
  for (int axis = 0; axis < 3; ++axis) {
    for (double sign : {1.0, -1.0}) {
      // The wheel sample with its spin moved to `axis` (a cyclic shift).
      ImuSample raw = spin_x;
      for (int i = 0; i < 3; ++i) {
        raw.gyro((i + axis) % 3) = spin_x.gyro(i);
        raw.accel((i + axis) % 3) = spin_x.accel(i);
      }
      const Vec3 axle_b = sign * Vec3::Unit(axis);
      const auto layout = factors::ErrorStateLayout::WithAxleCoupling(axle_b);
      ImuErrors e = e_hat;
      e.ng.setZero();
      e.ng(layout.coupling.across_axis[0], axis) = 2e-3;
      e.ng(layout.coupling.across_axis[1], axis) = -1.5e-3;
      e.ng(axis, layout.coupling.across_axis[0]) = 4e-4;  // an element the states do not hold
      SCOPED_TRACE("axle axis " + std::to_string(axis) + " sign " + std::to_string(sign));
      CheckTransitionAgainstMechanization(layout, e, raw);
    }
  }
}

TEST(EkfCore, UpdateKeepsCovarianceSymmetricPositiveDefiniteAndGates) {
  std::mt19937 rng(11);
  MechanizationOptions mech;
  ErrorStateEkf ekf(mech, TestNoise(), factors::ErrorStateLayout::Full());
  ekf.Initialize(MovingState(), ImuErrors(), RandomCovariance(&rng));
  std::normal_distribution<double> nd;
  const int m = 3;
  const double gate = ChiSquareQuantile(m, 0.9999);
  int accepted = 0;
  for (int k = 0; k < 200; ++k) {
    MeasJacobian H = MeasJacobian::Zero(m, kStateMax);
    for (int i = 0; i < m; ++i)
      for (int j = 0; j < kStateMax; ++j) H(i, j) = nd(rng);
    MeasCovariance R = MeasCovariance::Identity(m, m) * 1e-4;
    MeasVector r(m);
    for (int i = 0; i < m; ++i) r(i) = 1e-2 * nd(rng);
    if (ekf.Update(r, H, R, gate).accepted) ++accepted;
    const Covariance& P = ekf.P();
    ASSERT_LT((P - P.transpose()).cwiseAbs().maxCoeff(), 1e-14 * P.cwiseAbs().maxCoeff());
    const int n = ekf.layout().dim;
    Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> es(P.topLeftCorner(n, n));
    ASSERT_GT(es.eigenvalues().minCoeff(), 0.0) << "update " << k;
  }
  EXPECT_GT(accepted, 0);
  EXPECT_EQ(ekf.covariance_repairs(), 0);

  // An outlier far beyond the gate is rejected and leaves the state alone.
  const NavState before = ekf.nav();
  MeasJacobian H = MeasJacobian::Zero(m, kStateMax);
  H.block<3, 3>(0, kVel) = Mat3::Identity();
  MeasCovariance R = MeasCovariance::Identity(m, m) * 1e-4;
  MeasVector r(m);
  r << 1e3, 0.0, 0.0;
  const UpdateResult res = ekf.Update(r, H, R, gate);
  EXPECT_FALSE(res.accepted);
  EXPECT_GT(res.nis, gate);
  EXPECT_EQ(ekf.nav().v_n, before.v_n);
}

TEST(EkfCore, UpdateCorrectsInTheCorrectionConvention) {
  // A velocity measurement z = v_true with residual r = v_hat - z: the
  // correction must move v_hat toward v_true (dx = -K r).
  MechanizationOptions mech;
  ErrorStateEkf ekf(mech, TestNoise(), factors::ErrorStateLayout::Full());
  InitialStd sd;
  sd.velocity = Vec3::Constant(1.0);
  NavState x = MovingState();
  ekf.Initialize(x, ImuErrors(), sd);
  const Vec3 v_true = x.v_n + Vec3(0.5, -0.3, 0.2);
  MeasJacobian H = MeasJacobian::Zero(3, kStateMax);
  H.block<3, 3>(0, kVel) = Mat3::Identity();  // d(v_hat + dv - z)/d dv
  MeasCovariance R = MeasCovariance::Identity(3, 3) * 1e-6;
  const MeasVector r = x.v_n - v_true;
  ASSERT_TRUE(ekf.Update(r, H, R, 0.0).accepted);
  EXPECT_LT((ekf.nav().v_n - v_true).norm(), 1e-5);
  EXPECT_LT(ekf.P()(kVel, kVel), 1e-5);
}

TEST(EkfCore, ReducedLayoutsKeepExcludedStatesAtZero) {
  std::mt19937 rng(3);
  MechanizationOptions mech;
  for (const auto& layout :
       {factors::ErrorStateLayout::NoScale(), factors::ErrorStateLayout::NavOnly()}) {
    ErrorStateEkf ekf(mech, TestNoise(), layout);
    ImuErrors e;
    e.sg = Vec3::Constant(1e-3);
    ekf.Initialize(MovingState(), e, RandomCovariance(&rng));
    for (int k = 1; k <= 50; ++k) ekf.Predict(WheelSample(MovingState().t + k * kDt));
    MeasJacobian H = MeasJacobian::Constant(3, kStateMax, 1.0);
    MeasVector r = MeasVector::Constant(3, 0.01);
    ASSERT_TRUE(ekf.Update(r, H, MeasCovariance::Identity(3, 3), 0.0).accepted);
    const int n = layout.dim;
    EXPECT_EQ(ekf.P().bottomRows(kStateMax - n).cwiseAbs().maxCoeff(), 0.0);
    EXPECT_EQ(ekf.P().rightCols(kStateMax - n).cwiseAbs().maxCoeff(), 0.0);
    EXPECT_EQ(ekf.errors().sg, e.sg);  // not in either layout: never corrected
    EXPECT_GT(ekf.P().topLeftCorner(n, n).diagonal().minCoeff(), 0.0);
  }
}

TEST(ChiSquare, KnownQuantilesAndCdf) {
  // Table values (e.g. NIST/SEMATECH e-Handbook, chi-square critical values).
  EXPECT_NEAR(ChiSquareQuantile(1, 0.95), 3.841, 1e-3);
  EXPECT_NEAR(ChiSquareQuantile(3, 0.95), 7.815, 1e-3);
  EXPECT_NEAR(ChiSquareQuantile(3, 0.999), 16.266, 1e-3);
  EXPECT_NEAR(ChiSquareQuantile(60, 0.025), 40.482, 1e-3);
  EXPECT_NEAR(ChiSquareQuantile(60, 0.975), 83.298, 1e-3);
  // CDF of chi2(2) is 1 - exp(-x/2) in closed form.
  for (double x : {0.1, 1.0, 5.0, 20.0}) EXPECT_NEAR(ChiSquareCdf(2, x), 1.0 - std::exp(-x / 2), 1e-12);
  EXPECT_NEAR(ChiSquareCdf(5, ChiSquareQuantile(5, 0.3)), 0.3, 1e-10);
}

}  // namespace
}  // namespace ekf
}  // namespace wheelins
