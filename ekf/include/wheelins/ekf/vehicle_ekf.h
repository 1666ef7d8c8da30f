// Several wheel IMUs of one vehicle in one stacked EKF: the centralised
// form of Wheel-INS2 (Niu et al.), the filter counterpart of the vehicle
// batch (smoother/vehicle_batch.h; docs/vehicle.md).
//
// Frames, signs, units: wheelins/core/conventions.h. Error state of each
// IMU: factors/error_state.h; the single-IMU filter: wheel_ins_filter.h,
// error_state_ekf.h.
//
// Each IMU is a chain: the Wheel-INS filter of its own single-IMU run
// (WheelInsFilter: its front end, initialisation, gaps, re-acquisition,
// divergence monitor, gates). The stacked error state is
//   X = [x_0; x_1; ...; x_{N-1}]     (each x_i the single layout of chain i)
// with the joint covariance
//   P = [P_ij],  P_ii = chain i's own P (ErrorStateEkf::P()),
//                P_ij (i != j) the cross-covariances, held here.
// Chain i's filter tells this class of every change to P_ii through the
// ErrorStateEkf covariance link (error_state_ekf.h, "Cross-covariance
// link"), and the cross-covariances follow the joint filter:
//   prediction of chain i at its own IMU samples:  P_ij <- Phi_i P_ij;
//   chain i's own measurements (wheel-speed/NHC, ZUPT, ZIHR, with its
//   gate; H = [0 .. H_i .. 0]): S and the gate are the single filter's,
//   K_j = P_ji H_i^T S^-1 corrects every other chain (x_j <- x_j (+)
//   (-K_j r)), P_ij <- (I - K_i H_i) P_ij, P_jk <- P_jk - K_j S K_k^T;
//   re-initialisations (gap re-acquisition, divergence recovery) make the
//   re-initialised states uncorrelated with the other chains.
// Rigid-axle ties (factors/rigid_axle.h: the wheel centres a track width
// apart along the common axle, the axles parallel; 6 rows): for two
// non-steered wheels on one axle (estimation::AxlePairs), whenever both
// chains have had a wheel-speed/NHC update epoch within
// VehicleTieOptions::max_lag (the update clocks share the anchor 0:
// updates.clock_anchor, so epochs coincide within one IMU sample) and
// that pair of epochs is not tied yet, the pair model is applied, after
// the sample that completed the pair, as one update of the joint state:
//   r = h(x_a, x_b) (the pair model at the two chains' current states,
//       dt = t_b - t_a their times), H = [.. H_a .. H_b ..]
//       (factors::LinearizePair), R = diag(sigma_p^2 I, sigma_a^2 I),
//   S = H P H^T + R, NIS = r^T S^-1 r, gate: NIS <= chi2(6, gate
//   probability of chain a's ekf options),
//   K = P H^T S^-1, X <- X (+) (-K r) (every chain), and
//   P <- (I - K H) P (I - K H)^T + K R K^T (Joseph form, dense over the
//   initialised chains), each block written back.
// Gaps and faults (docs/vehicle.md "Gaps and faults"): a chain re-acquiring
// after a gap in its file (or a divergence) has its navigation states
// re-initialised from its own data (WheelInsFilter, wheel_reacquisition.h:
// the position dead-reckoned across the gap, P opened) and uncorrelated
// with the other chains. When its re-acquisition is done (its window
// replayed: the chain is at the current sample again, within one IMU
// sample of the others) its ties are applied at once ("bridge ties": the
// pair model as above, not waiting for the next common wheel epoch), so
// that the other wheel places it; the chain's epochs from the gap to that
// tie (the replayed window, dead-reckoned) are not emitted, so its outputs
// go on from before the gap to where the other wheel says it is. A chain
// whose data end early simply stops: the others go on (no tie of it
// completes any more).
// Each chain's outputs are its own (its wheel centre, as a single-IMU run).
//
// Not (yet): first-estimate Jacobians (ekf.first_estimate_jacobians:
// refused, the transport T_k is not propagated to P_ij), the chassis IMU
// as a chain, steered wheels, ODO/INS mode.
//
// Errors (InputError naming the chain's config and key): fewer than two
// chains, a chain tied to no other, a chain not in Wheel-IMU mode or with
// first-estimate Jacobians, tie std <= 0 or max lag < 0.
#pragma once

#include <functional>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "wheelins/core/config.h"
#include "wheelins/core/types.h"
#include "wheelins/ekf/ekf_options.h"
#include "wheelins/ekf/error_state_ekf.h"
#include "wheelins/ekf/wheel_ins_filter.h"
#include "wheelins/factors/rigid_axle.h"

