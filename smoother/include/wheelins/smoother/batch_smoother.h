// The full-batch smoother: every node of a run optimised at once with Ceres
// (docs/smoother.md, "Full-batch smoother").
//
// Front end = a navigator's run over the same data (frontend/navigator.h;
// the program chooses it: the EKF, ekf/navigator.h, for the EKF's
// decisions):
//   - a node at every epoch at which the navigator applied measurements
//     (the front end's update epochs, every updates.interval seconds:
//     wheel-speed/NHC or odometer/NHC, or ZUPT/ZIHR when its stationary
//     detector fires, and the epochs of registered kinds,
//     frontend/registry.h), plus the first node at the initialisation
//     epoch t0;
//   - each node's measurement factors are the navigator's measurements of
//     that epoch (frontend::Measurement::NewCost: the same model, noise and
//     speed-lag shift); the ones its gate rejected are kept
//     (smoother.use_rejected_updates);
//   - the prior on the first node is the navigator's initialisation: its
//     state and covariance at t0 (NodePrior);
//   - the initial guess of every node is the navigator's state after that
//     epoch's measurements.
// With smoother.decisions: own (smoother_options.h), Solve() then replays
// that solution through the batch's own front end (replay_navigator.h:
// the stationary detector, the speed and the speed-lag shift asked about
// the smoothed states, every measurement used) and solves the graph it
// makes, from that solution.
// Between consecutive nodes: the IMU factor (preintegration.h, imu_factor.h)
// over the raw samples (t_i, t_j] and the Gauss-Markov factors of the IMU
// errors (imu_error_factor.h).
//
// Node blocks (factors/cost.h storage): p_n[3], q_n_b[4], v_n[3], bg[3],
// ba[3], sg[3], sa[3]. ekf.state_dim chooses the estimated ones as it chooses
// the EKF's error states: 21 all; 15 holds sg, sa constant at the EKF's
// initial estimate; 9 holds bg, ba, sg, sa constant (there, the static
// alignment's gyro bias).
//
// Outputs at the IMU rate (Epochs): each node's optimised state, and between
// nodes the mechanization (wheelins/core/mechanization.h) integrated from the
// node with the node's IMU errors. The std of an epoch is the marginal std of
// its node (the inverse of the Gauss-Newton information at the solution, the
// numbers ceres::Covariance gives, computed by a block-tridiagonal recursion
// since the graph is a chain; held until the next node).
//
// Errors (wheelins::InputError naming the time and the factor): a factor
// that is not finite or cannot be evaluated at the initial guess, a
// degenerate window (no node after t0, an IMU interval of zero length), a
// solve that fails or ends without converging, a covariance that cannot be
// computed.
//
// Frames, signs, units: wheelins/core/conventions.h.
#pragma once

#include <array>
#include <functional>
#include <memory>
#include <ostream>
#include <string>
#include <vector>

#include "wheelins/core/config.h"
#include "wheelins/core/imu_checks.h"
#include "wheelins/core/progress.h"
#include "wheelins/core/run_events.h"
#include "wheelins/estimation/outputs.h"
#include "wheelins/frontend/navigator.h"
#include "wheelins/smoother/smoother_options.h"

namespace ceres {
class Manifold;
class Problem;
namespace internal {
class ResidualBlock;
}
}

namespace wheelins {
namespace smoother {

class ImuFactor;
class Preintegration;
struct ImuHistory;

// Parameter blocks of one node.
struct Node {
  double t = 0.0;           // [s]
  std::size_t sample = 0;   // index of the IMU sample at t
  double p_n[3] = {0, 0, 0};
  double q_n_b[4] = {0, 0, 0, 1};  // Eigen (x, y, z, w)
  double v_n[3] = {0, 0, 0};
  double bg[3] = {0, 0, 0};
  double ba[3] = {0, 0, 0};
  double sg[3] = {0, 0, 0};
  double sa[3] = {0, 0, 0};
  // The gyro non-orthogonality N (ImuErrors::ng) HELD at this node: not a
  // parameter block. Zero unless the front end estimates its spin-axis
  // column (ekf.estimate_gyro_axle_coupling; docs/smoother.md "Gyro axle
  // coupling"): the batch holds the front end's final estimate at every
  // node, the window the front end's estimate at the node's epoch.
  Mat3 ng = Mat3::Zero();
  std::array<double, factors::kFull> std{};  // marginal std (error-state order, SI)

