// Trajectory association: the reference (truth) interpolated at the epochs of
// an estimate. Estimate and truth may have different rates and spans.
//
// Frames and units: wheelins/core/conventions.h (n = NED at the start point,
// SI inside). Both inputs must be expressed in the same n frame.
//
// For each estimate epoch t with truth records t_i <= t <= t_{i+1}:
//   s = (t - t_i) / (t_{i+1} - t_i)
//   p_ref(t)   = p_i + s (p_{i+1} - p_i)                  (linear)
//   psi_ref(t) = psi_i + s WrapPi(psi_{i+1} - psi_i)      (shortest arc)
//   d_ref(t)   = d_i + s (d_{i+1} - d_i)                  (travelled distance)
// An estimate epoch outside [t_0, t_N] is dropped (counted in
// outside_span); one strictly inside a truth interval longer than
// max_truth_gap is dropped too (counted in in_truth_gap, logged once). Distances of the
// associated epochs are re-referenced to the first associated epoch
// (distance 0 there).
//
// Which point is compared: the estimate's positions as they are (the point
// its producer describes, optionally moved by a lever arm, see
// AssociationOptions::lever_arm_x) against the truth's wheel centre
// (p_wheel_n, the v-frame origin of a Wheel-IMU) by default, or the truth's
// IMU position (p_imu_n).
//
// Heading: the VEHICLE heading of both. The truth's is rpy_vehicle.z(); the
// estimate's comes from AssociationOptions::vehicle_heading (default: the
// heading of the described frame, i.e. the estimate describes the vehicle).
// For a Wheel-IMU estimate use WheelImuVehicleHeading().
//
// Travelled distance of the reference: the truth's `distance` field when it
// grows over the series; if it is zero throughout (a reference that carries
// no distance, e.g. an i2Nav .nav file), the 3-D path length of the compared
// truth point is accumulated instead (documented, logged).
//
// Bad input (empty series, non-finite values, times that do not increase, a
// decreasing distance) throws wheelins::InputError naming the series
// (AssociationOptions::estimate_name / truth_name), the record and the key.
#pragma once

#include <cstddef>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "wheelins/core/types.h"

namespace wheelins {
namespace evaluation {

// Which truth position the estimate is compared with.
enum class TruthPoint { kWheelCentre, kImu };

struct AssociationOptions {
  TruthPoint truth_point = TruthPoint::kWheelCentre;
  // A truth interval longer than this [s] is not interpolated across.
  double max_truth_gap = 1.0;
  // Lever arm in the estimate's described frame x, applied to the estimate
  // before comparison: p_compared = p_n + C_n_x l_x (e.g. the IMU-to-wheel-
  // centre lever arm l^b to compare an IMU trajectory with the wheel centre).
  Vec3 lever_arm_x = Vec3::Zero();
  // Vehicle heading [rad] of an estimate epoch. Empty: Heading(C_n_x).
  std::function<double(const TrajectoryPoint&)> vehicle_heading;
  // Decimation [s]: an estimate epoch less than this (minus 1 us of slack
  // for the rounding of sample times) after the last associated epoch is
  // skipped (counted in Association::decimated; it is
  // still checked). 0: every epoch. The scores' default
  // (DefaultScoreOptions, score.h) is kDefaultScoreInterval.
  double min_interval = 0.0;
  // Names used in error messages (typically the file paths).
  std::string estimate_name = "estimate";
  std::string truth_name = "truth";
};

// One estimate epoch paired with the interpolated reference.
struct AssociatedEpoch {
  double t = 0.0;                // [s]
  Vec3 p_est_n = Vec3::Zero();   // estimate position (after lever arm) [m]
  Vec3 p_ref_n = Vec3::Zero();   // reference position of the compared point [m]
  double heading_est = 0.0;      // estimate vehicle heading [rad]
  double heading_ref = 0.0;      // reference vehicle heading [rad]
  double distance_ref = 0.0;     // reference distance since the first epoch [m]
};

struct Association {
  std::vector<AssociatedEpoch> epochs;
  std::size_t outside_span = 0;   // estimate epochs outside the truth span
  std::size_t in_truth_gap = 0;   // estimate epochs inside a truth gap
  std::size_t decimated = 0;      // estimate epochs skipped by min_interval
  bool distance_from_positions = false;  // true: truth distance accumulated
};

// The truth one record at a time, in time order: returns false at the end.
// (A TruthStream, wheelins/core/truth_stream.h, or a series in memory.)
using TruthSource = std::function<bool(TruthRecord*)>;

// Associate() for an estimate that arrives one epoch at a time and a truth
// read as it is needed: memory holds the associated epochs only (decimated
// by AssociationOptions::min_interval), never the estimate or the truth
// series. Same rules, checks and result as Associate(); an estimate epoch
// is checked when added, a truth record when read, and Finish() reads and
// checks the rest of the truth.
class IncrementalAssociation {
 public:
  IncrementalAssociation(TruthSource truth, AssociationOptions options);
  // The next estimate epoch (times strictly increasing).
  void Add(const TrajectoryPoint& estimate);
  // The association; InputError when no epoch could be associated, or the
  // estimate or the truth is empty.
  Association Finish();

