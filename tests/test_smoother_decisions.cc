// Whose decisions the smoothers follow (smoother_options.h Decisions,
// docs/smoother.md "Decisions"), end to end on the simulated smoke route:
//   - own decisions need no measurement from the navigator: the window on a
//     navigator that applies none makes its measurements with its own front
//     end, and is as accurate as with the EKF's;
//   - own decisions use every measurement (no gate), and on the smoke route
//     both smoothers with their own decisions end within 20 % (+ 5 cm) of
//     the shared ones, with about the same number of wheel factors.
// Frames, signs, units: wheelins/core/conventions.h.
#include <gtest/gtest.h>

#include <cmath>
#include <memory>
#include <string>

#include "support/smoke_dataset.h"
#include "wheelins/ekf/navigator.h"
#include "wheelins/frontend/navigator.h"
#include "wheelins/simulator/simulation.h"
#include "wheelins/smoother/batch_smoother.h"
#include "wheelins/smoother/sliding_window.h"

namespace wheelins {
namespace smoother {
namespace {

// The EKF as a navigator whose measurements are kept from the smoother: a
// smoother on its decisions has no measurement factor.
class SilentNavigator final : public frontend::Navigator {
 public:
  SilentNavigator(const ekf::EkfOptions& o, const RunConfig& run)
      : inner_(ekf::MakeNavigator(o, run)) {}
  void SetEpochCallback(EpochCallback cb) override {
    inner_->SetEpochCallback([this, cb = std::move(cb)](const frontend::Navigator&) { cb(*this); });
  }
  void SetMeasurementCallback(MeasurementCallback) override {}
  void SetOdometer(const OdoSeries& odo) override { inner_->SetOdometer(odo); }
  void AddSource(std::shared_ptr<frontend::MeasurementSource> s) override {
    inner_->AddSource(std::move(s));
  }
  void AddImu(const ImuSample& raw, bool after_gap) override { inner_->AddImu(raw, after_gap); }
  void Finish() override { inner_->Finish(); }
  const NavState& nav() const override { return inner_->nav(); }
  const ImuErrors& errors() const override { return inner_->errors(); }
  frontend::ErrorCovariance Covariance() const override { return inner_->Covariance(); }
  const frontend::NavigationStats& navigation_stats() const override {
    return inner_->navigation_stats();
  }
  estimation::Mode mode() const override { return inner_->mode(); }
  factors::ErrorStateLayout layout() const override { return inner_->layout(); }
  Vec3 raw_gyro_offset() const override { return inner_->raw_gyro_offset(); }
  frontend::FrontEndOptions front_end_options() const override {
    return inner_->front_end_options();
  }
  std::string description() const override { return "a silent EKF"; }

 private:
  std::unique_ptr<frontend::Navigator> inner_;
};

struct Outcome {
  double final_error = NAN;  // [m] horizontal, vehicle point against the truth
  std::size_t wheel = 0;     // wheel-speed/NHC factors
  std::size_t rejected = 0;  // of the navigator's gate, used (batch)
};

const testsupport::SmokeDataset& Smoke() {
  static const testsupport::SmokeDataset s =
      testsupport::WriteSmokeDataset("wheelins_test_smoother_decisions");
  return s;
}

const simulator::Dataset& Data() {
  static const simulator::Dataset d = simulator::Simulate(Smoke().sim);
  return d;
}

double FinalError(const TrajectoryPoint& last) {
  const TruthRecord& truth = Data().wheel.truth.back();
  EXPECT_NEAR(last.t, truth.t, 1e-6);
  return (last.p_n - truth.p_wheel_n).head<2>().norm();
}

std::size_t WheelCount(
    const std::vector<std::pair<const frontend::MeasurementKind*, std::size_t>>& counts) {
  for (const auto& [kind, n] : counts) {
    if (kind == &frontend::WheelNhcKind()) return n;
  }
  return 0;
}

Outcome Window(const frontend::NavigatorFactory& navigator, Decisions decisions) {
  SmootherOptions o;
  o.covariance = false;
  o.decisions = decisions;
  WindowOptions w;
  w.covariance = false;
  SlidingWindowSmoother window(Smoke().config, navigator, o, w);
  TrajectoryPoint last;
  window.SetCausalSink([&](const estimation::OutputEpoch& e) { last = e.vehicle; });
  const ImuSeries& samples = Data().wheel.samples;
  for (const ImuSample& s : samples) window.AddImu(s, false);
  window.Finish();
  Outcome r;
  r.final_error = FinalError(last);
  r.wheel = WheelCount(window.stats().measurements);
  return r;
}

Outcome Batch(Decisions decisions) {
  SmootherOptions o;
  o.covariance = false;
  o.decisions = decisions;
  BatchSmoother batch(Smoke().config, ekf::EkfOptions(), o);
  ImuData imu;
  imu.samples = Data().wheel.samples;
  imu.file = "simulated smoke route";
  batch.Build(imu);
  batch.Solve();
  TrajectoryPoint last;
  batch.Epochs([&](const estimation::OutputEpoch& e) { last = e.vehicle; });
  Outcome r;
  r.final_error = FinalError(last);
  r.wheel = batch.counts().wheel;
  r.rejected = batch.counts().rejected_by_ekf;
  return r;
}

void ExpectClose(const char* what, const Outcome& own, const Outcome& shared) {
  std::printf("%-40s final error own %.3f m, shared %.3f m; wheel factors %zu / %zu\n", what,
              own.final_error, shared.final_error, own.wheel, shared.wheel);
  EXPECT_LT(own.final_error, 1.2 * shared.final_error + 0.05) << what;
  EXPECT_NEAR(static_cast<double>(own.wheel), static_cast<double>(shared.wheel),
              0.05 * static_cast<double>(shared.wheel))
      << what;
}

TEST(SmootherDecisions, OwnDecisionsNeedNoMeasurementFromTheNavigator) {
  const frontend::NavigatorFactory silent([](const RunConfig& run) {
    return std::make_unique<SilentNavigator>(ekf::EkfOptions(), run);
  });
  const Outcome shared_silent = Window(silent, Decisions::kShared);
  EXPECT_EQ(shared_silent.wheel, 0u) << "the silent navigator gives no measurement";
  const Outcome own = Window(silent, Decisions::kOwn);
  const Outcome shared = Window(ekf::EkfOptions(), Decisions::kShared);
  EXPECT_GT(own.wheel, 0u);
  ExpectClose("window, own decisions on a silent navigator", own, shared);
}

TEST(SmootherDecisions, BatchOwnDecisionsUseEveryMeasurementAndMatchShared) {
  const Outcome shared = Batch(Decisions::kShared);
  const Outcome own = Batch(Decisions::kOwn);
  EXPECT_EQ(own.rejected, 0u) << "own decisions have no gate verdicts";
  ExpectClose("batch, own against shared decisions", own, shared);
}

TEST(SmootherDecisions, WindowOwnDecisionsMatchShared) {
  const Outcome shared = Window(ekf::EkfOptions(), Decisions::kShared);
  const Outcome own = Window(ekf::EkfOptions(), Decisions::kOwn);
  ExpectClose("window, own against shared decisions", own, shared);
}

}  // namespace
}  // namespace smoother
}  // namespace wheelins
