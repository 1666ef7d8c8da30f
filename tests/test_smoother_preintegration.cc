// IMU preintegration, IMU factor and Gauss-Markov error factor
// (smoother/include/wheelins/smoother/{preintegration,imu_factor,
// imu_error_factor}.h): Jacobians against numeric differentiation over a
// spinning wheel, Monte-Carlo covariance, the rolling wheel against the
// mechanization, zero residuals on the simulator's noise-free data, bad input.
// Conventions: wheelins/core/conventions.h.
#include <ceres/manifold.h>
#include <gtest/gtest.h>

#include <cstdio>
#include <memory>
#include <random>
#include <vector>

#include "analytic_motion.h"
#include "wheelins/core/error.h"
#include "wheelins/core/mechanization.h"
#include "wheelins/simulator/simulation.h"
#include "wheelins/smoother/imu_error_factor.h"
#include "wheelins/smoother/imu_factor.h"
#include "wheelins/smoother/preintegration.h"

namespace wheelins::smoother {
namespace {

using test::SlalomPath;
using test::WheelImuMotion;
using DynMat = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;

constexpr double kJacobianRelTol = 1e-6;
// Relative error of A against the reference B (Frobenius norms).
double RelErr(const DynMat& A, const DynMat& B) {
  return (A - B).norm() / std::max(B.norm(), 1e-300);
}

// A wheel of radius r rolling on a slalom (changing turn rate) at speed
// spin * r, with mounting angles and a lever arm (the IMU off the hub).
struct WheelCase {
  double spin = 20.0;   // [rad/s]
  double rate = 200.0;  // [Hz]
  double duration = 4.0;
  bool earth = false;
};

WheelInstallation TestInstallation() {
  WheelInstallation inst;
  inst.wheel_radius = 0.3;
  inst.mount_pitch = 2.0 * kDegToRad;
  inst.mount_heading = -1.5 * kDegToRad;
  inst.lever_arm_b = Vec3(0.01, -0.12, 0.05);
  inst.axle = AxleDirection::kLeft;
  return inst;
}

MechanizationOptions Env(bool earth) {
  MechanizationOptions env;
  env.earth_rotation = earth;
  env.latitude = 30.0 * kDegToRad;
  return env;
}

std::shared_ptr<WheelImuMotion> MakeWheel(const WheelCase& c) {
  const WheelInstallation inst = TestInstallation();
  auto path = std::make_shared<SlalomPath>(Vec3(1.0, 2.0, 0.0), 0.3, c.spin * inst.wheel_radius,
                                           0.4, 1.3, c.duration + 1.0);
  return std::make_shared<WheelImuMotion>(path, inst, 0.2);
}

PreintegrationParams Params(bool earth) {
  PreintegrationParams p;
  p.mechanization = Env(earth);
  p.noise.arw = 0.3 * kDegPerSqrtHourToRadPerSqrtSec;
  p.noise.vrw = 0.2 * kMPerSecPerSqrtHourToMPerSecPerSqrtSec;
  return p;
}

// Nonzero IMU errors, applied to samples as measured = (1 + s) true + b.
ImuErrors TestErrors() {
  ImuErrors e;
  e.bg = Vec3(2e-3, -1e-3, 3e-3);
  e.ba = Vec3(0.03, -0.02, 0.05);
  e.sg = Vec3(1e-3, -2e-3, 1.5e-3);
  e.sa = Vec3(-1e-3, 2e-3, 1e-3);
  return e;
}
ImuSample Distort(const ImuSample& s, const ImuErrors& e) {
  ImuSample m = s;
  m.gyro = (Vec3::Ones() + e.sg).cwiseProduct(s.gyro) + e.bg;
  m.accel = (Vec3::Ones() + e.sa).cwiseProduct(s.accel) + e.ba;
  return m;
}

// Preintegration of samples[first + 1 .. last] (history: the two before).
std::shared_ptr<Preintegration> Preintegrate(const PreintegrationParams& params,
                                             const ImuSeries& samples, std::size_t first,
                                             std::size_t last, const ImuErrors& lin) {
  ImuHistory history;
  for (std::size_t k = (first >= 2 ? first - 1 : 1); k <= first && k >= 1; ++k) {
    history.Push(samples[k]);
  }
  auto p = std::make_shared<Preintegration>(params, samples[first].t, lin, history);
  for (std::size_t k = first + 1; k <= last; ++k) p->Add(samples[k]);
  return p;
}

// ---------------------------------------------------------------------------
// Bias-correction Jacobians of the deltas over a spinning interval.
// ---------------------------------------------------------------------------
// A gyro non-orthogonality of 0.1-0.2 deg (off-diagonal; the preintegration
// holds it: preintegration.h).
Mat3 TestNonOrthogonality() {
  Mat3 N;
  N << 0.0, 2e-3, -1.5e-3, -3e-3, 0.0, 1e-3, 2.5e-3, -2e-3, 0.0;
  return N;
}

// Without and with a held non-orthogonality N (then d / d bg = -M^-1 dt,
// M = I + diag(sg) + N: not diagonal).
TEST(Preintegration, ErrorJacobiansMatchNumericDifferentiation) {
  for (double spin : {15.0, 25.0, -20.0}) {
    WheelCase c;
    c.spin = std::abs(spin);
    const auto wheel = MakeWheel(c);
    const PreintegrationParams params = Params(false);
    ImuErrors truth_err = TestErrors();
    if (spin < 0.0) truth_err.ng = TestNonOrthogonality();  // the third case: a held N
    ImuSeries samples = test::SynthesizeImu(*wheel, 0.0, 2.0, c.rate, params.mechanization);
    for (ImuSample& s : samples) s = Distort(s, truth_err);
    const std::size_t first = 20, last = first + static_cast<std::size_t>(c.rate);  // 1 s
    const auto base = Preintegrate(params, samples, first, last, truth_err);
    // Central differences, one error component at a time.
    const double steps[4] = {1e-6, 1e-5, 1e-6, 1e-6};  // bg, ba, sg, sa
    DynMat numeric(kPreintDim, kErrDim);
    for (int col = 0; col < kErrDim; ++col) {
      const double h = steps[col / 3];
      Eigen::Matrix<double, 9, 1> plus_minus[2];
      for (int s = 0; s < 2; ++s) {
        ImuErrors e = truth_err;
        const double d = (s == 0 ? h : -h);
        Vec3* vecs[4] = {&e.bg, &e.ba, &e.sg, &e.sa};
        (*vecs[col / 3])(col % 3) += d;
        Preintegration p = *base;
        p.Reintegrate(e);
        plus_minus[s].segment<3>(kPreintPos) = p.delta_p();
        plus_minus[s].segment<3>(kPreintVel) = p.delta_v();
        plus_minus[s].segment<3>(kPreintAtt) = LogSO3(base->delta_R().transpose() * p.delta_R());
      }
      numeric.col(col) = (plus_minus[0] - plus_minus[1]) / (2.0 * h);
    }
    const DynMat analytic = base->jacobian();
    for (int row : {kPreintPos, kPreintVel, kPreintAtt}) {
      for (int col : {kErrBg, kErrBa, kErrSg, kErrSa}) {
        const DynMat a = analytic.block(row, col, 3, 3), n = numeric.block(row, col, 3, 3);
        if (n.norm() == 0.0) {
          EXPECT_EQ(a.norm(), 0.0);
          continue;
        }
        const double err = RelErr(a, n);
        std::printf("spin %.0f rad/s%s: d delta[%d] / d err[%d]: |J| %.3e, relative error %.2e\n",
                    c.spin, spin < 0.0 ? " (held N)" : "", row, col, n.norm(), err);
        EXPECT_LT(err, kJacobianRelTol) << "row " << row << " col " << col;
      }
    }
  }
}

// ---------------------------------------------------------------------------
// Factor Jacobians (all 10 blocks, through the quaternion manifold).
// ---------------------------------------------------------------------------
TEST(ImuFactor, JacobiansMatchNumericDifferentiation) {
  for (bool earth : {false, true}) {
    WheelCase c;
    c.spin = 20.0;
    const auto wheel = MakeWheel(c);
    PreintegrationParams params = Params(earth);
    params.reintegrate_threshold_bg = params.reintegrate_threshold_ba = -1.0;  // a fixed function
    params.reintegrate_threshold_sg = params.reintegrate_threshold_sa = -1.0;
    const ImuErrors lin = TestErrors();
    ImuSeries samples = test::SynthesizeImu(*wheel, 0.0, 2.0, c.rate, params.mechanization);
    for (ImuSample& s : samples) s = Distort(s, lin);
    const std::size_t first = 10, last = 110;
    auto pre = Preintegrate(params, samples, first, last, lin);
    std::unique_ptr<ceres::CostFunction> factor(ImuFactor::Create(pre));

    // States near the truth, errors away from the linearisation point.
    const NavState xi = test::TruthState(*wheel, samples[first].t);
    const NavState xj = test::TruthState(*wheel, samples[last].t);
    std::vector<std::vector<double>> blocks(kImuNumBlocks);
    auto vec = [](const Vec3& v) { return std::vector<double>{v.x(), v.y(), v.z()}; };
    auto quat = [](const Quat& q) { return std::vector<double>{q.x(), q.y(), q.z(), q.w()}; };
    blocks[kImuBlockPi] = vec(xi.p_n + Vec3(0.01, -0.02, 0.005));
    blocks[kImuBlockQi] = quat((QuatFromRotVec(Vec3(0.01, 0.02, -0.01)) * xi.q_n_b).normalized());
    blocks[kImuBlockVi] = vec(xi.v_n + Vec3(0.02, 0.01, -0.01));
    blocks[kImuBlockBg] = vec(lin.bg + Vec3(1e-4, -2e-4, 3e-4));
    blocks[kImuBlockBa] = vec(lin.ba + Vec3(-0.002, 0.001, 0.003));
    blocks[kImuBlockSg] = vec(lin.sg + Vec3(1e-4, 2e-4, -1e-4));
    blocks[kImuBlockSa] = vec(lin.sa + Vec3(-2e-4, 1e-4, 1e-4));
    blocks[kImuBlockPj] = vec(xj.p_n + Vec3(-0.01, 0.03, 0.0));
    blocks[kImuBlockQj] = quat((QuatFromRotVec(Vec3(-0.02, 0.01, 0.03)) * xj.q_n_b).normalized());
    blocks[kImuBlockVj] = vec(xj.v_n + Vec3(0.0, -0.02, 0.01));

    auto evaluate = [&](const std::vector<std::vector<double>>& b, double* r, double** jac) {
      std::vector<const double*> ptrs;
      for (const auto& x : b) ptrs.push_back(x.data());
      return factor->Evaluate(ptrs.data(), r, jac);
    };
    std::vector<std::vector<double>> jac_storage(kImuNumBlocks);
    std::vector<double*> jac_ptrs;
    for (int k = 0; k < kImuNumBlocks; ++k) {
      jac_storage[k].resize(kPreintDim * blocks[k].size());
      jac_ptrs.push_back(jac_storage[k].data());
    }
    double r0[kPreintDim];
    ASSERT_TRUE(evaluate(blocks, r0, jac_ptrs.data()));

    ceres::EigenQuaternionManifold manifold;
    for (int k = 0; k < kImuNumBlocks; ++k) {
      const bool is_quat = (k == kImuBlockQi || k == kImuBlockQj);
      const int ambient = static_cast<int>(blocks[k].size());
      const int tangent = is_quat ? 3 : ambient;
      DynMat J_amb = Eigen::Map<DynMat>(jac_storage[k].data(), kPreintDim, ambient);
      DynMat J_an = J_amb;
      if (is_quat) {
        DynMat plus_jac(4, 3);
        manifold.PlusJacobian(blocks[k].data(), plus_jac.data());
        J_an = J_amb * plus_jac;
      }
      DynMat J_num(kPreintDim, tangent);
      const double h = (k == kImuBlockBg || (k >= kImuBlockSg && k <= kImuBlockSa)) ? 1e-7 : 1e-6;
      for (int d = 0; d < tangent; ++d) {
        double r[2][kPreintDim];
        for (int s = 0; s < 2; ++s) {
          auto b = blocks;
          const double step = (s == 0 ? h : -h);
          if (is_quat) {
            double delta[3] = {0, 0, 0};
            delta[d] = step;
            manifold.Plus(blocks[k].data(), delta, b[k].data());
          } else {
            b[k][d] += step;
          }
          ASSERT_TRUE(evaluate(b, r[s], nullptr));
        }
        for (int i = 0; i < kPreintDim; ++i) J_num(i, d) = (r[0][i] - r[1][i]) / (2.0 * h);
      }
      const double err = RelErr(J_an, J_num);
      std::printf("earth %d block %d: |J| %.3e relative error %.2e\n", earth, k, J_num.norm(), err);
      EXPECT_LT(err, kJacobianRelTol) << "block " << k << " earth " << earth;
    }
  }
}

TEST(ImuErrorFactor, JacobiansAndResidual) {
  const double dt = 0.5, T = 300.0, sigma = 2e-4;
  std::unique_ptr<ceres::CostFunction> f(ImuErrorFactor::Create(10.0, 10.0 + dt, T, sigma));
  const double xi[3] = {1e-4, -2e-4, 5e-5}, xj[3] = {1.2e-4, -1.9e-4, 4e-5};
  const double* params[2] = {xi, xj};
  double r[3], Ji[9], Jj[9];
  double* jac[2] = {Ji, Jj};
  ASSERT_TRUE(f->Evaluate(params, r, jac));
  const double decay = std::exp(-dt / T);
  const double sigma_d = sigma * std::sqrt(1.0 - std::exp(-2.0 * dt / T));
  for (int a = 0; a < 3; ++a) EXPECT_NEAR(r[a], (xj[a] - decay * xi[a]) / sigma_d, 1e-9);
  // Numeric differentiation.
  for (int blk = 0; blk < 2; ++blk) {
    DynMat J_num(3, 3), J_an = Eigen::Map<DynMat>(jac[blk], 3, 3);
    for (int d = 0; d < 3; ++d) {
      double x[2][3] = {{xi[0], xi[1], xi[2]}, {xj[0], xj[1], xj[2]}};
      const double h = 1e-7;
      double rp[3], rm[3];
      x[blk][d] += h;
      const double* pp[2] = {x[0], x[1]};
      ASSERT_TRUE(f->Evaluate(pp, rp, nullptr));
      x[blk][d] -= 2.0 * h;
      ASSERT_TRUE(f->Evaluate(pp, rm, nullptr));
      for (int a = 0; a < 3; ++a) J_num(a, d) = (rp[a] - rm[a]) / (2.0 * h);
    }
    EXPECT_LT(RelErr(J_an, J_num), kJacobianRelTol) << "block " << blk;
  }
  // Bad input names the node times.
  EXPECT_THROW(ImuErrorFactor::Create(3.0, 3.0, T, sigma), InputError);
  EXPECT_THROW(ImuErrorFactor::Create(3.0, 4.0, T, 0.0), InputError);
  EXPECT_THROW(ImuErrorFactor::Create(3.0, 4.0, -1.0, sigma), InputError);
  try {
    ImuErrorFactor::Create(3.0, 2.5, T, sigma);
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("t = 3 .. 2.5 s"), std::string::npos) << e.what();
  }
}


// ---------------------------------------------------------------------------
// Rolling wheel: chained preintegrations predict the mechanization's state.
// ---------------------------------------------------------------------------
double AttitudeDiff(const Quat& a, const Quat& b) {
  return LogSO3(a.toRotationMatrix().transpose() * b.toRotationMatrix()).norm();
}

TEST(Preintegration, RollingWheelChainedIntervalsEqualTheMechanization) {
  constexpr double kRelTol = 1e-6;  // of the distance (position), speed (velocity); rad (attitude)
  for (bool earth : {false, true}) {
    for (double spin : {15.0, 25.0}) {
      for (double rate : {120.0, 200.0}) {
        WheelCase c;
        c.spin = spin;
        c.rate = rate;
        const auto wheel = MakeWheel(c);
        const PreintegrationParams params = Params(earth);
        const ImuErrors err = TestErrors();
        ImuSeries samples = test::SynthesizeImu(*wheel, 0.0, c.duration, rate, params.mechanization);
        for (ImuSample& s : samples) s = Distort(s, err);
        // Mechanization over every sample, on the error-corrected samples.
        Mechanization mech(params.mechanization);
        NavState mech_state = test::TruthState(*wheel, samples.front().t);
        for (std::size_t k = 1; k < samples.size(); ++k) mech.Propagate(err.Correct(samples[k]), &mech_state);
        // Chained preintegrations, nodes every 0.37 s (not a multiple of the sample period).
        NavState pre_state = test::TruthState(*wheel, samples.front().t);
        ImuHistory history;
        std::size_t k = 1;
        int intervals = 0;
        while (k < samples.size()) {
          Preintegration pre(params, pre_state.t, err, history);
          const double t_node = pre_state.t + 0.37;
          while (k < samples.size() && (pre.num_samples() == 0 || samples[k].t <= t_node)) pre.Add(samples[k++]);
          pre_state = pre.Predict(pre_state, err);
          history = pre.EndHistory();
          ++intervals;
        }
        const double distance = spin * TestInstallation().wheel_radius * c.duration;
        const double speed = mech_state.v_n.norm();
        const double dp = (pre_state.p_n - mech_state.p_n).norm() / distance;
        const double dv = (pre_state.v_n - mech_state.v_n).norm() / speed;
        const double dq = AttitudeDiff(pre_state.q_n_b, mech_state.q_n_b);
        std::printf("earth %d spin %.0f rad/s %.0f Hz, %d intervals: position %.2e of the distance, "
                    "velocity %.2e of the speed, attitude %.2e rad\n",
                    earth, spin, rate, intervals, dp, dv, dq);
        EXPECT_LT(dp, kRelTol);
        EXPECT_LT(dv, kRelTol);
        EXPECT_LT(dq, kRelTol);
        EXPECT_GT(intervals, 8);
      }
    }
  }
}

// Without the history a node boundary restarts the coning terms: the chained
// prediction then departs from the mechanization (what the history is for).
TEST(Preintegration, HistoryCarriesConingAcrossNodes) {
  WheelCase c;
  const auto wheel = MakeWheel(c);
  const PreintegrationParams params = Params(false);
  const ImuSeries samples = test::SynthesizeImu(*wheel, 0.0, 1.0, c.rate, params.mechanization);
  const std::size_t mid = samples.size() / 2;
  const auto whole = Preintegrate(params, samples, 0, samples.size() - 1, ImuErrors());
  const NavState x0 = test::TruthState(*wheel, 0.0);
  const NavState direct = whole->Predict(x0, ImuErrors());
  const auto first = Preintegrate(params, samples, 0, mid, ImuErrors());
  auto chained = [&](const ImuHistory& h) {
    Preintegration second(params, samples[mid].t, ImuErrors(), h);
    for (std::size_t k = mid + 1; k < samples.size(); ++k) second.Add(samples[k]);
    return second.Predict(first->Predict(x0, ImuErrors()), ImuErrors());
  };
  const NavState with = chained(first->EndHistory());
  const NavState without = chained(ImuHistory());
  EXPECT_LT((with.p_n - direct.p_n).norm(), 1e-12);
  EXPECT_LT(AttitudeDiff(with.q_n_b, direct.q_n_b), 1e-13);
  EXPECT_GT(AttitudeDiff(without.q_n_b, direct.q_n_b), 100.0 * AttitudeDiff(with.q_n_b, direct.q_n_b) + 1e-12);
}

// ---------------------------------------------------------------------------
// Monte Carlo: the propagated covariance against the scatter of noisy runs.
// ---------------------------------------------------------------------------
TEST(Preintegration, CovarianceMatchesMonteCarloScatter) {
  constexpr int kRuns = 2000;
  constexpr double kDiagTol = 0.15;  // sampling std of a variance: sqrt(2 / kRuns) = 3.2 %
  WheelCase c;
  const auto wheel = MakeWheel(c);
  PreintegrationParams params = Params(false);
  params.noise.arw = 0.5 * kDegPerSqrtHourToRadPerSqrtSec;   // consumer MEMS
  params.noise.vrw = 0.5 * kMPerSecPerSqrtHourToMPerSecPerSqrtSec;
  const ImuSeries samples = test::SynthesizeImu(*wheel, 0.0, 1.0, c.rate, params.mechanization);
  const std::size_t first = 5, last = first + 100;  // 0.5 s
  const auto nominal = Preintegrate(params, samples, first, last, ImuErrors());
  const PreintCovariance& P = nominal->covariance();
  const PreintCovariance P_inv = P.inverse();
  std::mt19937_64 rng(42);
  std::normal_distribution<double> normal(0.0, 1.0);
  PreintCovariance scatter = PreintCovariance::Zero();
  double nees = 0.0;
  for (int run = 0; run < kRuns; ++run) {
    ImuSeries noisy = samples;
    for (std::size_t k = first + 1; k <= last; ++k) {
      const double dt = samples[k].t - samples[k - 1].t;
      for (int a = 0; a < 3; ++a) {
        noisy[k].gyro(a) += params.noise.arw / std::sqrt(dt) * normal(rng);
        noisy[k].accel(a) += params.noise.vrw / std::sqrt(dt) * normal(rng);
      }
    }
    const auto p = Preintegrate(params, noisy, first, last, ImuErrors());
    Eigen::Matrix<double, kPreintDim, 1> xi;
    xi.segment<3>(kPreintPos) = p->delta_p() - nominal->delta_p();
    xi.segment<3>(kPreintVel) = p->delta_v() - nominal->delta_v();
    xi.segment<3>(kPreintAtt) = LogSO3(nominal->delta_R().transpose() * p->delta_R());
    scatter += xi * xi.transpose();
    nees += xi.dot(P_inv * xi);
  }
  scatter /= kRuns;
  nees /= kRuns;
  const double nees_tol = 4.0 * std::sqrt(2.0 * kPreintDim / kRuns);
  std::printf("Monte Carlo, %d runs: mean NEES %.3f (expected %d +- %.3f)\n", kRuns, nees, kPreintDim,
              nees_tol);
  EXPECT_NEAR(nees, kPreintDim, nees_tol);
  for (int i = 0; i < kPreintDim; ++i) {
    const double ratio = scatter(i, i) / P(i, i);
    std::printf("  state %d: propagated std %.3e, scatter std %.3e, variance ratio %.3f\n", i,
                std::sqrt(P(i, i)), std::sqrt(scatter(i, i)), ratio);
    EXPECT_NEAR(ratio, 1.0, kDiagTol) << "state " << i;
  }
}

// ---------------------------------------------------------------------------
// Re-integration: automatic in the factor past the threshold; what the
// first-order correction alone costs on a spinning wheel.
// The factor's parameter blocks at two states, with zero IMU errors.
struct FactorBlocks {
  double p_i[3], q_i[4], v_i[3], bg[3] = {0, 0, 0}, ba[3] = {0, 0, 0}, sg[3] = {0, 0, 0},
      sa[3] = {0, 0, 0}, p_j[3], q_j[4], v_j[3];
  const double* blocks[kImuNumBlocks] = {p_i, q_i, v_i, bg, ba, sg, sa, p_j, q_j, v_j};
  FactorBlocks(const NavState& xi, const NavState& xj) {
    Eigen::Map<Vec3>{p_i} = xi.p_n;
    Eigen::Map<Vec3>{v_i} = xi.v_n;
    Eigen::Map<Quat>{q_i} = xi.q_n_b;
    Eigen::Map<Vec3>{p_j} = xj.p_n;
    Eigen::Map<Vec3>{v_j} = xj.v_n;
    Eigen::Map<Quat>{q_j} = xj.q_n_b;
  }
  FactorBlocks(const FactorBlocks&) = delete;
  FactorBlocks& operator=(const FactorBlocks&) = delete;
};

// A factor over 1 s of a spinning wheel, linearised at `lin`, and its blocks
// at the true states (zero IMU errors).
struct ReintegrationCase {
  PreintegrationParams params = Params(false);
  ImuSeries samples;
  std::shared_ptr<Preintegration> pre;
  std::unique_ptr<ImuFactor> factor;
  std::unique_ptr<FactorBlocks> fb;
  explicit ReintegrationCase(const ImuErrors& lin) {
    WheelCase c;
    const auto wheel = MakeWheel(c);
    samples = test::SynthesizeImu(*wheel, 0.0, 1.0, c.rate, params.mechanization);
    pre = Preintegrate(params, samples, 2, 150, lin);
    factor.reset(static_cast<ImuFactor*>(ImuFactor::Create(pre)));
    fb = std::make_unique<FactorBlocks>(test::TruthState(*wheel, samples[2].t),
                                        test::TruthState(*wheel, samples[150].t));
  }
};
ImuErrors HeldN() {
  ImuErrors e;
  e.ng = TestNonOrthogonality();
  return e;
}

// ---------------------------------------------------------------------------
TEST(ImuFactor, ReintegratesPastTheThreshold) {
  const ReintegrationCase rc{ImuErrors()};
  double* bg = rc.fb->bg;
  double* ba = rc.fb->ba;
  double r[kPreintDim];
  bg[0] = 0.5 * rc.params.reintegrate_threshold_bg;
  ASSERT_TRUE(rc.factor->Evaluate(rc.fb->blocks, r, nullptr));
  EXPECT_EQ(rc.factor->num_reintegrations(), 0);
  bg[0] = 1.5 * rc.params.reintegrate_threshold_bg;
  ba[2] = 0.1 * rc.params.reintegrate_threshold_ba;
  ASSERT_TRUE(rc.factor->Evaluate(rc.fb->blocks, r, nullptr));
  EXPECT_EQ(rc.factor->num_reintegrations(), 1);
  // Equal to a factor built at these errors from the start.
  ImuErrors e;
  e.bg = Eigen::Map<Vec3>(bg);
  e.ba = Eigen::Map<Vec3>(ba);
  std::unique_ptr<ceres::CostFunction> fresh(
      ImuFactor::Create(Preintegrate(rc.params, rc.samples, 2, 150, e)));
  double r_fresh[kPreintDim];
  ASSERT_TRUE(fresh->Evaluate(rc.fb->blocks, r_fresh, nullptr));
  for (int i = 0; i < kPreintDim; ++i) EXPECT_NEAR(r[i], r_fresh[i], 1e-9 * (1.0 + std::abs(r_fresh[i])));
  EXPECT_EQ(rc.pre->lin().bg.x(), bg[0]);
}

// A held gyro non-orthogonality (ImuErrors::ng, not a parameter block)
// survives the factor's re-integration: the deltas after it equal those of
// a preintegration built at the new errors with the same N.
TEST(ImuFactor, ReintegrationKeepsTheHeldNonOrthogonality) {
  const ReintegrationCase rc{HeldN()};
  rc.fb->bg[1] = 2.0 * rc.params.reintegrate_threshold_bg;
  double r[kPreintDim];
  ASSERT_TRUE(rc.factor->Evaluate(rc.fb->blocks, r, nullptr));
  ASSERT_EQ(rc.factor->num_reintegrations(), 1);
  EXPECT_EQ(rc.pre->lin().ng, HeldN().ng);
  ImuErrors e = HeldN();
  e.bg = Eigen::Map<const Vec3>(rc.fb->bg);
  const auto fresh = Preintegrate(rc.params, rc.samples, 2, 150, e);
  EXPECT_LT((rc.pre->delta_p() - fresh->delta_p()).norm(), 1e-12);
  EXPECT_LT(LogSO3(rc.pre->delta_R().transpose() * fresh->delta_R()).norm(), 1e-12);
  // And N is not a no-op: without it the rotation differs by about |N| x the
  // turned angle.
  const auto without = Preintegrate(rc.params, rc.samples, 2, 150, ImuErrors());
  EXPECT_GT(LogSO3(rc.pre->delta_R().transpose() * without->delta_R()).norm(), 1e-4);
}

// The end-state error of the first-order correction alone (no
// re-integration) for an error offset de from the linearisation point, on a
// spinning wheel over 1 s (docs/smoother.md). It is second order in de.
TEST(Preintegration, FirstOrderCorrectionErrorOnASpinningWheel) {
  WheelCase c;
  c.spin = 20.0;
  const auto wheel = MakeWheel(c);
  const PreintegrationParams params = Params(false);
  const ImuSeries truth_samples = test::SynthesizeImu(*wheel, 0.0, 1.5, c.rate, params.mechanization);
  const NavState x0 = test::TruthState(*wheel, truth_samples[1].t);
  const char* names[4] = {"bg [rad/s]", "ba [m/s^2]", "sg [-]", "sa [-]"};
  const double offsets[4][3] = {{1e-4, 1e-3, 1e-2}, {1e-3, 1e-2, 1e-1}, {1e-4, 1e-3, 1e-2}, {1e-4, 1e-3, 1e-2}};
  for (int kind = 0; kind < 4; ++kind) {
    double prev_pos_err = 0.0;
    for (int m = 0; m < 3; ++m) {
      ImuErrors truth;
      Vec3* v[4] = {&truth.bg, &truth.ba, &truth.sg, &truth.sa};
      *v[kind] = offsets[kind][m] * Vec3(1.0, -0.7, 0.4).normalized();
      ImuSeries samples = truth_samples;
      for (ImuSample& s : samples) s = Distort(s, truth);
      auto pre = Preintegrate(params, samples, 1, 201, ImuErrors());  // linearised at 0
      const NavState first_order = pre->Predict(x0, truth);
      pre->Reintegrate(truth);
      const NavState exact = pre->Predict(x0, truth);
      const double ep = (first_order.p_n - exact.p_n).norm();
      const double ev = (first_order.v_n - exact.v_n).norm();
      const double eq = AttitudeDiff(first_order.q_n_b, exact.q_n_b);
      std::printf("first-order correction, |d%s| = %.0e: error after 1 s: position %.2e m, "
                  "velocity %.2e m/s, attitude %.2e rad\n",
                  names[kind], offsets[kind][m], ep, ev, eq);
      // (Re-integrated = the mechanization: RollingWheelChainedIntervalsEqualTheMechanization.)
      if (m > 0 && prev_pos_err > 1e-12) {
        const double ratio = ep / prev_pos_err;  // second order: ~100 for a 10x offset
        EXPECT_GT(ratio, 30.0) << names[kind];
        EXPECT_LT(ratio, 300.0) << names[kind];
      }
      prev_pos_err = ep;
    }
  }
}

// ---------------------------------------------------------------------------
// Bad input.
// ---------------------------------------------------------------------------
TEST(Preintegration, BadInputNamesTheTime) {
  const PreintegrationParams params = Params(false);
  Preintegration pre(params, 10.0, ImuErrors());
  ImuSample s;
  s.t = 10.005;
  s.accel = Vec3(0, 0, -9.8);
  pre.Add(s);
  ImuSample nan = s;
  nan.t = 10.01;
  nan.gyro.y() = std::nan("");
  try {
    pre.Add(nan);
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("t = 10.01 s"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("non-finite"), std::string::npos) << e.what();
  }
  ImuSample repeated = s;
  try {
    pre.Add(repeated);
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("does not increase"), std::string::npos) << e.what();
  }
  EXPECT_EQ(pre.num_samples(), 1);
  // No samples: no factor, no prediction.
  auto empty = std::make_shared<Preintegration>(params, 3.0, ImuErrors());
  try {
    ImuFactor::Create(empty);
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("t = 3 .. 3 s"), std::string::npos) << e.what();
  }
  EXPECT_THROW(empty->Predict(NavState(), ImuErrors()), InputError);
  // Zero white noise: no information matrix.
  PreintegrationParams no_noise = params;
  no_noise.noise.arw = 0.0;
  auto p0 = std::make_shared<Preintegration>(no_noise, 10.0, ImuErrors());
  p0->Add(s);
  EXPECT_THROW(ImuFactor::Create(p0), InputError);
  // A NaN parameter block: Evaluate returns false.
  auto p1 = std::make_shared<Preintegration>(params, 10.0, ImuErrors());
  p1->Add(s);
  std::unique_ptr<ceres::CostFunction> f(ImuFactor::Create(p1));
  double zeros[kImuNumBlocks][4] = {};
  for (int k : {kImuBlockQi, kImuBlockQj}) zeros[k][3] = 1.0;
  zeros[kImuBlockVj][0] = std::nan("");
  const double* blocks[kImuNumBlocks];
  for (int k = 0; k < kImuNumBlocks; ++k) blocks[k] = zeros[k];
  double r[kPreintDim];
  EXPECT_FALSE(f->Evaluate(blocks, r, nullptr));
}


