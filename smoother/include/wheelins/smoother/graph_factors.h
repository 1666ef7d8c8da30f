// Pieces of the smoother's chain graph that both estimators over nodes use
// (the batch smoother, batch_smoother.h, and the sliding window,
// sliding_window.h): a node's parameter blocks and their map to the error
// state, the prior from a covariance, the factors between two nodes, a
// measurement factor's loss, the coning memory of an output propagation
// from a node, and the names of the factor kinds used in messages.
//
// Node blocks and factor definitions: batch_smoother.h, imu_factor.h,
// imu_error_factor.h, node_factors.h. Frames, signs, units:
// wheelins/core/conventions.h.
#pragma once

#include <ceres/problem.h>

#include <array>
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
class Mechanization;

namespace smoother {

class Preintegration;
struct ImuHistory;

// The name of a factor kind (FactorKind, batch_smoother.h) in messages,
// labels and the calibration's residual kinds: "prior", "IMU", "IMU gap",
// "gyro-bias process", "accel-bias process", "gyro-scale process",
// "accel-scale process", or the measurement kind's name (`measurement`,
// needed for kMeasurement).
std::string FactorKindName(FactorKind kind, const frontend::MeasurementKind* measurement = nullptr);

// A node's parameter blocks in storage order (Node: p_n, q_n_b, v_n, bg,
// ba, sg, sa; factors/cost.h) with their place in the error state
// (factors/error_state.h): the one map from node blocks to error-state
// indices, for the marginal covariances of the batch and the window.
struct NodeBlock {
  const char* name;          // "q_n_b" (messages)
  int size;                  // stored values (q: 4)
  int error_index;           // its first error state (factors::kAtt), 3 of them
  double error_per_tangent;  // error state per tangent unit (q: the tangent of
                             // ceres::EigenQuaternionManifold is phi / 2)
};
inline constexpr int kNodeBlockCount = 7;
extern const NodeBlock kNodeBlocks[kNodeBlockCount];
// n's blocks in kNodeBlocks order.
std::array<double*, kNodeBlockCount> NodeBlocks(Node* n);
// The index in kNodeBlocks of `block` if it is one of n's blocks, else -1.
int NodeBlockIndex(const Node& n, const double* block);

// "t = 12.500000 s" (messages).
std::string GraphTimeString(double t);

// A NodePrior (node_factors.h) on a node at (nav, errors) with the
// covariance P of its error state's leading `dim` states (symmetrised, its
// variances floored at 1e-18: a configured std of 0 would give an infinite
// information). Throws InputError(file, where, what) if that block is not
// positive definite.
// With `keep`, only on the states k < dim with keep[k] (the marginal of P
// over them, NodePrior::SqrtInformationOfMarginal): the others are free.
ceres::CostFunction* NewNodePrior(const NavState& nav, const ImuErrors& errors,
                                  const frontend::ErrorCovariance& P, int dim,
                                  const std::string& file, const std::string& where,
                                  const std::string& what,
                                  const std::array<bool, factors::kFull>* keep = nullptr);

// The coning memory of `mech` (wheelins/core/mechanization.h) for an output
// propagation from a node at `nav` with IMU errors `errors`: the node's raw
// samples in `coning` (its own sample and the one before, none across a
// gap) propagated, corrected, on a scratch copy of `nav` that is discarded.
void SeedConing(const ImuHistory& coning, const ImuErrors& errors, const NavState& nav,
                Mechanization* mech);

// The robust loss of a measurement's factor (nullptr: none), by its kind's
// policy (frontend::SmootherLoss): the configured one (smoother.loss),
// none, or the measurement's own (Measurement::loss(), e.g. gnss.loss).
ceres::LossFunction* NewMeasurementLoss(const SmootherOptions& options,
                                        const frontend::Measurement& m);
// The loss that policy gives (type kNone: none).
frontend::LossSpec MeasurementLoss(const SmootherOptions& options, const frontend::Measurement& m);
// True if the residual block's whitened squared norm s = |S r|^2 at the
// problem's current values exceeds scale^2: the robust loss down-weights it
// (Huber: linear beyond c; Cauchy: weight 1 / (1 + s / c^2) < 1/2).
bool DownWeighted(const ceres::Problem& problem, ceres::ResidualBlockId id, double scale);

// Adds the factor of measurement `m` on node n (Measurement::NewCost over
// p, q, v, bg, sg; with `installation` not null, NewCostWithInstallation
// over those and the installation blocks, the calibration), with the kind's
// loss (NewMeasurementLoss). Returns its cost; `id` (may be null) gets its
// residual block.
const ceres::CostFunction* AddMeasurementFactor(ceres::Problem* problem, Node* n,
                                                const frontend::Measurement& m,
                                                const RunConfig& run,
                                                const SmootherOptions& options,
                                                InstallationBlocks* installation,
                                                ceres::ResidualBlockId* id);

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