namespace wheelins {
namespace ekf {

// One IMU of the vehicle.
struct VehicleEkfChain {
  std::string name;               // e.g. "rear_left" (outputs, summary)
  RunConfig run;                  // its single-IMU run config
  EkfOptions options;             // its EKF options (Wheel-IMU mode)
  Vec3 p_v_wheel = Vec3::Zero();  // its wheel centre in v (origin: rear axle centre) [m]
  bool steered = false;           // a front wheel: not tied by a rigid axle
  double time_offset = 0.0;       // [s] its IMU time + time_offset = the vehicle clock
};

// position_std, axle_std, max_lag (factors/rigid_axle.h).
using VehicleTieOptions = factors::RigidTieOptions;

// Ties between two chains, counted.
struct VehicleTieCount {
  std::size_t a = 0, b = 0;      // chain indices, a < b
  std::int64_t accepted = 0;     // joint updates applied
  std::int64_t rejected = 0;     // by the gate (or S not positive definite)
  std::int64_t degenerate = 0;   // the pair model reported a degenerate geometry
  std::int64_t bridges = 0;      // of the accepted: at a chain's re-acquisition (header)
  double nis_sum = 0.0;          // over the accepted ones
  double max_lag = 0.0;          // largest |t_b - t_a| of a tie [s]
};

class VehicleEkf {
 public:
  VehicleEkf(std::vector<VehicleEkfChain> chains, const VehicleTieOptions& ties);
  ~VehicleEkf();
  VehicleEkf(const VehicleEkf&) = delete;
  VehicleEkf& operator=(const VehicleEkf&) = delete;

  // Chain i's epoch callback (its filter after the epoch, as
  // WheelInsFilter::SetEpochCallback).
  using EpochCallback = std::function<void(std::size_t chain, const WheelInsFilter&)>;
  void SetEpochCallback(EpochCallback cb);

  // One raw sample of chain i, its time on the vehicle clock (time_offset
  // applied by the caller); the samples of all chains in time order.
  void AddImu(std::size_t chain, const ImuSample& raw, bool after_gap = false);
  // Ends the run (every chain's Finish; InputError as WheelInsFilter::Finish).
  void Finish();

  std::size_t size() const { return chains_.size(); }
  const VehicleEkfChain& spec(std::size_t i) const { return specs_[i]; }
  const WheelInsFilter& filter(std::size_t i) const { return *chains_[i]; }
  const std::vector<VehicleTieCount>& ties() const { return ties_; }
  // P_ij (rows chain i, columns chain j; i != j).
  Covariance Cross(std::size_t i, std::size_t j) const;

 private:
  class Link;
  friend class Link;
  void SetCross(std::size_t i, std::size_t j, const Covariance& P_ij);
  Covariance& Stored(std::size_t i, std::size_t j);  // i < j
  // The link's callbacks for chain i (error_state_ekf.h).
  void Propagated(std::size_t i);
  void Updated(std::size_t i, const MeasVector& r, const MeasJacobian& H, const MeasCovariance& S,
               const MeasGain& K);
  void Scaled(std::size_t i, double factor);
  void Decorrelated(std::size_t i, int first, int count);
  // A wheel-speed/NHC epoch of chain i: the ties it completes are due.
  void WheelEpoch(std::size_t i);
  // Returns true when the tie was applied (accepted by the gate).
  bool Tie(std::size_t pair);

  std::vector<VehicleEkfChain> specs_;
  VehicleTieOptions tie_options_;
  std::vector<std::unique_ptr<WheelInsFilter>> chains_;
  std::vector<std::unique_ptr<Link>> links_;
  std::vector<Covariance> cross_;  // P_ij for i < j, at CrossIndex(i, j)
  std::vector<std::pair<std::size_t, std::size_t>> pairs_;  // axle pairs (a < b)
  std::vector<VehicleTieCount> ties_;                       // one per pair
  struct EpochMark {
    bool valid = false;
    double t = 0.0;          // [s] of the last wheel-speed/NHC epoch
    std::int64_t count = 0;  // its number
  };
  std::vector<EpochMark> wheel_epoch_;  // per chain
  std::vector<std::pair<std::int64_t, std::int64_t>> tied_epochs_;  // per pair: last tied
  std::vector<std::size_t> due_;        // pairs to tie after the current sample
  std::vector<std::int64_t> reacquisitions_;  // per chain: its re-acquisitions seen
  std::vector<bool> holding_;  // per chain: re-acquiring, its epochs not emitted
  EpochCallback callback_;
};

// wheelins_run --estimator ekf with a vehicle config: reads every chain's
// IMU file (time_offset applied), runs the stacked EKF over the samples of
// all chains in time order and writes each chain's outputs
// (estimation/outputs.h) into out_dir/<name>/ with its summary.txt, and the
// vehicle's summary (chains, update counts, ties) into out_dir/summary.txt.
struct VehicleEkfChainOutput {
  std::string name;
  std::string out_dir;
  std::string summary;  // its update counts
  Trajectory vehicle;   // its wheel centre, C_n_v (VehiclePoint), at every output epoch
  RunEvents events;     // its gaps, divergences, re-acquisitions
  FilterStats stats;    // its update counts (wheel_ins_filter.h)
  bool diverged = false;
};
struct VehicleEkfResult {
  std::string summary;  // the vehicle's (what summary.txt holds)
  std::vector<VehicleEkfChainOutput> chains;
  std::vector<VehicleTieCount> ties;
  double seconds = 0.0;  // wall time of the run
};
VehicleEkfResult RunVehicleEkf(const std::vector<VehicleEkfChain>& chains,
                               const VehicleTieOptions& ties, const std::string& out_dir);

}  // namespace ekf
}  // namespace wheelins
