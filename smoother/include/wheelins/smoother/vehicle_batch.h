// Several wheel IMUs of one vehicle in one full-batch graph (the
// several-wheel runs; docs/vehicle.md).
//
// Each IMU is a chain: the full-batch smoother of its own single-IMU run
// (batch_smoother.h: its front end, nodes, IMU and IMU-error factors, its
// wheel-speed/NHC, ZUPT and ZIHR factors, its prior, its registered
// sources), every chain in ONE Ceres problem (BatchSmoother::ShareProblem).
// The chains are tied at their node epochs by a pair model of factors/ (a
// model over two IMUs' states): two non-steered wheels on one axle by the
// rigid axle (factors/rigid_axle.h: the centres a track width apart along
// the common axle, the axles parallel), through RigidAxleTrackCost, whose
// track width is a parameter block of the axle. A node of chain
// A is tied to the node of chain B nearest in time when they are at most
// RigidTieOptions::max_lag apart (the update clocks of the chains share an
// anchor: updates.clock_anchor, so that the nodes of two IMUs sampled alike
// coincide).
//
// Gaps and faults (docs/vehicle.md "Gaps and faults"): a gap in a chain's
// IMU file splits that chain (smoother.max_bridged_gap, batch_smoother.h);
// the prior after the split is on its front end's vertical velocity and
// tilt only (BatchSmoother::SetSplitPriorTiltOnly), so that the ties to
// the other chains, which go on through the gap, place it (position,
// horizontal velocity, heading) and its own single-wheel dead reckoning
// across the gap does not pull it away. A chain whose data end early (or
// start late) has no nodes there: the other chains go on untied, the
// summary says so (estimation::SpanNotes).
//
// Build: every chain's front end and preintegration (its own data only)
// one thread per chain, then its factors into the problem in chain order.
//
// Solve: one solve of the whole problem (SolvePasses, solve_passes.h: the
// re-integration passes over every chain's IMU factors), then each chain's
// marginal std from its own factors (BatchSmoother::FinishSharedSolve:
// the ties left out, so the std is that of the chain alone: conservative;
// after a split, with the front end's full prior, added after the solve).
// Each chain writes its own outputs (its wheel centre, as a single-IMU run);
// the vehicle's point is the v origin from the tied wheels.
//
// Not (yet): the chassis IMU as a chain, steered wheels, own decisions
// (smoother.decisions: own is refused: the re-decided graph would be built
// into the shared problem twice).
//
// Errors (InputError naming the chain's config and key): fewer than two
// chains, a chain tied to no other one (steered, or not on an axle with
// another wheel), smoother.decisions own.
//
// Frames, signs, units: wheelins/core/conventions.h.
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "wheelins/core/config.h"
#include "wheelins/core/imu_checks.h"
#include "wheelins/factors/rigid_axle.h"
#include "wheelins/frontend/navigator.h"
#include "wheelins/frontend/registry.h"
#include "wheelins/smoother/batch_smoother.h"
#include "wheelins/smoother/smoother_options.h"

namespace ceres {
class Manifold;
class Problem;
}

