// Pieces of the smoother's factor graph that any estimator over nodes needs
// (the sliding window, sliding_window.h; written so that the batch smoother,
// batch_smoother.cc, can use the same ones): a node's parameter blocks, the
// factors between two nodes, a measurement factor from a front-end
// measurement (frontend/measurement.h), and the names used in messages.
//
// Node blocks and factor definitions: batch_smoother.h, imu_factor.h,
// imu_error_factor.h, node_factors.h. Frames, signs, units:
// wheelins/core/conventions.h.
#pragma once

#include <functional>
#include <string>

#include "wheelins/core/config.h"
#include "wheelins/frontend/measurement.h"
#include "wheelins/factors/error_state.h"
#include "wheelins/smoother/batch_smoother.h"
#include "wheelins/smoother/smoother_options.h"

namespace ceres {
class CostFunction;
class LossFunction;
class Manifold;
class Problem;
}  // namespace ceres

namespace wheelins {
namespace smoother {

class Preintegration;

// The kinds of the factors between two nodes (AddIntervalFactors).
enum class FactorKind { kImu, kImuGap, kImuError };

// "t = 12.500000 s" (messages).
std::string GraphTimeString(double t);
// The robust loss of a kind's measurement factors (nullptr: none): the
// configured one (smoother.loss), unless the kind asks for none
// (frontend::SmootherLoss).
ceres::LossFunction* NewMeasurementLoss(const SmootherOptions& options,
                                        const frontend::MeasurementKind& kind);

// ++ the count of `kind` in `counts` (appended at its first factor).
void CountMeasurement(const frontend::MeasurementKind& kind,
                      std::vector<std::pair<const frontend::MeasurementKind*, std::size_t>>* counts);

// Adds a node's blocks (q with `quaternion`), holding constant the blocks
// the layout does not estimate.
void AddNodeBlocks(ceres::Problem* problem, Node* node, const factors::ErrorStateLayout& layout,
                   ceres::Manifold* quaternion);

// An IMU gap inside an interval (ImuData::AfterGap): its length and the
// gyro of the interval's two nodes (their own samples, corrected by the
// front end's IMU errors), for the GapFactor (gap_factor.h).
struct IntervalGap {
  double seconds = 0.0;          // [s] summed gap length in the interval (0: none)
  Vec3 gyro_a_b = Vec3::Zero();  // [rad/s] at node a's sample
  Vec3 gyro_b_b = Vec3::Zero();  // [rad/s] at node b's sample
  // The heading change across the gap [rad]: GapHeadingChange of the front
  // end's states at a and b (its re-acquisition turned the heading by the
  // mean of the yaw rates before and after the gap).
  double heading_change = 0.0;
  // The gap is not bridged (longer than smoother.max_bridged_gap): no
  // factor links the navigation states of a and b (the caller puts a prior
  // on b); the IMU errors stay linked by their Gauss-Markov factors.
  bool split = false;
};

// The first direction d1 of the GapFactor (gap_factor.h) in b: the axle
// of a wheel IMU, the vehicle's y axis of a body IMU.
Vec3 GapDirection(const RunConfig& run, estimation::Mode mode);

// The change of the heading of d1 (GapDirection) in n from C_n_b_a to
// C_n_b_b [rad, wrapped to (-pi, pi]].
double GapHeadingChange(const Mat3& C_n_b_a, const Mat3& C_n_b_b, const Vec3& d1_b);

// Adds the factors between nodes a and b: the IMU factor on
// `preintegration`, or, when the interval holds an IMU gap, the GapFactor
// (gap_factor.h: the motion model across the gap, the rotation about a
// wheel IMU's axle free) in its place; and the Gauss-Markov factors of the
// estimated IMU errors. `added` gets each cost and its kind (FactorKind).
using AddedFactor = std::function<void(const ceres::CostFunction*, FactorKind kind,
                                       const std::string& name)>;
void AddIntervalFactors(ceres::Problem* problem, Node* a, Node* b,
                        std::shared_ptr<Preintegration> preintegration, const IntervalGap& gap,
                        const RunConfig& run, estimation::Mode mode,
                        const factors::ErrorStateLayout& layout, const AddedFactor& added);

}  // namespace smoother
}  // namespace wheelins
