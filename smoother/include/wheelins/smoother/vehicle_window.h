// Several wheel IMUs of one vehicle in one sliding window (the several-IMU
// runs with `wheelins_run --estimator smoother`; docs/vehicle.md, "The
// sliding window").
//
// Each IMU is a chain: the sliding window of its own single-IMU run
// (sliding_window.h: its navigator and front end, nodes, IMU and IMU-error
// factors, measurement factors, prior, marginalization, causal and smoothed
// outputs), every chain in ONE Ceres problem (SlidingWindowSmoother::
// ShareProblem). The chains are tied at their node epochs by the rigid axle
// of the vehicle batch (vehicle_ties.h: RigidAxleTrackCost, the track width
// a parameter block of the axle with its prior; the same pairing rule:
// the node of chain B nearest in time to a node of chain A, within
// ties.max_lag; the chains' update clocks share an anchor), and each chain
// after the first has a free wheel-radius scale (ties.estimate_radius_ratio),
// as in the batch (its lever arm and mount blocks held constant before
// every solve: they join the problem with the chain's first wheel factor).
//
// Streaming: the samples of all chains are fed in time order (AddImu; the
// samples of one time stamp, then EndEpoch). A node of chain A is tied as
// soon as its partner is known: chain B has a node at or after t_A, or B's
// navigator (started) is past t_A + max_lag (then the nearest of B's nodes,
// if within max_lag, is before t_A), or the data end.
//
// Solve: after the samples of one time stamp, when a chain has a new node,
// ONE solve of the whole problem (all chains' windows and the ties between
// them; smoother.window_iterations Levenberg-Marquardt iterations, the
// single window's warm start, Eigen's sparse Cholesky: vehicle_window.cc),
// then each chain's nodes older than its newest - smoother.window leave
// (its own rule), and each chain emits its new node's causal epoch. smoother.solve_every counts each chain's new
// nodes, as in the single window. A node that leaves is marginalised with
// EVERY factor on it (marginalization.h, Marginalizer::AddFromProblem over
// the shared problem): its chain's factors, its ties to the other chains'
// nodes and the priors of earlier marginalizations of any chain; the prior
// over what stays then holds the cross-chain terms (the other chain's
// nodes, the track width and the radius scale blocks). The track width's
// prior stays in the problem (it touches no node). Marginalization off
// (smoother.marginalization false) drops the node with its ties.
//
// Failures: a joint solve that fails (sliding_window.h "Failures", checked
// for every chain) restores every chain's nodes, and the chains that had a
// new node restart (each from its navigator); a marginalization that fails
// restarts its chain only. A restarted chain's ties are gone with its
// nodes; its new nodes are tied again.
//
// Causal std: each chain's newest node's marginal covariance with the other
// chains held at their estimates (the ties as unary factors): conditional
// on the other chains, so optimistic where the batch's is conservative.
//
// Not (yet), as the batch: the chassis IMU, steered wheels, own decisions.
//
// Frames, signs, units: wheelins/core/conventions.h.
#pragma once

#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "wheelins/smoother/sliding_window.h"
#include "wheelins/smoother/vehicle_batch.h"
#include "wheelins/smoother/vehicle_ties.h"

namespace ceres {
class Problem;
}

namespace wheelins {
namespace smoother {

class VehicleWindow {
 public:
  VehicleWindow(std::vector<VehicleChainSpec> chains, const SmootherOptions& options,
                const WindowOptions& window, const RigidTieOptions& ties);
  ~VehicleWindow();

  std::size_t size() const { return windows_.size(); }
  SlidingWindowSmoother& chain(std::size_t i) { return *windows_[i]; }
  const SlidingWindowSmoother& chain(std::size_t i) const { return *windows_[i]; }
  const VehicleChainSpec& spec(std::size_t i) const { return specs_[i]; }

  // One raw sample of chain i; all chains' samples in time order.
  void AddImu(std::size_t i, const ImuSample& raw, bool after_gap = false);
  // After every sample of one time stamp: the joint solve when a chain has a
  // new node (header).
  void EndEpoch();
  // The end of the data: the last ties, the final solve (to convergence,
  // smoother.max_iterations), every node leaves (smoothed sinks).
  void Finish();
  // The whole run: next[i] gives chain i's samples in time order (false at
  // its end); they are merged in time order (AddImu, EndEpoch after each
  // time stamp), then Finish.
  using SampleSource = std::function<bool(ImuSample* sample, bool* after_gap)>;
  void Run(const std::vector<SampleSource>& next);

  // Ties between two chains, counted (TieCount of the batch; its
  // estimated_track the track width's current value).
  const std::vector<TieCount>& ties() const { return tie_counts_; }
  double radius_scale(std::size_t i) const;
  // The joint solves (solves, iterations, times), shared by every chain.
  const WindowStats& solve_stats() const { return windows_.front()->stats(); }
  // The marginalization priors made (every chain), those over another
  // chain's node blocks too, and those over a track width.
  struct PriorCounts {
    std::size_t priors = 0, cross_chain = 0, track_width = 0;
  };
  const PriorCounts& prior_counts() const { return prior_counts_; }

 private:
  struct Axle;
  // Joint solve and what follows it (header); `final`: Finish's.
  void SolveShared(bool final);
  // Ties the pending nodes of each axle whose partner is known (header);
  // all of them when `all`.
  void TiePending(bool all);
  // Counts the prior that chain i has just made (prior_counts).
  void CountPrior(std::size_t i);

  std::vector<VehicleChainSpec> specs_;
  SmootherOptions options_;
  WindowOptions window_;
  RigidTieOptions tie_options_;
  // Must outlive problem_'s use by the windows and be destroyed after it.
  std::vector<std::unique_ptr<InstallationBlocks>> installation_;
  std::vector<std::unique_ptr<Axle>> axles_;
  std::vector<TieCount> tie_counts_;
  PriorCounts prior_counts_;
  std::vector<std::unique_ptr<SlidingWindowSmoother>> windows_;
  // Declared after windows_ (destroyed before them: it refers to their
  // quaternion manifolds).
  std::unique_ptr<ceres::Problem> problem_;
  bool solving_ = false;
  bool tied_since_solve_ = false;
};

// wheelins_run --estimator smoother with a vehicle config (docs/vehicle.md):
// streams every chain's IMU file, runs the vehicle window and writes each
// chain's outputs into out_dir/<name>/ as the single window does (causal
// estimation/outputs.h files, traj_smoothed.txt, vehicle_smoothed.txt);
// returns the vehicle's summary and each chain's window summary, causal
// wheel-centre trajectory (`vehicle`) and events (VehicleRunResult of the
// batch).
VehicleRunResult RunVehicleWindow(std::vector<VehicleChainSpec> chains,
                                  const SmootherOptions& options, const WindowOptions& window,
                                  const RigidTieOptions& ties, const std::string& out_dir);

}  // namespace smoother
}  // namespace wheelins
