// Running the batch and the sliding-window smoother over an IMU record with
// a cut gap (tests/support/gap_runs.h CutGap), for the smoothers' gap tests
// (issue 21, item 1; docs/smoother.md "Gaps"): the vehicle-point track of
// every output epoch, as gap_runs.h's RunFilter gives it for the EKF, and the
// run's events. Frames, signs, units: wheelins/core/conventions.h.
#pragma once

#include <cmath>
#include <vector>

#include "support/gap_runs.h"
#include "wheelins/ekf/navigator.h"
#include "wheelins/core/rotation.h"
#include "wheelins/core/run_events.h"
#include "wheelins/smoother/batch_smoother.h"
#include "wheelins/smoother/sliding_window.h"

namespace wheelins {
namespace test {

struct SmootherTrack {
  RunTrack track;   // t, vehicle p_n and heading of every output epoch
  RunEvents events;
  bool finite = true;  // every output epoch finite
};

// The flags of a FlaggedImu as ImuData::gaps (as ReadImu reports them).
inline ImuData ToImuData(const FlaggedImu& imu) {
  ImuData d;
  d.samples = imu.samples;
  d.file = "cut record";
  for (std::size_t i = 1; i < imu.samples.size(); ++i) {
    if (imu.after_gap[i]) d.gaps.push_back({i, imu.samples[i - 1].t, imu.samples[i].t});
  }
  return d;
}

inline void AddEpoch(const estimation::OutputEpoch& e, SmootherTrack* out) {
  const TrajectoryPoint& v = e.vehicle;
  out->finite = out->finite && v.p_n.allFinite() && v.v_n.allFinite() &&
                v.q_n_x.coeffs().allFinite() && e.nav.v_n.allFinite();
  out->track.t.push_back(v.t);
  out->track.p_n.push_back(v.p_n);
  out->track.heading.push_back(Heading<double>(v.q_n_x.toRotationMatrix()));
}

inline SmootherTrack RunBatchTrack(const RunConfig& config, const ekf::EkfOptions& ekf_options,
                                   const smoother::SmootherOptions& options,
                                   const FlaggedImu& imu) {
  SmootherTrack out;
  const ImuData data = ToImuData(imu);
  smoother::BatchSmoother batch(config, ekf_options, options);
  batch.Build(data);
  batch.Solve();
  batch.Epochs([&out](const estimation::OutputEpoch& e) { AddEpoch(e, &out); });
  static_cast<frontend::NavigationStats&>(out.track.stats) = batch.navigation_stats();
  out.events = batch.events();
  return out;
}

// The window's causal output.
inline SmootherTrack RunWindowTrack(const RunConfig& config, const ekf::EkfOptions& ekf_options,
                                    const smoother::SmootherOptions& options,
                                    const smoother::WindowOptions& window,
                                    const FlaggedImu& imu) {
  SmootherTrack out;
  smoother::SlidingWindowSmoother w(config, ekf_options, options, window);
  w.SetCausalSink([&out](const estimation::OutputEpoch& e) { AddEpoch(e, &out); });
  for (std::size_t i = 0; i < imu.samples.size(); ++i) w.AddImu(imu.samples[i], imu.after_gap[i]);
  w.Finish();
  static_cast<frontend::NavigationStats&>(out.track.stats) = w.navigation_stats();
  out.events = w.events();
  return out;
}

inline std::size_t CountEvents(const RunEvents& events, RunEventKind kind) {
  std::size_t n = 0;
  for (const RunEvent& e : events) n += e.kind == kind ? 1 : 0;
  return n;
}

}  // namespace test
}  // namespace wheelins