  NavState Nav() const;
  ImuErrors Errors() const;
  void Set(const NavState& nav, const ImuErrors& errors);
};

// The kinds of the graph's factors: a node's prior (NewNodePrior), the
// factors between two nodes (AddIntervalFactors: the IMU or IMU gap factor
// and the Gauss-Markov process of each estimated IMU error), and a
// measurement factor (its frontend::MeasurementKind names it). Names:
// FactorKindName (graph_factors.h).
enum class FactorKind {
  kPrior,
  kImu,
  kImuGap,
  kGyroBiasProcess,
  kAccelBiasProcess,
  kGyroScaleProcess,
  kAccelScaleProcess,
  kMeasurement
};

// The installation as free parameter blocks (factors/cost.h sizes), for the
// calibration (calibration.h): with SetInstallationBlocks, the measurement
// factors are factors::ModelCostWithInstallation over these blocks (nominal:
// the run's installation) instead of factors::ModelCost with the run's
// installation held constant.
struct InstallationBlocks {
  double lever_arm_b[3] = {0, 0, 0};  // [m]
  double mount[2] = {0, 0};           // [mount_pitch, mount_heading] [rad]
  double radius_scale[1] = {1.0};     // [-]
};

struct GraphCounts {
  std::size_t nodes = 0;
  std::size_t imu = 0;
  std::size_t imu_error = 0;
  std::size_t wheel = 0;     // wheel-speed/NHC (or odometer/NHC)
  std::size_t zupt = 0;
  std::size_t zihr = 0;
  // Measurement factors of registered kinds (frontend/registry.h), by kind
  // in the order they first appear.
  std::vector<std::pair<const frontend::MeasurementKind*, std::size_t>> extension;
  // Counts one factor of `kind` (built-in or registered).
  void Count(const frontend::MeasurementKind& kind);
  std::size_t rejected_by_ekf = 0;  // of the above, rejected by the navigator's gate
  std::size_t dropped_rejected = 0; // rejected ones left out (use_rejected_updates false)
  std::size_t gaps = 0;             // IMU intervals with a gap (each bridged by a gap factor or split)
  std::size_t splits = 0;           // of them, gaps longer than smoother.max_bridged_gap: split
  std::size_t gap_factors = 0;      // IMU gap factors (gap_factor.h) in place of IMU factors
};

struct SolveReport {
  int passes = 0;          // solves (1 + passes after IMU re-integrations)
  int reintegrations = 0;  // automatic IMU-factor re-integrations, all passes
  int iterations = 0;      // summed over the passes
  double initial_cost = 0.0;
  double final_cost = 0.0;
  double solve_seconds = 0.0;   // Ceres time summed over the passes
  double evaluation_seconds = 0.0;     // of which residuals and Jacobians
  double linear_solver_seconds = 0.0;  // of which the linear solver
  double covariance_seconds = 0.0;
  std::string termination;      // of the last pass
  std::string linear_solver;
  std::string brief;            // Ceres' BriefReport of the last pass
  // Measurement factors under a robust loss, by kind, and of them those the
  // loss down-weights at the solution (DownWeighted, graph_factors.h).
  std::vector<std::pair<const frontend::MeasurementKind*, std::size_t>> robust, down_weighted;
};

// Progress of Build and Solve on long data (wheelins_run --estimator
// batch, wheelins_calibrate). `front_end` (wheelins/core/progress.h) gets
// Update(samples done) while the front end runs and Finish() after it;
// `solve_lines` one line per solver iteration, at most every
// `solve_line_seconds` (iteration 0, the initial cost, always), and one when
// each pass ends:
//   calibration solve: pass 1, iteration 7 (at most 100): cost 1.234568e+04 (-0.123 %), 12.4 s
//   calibration solve: pass 1 done: 9 iterations, cost 5.6e+05 -> 1.2e+04, CONVERGENCE, 15.1 s
// Both may be null (no progress).
struct BatchProgress {
  ProgressReporter* front_end = nullptr;
  std::ostream* solve_lines = nullptr;
  std::string label = "batch";
  double solve_line_seconds = 0.0;  // [s] 0: every iteration
};

class BatchSmoother {
 public:
  // `navigator`: the front end's estimator (frontend/navigator.h; e.g. the
  // EKF's options, ekf/navigator.h).
  BatchSmoother(const RunConfig& run, const frontend::NavigatorFactory& navigator,
                const SmootherOptions& options);
  ~BatchSmoother();

