// Proof of the open registry (issue 18 item 4, docs/adding_a_factor.md): a
// toy barometric height (baro_height.h, baro_source.{h,cc}) added from
// outside ekf/ and smoother/ reaches the EKF, the batch smoother and the
// sliding window through one registration, and each of them uses it: its
// count, and a better height of the wheel centre than without it on the
// simulated smoke route (a hill of 8 deg).
#include <gtest/gtest.h>

#include <ceres/ceres.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <random>
#include <sstream>
#include <string>

#include "baro_height.h"
#include "baro_source.h"
#include "support/test_temp_path.h"
#include "wheelins/core/config.h"
#include "wheelins/core/error.h"
#include "wheelins/core/imu_checks.h"
#include "wheelins/core/io.h"
#include "wheelins/core/rotation.h"
#include "wheelins/ekf/navigator.h"
#include "wheelins/ekf/wheel_ins_filter.h"
#include "wheelins/frontend/registry.h"
#include "wheelins/simulator/dataset_writer.h"
#include "wheelins/simulator/simulation.h"
#include "wheelins/simulator/simulation_config.h"
#include "wheelins/smoother/batch_smoother.h"
#include "wheelins/smoother/sliding_window.h"

namespace wheelins {
namespace {

namespace fs = std::filesystem;

constexpr double kBaroStd = 0.02;   // [m]
constexpr double kBaroRate = 10.0;  // [Hz]
constexpr int kBaroSeed = 11;

// --- the model: its Jacobian, through the EKF's and the smoothers' paths --

TEST(ExtensionBaro, MeasurementJacobianMatchesNumericDifferentiation) {
  std::mt19937 rng(3);
  std::normal_distribution<double> n(0.0, 1.0);
  for (int trial = 0; trial < 10; ++trial) {
    NavState x;
    x.p_n = Vec3(n(rng), n(rng), n(rng)) * 10.0;
    x.v_n = Vec3(n(rng), n(rng), n(rng));
    x.q_n_b = QuatFromRotVec(Vec3(n(rng), n(rng), n(rng)));
    ImuErrors e;
    WheelInstallation inst;
    inst.lever_arm_b = Vec3(n(rng), n(rng), n(rng)) * 0.05;
    extension::BaroHeightModel model;
    model.height = 3.0 + n(rng);
    model.sigma = 0.3;
    const auto m = frontend::MakeMeasurement(extension::BaroKind(), 1.0, model);
    const factors::ErrorStateLayout layout = factors::ErrorStateLayout::Full();
    frontend::MeasVector r;
    frontend::MeasJacobian H;
    frontend::MeasCovariance R;
    ASSERT_TRUE(m->Linearize(x, e, inst, layout, &r, &H, &R));
    ASSERT_EQ(r.size(), 1);
    EXPECT_NEAR(R(0, 0), model.sigma * model.sigma, 1e-15);
    // Numeric: p += dr, C_n_b = Exp(phi) C_n_b (factors/error_state.h).
    const auto residual = [&](const Vec3& dr, const Vec3& phi) {
      const Vec3 p = x.p_n + dr;
      const Mat3 C = ExpSO3<double>(phi) * x.C_n_b();
      return -(p + C * inst.lever_arm_b).z() - model.height;
    };
    EXPECT_NEAR(r(0), residual(Vec3::Zero(), Vec3::Zero()), 1e-12);
    constexpr double h = 1e-6;
    for (int i = 0; i < 3; ++i) {
      const Vec3 d = Vec3::Unit(i) * h;
      const double d_pos = (residual(d, Vec3::Zero()) - residual(-d, Vec3::Zero())) / (2 * h);
      const double d_att = (residual(Vec3::Zero(), d) - residual(Vec3::Zero(), -d)) / (2 * h);
      EXPECT_NEAR(H(0, factors::kPos + i), d_pos, 1e-7) << "trial " << trial << " pos " << i;
      EXPECT_NEAR(H(0, factors::kAtt + i), d_att, 1e-7) << "trial " << trial << " att " << i;
    }
    for (int j = factors::kVel; j < factors::kVel + 3; ++j) EXPECT_EQ(H(0, j), 0.0);
    // The smoothers' factor: the whitened residual S r at the same state.
    std::unique_ptr<ceres::CostFunction> cost(m->NewCost(inst));
    const Quat q = x.q_n_b;
    double p[3] = {x.p_n.x(), x.p_n.y(), x.p_n.z()}, qd[4] = {q.x(), q.y(), q.z(), q.w()};
    double v[3] = {x.v_n.x(), x.v_n.y(), x.v_n.z()}, bg[3] = {0, 0, 0}, sg[3] = {0, 0, 0};
    const double* blocks[] = {p, qd, v, bg, sg};
    double whitened = 0.0;
    ASSERT_TRUE(cost->Evaluate(blocks, &whitened, nullptr));
    EXPECT_NEAR(whitened, r(0) / model.sigma, 1e-9);
  }
}

// --- the reader and the registration --------------------------------------

// The running test's own folder (ctest runs the tests of this file in
// parallel processes).
std::string TempDir(const std::string& name) {
  const fs::path dir = test::TestTempPath(name);
  fs::remove_all(dir);
  fs::create_directories(dir);
  return dir.string();
}

TEST(ExtensionBaro, ReaderNamesTheFileAndTheLine) {
  const std::string path = TempDir("reader") + "/baro.txt";
  std::ofstream(path) << "# t height\n1.0 2.0\n1.1 x\n";
  try {
    extension::ReadBaroFile(path);
    FAIL() << "a bad record must be an error";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find(path), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("line 3"), std::string::npos) << e.what();
  }
  std::ofstream(path) << "1.0 2.0\n1.0 2.1\n";
  EXPECT_THROW(extension::ReadBaroFile(path), InputError);
}

TEST(ExtensionBaro, RegisteredBySectionAndOpenedFromTheConfig) {
  const frontend::MeasurementRegistration* r =
      frontend::MeasurementRegistry::Global().FindSection("baro");
  ASSERT_NE(r, nullptr);
  EXPECT_EQ(&r->kind, &extension::BaroKind());
  EXPECT_EQ(r->kind.count_key, "baro");
  // A second registration of the same section is refused.
  EXPECT_THROW(frontend::MeasurementRegistry::Global().Register(*r), std::invalid_argument);
  // A key the registration does not name is an error naming the file and the key.
  const std::string dir = TempDir("keys");
  std::ofstream(dir + "/baro.txt") << "1.0 2.0\n";
  std::ofstream(dir + "/run.yaml") << "baro:\n  path: baro.txt\n  sigma: 0.1\n";
  const ConfigReader root = ConfigReader::Load(dir + "/run.yaml");
  try {
    frontend::OpenSources(root, RunConfig());
    FAIL() << "an unknown key must be an error";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("baro.sigma"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("path, std"), std::string::npos) << e.what();
  }
  std::ofstream(dir + "/run.yaml") << "baro:\n  path: baro.txt\n  std: 0.1\n";
  EXPECT_EQ(frontend::OpenSources(ConfigReader::Load(dir + "/run.yaml"), RunConfig()).size(), 1u);
}

// --- through the three estimators -----------------------------------------

struct BaroDataset {
  simulator::Dataset data;
  std::string config_path;       // wheel_imu.yaml + the baro section
  std::string plain_path;        // wheel_imu.yaml as written
};

const BaroDataset& Smoke() {
  static const BaroDataset d = [] {
    BaroDataset s;
    simulator::SimulationConfig sim = simulator::LoadSimulationConfig(
        std::string(WHEELINS_SOURCE_DIR) + "/data/smoke/simulation.yaml");
    sim.seed = 1;
    s.data = simulator::Simulate(sim);
    const std::string dir = TempDir("smoke");
    simulator::WriteDataset(sim, s.data, dir);
    // The barometer: the true wheel-centre height at 10 Hz plus white noise.
    std::mt19937 rng(kBaroSeed);
    std::normal_distribution<double> noise(0.0, kBaroStd);
    std::ofstream baro(dir + "/baro.txt");
    baro.precision(12);
    baro << "# t [s] height [m]\n";
    double next = s.data.wheel.truth.front().t;
    for (const TruthRecord& r : s.data.wheel.truth) {
      if (r.t + 1e-9 < next) continue;
      baro << r.t << " " << -r.p_wheel_n.z() + noise(rng) << "\n";
      next += 1.0 / kBaroRate;
    }
    s.plain_path = dir + "/wheel_imu.yaml";
    s.config_path = dir + "/wheel_imu_baro.yaml";
    std::ifstream plain(s.plain_path);
    std::ostringstream text;
    text << plain.rdbuf() << "\nbaro:\n  path: baro.txt\n  std: " << kBaroStd << "\n";
    std::ofstream(s.config_path) << text.str();
    return s;
  }();
  return d;
}

// RMS of the estimated minus the true wheel-centre height over the epochs.
class HeightError {
 public:
  explicit HeightError(const TruthSeries& truth) : truth_(truth) {}
  void Add(const TrajectoryPoint& p) {
    const auto it = std::lower_bound(truth_.begin(), truth_.end(), p.t - 1e-9,
                                     [](const TruthRecord& r, double t) { return r.t < t; });
    if (it == truth_.end() || std::abs(it->t - p.t) > 1e-9) return;
    const double d = p.p_n.z() - it->p_wheel_n.z();
    sum_ += d * d;
    ++n_;
  }
  double Rms() const { return n_ > 0 ? std::sqrt(sum_ / static_cast<double>(n_)) : NAN; }
  std::size_t epochs() const { return n_; }

