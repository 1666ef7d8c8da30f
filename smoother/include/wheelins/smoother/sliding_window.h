// The sliding-window smoother (docs/smoother.md, "Sliding-window smoother";
// `wheelins_run --estimator smoother`).
//
// Streaming, causal: a navigator (frontend/navigator.h; the EKF for the
// EKF's decisions, ekf/navigator.h) runs the front end over the same
// samples (as the batch smoother's, batch_smoother.h), and at every epoch at
// which it applied measurements a node joins the window, with the same
// factors as the batch: the IMU factor (preintegration.h, imu_factor.h) and
// the Gauss-Markov factors (imu_error_factor.h) to the previous node, and
// the navigator's measurements of that epoch (frontend::Measurement::
// NewCost). The first node gets the navigator's initialisation as its prior
// (NodePrior). A new node's initial guess is the navigator's state at its
// epoch. With smoother.decisions: own (smoother_options.h) the window's
// own front end makes the measurements, asked about the window's causal
// estimate (the newest node propagated), every measurement used, and a new
// node's initial guess is that causal estimate.
//
// Window: the nodes of the last WindowOptions::window seconds (at least the
// newest one). Ceres solves it every `solve_every` new nodes (and at the
// end); then every node older than newest - window leaves, oldest first:
//   marginalization on: it is marginalised into a prior on the nodes it
//     is linked to (marginalization.h; the previous prior is part of what
//     is marginalised, so the prior always carries all the past);
//   marginalization off: it is dropped, and the oldest kept node is held
//     constant at its current estimate (the window's gauge: without it
//     position and heading float freely). Documented, not recommended.
//
// Outputs (sinks, all at the IMU rate, estimation::OutputEpoch):
//   causal:   each epoch as the window estimated it when the epoch was
//             newest: the newest node just after its solve, then the
//             mechanization from that node (with its IMU errors) for the
//             samples until the next node. Comparable with the EKF (same
//             information). std: the newest node's marginal std (the
//             window's marginal covariance, WindowOptions::covariance: a
//             sparse Cholesky factor of the window's Gauss-Newton
//             information, the newest node last), held until the next node.
//   smoothed: each node's state as it left the window (its last estimate,
//             with all the data of the window after it), and the
//             mechanization from it until the next node; std as its causal
//             one.
//
// Failures: a solve that Ceres reports as failed, a non-finite node, a
// factor that is not finite after the solve, or a marginalization that
// fails (MarginalizationError) is logged (glog WARNING) with the time, the
// factor and the cause, counted in WindowStats::failures, and the window
// restarts: every node is dropped, and the newest node starts a new window
// with the navigator's state and covariance at that epoch as its prior (the
// navigator never depends on the window, so that state is always good). The run goes on. An IMU gap longer than the window leaves a
// window of the one node after it, with the prior marginalised across the
// gap-weighted IMU factor.
//
// Memory: the window holds its nodes, their factors and the raw samples of
// their intervals only (bounded by the window length); the per-solve
// timings kept for the statistics are 2 doubles per solve.
//
// Frames, signs, units: wheelins/core/conventions.h.
#pragma once

#include <deque>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <unordered_map>
#include <vector>

#include "wheelins/core/config.h"
#include "wheelins/core/imu_checks.h"
#include "wheelins/core/mechanization.h"
#include "wheelins/core/progress.h"
#include "wheelins/core/run_events.h"
#include "wheelins/estimation/outputs.h"
#include "wheelins/frontend/front_end.h"
#include "wheelins/frontend/navigator.h"
#include "wheelins/smoother/batch_smoother.h"
#include "wheelins/smoother/marginalization.h"
#include "wheelins/smoother/preintegration.h"
#include "wheelins/smoother/smoother_options.h"

#include <ceres/solver.h>

namespace ceres {
class Problem;
class CostFunction;
class EigenQuaternionManifold;
}  // namespace ceres