  // A source of a registered measurement kind (frontend/registry.h), given
  // to the navigator at Build.
  void AddSource(std::shared_ptr<frontend::MeasurementSource> source);
  // Runs the navigator over `imu` and builds the graph. `odometer` is
  // needed in ODO/INS mode. Throws InputError (degenerate window, ...).
  void Build(const ImuData& imu, const OdoSeries* odometer = nullptr);
  // Build in its two steps (Build = PrepareGraph, then AddGraph): the
  // front end and the preintegration (this chain's own data only: chains
  // of one vehicle run them in parallel, vehicle_batch.h), then the nodes
  // and factors added to the problem (one chain at a time).
  void PrepareGraph(const ImuData& imu, const OdoSeries* odometer = nullptr);
  void AddGraph() { AddFactors(); }
  // Checks every factor at the current node values, optimises, re-integrates
  // and computes the marginal std. Throws InputError on failure. With own
  // decisions (SmootherOptions::decisions), then builds the graph again from
  // the batch's own front end over that solution and solves it (the report
  // sums both).
  const SolveReport& Solve();
  // Set before Build (the front end) or Solve (the iteration lines).
  void SetProgress(const BatchProgress& progress) { progress_ = progress; }
  // The output epochs at the IMU rate, t0 to the end of the data.
  void Epochs(const std::function<void(const estimation::OutputEpoch&)>& sink) const;