 private:
  const TruthSeries& truth_;
  double sum_ = 0.0;
  std::size_t n_ = 0;
};

// A run's config, options and the registered sources of its config.
struct Run {
  explicit Run(const std::string& path)
      : root(ConfigReader::Load(path)),
        config(LoadRunConfig(root, {"ekf", "smoother", "baro"})),
        ekf(ekf::ReadEkfOptions(root.Child("ekf"))),
        smoother(smoother::ReadSmootherOptions(root.Child("smoother"))),
        window(smoother::ReadWindowOptions(root.Child("smoother"))) {
    config.mechanization.earth_rotation = true;  // sensed by the simulated gyros
    ekf.mode = ekf::ResolveMode(ekf, config);
    ekf.mode_auto = false;
  }
  // [docs:open]
  std::vector<std::shared_ptr<frontend::MeasurementSource>> Sources() const {
    return frontend::OpenSources(root, config);
  }
  // [docs:open]
  ConfigReader root;
  RunConfig config;
  ekf::EkfOptions ekf;
  smoother::SmootherOptions smoother;
  smoother::WindowOptions window;
};

struct Outcome {
  double rms = NAN;          // [m] height error of the wheel centre
  std::size_t used = 0;      // barometer measurements the estimator used
};

Outcome RunEkf(const std::string& path) {
  Run run(path);
  const ImuData imu = ReadImu(run.config.imu);
  HeightError error(Smoke().data.wheel.truth);
  // [docs:ekf]
  ekf::WheelInsFilter filter(run.config, run.ekf);
  for (auto& source : run.Sources()) filter.AddSource(std::move(source));
  // [docs:ekf]
  filter.SetEpochCallback([&](const ekf::WheelInsFilter& f) { error.Add(f.Vehicle()); });
  for (std::size_t i = 0; i < imu.samples.size(); ++i) filter.AddImu(imu.samples[i], imu.AfterGap(i));
  filter.Finish();
  Outcome o;
  o.rms = error.Rms();
  for (const auto& [kind, counts] : filter.stats().extension) {
    if (kind == &extension::BaroKind()) o.used = static_cast<std::size_t>(counts.accepted);
  }
  return o;
}

Outcome RunBatchSmoother(const std::string& path) {
  Run run(path);
  const ImuData imu = ReadImu(run.config.imu);
  // [docs:batch]
  smoother::BatchSmoother batch(run.config, run.ekf, run.smoother);
  for (auto& source : run.Sources()) batch.AddSource(std::move(source));
  batch.Build(imu);
  batch.Solve();
  // [docs:batch]
  HeightError error(Smoke().data.wheel.truth);
  batch.Epochs([&](const estimation::OutputEpoch& e) { error.Add(e.vehicle); });
  Outcome o;
  o.rms = error.Rms();
  for (const auto& [kind, n] : batch.counts().extension) {
    if (kind == &extension::BaroKind()) o.used = n;
  }
  return o;
}

Outcome RunWindowSmoother(const std::string& path) {
  Run run(path);
  const ImuData imu = ReadImu(run.config.imu);
  HeightError error(Smoke().data.wheel.truth);
  // [docs:window]
  smoother::SlidingWindowSmoother window(run.config, run.ekf, run.smoother, run.window);
  for (auto& source : run.Sources()) window.AddSource(std::move(source));
  // [docs:window]
  window.SetCausalSink([&](const estimation::OutputEpoch& e) { error.Add(e.vehicle); });
  for (std::size_t i = 0; i < imu.samples.size(); ++i) window.AddImu(imu.samples[i], imu.AfterGap(i));
  window.Finish();
  Outcome o;
  o.rms = error.Rms();
  for (const auto& [kind, n] : window.stats().measurements) {
    if (kind == &extension::BaroKind()) o.used = n;
  }
  return o;
}

void ExpectUsedAndBetter(const char* estimator, Outcome (*run)(const std::string&)) {
  const Outcome without = run(Smoke().plain_path);
  const Outcome with = run(Smoke().config_path);
  std::printf("%-8s height RMS without the barometer %.4f m, with it %.4f m (%zu used)\n",
              estimator, without.rms, with.rms, with.used);
  EXPECT_EQ(without.used, 0u) << estimator;
  // About 10 Hz over the route (the static start included): most are used.
  const double duration = Smoke().data.duration;
  EXPECT_GT(static_cast<double>(with.used), 0.8 * kBaroRate * duration) << estimator;
  EXPECT_LT(with.rms, 0.7 * without.rms) << estimator;
  EXPECT_LT(with.rms, 2.0 * kBaroStd) << estimator;
}

TEST(ExtensionBaro, TheEkfUsesItAndItsHeightImproves) { ExpectUsedAndBetter("ekf", RunEkf); }

TEST(ExtensionBaro, TheBatchSmootherUsesItAndItsHeightImproves) {
  ExpectUsedAndBetter("batch", RunBatchSmoother);
}

TEST(ExtensionBaro, TheSlidingWindowUsesItAndItsHeightImproves) {
  ExpectUsedAndBetter("window", RunWindowSmoother);
}

}  // namespace
}  // namespace wheelins
