// The HAC covariance of the calibration (smoother/hac_covariance.h): Monte
// Carlo on a small linear problem with time-correlated noise whose level
// differs from the stated one. The white-noise (Gauss-Newton) std is then
// wrong by the long-run factor; the HAC std must be honest: the RMS of
// error / std over the runs near 1. Frames: none (conventions.h not
// involved: scalar parameters).
#include <gtest/gtest.h>

#include <ceres/ceres.h>

#include <cmath>
#include <random>
#include <vector>

#include "wheelins/smoother/hac_covariance.h"

namespace wheelins {
namespace smoother {
namespace {

// y_t = a + b x_t + e_t, whitened with the stated sigma.
struct Line {
  double x, y, sigma;
  template <typename T>
  bool operator()(const T* a, const T* b, T* r) const {
    r[0] = (a[0] + b[0] * T(x) - T(y)) / T(sigma);
    return true;
  }
};

// Prior on a block (epoch -1: keeps its stated covariance).
struct Prior {
  double x0, sigma;
  template <typename T>
  bool operator()(const T* a, T* r) const {
    r[0] = (a[0] - T(x0)) / T(sigma);
    return true;
  }
};

struct Trial {
  double error_a, std_hac, std_white, bandwidth;
};

Trial RunTrial(std::mt19937_64* rng, double rho, double innovation_std, double stated_sigma,
               int epochs) {
  constexpr double kTrueA = 0.3, kTrueB = -1.2;
  constexpr double kWeakPrior = 100.0;
  std::normal_distribution<double> n01(0.0, 1.0);
  double a = 0.0, b = 0.0;
  ceres::Problem problem;
  std::vector<EpochResidualBlock> tags;
  // AR(1) noise at its stationary start.
  double e = n01(*rng) * innovation_std / std::sqrt(1.0 - rho * rho);
  for (int t = 0; t < epochs; ++t) {
    const double x = std::sin(0.05 * t);  // a slowly varying regressor
    auto* c = new ceres::AutoDiffCostFunction<Line, 1, 1, 1>(
        new Line{x, kTrueA + kTrueB * x + e, stated_sigma});
    tags.push_back({problem.AddResidualBlock(c, nullptr, &a, &b), t, "line"});
    e = rho * e + innovation_std * n01(*rng);
  }
  tags.push_back({problem.AddResidualBlock(
                      new ceres::AutoDiffCostFunction<Prior, 1, 1>(new Prior{0.0, kWeakPrior}),
                      nullptr, &a),
                  -1, "prior"});
  ceres::Solver::Options so;
  so.linear_solver_type = ceres::DENSE_QR;
  so.logging_type = ceres::SILENT;
  ceres::Solver::Summary summary;
  ceres::Solve(so, &problem, &summary);
  const HacResult h = ComputeHacCovariance(&problem, {&a}, tags, static_cast<std::size_t>(epochs),
                                           HacOptions());
  return {a - kTrueA, std::sqrt(h.hac(0, 0)), std::sqrt(h.model(0, 0)), h.bandwidth};
}

TEST(SmootherHacCovariance, HonestUnderCorrelatedNoise) {
  constexpr int kTrials = 200;
  constexpr int kEpochs = 600;
  constexpr double kRho = 0.7;             // lag-1 correlation of the noise
  constexpr double kInnovationStd = 0.5;   // actual level ...
  constexpr double kStatedSigma = 0.5;     // ... as stated: only the correlation is wrong
  std::mt19937_64 rng(12345);
  double sum_hac = 0.0, sum_white = 0.0;
  for (int k = 0; k < kTrials; ++k) {
    const Trial t = RunTrial(&rng, kRho, kInnovationStd, kStatedSigma, kEpochs);
    sum_hac += std::pow(t.error_a / t.std_hac, 2);
    sum_white += std::pow(t.error_a / t.std_white, 2);
    EXPECT_GT(t.bandwidth, 1.0);
  }
  const double rms_hac = std::sqrt(sum_hac / kTrials);
  const double rms_white = std::sqrt(sum_white / kTrials);
  // White noise would give 1 for both; the AR(1) long-run factor is
  // sqrt((1 + rho) / (1 - rho)) = 2.4 for the white std.
  EXPECT_GT(rms_white, 1.8) << "the white-noise std should be too small here";
  EXPECT_GT(rms_hac, 0.75);
  EXPECT_LT(rms_hac, 1.3) << "white: " << rms_white;
}

TEST(SmootherHacCovariance, ResidualLevelDifferentFromStated) {
  // White noise 3 x smaller than stated: the white std is 3 x too large,
  // the HAC one right.
  constexpr int kTrials = 200;
  constexpr int kEpochs = 400;
  std::mt19937_64 rng(777);
  double sum_hac = 0.0, sum_white = 0.0;
  for (int k = 0; k < kTrials; ++k) {
    const Trial t = RunTrial(&rng, 0.0, 0.1, 0.3, kEpochs);
    sum_hac += std::pow(t.error_a / t.std_hac, 2);
    sum_white += std::pow(t.error_a / t.std_white, 2);
  }
  const double rms_hac = std::sqrt(sum_hac / kTrials);
  const double rms_white = std::sqrt(sum_white / kTrials);
  EXPECT_LT(rms_white, 0.5);
  EXPECT_GT(rms_hac, 0.8);
  EXPECT_LT(rms_hac, 1.25);
}

TEST(SmootherHacCovariance, ModelCovarianceMatchesCeres) {
  std::mt19937_64 rng(1);
  std::normal_distribution<double> n01(0.0, 1.0);
  double a = 0.0, b = 0.0;
  ceres::Problem problem;
  std::vector<EpochResidualBlock> tags;
  for (int t = 0; t < 50; ++t) {
    const double x = 0.1 * t;
    tags.push_back({problem.AddResidualBlock(new ceres::AutoDiffCostFunction<Line, 1, 1, 1>(
                                                 new Line{x, 1.0 + x + 0.1 * n01(rng), 0.1}),
                                             nullptr, &a, &b),
                    t, "line"});
  }
  ceres::Solver::Options so;
  so.logging_type = ceres::SILENT;
  ceres::Solver::Summary summary;
  ceres::Solve(so, &problem, &summary);
  const HacResult h = ComputeHacCovariance(&problem, {&a, &b}, tags, 50, HacOptions());
  ceres::Covariance::Options co;
  ceres::Covariance cov(co);
  ASSERT_TRUE(cov.Compute({{&a, &a}, {&a, &b}, {&b, &b}}, &problem));
  double c[4];
  cov.GetCovarianceMatrix({&a, &b}, c);
  for (int i = 0; i < 2; ++i) {
    for (int j = 0; j < 2; ++j) EXPECT_NEAR(h.model(i, j), c[2 * i + j], 1e-9 * std::abs(c[0]));
  }
  // The kind's statistics: whitened mean square near 1 (noise as stated),
  // two parameters absorbed.
  ASSERT_EQ(h.kinds.size(), 1u);
  EXPECT_NEAR(h.kinds[0].mean_square * 50.0 / (50.0 - h.kinds[0].hat_trace), 1.0, 0.5);
  EXPECT_NEAR(h.kinds[0].hat_trace, 2.0, 1.0);
}

TEST(SmootherHacCovariance, UntaggedResidualBlockIsAnError) {
  double a = 0.0, b = 0.0;
  ceres::Problem problem;
  problem.AddResidualBlock(new ceres::AutoDiffCostFunction<Line, 1, 1, 1>(new Line{0, 1, 1}),
                           nullptr, &a, &b);
  EXPECT_THROW(ComputeHacCovariance(&problem, {&a}, {}, 1, HacOptions()), std::runtime_error);
}

}  // namespace
}  // namespace smoother
}  // namespace wheelins
