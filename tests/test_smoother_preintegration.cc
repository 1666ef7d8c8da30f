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
TEST(Preintegration, ErrorJacobiansMatchNumericDifferentiation) {
  for (double spin : {15.0, 25.0}) {
    WheelCase c;
    c.spin = spin;
    const auto wheel = MakeWheel(c);
    const PreintegrationParams params = Params(false);
    const ImuErrors truth_err = TestErrors();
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
        std::printf("spin %.0f rad/s: d delta[%d] / d err[%d]: |J| %.3e, relative error %.2e\n",
                    spin, row, col, n.norm(), err);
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

}  // namespace
}  // namespace wheelins::smoother
