// Trajectory association (see wheelins/evaluation/association.h).
#include "wheelins/evaluation/association.h"

#include <glog/logging.h>

#include <algorithm>
#include <cmath>
#include <deque>
#include <string>
#include <utility>

#include "wheelins/core/error.h"

namespace wheelins {
namespace evaluation {
namespace {

std::string Record(std::size_t i) { return "record " + std::to_string(i); }

bool Finite(const Vec3& v) { return v.allFinite(); }

// One estimate epoch (record i, previous epoch `prev` or null).
void CheckEstimatePoint(const TrajectoryPoint& p, const TrajectoryPoint* prev, std::size_t i,
                        const std::string& name) {
  if (!std::isfinite(p.t)) throw InputError(name, Record(i), "key t: not finite");
  if (!Finite(p.p_n)) throw InputError(name, Record(i), "key position: not finite");
  if (!p.q_n_x.coeffs().allFinite()) throw InputError(name, Record(i), "key attitude: not finite");
  if (prev && !(p.t > prev->t))
    throw InputError(name, Record(i),
                     "key t: time " + std::to_string(p.t) + " does not increase (previous " +
                         std::to_string(prev->t) + ")");
}

void CheckEstimate(const Trajectory& est, const std::string& name) {
  if (est.empty()) throw InputError(name, "", "the trajectory is empty");
  for (std::size_t i = 0; i < est.size(); ++i)
    CheckEstimatePoint(est[i], i > 0 ? &est[i - 1] : nullptr, i, name);
}

const Vec3& TruthPosition(const TruthRecord& r, TruthPoint point) {
  return point == TruthPoint::kImu ? r.p_imu_n : r.p_wheel_n;
}

// Checks what is used of truth record i (previous record `prev` or null):
// time, the compared point, the vehicle heading and the distance (an i2Nav
// .nav reference has no IMU fields: NaN there is fine unless the IMU point
// is compared).
void CheckTruthRecord(const TruthRecord& r, const TruthRecord* prev, std::size_t i,
                      TruthPoint point, const std::string& name) {
  if (!std::isfinite(r.t)) throw InputError(name, Record(i), "key t: not finite");
  if (!Finite(TruthPosition(r, point)))
    throw InputError(name, Record(i),
                     point == TruthPoint::kImu ? "key p_imu_n: not finite"
                                               : "key p_wheel_n: not finite");
  if (!std::isfinite(r.rpy_vehicle.z()))
    throw InputError(name, Record(i), "key rpy_vehicle (yaw): not finite");
  if (!std::isfinite(r.distance)) throw InputError(name, Record(i), "key distance: not finite");
  if (prev && !(r.t > prev->t))
    throw InputError(name, Record(i),
                     "key t: time " + std::to_string(r.t) + " does not increase (previous " +
                         std::to_string(prev->t) + ")");
  if (prev && r.distance < prev->distance)
    throw InputError(name, Record(i), "key distance: travelled distance decreases");
}

void CheckTruth(const TruthSeries& truth, TruthPoint point, const std::string& name) {
  if (truth.size() < 2) throw InputError(name, "", "the truth needs at least 2 records");
  for (std::size_t i = 0; i < truth.size(); ++i)
    CheckTruthRecord(truth[i], i > 0 ? &truth[i - 1] : nullptr, i, point, name);
}

}  // namespace

IncrementalAssociation::IncrementalAssociation(TruthSource truth, AssociationOptions options)
    : truth_(std::move(truth)), options_(std::move(options)) {
  // The first interval [a_, b_] (b_ is read on the first Add or at Finish).
  if (ReadTruth()) {
    first_truth_ = b_;
    a_ = b_;
    path_a_ = path_b_ = 0.0;
    ReadTruth();
  }
}

bool IncrementalAssociation::ReadTruth() {
  if (truth_ended_) return false;
  TruthRecord next;
  if (!truth_(&next)) {
    truth_ended_ = true;
    return false;
  }
  CheckTruthRecord(next, truth_records_ > 0 ? &b_ : nullptr, truth_records_, options_.truth_point,
                   options_.truth_name);
  if (truth_records_ > 0) {
    path_a_ = path_b_;
    path_b_ += (TruthPosition(next, options_.truth_point) - TruthPosition(b_, options_.truth_point))
                   .norm();
    a_ = b_;
  }
  b_ = next;
  ++truth_records_;
  return true;
}

void IncrementalAssociation::Add(const TrajectoryPoint& e) {
  TrajectoryPoint prev;
  prev.t = prev_estimate_t_;
  CheckEstimatePoint(e, estimates_ > 0 ? &prev : nullptr, estimates_, options_.estimate_name);
  ++estimates_;
  prev_estimate_t_ = e.t;
  // 1 us of slack: sample times of a fixed rate are not exact multiples.
  constexpr double kIntervalSlack = 1e-6;  // [s]
  if (have_last_ && e.t - last_t_ < options_.min_interval - kIntervalSlack) {
    ++out_.decimated;
    return;
  }
  // The first truth interval whose end is at or after e.t ([a_, b_] with
  // b_.t >= e.t), as long as there is a later record.
  while (b_.t < e.t && !truth_ended_) ReadTruth();
  if (truth_records_ < 2 || e.t < first_truth_.t || e.t > b_.t) {
    ++out_.outside_span;
    return;
  }
  const double span = b_.t - a_.t;
  // An epoch on a truth record needs no interpolation, even next to a gap.
  const bool on_record = e.t == a_.t || e.t == b_.t;
  if (span > options_.max_truth_gap && !on_record) {
    if (!gap_logged_)
      LOG(WARNING) << options_.truth_name << ": gap of " << span << " s after "
                   << Record(truth_records_ - 2) << " (t = " << a_.t
                   << "); estimate epochs inside it are not scored";
    gap_logged_ = true;
    ++out_.in_truth_gap;
    return;
  }
  const double s = span > 0.0 ? (e.t - a_.t) / span : 0.0;
  AssociatedEpoch ep;
  ep.t = e.t;
  ep.p_est_n = e.p_n + e.q_n_x.toRotationMatrix() * options_.lever_arm_x;
  const Vec3& pa = TruthPosition(a_, options_.truth_point);
  const Vec3& pb = TruthPosition(b_, options_.truth_point);
  ep.p_ref_n = pa + s * (pb - pa);
  ep.heading_est = WrapPi(options_.vehicle_heading ? options_.vehicle_heading(e)
                                                   : Heading<double>(e.q_n_x.toRotationMatrix()));
  ep.heading_ref = WrapPi(a_.rpy_vehicle.z() + s * WrapPi(b_.rpy_vehicle.z() - a_.rpy_vehicle.z()));
  ep.distance_ref = a_.distance + s * (b_.distance - a_.distance);
  if (!std::isfinite(ep.heading_est))
    throw InputError(options_.estimate_name, "t = " + std::to_string(e.t),
                     "key heading: vehicle heading not finite");
  out_.epochs.push_back(ep);
  path_.push_back(path_a_ + s * (path_b_ - path_a_));
  have_last_ = true;
  last_t_ = e.t;
}

Association IncrementalAssociation::Finish() {
  while (ReadTruth()) {
  }  // the rest of the truth is checked too
  if (estimates_ == 0) throw InputError(options_.estimate_name, "", "the trajectory is empty");
  if (truth_records_ < 2)
    throw InputError(options_.truth_name, "", "the truth needs at least 2 records");
  if (out_.epochs.empty())
    throw InputError(options_.estimate_name, "",
                     "no estimate epoch lies inside the time span of " + options_.truth_name);
  // Travelled distance: the truth's field, or the accumulated 3-D path
  // length of the compared point when the field does not grow.
  out_.distance_from_positions = b_.distance <= first_truth_.distance;
  if (out_.distance_from_positions) {
    LOG(INFO) << options_.truth_name
              << ": the truth carries no travelled distance; using the path length of the "
                 "compared truth point";
    for (std::size_t i = 0; i < out_.epochs.size(); ++i) out_.epochs[i].distance_ref = path_[i];
  }
  const double d0 = out_.epochs.front().distance_ref;
  for (AssociatedEpoch& ep : out_.epochs) ep.distance_ref -= d0;
  path_.clear();
  return std::move(out_);
}

// The truth records between the slowest and the fastest reader.
struct SharedTruthAssociation::Buffer {
  TruthSource source;
  std::deque<TruthRecord> held;     // records first .. first + held.size() - 1
  std::size_t first = 0;
  std::vector<std::size_t> next;    // per reader: the index of its next record
  bool ended = false;
  std::size_t max_held = 0;

