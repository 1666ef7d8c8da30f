// A navigator: an estimator that runs the front end (front_end.h) sample by
// sample and answers its queries; what the smoothers run on. The smoothers
// (smoother/) take a NavigatorFactory and never name an estimator type: the
// EKF is one navigator (ekf::MakeNavigator, ekf/navigator.h), given by the
// program that chooses it (apps/, the tests), so that smoother/ neither
// includes nor links ekf/ (tests/test_module_boundaries.cc checks it).
//
// What a smoother takes from its navigator:
//   - its measurements with their verdicts (MeasurementCallback: every
//     measurement it applied, AppliedMeasurement), the nodes' epochs;
//   - its state after every sample (EpochCallback: nav, errors, the
//     error-state covariance), the nodes' initial guesses, the prior of the
//     first node, and the prior after a gap the graph does not bridge;
//   - its gaps, re-acquisitions and divergences (stats().events).
// The EKF as navigator is "shared decisions": the smoother uses the EKF's
// stationary detector, speed-lag shift and gate (docs/smoother.md).
//
// Frames, signs, units: wheelins/core/conventions.h.
#pragma once

#include <functional>
#include <memory>
#include <string>
#include <type_traits>
#include <utility>

#include <Eigen/Core>

#include "wheelins/core/config.h"
#include "wheelins/core/run_events.h"
#include "wheelins/estimation/initialization.h"
#include "wheelins/factors/error_state.h"
#include "wheelins/frontend/front_end.h"
#include "wheelins/frontend/measurement.h"
#include "wheelins/frontend/registry.h"

namespace wheelins {
namespace frontend {

// What every navigator counts (the smoothers' summaries).
struct NavigationStats {
  std::int64_t imu_samples = 0;  // samples processed (after initialisation)
  std::int64_t gaps = 0;
  double gap_time = 0.0;         // [s] summed over the gaps
  double first_time = 0.0;
  double last_time = 0.0;
  std::int64_t reacquisitions = 0;
  double distance = 0.0;         // travelled by the vehicle point [m]
  estimation::AlignmentResult alignment;
  // Gaps, divergences and re-acquisitions with their times (run_events.h).
  RunEvents events;
};

using ErrorCovariance = Eigen::Matrix<double, factors::kFull, factors::kFull>;

class Navigator {
 public:
  virtual ~Navigator() = default;
  using EpochCallback = std::function<void(const Navigator&)>;
  using MeasurementCallback = std::function<void(const AppliedMeasurement&)>;

  // After every sample's prediction and updates (every sample: a navigator
  // for a smoother has no output interval).
  virtual void SetEpochCallback(EpochCallback cb) = 0;
  // At every measurement applied, before its epoch callback.
  virtual void SetMeasurementCallback(MeasurementCallback cb) = 0;
  virtual void SetOdometer(const OdoSeries& odo) = 0;
  virtual void AddSource(std::shared_ptr<MeasurementSource> source) = 0;
  virtual void AddImu(const ImuSample& raw, bool after_gap) = 0;
  // Throws InputError if the data ended before it could initialise.
  virtual void Finish() = 0;

  virtual const NavState& nav() const = 0;
  virtual const ImuErrors& errors() const = 0;
  // The error-state covariance (factors/error_state.h order, kFull x kFull).
  virtual ErrorCovariance Covariance() const = 0;
  virtual const NavigationStats& navigation_stats() const = 0;
  virtual estimation::Mode mode() const = 0;
  // The error states estimated (ekf.state_dim: 21, 15 or 9).
  virtual factors::ErrorStateLayout layout() const = 0;
  // Added to every raw gyro sample before use [rad/s] (ekf.raw_gyro_offset).
  virtual Vec3 raw_gyro_offset() const = 0;
  // The options of its front end (a smoother with decisions of its own
  // runs a front end of its own with the same keys).
  virtual FrontEndOptions front_end_options() const = 0;
  // "the EKF's run": how summaries name the front end.
  virtual std::string description() const = 0;
};

// Makes the navigator of a run. Constructed from a callable, or from the
// options of an estimator for which a function
//   std::unique_ptr<Navigator> MakeNavigator(const Options&, const RunConfig&)
// is found by argument-dependent lookup (ekf::MakeNavigator for
// ekf::EkfOptions): `BatchSmoother smoother(run, ekf_options, options)`
// compiles where the caller includes ekf/navigator.h, and smoother/ does not.
class NavigatorFactory {
 public:
  using Make = std::function<std::unique_ptr<Navigator>(const RunConfig&)>;
  NavigatorFactory() = default;
  explicit NavigatorFactory(Make make) : make_(std::move(make)) {}
  template <class Options,
            class = decltype(MakeNavigator(std::declval<const Options&>(),
                                           std::declval<const RunConfig&>()))>
  NavigatorFactory(const Options& options)  // NOLINT: implicit by design (header)
      : make_([options](const RunConfig& run) { return MakeNavigator(options, run); }) {}

  // Throws std::logic_error when empty.
  std::unique_ptr<Navigator> operator()(const RunConfig& run) const;
  explicit operator bool() const { return static_cast<bool>(make_); }

 private:
  Make make_;
};

}  // namespace frontend
}  // namespace wheelins