namespace wheelins {
namespace smoother {

// The sliding-window keys of the `smoother:` section (docs/config.md).
struct WindowOptions {
  double window = 5.0;        // [s] nodes of the last `window` seconds
  int solve_every = 1;        // solve at every k-th new node
  // Levenberg-Marquardt iterations per window solve (at most; a solve that
  // reaches it is used). The window is warm started and a node is re-solved
  // at every solve while it is in the window (about window / updates
  // interval times), so a node's estimate sees many iterations in all: 2
  // per solve give the drift of fully converged solves (docs/smoother.md,
  // "Speed"). The final solve at the end of the data and the window-as-long-
  // as-the-data case want more (a test sets 100).
  int iterations = 2;
  bool marginalization = true;
  // First-estimate Jacobians in the marginalization (marginalization.h).
  bool first_estimates = false;
  // The newest node's marginal covariance (std.txt and the NEES); false
  // writes zeros and is faster.
  bool covariance = true;
  // How the newest node's covariance is computed: false (the default) = one
  // Jacobian evaluation and a sparse Cholesky factor of the window's
  // information (falls back to the elimination when it fails); true = the
  // reference, forward elimination along the chain with Marginalizer
  // (pseudo-inverses; about 5 x slower). Not a config key (tests).
  bool covariance_by_elimination = false;
};

// Reads the window keys of the `smoother` section (the batch keys are read
// by ReadSmootherOptions from the same section).
WindowOptions ReadWindowOptions(const ConfigReader& section);

// Error-state covariance of a node (factors/error_state.h order, SI; phi =
// 2 x the quaternion tangent; zero rows/cols for constant blocks).
using NodeCovariance = Eigen::Matrix<double, factors::kFull, factors::kFull>;

struct WindowStats {
  std::size_t nodes = 0;
  std::size_t solves = 0;
  std::size_t iterations = 0;
  std::size_t no_convergence = 0;  // solves ended at their iteration limit (used)
  std::size_t marginalizations = 0;
  std::size_t dropped_nodes = 0;   // left without marginalization
  std::size_t restarts = 0;
  std::size_t splits = 0;          // gaps longer than smoother.max_bridged_gap
  std::size_t gaps = 0;
  // Measurement factors added, by kind (built-in and registered,
  // frontend/measurement.h) in the order they first appear.
  std::vector<std::pair<const frontend::MeasurementKind*, std::size_t>> measurements;
  std::vector<std::string> failures;  // one line each (time, factor, cause)
  std::vector<double> solve_seconds;  // per solve (Ceres time)
  std::vector<double> marginalization_seconds;  // per leaving node
  std::vector<double> covariance_seconds;       // per newest-node covariance
  // Where the solve time goes, summed over the solves (Ceres' summary).
  double solve_preprocess_seconds = 0.0;  // problem set-up and ordering
  double solve_evaluation_seconds = 0.0;  // residuals and Jacobians
  double solve_linear_seconds = 0.0;      // linear solver
  std::size_t max_window_nodes = 0;
};

class SlidingWindowSmoother {
 public:
  using EpochSink = std::function<void(const estimation::OutputEpoch&)>;
  // After each node's solve: the newest node and its marginal covariance
  // (zero when WindowOptions::covariance is false).
  using NodeSink = std::function<void(const Node&, const NodeCovariance&)>;

  // `navigator`: the front end's estimator (frontend/navigator.h; e.g. the
  // EKF's options, ekf/navigator.h).
  SlidingWindowSmoother(const RunConfig& run, const frontend::NavigatorFactory& navigator,
                        const SmootherOptions& options, const WindowOptions& window);
  ~SlidingWindowSmoother();

  void SetCausalSink(EpochSink sink) { causal_sink_ = std::move(sink); }
  void SetSmoothedSink(EpochSink sink) { smoothed_sink_ = std::move(sink); }
  void SetNodeSink(NodeSink sink) { node_sink_ = std::move(sink); }
  // ODO/INS mode.
  void SetOdometer(const OdoSeries& odo);
  // A source of a registered measurement kind (frontend/registry.h), given
  // to the navigator; before the first AddImu.
  void AddSource(std::shared_ptr<frontend::MeasurementSource> source);
  // Fault injection (tests of the restart path): called with the newest
  // node just before and just after each window solve; a hook that writes a
  // NaN into the node makes the solve fail (before) or leaves a non-finite
  // node (after), as a real failure would.
  enum class SolvePhase { kBefore, kAfter };
  using SolveHook = std::function<void(SolvePhase, Node* newest)>;
  void SetSolveHook(SolveHook hook) { solve_hook_ = std::move(hook); }

  // Several windows in one Ceres problem (vehicle_window.h), before the
  // first AddImu: the window's blocks and factors go into `problem` (made
  // with enable_fast_removal false and DO_NOT_TAKE_OWNERSHIP of manifolds),
  // a new node's solve is left to the owner of the problem (VehicleWindow
  // solves all windows at once, then each one's old nodes leave), and
  // `solve_pending` is called when the window must go on (a later epoch)
  // while a node still waits for that solve.
  void ShareProblem(ceres::Problem* problem, std::function<void()> solve_pending);
  // The wheel-speed factors over these blocks (a vehicle chain's free wheel
  // radius scale, vehicle_ties.h); before the first AddImu; not owned.
  void SetInstallationBlocks(InstallationBlocks* blocks) { installation_ = blocks; }