 private:
  friend class SharedTruthAssociation;  // reads the rest of the truth in step
  bool ReadTruth();  // the next record into b_; false at the end

  TruthSource truth_;
  AssociationOptions options_;
  Association out_;
  std::vector<double> path_;      // path length of the truth point, per epoch
  std::size_t estimates_ = 0;     // epochs added
  double prev_estimate_t_ = 0.0;
  std::size_t truth_records_ = 0; // truth records read
  bool truth_ended_ = false;
  TruthRecord a_, b_;             // the truth interval [a_, b_]
  TruthRecord first_truth_;
  double path_a_ = 0.0, path_b_ = 0.0;  // path length at a_ and b_
  bool have_last_ = false;
  double last_t_ = 0.0;           // last associated epoch
  bool gap_logged_ = false;
};

// Several estimates of one run (e.g. the causal and the smoothed trajectory
// of the sliding window) associated with one truth read once: each estimate
// is an IncrementalAssociation with the same options (so each result is the
// one a truth of its own gives), fed from one TruthSource. The records
// between the estimate furthest behind and the one furthest ahead are held
// (memory grows with that lag, not with the truth), and Finish() reads the
// rest of the truth for all estimates in step. After an exception from Add()
// or Finish() the object is only to be destroyed.
class SharedTruthAssociation {
 public:
  SharedTruthAssociation(TruthSource truth, const AssociationOptions& options,
                         std::size_t estimates);
  ~SharedTruthAssociation();
  SharedTruthAssociation(const SharedTruthAssociation&) = delete;
  SharedTruthAssociation& operator=(const SharedTruthAssociation&) = delete;
  // The next epoch of estimate `estimate` (< estimates; IncrementalAssociation::Add).
  void Add(std::size_t estimate, const TrajectoryPoint& epoch);
  // The associations, in the order of the estimates (IncrementalAssociation::Finish).
  std::vector<Association> Finish();
  // Most truth records held at once so far.
  std::size_t max_held() const;
  // Truth records read from the source so far.
  std::size_t truth_records() const;

 private:
  struct Buffer;
  std::unique_ptr<Buffer> buffer_;
  std::vector<std::unique_ptr<IncrementalAssociation>> associations_;
};

// Pairs every estimate epoch with the truth interpolated at its time.
// Throws InputError on bad input, and when no epoch can be associated.
Association Associate(const Trajectory& estimate, const TruthSeries& truth,
                      const AssociationOptions& options = {});

// Vehicle heading from the attitude C_n_b of a Wheel-IMU (conventions.h,
// chain C_b^n = C_v^n C_w^v Rx(alpha) C_b^w). The axle direction in n,
//   a^n = C_n_b C_b_w e_x = C_n_v C_v_w e_x,
// does not depend on the wheel angle alpha. C_v_w e_x = Rz(AxleYaw) e_x =
// +-e_y (the vehicle's lateral axis), which Ry(theta_v) leaves unchanged, so
// for a vehicle of zero roll (C_n_v = Rz(psi_v) Ry(theta_v)) a^n is
// horizontal and points at psi_v + AxleYaw; hence
//   psi_v = atan2(a^n_E, a^n_N) - AxleYaw(axle), wrapped to (-pi, pi].
// Exact for zero vehicle roll (any pitch); otherwise off by about
// roll * pitch (second order).
double WheelImuVehicleHeading(const Quat& q_n_b, const WheelInstallation& installation);

}  // namespace evaluation
}  // namespace wheelins
