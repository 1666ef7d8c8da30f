// IMU preintegration and IMU factor speed (docs/smoother.md, "IMU
// preintegration"), on one core, in ns per IMU sample (items/s inverted):
//
//   bench_smoother --benchmark_filter=Preint
//
// BM_PreintAdd            Preintegration::Add per sample (increments, coning
//                         and sculling, their error derivatives, 9x12
//                         Jacobians and 9x9 covariance), 1 s intervals.
// BM_PreintReintegrate    Preintegration::Reintegrate of a 1 s interval, per
//                         sample.
// BM_PreintFactorEvaluate ImuFactor::Evaluate with all Jacobians (10 blocks,
//                         automatic differentiation), per evaluation; the
//                         per-sample figure divides by the interval's samples.
// The synthetic motion is a wheel of radius 0.3 m rolling at 6 m/s (spin 20
// rad/s about the IMU x axis) on a gentle turn, at 200 Hz; GTSAM publishes
// 150-500 ns per sample for its (mid-point, bias-Jacobian) preintegration.
// Conventions: wheelins/core/conventions.h.
#include <benchmark/benchmark.h>

#include <memory>

#include "wheelins/smoother/imu_factor.h"
#include "wheelins/smoother/preintegration.h"

namespace wheelins {
namespace smoother {
namespace {

constexpr double kRate = 200.0;      // [Hz]
constexpr double kSpin = 20.0;       // [rad/s]
constexpr double kTurnRate = 0.2;    // [rad/s]
constexpr int kSamplesPerInterval = 200;

// Raw samples of the synthetic wheel (plausible, not an exact motion).
ImuSeries SyntheticSamples(int n) {
  ImuSeries s(n + 1);
  for (int k = 0; k <= n; ++k) {
    const double t = k / kRate;
    const double alpha = kSpin * t;
    s[k].t = t;
    s[k].dt = k == 0 ? 0.0 : 1.0 / kRate;
    // Spin about x; the turn (about n's vertical) seen in the spinning axes.
    s[k].gyro = Vec3(kSpin, kTurnRate * std::sin(alpha), kTurnRate * std::cos(alpha)) +
                Vec3(1e-3, -2e-3, 5e-4);
    // Gravity rotating in the wheel plane, plus a centripetal part.
    s[k].accel = Vec3(0.3, -kDefaultGravity * std::sin(alpha), -kDefaultGravity * std::cos(alpha)) +
                 Vec3(0.0, 1.2, 0.0);
  }
  return s;
}

PreintegrationParams BenchParams() {
  PreintegrationParams p;
  p.noise.arw = 0.24 * kDegPerSqrtHourToRadPerSqrtSec;
  p.noise.vrw = 3.0 * kMPerSecPerSqrtHourToMPerSecPerSqrtSec;
  p.mechanization.earth_rotation = true;
  p.mechanization.latitude = 0.5;
  return p;
}

std::shared_ptr<Preintegration> Interval(const ImuSeries& samples) {
  auto pre = std::make_shared<Preintegration>(BenchParams(), samples.front().t, ImuErrors());
  for (std::size_t k = 1; k < samples.size(); ++k) pre->Add(samples[k]);
  return pre;
}

void BM_PreintAdd(benchmark::State& state) {
  const ImuSeries samples = SyntheticSamples(kSamplesPerInterval);
  for (auto _ : state) {
    Preintegration pre(BenchParams(), samples.front().t, ImuErrors());
    for (std::size_t k = 1; k < samples.size(); ++k) pre.Add(samples[k]);
    benchmark::DoNotOptimize(pre.delta_p());
  }
  state.SetItemsProcessed(state.iterations() * kSamplesPerInterval);
}
BENCHMARK(BM_PreintAdd);

void BM_PreintReintegrate(benchmark::State& state) {
  const auto pre = Interval(SyntheticSamples(kSamplesPerInterval));
  ImuErrors e;
  for (auto _ : state) {
    e.bg.x() += 1e-9;
    pre->Reintegrate(e);
    benchmark::DoNotOptimize(pre->delta_p());
  }
  state.SetItemsProcessed(state.iterations() * kSamplesPerInterval);
}
BENCHMARK(BM_PreintReintegrate);

void BM_PreintFactorEvaluate(benchmark::State& state) {
  const auto pre = Interval(SyntheticSamples(kSamplesPerInterval));
  std::unique_ptr<ceres::CostFunction> factor(ImuFactor::Create(pre));
  double p_i[3] = {0, 0, 0}, q_i[4] = {0, 0, 0, 1}, v_i[3] = {6, 0, 0}, bg[3] = {0, 0, 0},
         ba[3] = {0, 0, 0}, sg[3] = {0, 0, 0}, sa[3] = {0, 0, 0}, p_j[3] = {6, 0.5, 0},
         q_j[4] = {0.1, 0, 0.1, 0.99}, v_j[3] = {6, 1, 0};
  const double* blocks[kImuNumBlocks] = {p_i, q_i, v_i, bg, ba, sg, sa, p_j, q_j, v_j};
  double residual[kPreintDim];
  double jac[kImuNumBlocks][kPreintDim * 4];
  double* jacobians[kImuNumBlocks];
  for (int k = 0; k < kImuNumBlocks; ++k) jacobians[k] = jac[k];
  for (auto _ : state) {
    benchmark::DoNotOptimize(factor->Evaluate(blocks, residual, jacobians));
  }
  state.SetItemsProcessed(state.iterations());
  state.counters["ns_per_sample"] = benchmark::Counter(
      static_cast<double>(state.iterations()) * kSamplesPerInterval,
      benchmark::Counter::kIsRate | benchmark::Counter::kInvert);
}
BENCHMARK(BM_PreintFactorEvaluate);

}  // namespace
}  // namespace smoother
}  // namespace wheelins

BENCHMARK_MAIN();