// ---------------------------------------------------------------------------
// The simulator's noise-free smoke route (Earth rotation sensed): every IMU
// factor's residual at the truth states is zero to numerical precision.
// ---------------------------------------------------------------------------
TEST(ImuFactor, ZeroResidualOnNoiseFreeSimulatedData) {
  simulator::SimulationConfig config = simulator::LoadSimulationConfig(
      std::string(WHEELINS_SOURCE_DIR) + "/data/smoke/simulation.yaml");
  config.DisableErrors();
  config.earth_rotation = true;
  config.latitude = 30.5 * kDegToRad;
  const simulator::Dataset d = simulator::Simulate(config);
  const simulator::VehicleMotion motion = simulator::BuildMotion(config);
  PreintegrationParams params = Params(true);
  params.mechanization.gravity = config.gravity;
  params.mechanization.latitude = config.latitude;
  const ImuSeries& samples = d.wheel.samples;
  const int per_node = static_cast<int>(std::lround(config.imu_rate * 0.5));  // nodes every 0.5 s
  double max_p = 0, max_v = 0, max_phi = 0, max_whitened = 0, max_mech_v = 0, max_mech_p = 0, max_dev = 0;
  int factors = 0;
  ImuHistory history;
  for (std::size_t first = 1; first + per_node < samples.size(); first += per_node) {
    const std::size_t last = first + per_node;
    auto pre = std::make_shared<Preintegration>(params, samples[first].t, ImuErrors(), history);
    for (std::size_t k = first + 1; k <= last; ++k) pre->Add(samples[k]);
    history = pre->EndHistory();
    std::unique_ptr<ImuFactor> factor(static_cast<ImuFactor*>(ImuFactor::Create(pre)));
    const NavState xi = simulator::ExactImuState(motion, d.wheel.mount, samples[first].t, config.gravity);
    const NavState xj = simulator::ExactImuState(motion, d.wheel.mount, samples[last].t, config.gravity);
    double zero[3] = {0, 0, 0}, q_i[4], q_j[4];
    Eigen::Map<Quat>{q_i} = xi.q_n_b;
    Eigen::Map<Quat>{q_j} = xj.q_n_b;
    const double* blocks[kImuNumBlocks] = {xi.p_n.data(), q_i, xi.v_n.data(), zero, zero, zero, zero,
                                           xj.p_n.data(), q_j, xj.v_n.data()};
    double r[kPreintDim], w[kPreintDim];
    ASSERT_TRUE(factor->UnwhitenedResidual(blocks, r));
    ASSERT_TRUE(factor->Evaluate(blocks, w, nullptr));
    const Eigen::Map<const Eigen::Matrix<double, kPreintDim, 1>> rv(r), wv(w);
    // The mechanization over the same samples from the same truth state.
    Mechanization mech(params.mechanization);
    NavState xm = xi;
    for (std::size_t k = std::max<std::size_t>(first, 3) - 2; k <= first; ++k) {
      NavState dummy;
      dummy.t = samples[k].t - samples[k].dt;
      mech.Propagate(samples[k], &dummy);  // the coning history only
    }
    for (std::size_t k = first + 1; k <= last; ++k) mech.Propagate(samples[k], &xm);
    max_mech_v = std::max(max_mech_v, (xm.v_n - xj.v_n).norm());
    max_mech_p = std::max(max_mech_p, (xm.p_n - xj.p_n).norm());
    // The residual is exactly the mechanization's discretisation error.
    const Mat3 R_i = xi.C_n_b();
    max_dev = std::max(max_dev, (rv.segment<3>(kPreintPos) - R_i.transpose() * (xj.p_n - xm.p_n)).norm());
    max_dev = std::max(max_dev, (rv.segment<3>(kPreintVel) - R_i.transpose() * (xj.v_n - xm.v_n)).norm());
    max_p = std::max(max_p, rv.segment<3>(kPreintPos).norm());
    max_v = std::max(max_v, rv.segment<3>(kPreintVel).norm());
    max_phi = std::max(max_phi, rv.segment<3>(kPreintAtt).norm());
    max_whitened = std::max(max_whitened, wv.norm());
    ++factors;
  }
  std::printf("smoke route, noise-free, Earth rotation: %d IMU factors over %.0f s: max |r_p| %.2e m, "
              "|r_v| %.2e m/s, |r_phi| %.2e rad, whitened |r| %.2e (sigmas)\n",
              factors, samples.back().t - samples.front().t, max_p, max_v, max_phi, max_whitened);
  std::printf("  the mechanization over the same intervals from the truth: max position error %.2e m, "
              "velocity %.2e m/s\n", max_mech_p, max_mech_v);
  std::printf("  residual minus the mechanization's error: max %.2e\n", max_dev);
  EXPECT_GT(factors, 100);
  EXPECT_LT(max_dev, 1e-7);       // the factor is the mechanization (Earth terms: first order)
  EXPECT_LT(max_phi, 1e-7);       // [rad]
  EXPECT_LT(max_p, 1e-3);         // [m]: the mechanization's own error over 0.5 s
  EXPECT_LT(max_v, 1e-3);         // [m/s]
  EXPECT_LT(max_whitened, 0.5);   // in sigmas of a tactical-grade IMU's white noise
}

}  // namespace
}  // namespace wheelins::smoother