namespace wheelins {
namespace smoother {

// One IMU of the vehicle.
struct VehicleChainSpec {
  std::string name;                   // e.g. "rear_left" (outputs, summary)
  RunConfig run;                      // its single-IMU run config, in the vehicle clock
  frontend::NavigatorFactory navigator;  // its front end (ekf/navigator.h)
  Vec3 p_v_wheel = Vec3::Zero();      // its wheel centre in v (origin: rear axle centre) [m]
  bool steered = false;               // a front wheel: not tied by a rigid axle
  frontend::MeasurementSources sources;  // registered kinds for this chain (e.g. GNSS)
};

// The `ties:` section of a vehicle config (docs/config.md "Vehicle runs").
// The tie's noise and node pairing are the estimators' common ones
// (factors::RigidTieOptions: position_std, axle_std, max_lag); the batch
// estimates two more things:
struct RigidTieOptions : factors::RigidTieOptions {
  // Each chain after the first gets a free wheel-radius scale (its
  // wheel-speed factors over InstallationBlocks::radius_scale, lever arm and
  // mount held): the differential odometry of the ties is then not ruled by
  // the configured radii's mismatch (0.1 % at 10 m/s on a 1.4 m track turns
  // the axle by 0.4 deg/s). The first chain's radius stays the configured
  // one: the common scale is not observable without an absolute aid.
  bool estimate_radius_ratio = true;
  // [m] std of the prior on each axle's track width about the configured
  // one: the track width is a parameter block of the ties (a 2 cm error
  // scales the differential odometry's yaw rate by 1.4 % on a 1.4 m track,
  // 14 x a MEMS gyro's scale error); 0 holds it at the configured value.
  double track_width_std = 0.05;
};
// Reads `ties:` (keys position_std [m], axle_std [deg], max_lag [s],
// estimate_radius_ratio [bool], track_width_std [m]; absent:
// the defaults above); InputError naming the file, line and key.
RigidTieOptions ReadRigidTieOptions(const ConfigReader& ties);

// Ties between two chains, counted.
struct TieCount {
  std::size_t a = 0, b = 0;     // chain indices, a < b
  std::size_t ties = 0;         // node pairs tied
  std::size_t untied = 0;       // nodes of a with no node of b within max_lag
  double max_lag = 0.0;         // largest |t_b - t_a| of a tie [s]
  double track_width = 0.0;     // configured |p^v_B - p^v_A| [m]
  const double* estimated_track = nullptr;  // its block (the solution after Solve)
};

class VehicleBatch {
 public:
  VehicleBatch(std::vector<VehicleChainSpec> chains, const SmootherOptions& options,
               const RigidTieOptions& ties);
  ~VehicleBatch();
  // Runs every chain's front end over its IMU data (imu[i] for chain i) and
  // builds the one graph with the ties.
  void Build(const std::vector<const ImuData*>& imu);
  // Solves it; throws InputError as BatchSmoother::Solve.
  const SolveReport& Solve();
  void SetProgress(const BatchProgress& progress) { progress_ = progress; }

  std::size_t size() const { return chains_.size(); }
  const BatchSmoother& chain(std::size_t i) const { return *chains_[i]; }
  BatchSmoother& mutable_chain(std::size_t i) { return *chains_[i]; }
  const VehicleChainSpec& spec(std::size_t i) const { return specs_[i]; }
  const std::vector<TieCount>& ties() const { return tie_counts_; }
  // The radius scale of chain i at the solution (1 for the first chain, and
  // for every chain without estimate_radius_ratio).
  double radius_scale(std::size_t i) const;
  const SolveReport& report() const { return report_; }

 private:
  void AddTies(std::size_t a, std::size_t b);

  std::vector<VehicleChainSpec> specs_;
  SmootherOptions options_;
  RigidTieOptions tie_options_;
  BatchProgress progress_;
  std::vector<std::unique_ptr<BatchSmoother>> chains_;
  // Chain i's installation blocks (estimate_radius_ratio, i >= 1); must
  // outlive problem_.
  std::vector<std::unique_ptr<InstallationBlocks>> installation_;
  // The track width blocks' manifolds (the lower bound); must outlive problem_.
  std::vector<std::unique_ptr<ceres::Manifold>> track_manifolds_;
  // Declared after chains_ (destroyed before them: it refers to their
  // quaternion manifolds).
  std::unique_ptr<ceres::Problem> problem_;
  std::vector<TieCount> tie_counts_;
  std::vector<std::unique_ptr<double>> track_blocks_;  // one per axle pair
  SolveReport report_;
};

// wheelins_run --estimator batch with a vehicle config (docs/vehicle.md):
// reads every chain's IMU data, runs the vehicle
// batch and writes each chain's outputs (estimation/outputs.h) into
// out_dir/<name>/ with its summary.txt; returns the vehicle's summary (the
// chains, the ties, the solve), each chain's summary and wheel-centre
// trajectory (for scoring against its own truth; the v origin from them:
// estimation::VehicleOrigin).
struct VehicleChainOutput {
  std::string name;
  std::string out_dir;
  std::string summary;  // its batch summary (BatchSummary)
  std::string label;    // "batch wheel_imu rear_left"
  Trajectory vehicle;   // its wheel centre, C_n_v (the window's: causal)
  Trajectory vehicle_smoothed;  // the window's smoothed one (empty for the batch)
  RunEvents events;
};
struct VehicleRunResult {
  std::string summary;
  std::string timing;
  std::vector<VehicleChainOutput> chains;
};
VehicleRunResult RunVehicleBatch(std::vector<VehicleChainSpec> chains,
                                 const SmootherOptions& options, const RigidTieOptions& ties,
                                 const std::string& out_dir,
                                 const BatchProgress& progress = BatchProgress());

// The chains' pairs that a rigid axle ties (estimation::AxlePairs of their
// wheel centres and steering).
std::vector<std::pair<std::size_t, std::size_t>> AxlePairs(
    const std::vector<VehicleChainSpec>& chains);

}  // namespace smoother
}  // namespace wheelins