  const std::vector<Node>& nodes() const { return nodes_; }
  // Node values before Solve (tests perturb the initial guess).
  std::vector<Node>& mutable_nodes() { return nodes_; }
  const GraphCounts& counts() const { return counts_; }
  const SolveReport& report() const { return report_; }
  // The navigator's counts after Build.
  const frontend::NavigationStats& navigation_stats() const { return navigation_stats_; }
  const std::string& navigator_description() const { return navigator_description_; }
  // The gyro non-orthogonality held at every node after Build (Node::ng).
  const Mat3& held_ng() const { return held_ng_; }
  // The run's events (wheelins/core/run_events.h) in time order: the
  // navigator's gaps, divergences and re-acquisitions and the graph's own
  // (AddEvent: a split where a gap cannot be bridged).
  RunEvents events() const { return MergeRunEvents(navigation_stats_.events, events_); }
  // Records an event of the graph (e.g. AddEvent(t, RunEventKind::kSplit,
  // "IMU gap of 4.000 s: two chains")); listed in summary.txt, events.csv
  // and scores.json by wheelins_run.
  void AddEvent(double t, RunEventKind kind, std::string detail) {
    events_.push_back({t, kind, std::move(detail)});
  }
  estimation::Mode mode() const { return mode_; }
  const RunConfig& run() const { return run_; }
  // Calibration hook (calibration.h): set before Build; the blocks must
  // outlive the smoother. problem() lets the caller add factors on the node
  // and installation blocks after Build (nullptr before).
  void SetInstallationBlocks(InstallationBlocks* blocks) { installation_blocks_ = blocks; }
  ceres::Problem* problem() { return problem_; }
  // Several chains in one problem (vehicle_batch.h): set before Build, Build
  // adds this chain's blocks and factors to `problem` (created with
  // manifold_ownership DO_NOT_TAKE_OWNERSHIP; it must not outlive this
  // smoother, which owns its quaternion manifold). The owner then solves
  // the problem (SolvePasses, solve_passes.h, with CheckFactors and
  // reintegrations of every chain) and calls FinishSharedSolve on each.
  void ShareProblem(ceres::Problem* problem) { shared_problem_ = problem; }
  // A chain tied to others (vehicle_batch.h, docs/vehicle.md "Gaps and
  // faults"): set before Build. The prior of a split after an IMU gap is
  // then on the front end's vertical velocity and tilt only (the marginal
  // of its covariance): the position, the horizontal velocity and the
  // heading are left to the ties, which place the chain where the other
  // wheels say it is (the front end of this chain alone has dead-reckoned
  // them, with its own single-wheel heading).
  void SetSplitPriorTiltOnly(bool tilt_only) { split_prior_tilt_only_ = tilt_only; }
  // The checks of every factor and node state (`when`: "after the solve");
  // throws InputError naming the factor.
  void CheckFactors(const char* when) const;
  // The IMU factors' re-integrations so far, summed.
  int reintegrations() const;
  // After the owner's solve of a shared problem: takes its report, computes
  // the marginal std of this chain's nodes from this chain's own factors
  // only (the ties to other chains left out: conservative) and counts the
  // down-weighted measurements.
  void FinishSharedSolve(const SolveReport& report);
  // The graph's factors after Build, for the calibration's covariance of
  // correlated residuals (calibration.h): the residual block, its kind
  // (graph_factors.h; a measurement factor: its measurement kind too,
  // FactorKindName names both) and its node (an interval factor: the
  // interval's first node).
  struct FactorTag {
    ceres::internal::ResidualBlock* id = nullptr;
    FactorKind kind = FactorKind::kPrior;
    const frontend::MeasurementKind* measurement = nullptr;
    std::size_t node = 0;
  };
  std::vector<FactorTag> factor_tags() const;

 private:
  struct Measurement;
  struct FactorInfo;
  void RunFrontEnd(const OdoSeries* odometer);
  void AddFactors();
  struct Split;
  // A NodePrior on n at (nav, errors) with the covariance P of its leading
  // dim states (NewNodePrior, graph_factors.h; `what`: the message if P is
  // not positive definite).
  void AddPrior(Node* n, const NavState& nav, const ImuErrors& errors,
                const frontend::ErrorCovariance& P, int dim, const char* what,
                const std::array<bool, factors::kFull>* keep = nullptr);
  void AddSplitPrior(const Split& split);
  void SolveGraph();
  void CountRobust();
  std::vector<ceres::internal::ResidualBlock*> OwnResidualBlocks() const;
  void Redecide();
  // Epochs(); with predicted_at_nodes, a node's sample (but the first's) has
  // the state propagated from the previous node, as a filter's prediction
  // (the replayed trajectory of Redecide: continuous where the nodes are).
  void EmitEpochs(const std::function<void(const estimation::OutputEpoch&)>& sink,
                  bool predicted_at_nodes) const;
  void ComputeStd();
  std::size_t SampleAt(double t) const;
  ImuSample Raw(std::size_t k) const;  // raw sample + the navigator's raw_gyro_offset
  // The coning memory of a node at sample k (graph_factors.h SeedConing):
  // its raw sample and the one before, none across a gap.
  ImuHistory Coning(std::size_t k) const;

