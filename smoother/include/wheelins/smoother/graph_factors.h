// Pieces of the smoother's factor graph that any estimator over nodes needs
// (the sliding window, sliding_window.h; written so that the batch smoother,
// batch_smoother.cc, can use the same ones): a node's parameter blocks, the
// factors between two nodes, a measurement factor from an EKF update
// record, and the names used in messages.
//
// Node blocks and factor definitions: batch_smoother.h, imu_factor.h,
// imu_error_factor.h, node_factors.h. Frames, signs, units:
// wheelins/core/conventions.h.
#pragma once

#include <functional>
#include <string>

#include "wheelins/core/config.h"
#include "wheelins/ekf/wheel_ins_filter.h"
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

// "t = 12.500000 s" (messages).
std::string GraphTimeString(double t);
// "wheel-speed/NHC", "odometer/NHC", "ZUPT", "ZIHR".
std::string UpdateModelName(const ekf::UpdateRecord::Model& model);
// The configured robust loss of the measurement factors (nullptr: none).
ceres::LossFunction* NewMeasurementLoss(const SmootherOptions& options);
// The measurement factor of an EKF update (factors::ModelCost of the
// ShiftedModel with the record's speed-lag shift) over p, q, v, bg, sg.
ceres::CostFunction* NewMeasurementCost(const ekf::UpdateRecord& record, const RunConfig& run);
// The same with the installation free: factors::ModelCostWithInstallation
// over p, q, v, bg, sg, lever_arm_b, mount, radius_scale (nominal: the run's
// installation; the calibration, calibration.h).
ceres::CostFunction* NewMeasurementCostWithInstallation(const ekf::UpdateRecord& record,
                                                        const RunConfig& run);

// Adds a node's blocks (q with `quaternion`), holding constant the blocks
// the layout does not estimate.
void AddNodeBlocks(ceres::Problem* problem, Node* node, const factors::ErrorStateLayout& layout,
                   ceres::Manifold* quaternion);

// Adds the IMU factor on `preintegration` (weighted across an IMU gap of
// `gap_seconds` by w = s_v^2 / (s_v^2 + (g gap)^2), s_v^2 = trace(Sigma_vv)/3,
// as the EKF inflates P_vv) and the Gauss-Markov factors of the estimated
// IMU errors between nodes a and b. `added` gets each cost and its name.
using AddedFactor = std::function<void(const ceres::CostFunction*, const std::string& name)>;
void AddIntervalFactors(ceres::Problem* problem, Node* a, Node* b,
                        std::shared_ptr<Preintegration> preintegration, double gap_seconds,
                        const RunConfig& run, const factors::ErrorStateLayout& layout,
                        const AddedFactor& added);

}  // namespace smoother
}  // namespace wheelins