  // One raw sample, in time order.
  void AddImu(const ImuSample& raw, bool after_gap = false);
  // Final solve; every node left leaves (smoothed sink). Throws InputError
  // if the data ended before the front end could initialise.
  void Finish();

  const WindowStats& stats() const { return stats_; }
  const frontend::NavigationStats& navigation_stats() const;
  std::string navigator_description() const;
  // The run's events (wheelins/core/run_events.h) in time order: the
  // navigator's gaps, divergences and re-acquisitions and the window's own:
  // each restart (at the epoch of the node that failed, detail the failure)
  // and what AddEvent records (a split where a gap cannot be bridged).
  RunEvents events() const { return MergeRunEvents(navigation_stats().events, events_); }
  void AddEvent(double t, RunEventKind kind, std::string detail) {
    events_.push_back({t, kind, std::move(detail)});
  }
  estimation::Mode mode() const { return mode_; }
  const RunConfig& run() const { return run_; }

 private:
  friend class VehicleWindow;  // drives the shared solve (vehicle_window.h)
  struct WNode;
  void OnEpoch(const frontend::Navigator& f);
  void Consume(const ImuSample& raw, bool after_gap);
  void EmitCausal(const ImuSample& raw, bool after_gap);
  // The causal estimate propagated by one raw sample, as an output epoch.
  estimation::OutputEpoch PropagateCausal(const ImuSample& raw, bool after_gap);
  // Own decisions (SmootherOptions::decisions): the buffered samples up to
  // t through the causal estimate and the own front end.
  void ConsumeOwn(double t, bool gap_epoch);
  void StartWindow(const frontend::Navigator& f);
  void AddMeasurements(WNode* n);
  void AddNode(const frontend::Navigator& f);
  bool Solve(int max_iterations, std::string* failure);
  // The pieces of Solve (the vehicle window solves several windows at once):
  // ceres::Solve of the problem, the solve's statistics, the failure of the
  // solve for this window ("" if none), the nodes' values before it.
  // `library`: the sparse library of the normal equations' Cholesky factor
  // (default: SolverOptions'; the vehicle window's, vehicle_window.h).
  ceres::Solver::Summary RunSolver(
      int max_iterations,
      std::optional<ceres::SparseLinearAlgebraLibraryType> library = std::nullopt);
  void RecordSolve(const ceres::Solver::Summary& summary);
  std::string SolveFailure(const ceres::Solver::Summary& summary) const;
  std::vector<Node> NodeValues() const;
  void RestoreNodes(const std::vector<Node>& values);
  // A new node's causal epoch and propagation, or with a shared problem
  // after the owner's solve.
  void AfterAddNode(bool emit_causal);
  // Finish without the final solve, and the nodes' leaving after it.
  void FinishData();
  void EmitRemaining();
  void LeaveOldNodes();
  void Leave(bool marginalize);
  void Restart(const frontend::Navigator& f, const std::string& failure);
  // A gap longer than smoother.max_bridged_gap: every node leaves and a new
  // window starts at the front end's state and covariance after the gap.
  void Split(const frontend::Navigator& f);
  // Every node leaves (smoothed sink; the newest only if emit_newest), the
  // problem is emptied.
  void EndWindow(bool emit_newest);
  // After a node joined: its std, the node sink, the causal propagation
  // from it (and its causal epoch when emit_causal).
  void NodeAdded(bool emit_causal);
  NodeCovariance NewestCovariance();
  bool NewestCovarianceByCholesky(NodeCovariance* P);
  NodeCovariance NewestCovarianceByElimination();
  void EmitSmoothed(const WNode& n);
  void SeedMechanization(const WNode& n, Mechanization* mech) const;
  // The first factor of the window that cannot be evaluated or has a
  // non-finite residual, named by its type and time ("" if none).
  std::string FindBadFactor() const;
  // Ceres' message of a failed solve, its first line, a parameter-block
  // address in it replaced by the node's state it is ("p_n of the node at
  // t = ... s").
  std::string DescribeSolverMessage(const std::string& message) const;
  void AddNodeBlocks(WNode* n);
  // A node at the filter's current state, taking the pending update records
  // and the coning history, its blocks added to the problem.
  std::unique_ptr<WNode> NewNode(const frontend::Navigator& f);
  std::vector<double*> Blocks(WNode* n) const;

