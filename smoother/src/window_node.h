// Internal to the sliding window (not installed): a node of the window with
// its raw samples and factors, shared by sliding_window.cc and
// window_marginals.cc.
#pragma once

#include <ceres/ceres.h>

#include <vector>

#include "wheelins/smoother/sliding_window.h"

namespace wheelins {
namespace smoother {

struct SlidingWindowSmoother::WNode {
  Node node;
  ImuHistory seed;                 // raw samples at and before the node (its own sample: prev)
  // The coning memory of the node: seed without a sample after a gap (its
  // interval is the gap: gyro x dt is no increment), as the EKF's
  // mechanization restarts after a re-acquisition.
  ImuHistory coning;
  std::vector<ImuSample> samples;  // raw samples (t_node, t_next] (to the end if last)
  std::vector<bool> after_gap;     // per sample
  bool closed = false;             // samples end at the next node's sample
  std::vector<frontend::AppliedMeasurement> records;  // this epoch's measurements
  std::vector<const ceres::CostFunction*> costs;  // labelled costs removed with this node
  bool held_constant = false;
  Mat3 front_C_n_b = Mat3::Identity();  // the front end's attitude at the node's epoch
};

}  // namespace smoother
}  // namespace wheelins
