// The EKF as a navigator (navigator.h).
#include "wheelins/ekf/navigator.h"

#include "wheelins/ekf/wheel_ins_filter.h"

namespace wheelins {
namespace ekf {
namespace {

class FilterNavigator final : public frontend::Navigator {
 public:
  FilterNavigator(const RunConfig& run, const EkfOptions& options)
      : options_(Front(options, run)), filter_(run, options_) {}

  void SetEpochCallback(EpochCallback cb) override {
    filter_.SetEpochCallback([this, cb = std::move(cb)](const WheelInsFilter&) { cb(*this); });
  }
  void SetMeasurementCallback(MeasurementCallback cb) override {
    filter_.SetMeasurementCallback(std::move(cb));
  }
  void SetOdometer(const OdoSeries& odo) override { filter_.SetOdometer(odo); }
  void AddSource(std::shared_ptr<frontend::MeasurementSource> source) override {
    filter_.AddSource(std::move(source));
  }
  void AddImu(const ImuSample& raw, bool after_gap) override { filter_.AddImu(raw, after_gap); }
  void Finish() override { filter_.Finish(); }

  const NavState& nav() const override { return filter_.ekf().nav(); }
  const ImuErrors& errors() const override { return filter_.ekf().errors(); }
  frontend::ErrorCovariance Covariance() const override {
    return filter_.ekf().P().topLeftCorner<factors::kFull, factors::kFull>();
  }
  const frontend::NavigationStats& navigation_stats() const override { return filter_.stats(); }
  estimation::Mode mode() const override { return options_.mode; }
  factors::ErrorStateLayout layout() const override {
    return factors::ErrorStateLayout::FromDim(options_.state_dim);
  }
  Vec3 raw_gyro_offset() const override { return options_.raw_gyro_offset; }
  frontend::FrontEndOptions front_end_options() const override {
    return FrontEndOptionsOf(options_);
  }
  std::string description() const override { return "the EKF's run"; }

 private:
  static EkfOptions Front(const EkfOptions& options, const RunConfig& run) {
    EkfOptions front = options;
    front.mode = ResolveMode(options, run);
    front.mode_auto = false;
    front.output_interval = 0.0;  // an epoch callback after every sample
    // With ekf.estimate_gyro_axle_coupling the front end estimates the
    // spin-axis column of N, which the smoothers hold (Node::ng; its error
    // states stay the 21 of layout(): N is not a parameter block).
    return front;
  }

  EkfOptions options_;
  WheelInsFilter filter_;
};

}  // namespace

std::unique_ptr<frontend::Navigator> MakeNavigator(const EkfOptions& options,
                                                   const RunConfig& run) {
  return std::make_unique<FilterNavigator>(run, options);
}

}  // namespace ekf
}  // namespace wheelins
