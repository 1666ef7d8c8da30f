// Internal to the calibration (not installed): what calibration.cc (steps
// 1, 2, 4-6 of calibration.h) shares with calibration_reference.cc (step 3,
// the reference).
#pragma once

#include <ceres/ceres.h>

#include <cstddef>
#include <sstream>
#include <string>
#include <utility>
#include <vector>

#include "wheelins/factors/gnss_position.h"
#include "wheelins/smoother/batch_smoother.h"
#include "wheelins/smoother/calibration.h"

namespace wheelins {
namespace smoother {
namespace calibration_internal {

// Prior (x - x0) / sigma on an N-vector block.
template <int N>
struct BlockPrior {
  Eigen::Matrix<double, N, 1> x0, sigma;
  template <typename T>
  bool operator()(const T* x, T* r) const {
    for (int i = 0; i < N; ++i) r[i] = (x[i] - T(x0[i])) / T(sigma[i]);
    return true;
  }
  static ceres::CostFunction* Create(const Eigen::Matrix<double, N, 1>& x0,
                                     const Eigen::Matrix<double, N, 1>& sigma) {
    auto* p = new BlockPrior;
    p->x0 = x0;
    p->sigma = sigma;
    return new ceres::AutoDiffCostFunction<BlockPrior, N, N>(p);
  }
};

// The factor graph of the calibration: the batch's nodes plus the
// installation blocks, the reference's origin and clock offset, and the
// residual blocks added here (the calibration blocks' priors and the
// reference factors), for the covariance of step 4. Its blocks are referred
// to by the problem: it outlives the solve.
struct CalibrationGraph {
  InstallationBlocks blocks;
  double origin[3] = {0, 0, 0};
  double time_offset[1] = {0.0};
  double antenna_lever_arm[3] = {0, 0, 0};  // l_ant^v [m] (step 3g)
  std::vector<ceres::ResidualBlockId> calibration_priors;
  std::vector<std::pair<std::size_t, ceres::ResidualBlockId>> reference_blocks;  // (node, id)
};

// "[a, b] s" for the spans in an error message.
inline std::string Span(double a, double b) {
  std::ostringstream os;
  os.precision(3);
  os << std::fixed << "[" << a << ", " << b << "] s";
  return os.str();
}

// Step 3 (calibration_reference.cc): the nodes matched to the reference, the yaw check of its axes,
// the origin offset and the alignment of the nodes (step 3b), and the
// reference factors (with the clock offset's prior, or the offset held).
void AddReference(const RunConfig& run, const CalibrationOptions& opt, const ImuData& imu,
                  const TruthSeries& reference, const std::string& reference_file,
                  BatchSmoother* smoother, CalibrationGraph* g, CalibrationResult* res);

// Step 3g (calibration_gnss.cc), one GNSS epoch the front end applied: its
// time (the node's) and model.
struct GnssEpoch {
  double t = 0.0;
  factors::GnssPositionModel model;
};
// The GNSS reference's source as the front end gets it (before Build): its
// measurements recorded into `epochs`, their EKF covariance loosened by
// opt.prior_antenna_lever_arm_std while the lever arm is estimated, their
// factors in the batch's own graph at kGnssGraphWeight.
std::shared_ptr<frontend::MeasurementSource> RecordingGnssSource(
    const GnssReference& gnss, const CalibrationOptions& opt, std::vector<GnssEpoch>* epochs);
// After Build: the reference factors (factors::GnssLeverArmCost) at the
// nodes of the recorded epochs, the antenna block (constant, or free with
// its prior) and the front end's largest horizontal antenna error at the
// guess (res->guess_alignment; nothing is aligned).
void AddGnssReference(const RunConfig& run, const CalibrationOptions& opt,
                      const GnssReference& gnss, const std::vector<GnssEpoch>& epochs,
                      const std::string& reference_file, BatchSmoother* smoother,
                      CalibrationGraph* g, CalibrationResult* res);

}  // namespace calibration_internal
}  // namespace smoother
}  // namespace wheelins
