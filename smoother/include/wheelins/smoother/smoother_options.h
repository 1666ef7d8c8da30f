// Options of the full-batch smoother, read from the `smoother:` section of a
// native configuration (docs/config.md, "Smoother"); an original Wheel-INS
// config has no such section and gets the defaults below. The program also
// gives the smoother its navigator (frontend/navigator.h; the EKF's run,
// from the `ekf:` section: node epochs, measurements, initial guess,
// priors), and `ekf.state_dim` (21 / 15 / 9) chooses the estimated node
// blocks the same way it chooses the EKF's error states (batch_smoother.h).
//
// Frames, signs, units: wheelins/core/conventions.h.
#pragma once

#include <ceres/solver.h>

#include <string>

#include "wheelins/core/config.h"
#include "wheelins/frontend/measurement.h"

namespace wheelins {
namespace smoother {

using frontend::RobustLoss;
using frontend::RobustLossName;

// Whose decisions the smoother's measurements follow (docs/smoother.md
// "Decisions"): the state-dependent ones of the front end
// (frontend/front_end.h: the stationary detector's rest rate, the speed,
// the speed-lag shift) and the gate.
//   kShared: the navigator's (the EKF's): its measurements with its gate
//            verdicts (use_rejected_updates), at its epochs;
//   kOwn:    the smoother's own front end, asked about the smoother's own
//            estimate (the window: its causal estimate; the batch: its
//            smoothed solution with the shared decisions, then a second
//            solve), every measurement used (no gate: the robust loss is
//            the smoother's protection). The navigator still gives the
//            initialisation, the priors after a split or a restart and the
//            re-acquisition after a gap.
enum class Decisions { kShared, kOwn };

struct SmootherOptions {
  // Robust loss on the measurement factors (wheel/NHC, odometer/NHC, ZUPT,
  // ZIHR); never on the IMU, bias-process and prior factors. The scale is in
  // whitened units (sigmas of the factor's noise).
  RobustLoss loss = RobustLoss::kNone;
  double loss_scale = 3.0;  // [-]
  // Also use the updates that the EKF's chi-square gate rejected (the
  // smoother sees every epoch; false keeps only the accepted ones).
  bool use_rejected_updates = true;
  Decisions decisions = Decisions::kShared;  // smoother.decisions: shared | own
  // Ceres: Levenberg-Marquardt, sparse normal Cholesky (SuiteSparse when
  // Ceres has it, else Eigen's sparse Cholesky).
  int max_iterations = 100;
  int threads = 1;
  double function_tolerance = 1e-8;   // relative cost decrease that ends the solve
  double gradient_tolerance = 1e-10;
  double parameter_tolerance = 1e-8;
  // Re-integrate every IMU factor at the node biases after each solve and
  // solve again, at most this many times (0: never); a pass whose
  // linearisation point moved less than the preintegration's threshold
  // stops the loop.
  int max_reintegrations = 3;
  // An IMU gap up to this long is bridged by the gap factor (gap_factor.h:
  // the EKF's re-acquisition motion model); a longer one splits the graph:
  // the navigation after it starts from the EKF front end's state and
  // covariance (batch: a prior on the node after the gap; window: a new
  // window), reported as a "split" event.
  double max_bridged_gap = 0.0;  // [s] (0: every gap splits; docs/smoother.md "Gaps")
  // std.txt: "covariance" = marginal std of every node (the inverse of the
  // information at the solution, batch_smoother.h; held between nodes);
  // "none" = zeros.
  bool covariance = true;
};

// Reads the `smoother` section (may be an absent Child: defaults). Unknown
// keys are reported by the root's CheckNoUnknownKeys().
SmootherOptions ReadSmootherOptions(const ConfigReader& section);

// The Ceres solver options of every smoother solve (batch, window):
// SPARSE_NORMAL_CHOLESKY on SuiteSparse when Ceres has it (else Eigen's
// sparse Cholesky), the iteration limit, threads and tolerances of `options`,
// silent.
ceres::Solver::Options SolverOptions(const SmootherOptions& options);

std::string DecisionsName(Decisions decisions);  // "shared", "own"

}  // namespace smoother
}  // namespace wheelins