  bool Read(std::size_t reader, TruthRecord* r) {
    std::size_t& i = next[reader];
    if (i == first + held.size()) {
      TruthRecord record;
      if (ended || !source(&record)) {
        ended = true;
        return false;
      }
      held.push_back(record);
      max_held = std::max(max_held, held.size());
    }
    *r = held[i - first];
    ++i;
    const std::size_t slowest = *std::min_element(next.begin(), next.end());
    while (first < slowest) {
      held.pop_front();
      ++first;
    }
    return true;
  }
};

SharedTruthAssociation::SharedTruthAssociation(TruthSource truth, const AssociationOptions& options,
                                               std::size_t estimates)
    : buffer_(std::make_unique<Buffer>()) {
  buffer_->source = std::move(truth);
  buffer_->next.assign(estimates, 0);
  for (std::size_t k = 0; k < estimates; ++k) {
    Buffer* buffer = buffer_.get();  // outlives the associations (members)
    associations_.push_back(std::make_unique<IncrementalAssociation>(
        [buffer, k](TruthRecord* r) { return buffer->Read(k, r); }, options));
  }
}

SharedTruthAssociation::~SharedTruthAssociation() = default;

void SharedTruthAssociation::Add(std::size_t estimate, const TrajectoryPoint& epoch) {
  associations_.at(estimate)->Add(epoch);
}

std::vector<Association> SharedTruthAssociation::Finish() {
  // The rest of the truth, one record per estimate in turn: nothing piles up.
  bool more = true;
  while (more) {
    more = false;
    for (auto& a : associations_) more = a->ReadTruth() || more;
  }
  std::vector<Association> out;
  for (auto& a : associations_) out.push_back(a->Finish());
  return out;
}

std::size_t SharedTruthAssociation::max_held() const { return buffer_->max_held; }
std::size_t SharedTruthAssociation::truth_records() const {
  return buffer_->first + buffer_->held.size();
}

Association Associate(const Trajectory& estimate, const TruthSeries& truth,
                      const AssociationOptions& options) {
  // The whole inputs are checked first (their errors before any other).
  CheckEstimate(estimate, options.estimate_name);
  CheckTruth(truth, options.truth_point, options.truth_name);
  std::size_t next = 0;
  IncrementalAssociation a(
      [&truth, &next](TruthRecord* r) {
        if (next >= truth.size()) return false;
        *r = truth[next++];
        return true;
      },
      options);
  for (const TrajectoryPoint& e : estimate) a.Add(e);
  return a.Finish();
}

double WheelImuVehicleHeading(const Quat& q_n_b, const WheelInstallation& installation) {
  const Vec3 axle_n = q_n_b.toRotationMatrix() * installation.axle_b();
  return WrapPi(std::atan2(axle_n.y(), axle_n.x()) - AxleYaw(installation.axle));
}

}  // namespace evaluation
}  // namespace wheelins
