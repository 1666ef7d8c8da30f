// What the several-IMU estimators of the smoother share (the vehicle batch,
// vehicle_batch.h, and the vehicle sliding window, vehicle_window.h;
// docs/vehicle.md "The graph"): the checks of the chains, the rigid-axle tie
// between two chains' nodes (factors/rigid_axle.h through
// RigidAxleTrackCost: the pair residual with the axle's track width as a
// parameter block), the track width's block and prior, the node pairing
// rule, and the free wheel-radius scale of the chains after the first.
//
// Track width prior (ties.track_width_std = sigma_w > 0):
//   r_w = (w - w0) / sigma_w,  w >= w0 / 2 (a bound);  sigma_w = 0 holds w = w0,
// w0 = |y^v_B - y^v_A| the configured width of the axle.
// Pairing: a node of chain A at t_A is tied to the node of chain B nearest
// in time, when |t_B - t_A| <= RigidTieOptions::max_lag (the tie's model
// takes dt = t_B - t_A); the chains' update clocks share an anchor
// (updates.clock_anchor), so that nodes of IMUs sampled alike coincide.
//
// Frames, signs, units: wheelins/core/conventions.h.
#pragma once

#include <cmath>
#include <memory>
#include <string>
#include <vector>

#include "wheelins/factors/rigid_axle.h"
#include "wheelins/smoother/vehicle_batch.h"

namespace ceres {
class Problem;
class CostFunction;
class Manifold;
}  // namespace ceres

namespace wheelins {
namespace smoother {

// InputError naming the chain's config and key: fewer than two chains,
// smoother.decisions own, a tie std <= 0 or a negative max lag, a chain
// tied to no other one.
void CheckVehicleChains(const std::vector<VehicleChainSpec>& chains, const SmootherOptions& options,
                        const RigidTieOptions& ties);

// The rigid axle between chains a and b (a < b) of AxlePairs.
struct AxleTie {
  std::size_t a = 0, b = 0;
  factors::RigidAxleModel model;  // d = y^v_B - y^v_A, the std; dt set per tie
  double side = 1.0;              // sign of d (RigidAxleTrackCost)
  double track_width = 0.0;       // |d|, the configured width [m]
  const WheelInstallation* inst_a = nullptr;
  const WheelInstallation* inst_b = nullptr;
};
AxleTie MakeAxleTie(const std::vector<VehicleChainSpec>& chains, std::size_t a, std::size_t b,
                    const RigidTieOptions& ties);

// Adds the track width block *track (set to the configured width) to the
// problem with its prior, or held (header), at or above half the configured
// width: with `bounds`, through a clamping manifold stored there (it must
// outlive the problem; no projected line search, which a bounded problem
// runs after every step: the batch), else Problem::SetParameterLowerBound
// (the window, whose marginalization takes the block as it is).
void AddTrackWidthBlock(ceres::Problem* problem, const AxleTie& tie, const RigidTieOptions& ties,
                        double* track,
                        std::vector<std::unique_ptr<ceres::Manifold>>* bounds = nullptr);

// Adds the tie between node x of chain a and node y of chain b; returns its
// cost (owned by the problem).
const ceres::CostFunction* AddAxleTie(ceres::Problem* problem, AxleTie tie, Node* x, Node* y,
                                      double* track);

// The element of [begin, end) (sorted by time_of) nearest in time to t
// within max_lag; end when there is none.
template <typename It, typename TimeOf>
It NearestWithin(It begin, It end, double t, double max_lag, TimeOf time_of) {
  It lo = begin, hi = end;
  while (lo != hi) {  // first element with time_of >= t
    It mid = lo + (hi - lo) / 2;
    if (time_of(*mid) < t) {
      lo = mid + 1;
    } else {
      hi = mid;
    }
  }
  It best = end;
  if (lo != end) best = lo;
  if (lo != begin && (best == end || t - time_of(*(lo - 1)) < time_of(*best) - t)) best = lo - 1;
  if (best != end && std::abs(time_of(*best) - t) > max_lag) return end;
  return best;
}

// Chain i's installation blocks when its wheel radius scale is free
// (ties.estimate_radius_ratio and i >= 1; else null): the configured lever
// arm and mount (held, HoldInstallation) and a scale of 1.
std::unique_ptr<InstallationBlocks> RadiusScaleBlocks(const std::vector<VehicleChainSpec>& chains,
                                                      std::size_t i, const RigidTieOptions& ties);
// Holds the lever arm and mount blocks constant once the problem has them
// (only the radius scale is free).
void HoldInstallation(ceres::Problem* problem, InstallationBlocks* blocks);

// The summary lines of a vehicle run (the batch's and the window's): per
// chain its config, wheel centre in v, `nodes[i]` (e.g. "1200 nodes") and,
// estimated, its radius scale radius_scale[i]; per axle its ties, std and
// track width.
std::string VehicleChainLines(const std::vector<VehicleChainSpec>& chains,
                              const std::vector<std::string>& nodes,
                              const std::vector<double>& radius_scale,
                              const std::vector<TieCount>& counts, const RigidTieOptions& ties);

}  // namespace smoother
}  // namespace wheelins