  RunConfig run_;
  frontend::NavigatorFactory navigator_;
  SmootherOptions options_;
  estimation::Mode mode_ = estimation::Mode::kWheelImu;
  factors::ErrorStateLayout layout_;
  Vec3 raw_gyro_offset_ = Vec3::Zero();
  std::string navigator_description_;
  frontend::FrontEndOptions front_end_options_;  // the navigator's (own decisions)
  std::vector<std::shared_ptr<frontend::MeasurementSource>> sources_;
  const OdoSeries* odometer_ = nullptr;  // Build's
  bool redecided_ = false;  // own decisions: the second graph is built
  const ImuData* imu_ = nullptr;
  std::vector<Node> nodes_;
  std::vector<Measurement> measurements_;
  std::vector<std::shared_ptr<Preintegration>> preint_;  // preint_[i]: node i -> i + 1
  std::vector<double> gap_seconds_;                       // IMU gap time within interval i
  // A gap longer than smoother.max_bridged_gap: the node after it and the
  // front end's covariance of its navigation states there (the split's prior).
  static constexpr int kNavDim = 9;  // kPos, kVel, kAtt (factors/error_state.h)
  struct Split {
    std::size_t node = 0;
    Eigen::Matrix<double, kNavDim, kNavDim> P_nav;
    double gap = 0.0;  // [s]
    NavState nav;      // the navigator's state there (the prior's mean)
    ImuErrors errors;
  };
  std::vector<Split> splits_;
  std::vector<const ImuFactor*> imu_factors_;             // owned by problem_
  std::vector<FactorInfo> factors_;
  std::unique_ptr<ceres::Manifold> quaternion_manifold_;
  std::unique_ptr<ceres::Problem> own_problem_;
  ceres::Problem* problem_ = nullptr;         // own_problem_, or the shared one
  ceres::Problem* shared_problem_ = nullptr;  // ShareProblem
  bool split_prior_tilt_only_ = false;        // SetSplitPriorTiltOnly
  Eigen::Matrix<double, factors::kFull, factors::kFull> P0_;
  NavState nav0_;
  ImuErrors errors0_;
  GraphCounts counts_;
  SolveReport report_;
  frontend::NavigationStats navigation_stats_;
  Mat3 held_ng_ = Mat3::Zero();  // the gyro non-orthogonality held at every node (Node::ng)
  RunEvents events_;  // the graph's own (AddEvent)
  InstallationBlocks* installation_blocks_ = nullptr;
  BatchProgress progress_;
};

// wheelins_run --estimator batch: with the run config (native or original
// layout) and the `smoother` section read, reads the IMU data
// (and the odometer in ODO/INS mode), runs the batch smoother, writes the
// outputs (estimation/outputs.h) into `out_dir` and returns the summary (the
// solver report included) and the vehicle trajectory for scoring.
struct BatchRunResult {
  std::string summary;
  std::string timing;  // wall-clock figures, for timing.txt (not in the summary)
  Trajectory vehicle;
  std::string label;  // "batch wheel_imu"
  estimation::Mode mode = estimation::Mode::kWheelImu;
  RunEvents events;  // BatchSmoother::events()
};
// The summary of a solved batch (`epochs`: the epochs written) and its
// wall-clock figures (timing.txt), as RunBatch writes them.
std::string BatchSummary(const BatchSmoother& s, const SmootherOptions& o, std::size_t epochs);
std::string BatchTiming(const BatchSmoother& s, const SmootherOptions& o, double seconds);

// `sources`: of registered measurement kinds (frontend::OpenSources).
BatchRunResult RunBatch(const RunConfig& run, const frontend::NavigatorFactory& navigator,
                        const SmootherOptions& options, const std::string& out_dir,
                        const BatchProgress& progress = BatchProgress(),
                        std::vector<std::shared_ptr<frontend::MeasurementSource>> sources = {});

}  // namespace smoother
}  // namespace wheelins
