// Trajectory association (see wheelins/evaluation/association.h).
#include "wheelins/evaluation/association.h"

#include <glog/logging.h>

#include <algorithm>
#include <cmath>
#include <string>

#include "wheelins/core/error.h"

namespace wheelins {
namespace evaluation {
namespace {

std::string Record(std::size_t i) { return "record " + std::to_string(i); }

bool Finite(const Vec3& v) { return v.allFinite(); }

void CheckEstimate(const Trajectory& est, const std::string& name) {
  if (est.empty()) throw InputError(name, "", "the trajectory is empty");
  for (std::size_t i = 0; i < est.size(); ++i) {
    const TrajectoryPoint& p = est[i];
    if (!std::isfinite(p.t)) throw InputError(name, Record(i), "key t: not finite");
    if (!Finite(p.p_n)) throw InputError(name, Record(i), "key position: not finite");
    if (!p.q_n_x.coeffs().allFinite())
      throw InputError(name, Record(i), "key attitude: not finite");
    if (i > 0 && !(p.t > est[i - 1].t))
      throw InputError(name, Record(i),
                       "key t: time " + std::to_string(p.t) + " does not increase (previous " +
                           std::to_string(est[i - 1].t) + ")");
  }
}

const Vec3& TruthPosition(const TruthRecord& r, TruthPoint point) {
  return point == TruthPoint::kImu ? r.p_imu_n : r.p_wheel_n;
}

// Checks what is used: time, the compared point, the vehicle heading and
// the distance (an i2Nav .nav reference has no IMU fields: NaN there is fine
// unless the IMU point is compared).
void CheckTruth(const TruthSeries& truth, TruthPoint point, const std::string& name) {
  if (truth.size() < 2) throw InputError(name, "", "the truth needs at least 2 records");
  for (std::size_t i = 0; i < truth.size(); ++i) {
    const TruthRecord& r = truth[i];
    if (!std::isfinite(r.t)) throw InputError(name, Record(i), "key t: not finite");
    if (!Finite(TruthPosition(r, point)))
      throw InputError(name, Record(i),
                       point == TruthPoint::kImu ? "key p_imu_n: not finite"
                                                 : "key p_wheel_n: not finite");
    if (!std::isfinite(r.rpy_vehicle.z()))
      throw InputError(name, Record(i), "key rpy_vehicle (yaw): not finite");
    if (!std::isfinite(r.distance)) throw InputError(name, Record(i), "key distance: not finite");
    if (i > 0 && !(r.t > truth[i - 1].t))
      throw InputError(name, Record(i),
                       "key t: time " + std::to_string(r.t) + " does not increase (previous " +
                           std::to_string(truth[i - 1].t) + ")");
    if (i > 0 && r.distance < truth[i - 1].distance)
      throw InputError(name, Record(i), "key distance: travelled distance decreases");
  }
}

// Travelled distance of each truth record: the field, or the accumulated
// 3-D path length of the compared point when the field is zero throughout.
std::vector<double> TruthDistances(const TruthSeries& truth, TruthPoint point,
                                   bool* from_positions) {
  std::vector<double> d(truth.size(), 0.0);
  *from_positions = truth.back().distance <= truth.front().distance;
  if (!*from_positions) {
    for (std::size_t i = 0; i < truth.size(); ++i) d[i] = truth[i].distance;
    return d;
  }
  for (std::size_t i = 1; i < truth.size(); ++i)
    d[i] = d[i - 1] + (TruthPosition(truth[i], point) - TruthPosition(truth[i - 1], point)).norm();
  return d;
}

}  // namespace

Association Associate(const Trajectory& estimate, const TruthSeries& truth,
                      const AssociationOptions& options) {
  CheckEstimate(estimate, options.estimate_name);
  CheckTruth(truth, options.truth_point, options.truth_name);

  Association out;
  const std::vector<double> distance =
      TruthDistances(truth, options.truth_point, &out.distance_from_positions);
  if (out.distance_from_positions)
    LOG(INFO) << options.truth_name
              << ": the truth carries no travelled distance; using the path length of the "
                 "compared truth point";

  const auto heading_of = [&options](const TrajectoryPoint& p) {
    return options.vehicle_heading ? options.vehicle_heading(p)
                                   : Heading<double>(p.q_n_x.toRotationMatrix());
  };

  std::size_t i = 0;  // truth interval [i, i+1]; estimate times increase
  for (const TrajectoryPoint& e : estimate) {
    if (e.t < truth.front().t || e.t > truth.back().t) {
      ++out.outside_span;
      continue;
    }
    while (i + 2 < truth.size() && truth[i + 1].t < e.t) ++i;
    const TruthRecord& a = truth[i];
    const TruthRecord& b = truth[i + 1];
    const double span = b.t - a.t;
    // An epoch on a truth record needs no interpolation, even next to a gap.
    const bool on_record = e.t == a.t || e.t == b.t;
    if (span > options.max_truth_gap && !on_record) {
      if (out.in_truth_gap == 0)
        LOG(WARNING) << options.truth_name << ": gap of " << span << " s after "
                     << Record(i) << " (t = " << a.t
                     << "); estimate epochs inside it are not scored";
      ++out.in_truth_gap;
      continue;
    }
    const double s = (e.t - a.t) / span;
    AssociatedEpoch ep;
    ep.t = e.t;
    ep.p_est_n = e.p_n + e.q_n_x.toRotationMatrix() * options.lever_arm_x;
    const Vec3& pa = TruthPosition(a, options.truth_point);
    const Vec3& pb = TruthPosition(b, options.truth_point);
    ep.p_ref_n = pa + s * (pb - pa);
    ep.heading_est = WrapPi(heading_of(e));
    ep.heading_ref =
        WrapPi(a.rpy_vehicle.z() + s * WrapPi(b.rpy_vehicle.z() - a.rpy_vehicle.z()));
    ep.distance_ref = distance[i] + s * (distance[i + 1] - distance[i]);
    if (!std::isfinite(ep.heading_est))
      throw InputError(options.estimate_name, "t = " + std::to_string(e.t),
                       "key heading: vehicle heading not finite");
    out.epochs.push_back(ep);
  }
  if (out.epochs.empty())
    throw InputError(options.estimate_name, "",
                     "no estimate epoch lies inside the time span of " + options.truth_name);
  const double d0 = out.epochs.front().distance_ref;
  for (AssociatedEpoch& ep : out.epochs) ep.distance_ref -= d0;
  return out;
}

double WheelImuVehicleHeading(const Quat& q_n_b, const WheelInstallation& installation) {
  const Vec3 axle_n = q_n_b.toRotationMatrix() * installation.axle_b();
  return WrapPi(std::atan2(axle_n.y(), axle_n.x()) - AxleYaw(installation.axle));
}

}  // namespace evaluation
}  // namespace wheelins
