// Internal to the batch smoother (not installed): a navigator
// (frontend/navigator.h) that replays a solved trajectory, for the batch's
// own decisions (smoother_options.h Decisions::kOwn). Its front end
// (frontend/front_end.h) is asked about the replayed estimate: the
// stationary detector's rest rate, the speed and the speed-lag shift come
// from the batch's smoothed solution, and every measurement is used (no
// gate). The initialisation, the covariance at t0 and after a split, the
// gaps and the events are those of the first (shared-decisions) pass.
#pragma once

#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "wheelins/core/config.h"
#include "wheelins/estimation/outputs.h"
#include "wheelins/frontend/front_end.h"
#include "wheelins/frontend/navigator.h"

namespace wheelins {
namespace smoother {

// The replayed trajectory: per IMU sample from t0 on, the state and the
// vehicle point's velocity; the IMU errors per node (held between nodes).
struct ReplayedTrajectory {
  std::vector<NavState> nav;
  std::vector<Vec3> vehicle_v_n;
  std::vector<std::uint32_t> errors_index;  // into `errors`, per sample
  std::vector<ImuErrors> errors;
  // The first pass's navigator state and covariance at t0 and at the node
  // after each split: the priors of the second graph are the first's (a
  // prior centred on the smoothed state would count the data twice).
  struct Prior {
    double t = 0.0;
    NavState nav;
    ImuErrors errors;
    frontend::ErrorCovariance P = frontend::ErrorCovariance::Zero();
  };
  std::vector<Prior> priors;
  const Prior* PriorAt(double t) const;
  void Add(const estimation::OutputEpoch& e);
};

class ReplayNavigator final : public frontend::Navigator {
 public:
  // What the first pass's navigator said of itself.
  struct Identity {
    estimation::Mode mode = estimation::Mode::kWheelImu;
    factors::ErrorStateLayout layout;
    Vec3 raw_gyro_offset = Vec3::Zero();
    frontend::FrontEndOptions front_end;
    std::string description;
  };
  ReplayNavigator(const RunConfig& run, const Identity& identity,
                  std::shared_ptr<const ReplayedTrajectory> trajectory,
                  const frontend::NavigationStats& stats);

  void SetEpochCallback(EpochCallback cb) override { epoch_cb_ = std::move(cb); }
  void SetMeasurementCallback(MeasurementCallback cb) override { measurement_cb_ = std::move(cb); }
  void SetOdometer(const OdoSeries& odo) override { front_.SetOdometer(odo); }
  void AddSource(std::shared_ptr<frontend::MeasurementSource> s) override {
    front_.AddSource(std::move(s));
  }
  void AddImu(const ImuSample& raw, bool after_gap) override;
  void Finish() override {}

  const NavState& nav() const override { return current_.nav_; }
  const ImuErrors& errors() const override { return current_.errors_; }
  frontend::ErrorCovariance Covariance() const override;
  const frontend::NavigationStats& navigation_stats() const override { return stats_; }
  estimation::Mode mode() const override { return identity_.mode; }
  factors::ErrorStateLayout layout() const override { return identity_.layout; }
  Vec3 raw_gyro_offset() const override { return identity_.raw_gyro_offset; }
  frontend::FrontEndOptions front_end_options() const override { return identity_.front_end; }
  std::string description() const override {
    return "its own solution with " + identity_.description + "'s decisions";
  }

 private:
  // The replayed estimate as the front end's Estimate.
  struct Current final : frontend::Estimate {
    NavState nav_;
    ImuErrors errors_;
    Vec3 vehicle_v_n_ = Vec3::Zero();
    const NavState& nav() const override { return nav_; }
    const ImuErrors& errors() const override { return errors_; }
    Vec3 VehicleVelocity() const override { return vehicle_v_n_; }
  };

  RunConfig run_;
  Identity identity_;
  std::shared_ptr<const ReplayedTrajectory> trajectory_;
  frontend::NavigationStats stats_;
  frontend::FrontEnd front_;
  Current current_;
  std::size_t next_ = 0;  // the next replayed sample
  EpochCallback epoch_cb_;
  MeasurementCallback measurement_cb_;
};

}  // namespace smoother
}  // namespace wheelins