  RunConfig run_;
  SmootherOptions options_;
  WindowOptions window_;
  std::unique_ptr<frontend::Navigator> filter_;
  estimation::Mode mode_ = estimation::Mode::kWheelImu;
  factors::ErrorStateLayout layout_;
  std::unique_ptr<ceres::EigenQuaternionManifold> quaternion_manifold_;
  std::unique_ptr<ceres::Problem> own_problem_;
  ceres::Problem* problem_ = nullptr;  // own_problem_ or the shared one
  std::function<void()> solve_pending_;  // shared problem (ShareProblem)
  bool awaiting_solve_ = false;          // the newest node waits for the shared solve
  bool awaiting_emit_causal_ = true;
  InstallationBlocks* installation_ = nullptr;
  std::deque<std::unique_ptr<WNode>> nodes_;
  std::unordered_map<const ceres::CostFunction*, std::string> labels_;
  std::vector<frontend::AppliedMeasurement> pending_;
  // The interval after the newest node: its preintegration (made at the
  // first sample after the node) and raw samples.
  std::shared_ptr<Preintegration> preint_;
  std::vector<ImuSample> interval_samples_;
  std::vector<bool> interval_after_gap_;
  bool started_ = false;
  double interval_gap_ = 0.0;
  ImuHistory history_;  // the last two raw samples (cut at gaps)
  ImuHistory coning_;   // the same without a sample after a gap (window_node.h WNode::coning)
  std::deque<std::pair<ImuSample, bool>> buffer_;  // raw samples not yet at an epoch
  int since_solve_ = 0;
  // The current prior (marginalization on).
  const ceres::CostFunction* prior_cost_ = nullptr;
  std::unordered_map<const double*, Eigen::VectorXd> prior_x0_;
  // Causal propagation between nodes.
  std::unique_ptr<Mechanization> causal_mech_;
  NavState causal_nav_;
  ImuErrors causal_errors_;
  std::array<double, factors::kFull> causal_std_{};
  bool have_causal_ = false;
  ImuSample causal_corrected_;  // the last sample the causal estimate used, corrected
  // Own decisions: the window's front end and its Estimate (the causal state).
  class CausalEstimate;
  std::unique_ptr<frontend::FrontEnd> own_front_;
  std::unique_ptr<CausalEstimate> causal_estimate_;
  EpochSink causal_sink_, smoothed_sink_;
  NodeSink node_sink_;
  SolveHook solve_hook_;
  WindowStats stats_;
  RunEvents events_;  // the window's own (AddEvent)
};

// wheelins_run --estimator smoother: reads the config's `smoother` section
// (the caller has read the navigator's), runs the window over the data, writes the causal outputs
// (estimation/outputs.h files) and traj_smoothed.txt / vehicle_smoothed.txt into
// `out_dir`, and returns the summary. Each causal / smoothed vehicle epoch
// also goes to `causal_vehicle` / `smoothed_vehicle` (may be null; the
// caller scores them as they come, so nothing grows with the data).
// `progress` (may be null) is told the IMU records read so far
// (wheelins/core/progress.h; its total: the records of the IMU file).
struct WindowRunResult {
  std::string summary;
  std::string timing;           // wall-clock figures, for timing.txt (not in the summary)
  std::string label;            // "smoother wheel_imu"
  estimation::Mode mode = estimation::Mode::kWheelImu;
  RunEvents events;             // SlidingWindowSmoother::events()
};
using VehicleSink = std::function<void(const TrajectoryPoint&)>;
// `sources`: of registered measurement kinds (frontend::OpenSources).
WindowRunResult RunWindow(const ConfigReader& root, const RunConfig& run,
                          const frontend::NavigatorFactory& navigator,
                          const std::string& out_dir, ProgressReporter* progress = nullptr,
                          const VehicleSink& causal_vehicle = nullptr,
                          const VehicleSink& smoothed_vehicle = nullptr,
                          std::vector<std::shared_ptr<frontend::MeasurementSource>> sources = {});

// The texts of RunWindow: its summary (`epochs` causal and `smoothed`
// epochs written) and its timing (`seconds` of wall clock).
std::string WindowSummary(const SlidingWindowSmoother& s, const SmootherOptions& options,
                          const WindowOptions& window, std::size_t epochs, std::size_t smoothed);
std::string WindowTiming(const SlidingWindowSmoother& s, const WindowOptions& window,
                         double seconds);

// Mean, 99th percentile and maximum of a list of timings (0s when empty).
struct TimingSummary {
  double mean = 0.0, p99 = 0.0, max = 0.0;
};
TimingSummary SummarizeTimings(std::vector<double> seconds);

}  // namespace smoother
}  // namespace wheelins
