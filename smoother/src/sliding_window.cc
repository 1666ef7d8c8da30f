// The sliding-window smoother; the design is in sliding_window.h.
#include "wheelins/smoother/sliding_window.h"

#include <ceres/ceres.h>
#include <glog/logging.h>

#include <Eigen/SparseCholesky>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <iomanip>
#include <sstream>
#include <unordered_set>
#include <variant>

#include "wheelins/core/error.h"
#include "wheelins/core/imu_stream.h"
#include "wheelins/core/io.h"
#include "wheelins/core/mechanization.h"
#include "wheelins/smoother/graph_factors.h"
#include "wheelins/smoother/node_factors.h"
#include "wheelins/smoother/preintegration.h"

namespace wheelins {
namespace smoother {
namespace {

constexpr double kMaxWindow = 1e9;      // [s] ("as long as the data")
constexpr int kMaxSolveEvery = 100000;
constexpr int kMaxWindowIterations = 100000;
constexpr double kWarmStartTrustRegionRadius = 1e10;  // Ceres' LM: 1 / initial damping
constexpr double kWindowTimeTolerance = 1e-9;  // [s]
// As the batch smoother (batch_smoother.cc): a configured std of 0 would give
// an infinite prior information.
constexpr double kPriorVarianceFloor = 1e-18;
constexpr double kPhiPerQuatTangent = 2.0;  // ceres::EigenQuaternionManifold tangent = phi / 2
constexpr int kBlock = 3;  // a 3-vector block

double Seconds(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

}  // namespace

WindowOptions ReadWindowOptions(const ConfigReader& s) {
  WindowOptions o;
  o.window = s.Number("window", o.window, 0.0, kMaxWindow);
  o.solve_every = s.Integer("solve_every", o.solve_every, 1, kMaxSolveEvery);
  o.iterations = s.Integer("window_iterations", o.iterations, 1, kMaxWindowIterations);
  o.marginalization = s.Bool("marginalization", o.marginalization);
  o.first_estimates = s.Bool("first_estimates", o.first_estimates);
  o.covariance = s.Bool("window_covariance", o.covariance);
  return o;
}

TimingSummary SummarizeTimings(std::vector<double> v) {
  TimingSummary t;
  if (v.empty()) return t;
  std::sort(v.begin(), v.end());
  double sum = 0.0;
  for (double x : v) sum += x;
  t.mean = sum / static_cast<double>(v.size());
  const std::size_t i99 = std::min(v.size() - 1, static_cast<std::size_t>(0.99 * v.size()));
  t.p99 = v[i99];
  t.max = v.back();
  return t;
}

struct SlidingWindowSmoother::WNode {
  Node node;
  ImuHistory seed;                 // raw samples at and before the node (coning memory)
  std::vector<ImuSample> samples;  // raw samples (t_node, t_next] (to the end if last)
  std::vector<bool> after_gap;     // per sample
  bool closed = false;             // samples end at the next node's sample
  std::vector<ekf::UpdateRecord> records;  // this epoch's measurements
  std::vector<const ceres::CostFunction*> costs;  // labelled costs removed with this node
  bool held_constant = false;
  Mat3 front_C_n_b = Mat3::Identity();  // the front end's attitude at the node's epoch
};

SlidingWindowSmoother::SlidingWindowSmoother(const RunConfig& run,
                                             const ekf::EkfOptions& ekf_options,
                                             const SmootherOptions& options,
                                             const WindowOptions& window)
    : run_(run),
      ekf_options_(ekf_options),
      options_(options),
      window_(window),
      layout_(factors::ErrorStateLayout::FromDim(ekf_options.state_dim)) {
  ekf_options_.mode = ekf::ResolveMode(ekf_options, run);
  ekf_options_.mode_auto = false;
  ekf::EkfOptions front = ekf_options_;
  front.output_interval = 0.0;  // an epoch callback after every sample
  // The smoother's IMU factors have no gyro non-orthogonality: its front
  // end runs without the EKF's axle-coupling states (docs/config.md).
  front.estimate_gyro_axle_coupling = false;
  filter_ = std::make_unique<ekf::WheelInsFilter>(run_, front);
  filter_->SetUpdateCallback([this](const ekf::UpdateRecord& r) { pending_.push_back(r); });
  filter_->SetEpochCallback([this](const ekf::WheelInsFilter& f) { OnEpoch(f); });
  quaternion_manifold_ = std::make_unique<ceres::EigenQuaternionManifold>();
  ceres::Problem::Options po;
  po.manifold_ownership = ceres::DO_NOT_TAKE_OWNERSHIP;
  // No fast removal: with it Ceres keeps each parameter block's residual
  // blocks in a hash set of pointers, and RemoveParameterBlock (a leaving
  // node) and GetResidualBlocksForParameterBlock (the marginalization) visit
  // them in address order, which ASLR changes from run to run: the program's
  // residual order, so the sums of the normal equations and of the
  // marginalization, and so the last bits of every estimate, differed between
  // two runs of the same data (issue 21 item 4). Without it both scan the
  // residual blocks in program order; a window holds a few dozen.
  po.enable_fast_removal = false;
  problem_ = std::make_unique<ceres::Problem>(po);
}

SlidingWindowSmoother::~SlidingWindowSmoother() = default;

void SlidingWindowSmoother::SetOdometer(const OdoSeries& odo) { filter_->SetOdometer(odo); }

const ekf::FilterStats& SlidingWindowSmoother::ekf_stats() const { return filter_->stats(); }

std::vector<double*> SlidingWindowSmoother::Blocks(WNode* n) const {
  Node& x = n->node;
  return {x.p_n, x.q_n_b, x.v_n, x.bg, x.ba, x.sg, x.sa};
}

namespace {
// The blocks of Blocks() by name, with their sizes.
struct NodeBlock {
  const char* name;
  int size;
};
constexpr NodeBlock kNodeBlocks[] = {{"p_n", 3}, {"q_n_b", 4}, {"v_n", 3}, {"bg", 3},
                                     {"ba", 3},  {"sg", 3},    {"sa", 3}};

// The first block of `blocks` (in Blocks() order) holding a non-finite value; null if none.
const char* NonFiniteBlock(const std::vector<double*>& blocks) {
  for (std::size_t i = 0; i < blocks.size(); ++i) {
    for (int k = 0; k < kNodeBlocks[i].size; ++k)
      if (!std::isfinite(blocks[i][k])) return kNodeBlocks[i].name;
  }
  return nullptr;
}
}  // namespace

void SlidingWindowSmoother::AddNodeBlocks(WNode* n) {
  smoother::AddNodeBlocks(problem_.get(), &n->node, layout_, quaternion_manifold_.get());
}

void SlidingWindowSmoother::AddImu(const ImuSample& raw_in, bool after_gap) {
  ImuSample raw = raw_in;
  raw.gyro += ekf_options_.raw_gyro_offset;
  // A node at the last sample before a gap (docs/smoother.md, "Gaps"): the
  // front end's state is still that sample's epoch (unless it is
  // re-acquiring after an earlier gap: then the gap factor spans the
  // samples since the newest node too), and its samples are consumed.
  if (after_gap && started_ && buffer_.empty() && pending_.empty() && history_.size > 0 &&
      std::abs(filter_->ekf().nav().t - history_.prev.t) <= kWindowTimeTolerance &&
      nodes_.back()->node.t < history_.prev.t - kWindowTimeTolerance) {
    AddNode(*filter_);
    NodeAdded(/*emit_causal=*/false);  // its sample's causal epoch is out already
  }
  // Buffered until the front end's epoch of its time (the front end may
  // call back several epochs in one AddImu: its static period is replayed).
  buffer_.push_back({raw, after_gap});
  filter_->AddImu(raw_in, after_gap);
}

void SlidingWindowSmoother::Consume(const ImuSample& raw, bool after_gap) {
  if (!nodes_.empty()) {
    if (!preint_) {
      PreintegrationParams params;
      params.mechanization = run_.mechanization;
      params.noise = run_.imu_noise;
      params.estimate_scale = layout_.has_scale;
      const WNode& newest = *nodes_.back();
      // The coning history of the node, cut when the interval starts with a gap.
      preint_ = std::make_shared<Preintegration>(params, newest.node.t, newest.node.Errors(),
                                                 after_gap ? ImuHistory() : history_);
      interval_gap_ = 0.0;
    }
    preint_->Add(raw);
    if (after_gap) interval_gap_ += raw.dt;
    interval_samples_.push_back(raw);
    interval_after_gap_.push_back(after_gap);
  }
  if (after_gap) history_ = ImuHistory();
  history_.Push(raw);
}

void SlidingWindowSmoother::EmitCausal(const ImuSample& raw, bool after_gap) {
  if (!have_causal_ || !causal_sink_) return;
  if (after_gap) causal_mech_->Reset();
  const ImuSample corrected = causal_errors_.Correct(raw);
  causal_mech_->Propagate(corrected, &causal_nav_);
  ekf::OutputEpoch e;
  e.nav = causal_nav_;
  e.errors = causal_errors_;
  e.std = causal_std_;
  e.vehicle = ekf::VehiclePoint(causal_nav_, causal_errors_, corrected, run_, ekf_options_.mode);
  causal_sink_(e);
}

void SlidingWindowSmoother::OnEpoch(const ekf::WheelInsFilter& f) {
  const double t = f.ekf().nav().t;
  // A node at every update epoch and at the first sample after an IMU gap
  // (the front end's state after its re-acquisition; docs/smoother.md,
  // "Gaps").
  bool gap_epoch = false;
  for (const auto& [raw, after_gap] : buffer_) {
    if (raw.t > t + kWindowTimeTolerance) break;
    if (after_gap && std::abs(raw.t - t) <= kWindowTimeTolerance) gap_epoch = started_;
  }
  const bool node_epoch = !started_ || !pending_.empty() || gap_epoch;
  // Every buffered sample up to this epoch joins the interval after the
  // newest node; all but a node's own sample are causal epochs.
  while (!buffer_.empty() && buffer_.front().first.t <= t + kWindowTimeTolerance) {
    const auto [raw, after_gap] = buffer_.front();
    buffer_.pop_front();
    Consume(raw, after_gap);
    if (!(node_epoch && std::abs(raw.t - t) <= kWindowTimeTolerance)) EmitCausal(raw, after_gap);
  }
  if (!node_epoch) return;
  if (!started_) {
    started_ = true;
    StartWindow(f);
  } else {
    AddNode(f);
  }
  NodeAdded(/*emit_causal=*/true);
}

void SlidingWindowSmoother::NodeAdded(bool emit_causal) {
  // The newest node's causal epoch, and the propagation from it.
  WNode& n = *nodes_.back();
  NodeCovariance P = NodeCovariance::Zero();
  if (window_.covariance) {
    const auto t0 = std::chrono::steady_clock::now();
    try {
      P = NewestCovariance();
    } catch (const MarginalizationError& e) {
      LOG(WARNING) << "sliding window: " << GraphTimeString(n.node.t)
                   << ": marginal covariance not available: " << e.what();
    }
    stats_.covariance_seconds.push_back(Seconds(t0));
  }
  for (int k = 0; k < factors::kFull; ++k) {
    n.node.std[static_cast<std::size_t>(k)] = std::sqrt(std::max(0.0, P(k, k)));
  }
  if (node_sink_) node_sink_(n.node, P);
  causal_nav_ = n.node.Nav();
  causal_errors_ = n.node.Errors();
  causal_std_ = n.node.std;
  causal_mech_ = std::make_unique<Mechanization>(run_.mechanization);
  SeedMechanization(n, causal_mech_.get());
  have_causal_ = true;
  if (emit_causal && causal_sink_ && history_.size > 0) {
    const ImuSample corrected = causal_errors_.Correct(history_.prev);
    ekf::OutputEpoch e;
    e.nav = causal_nav_;
    e.errors = causal_errors_;
    e.std = causal_std_;
    e.vehicle = ekf::VehiclePoint(causal_nav_, causal_errors_, corrected, run_, ekf_options_.mode);
    causal_sink_(e);
  }
}

void SlidingWindowSmoother::SeedMechanization(const WNode& n, Mechanization* mech) const {
  // The coning memory from the node's sample and the one before (a scratch
  // propagation, discarded), as the batch smoother's Epochs().
  const ImuErrors errors = n.node.Errors();
  NavState scratch = n.node.Nav();
  const auto push = [&](const ImuSample& s) {
    scratch.t = s.t - s.dt;
    mech->Propagate(errors.Correct(s), &scratch);
  };
  if (n.seed.size >= 2) push(n.seed.prev2);
  if (n.seed.size >= 1) push(n.seed.prev);
}

std::unique_ptr<SlidingWindowSmoother::WNode> SlidingWindowSmoother::NewNode(
    const ekf::WheelInsFilter& f) {
  auto owned = std::make_unique<WNode>();
  const ekf::ErrorStateEkf& e = f.ekf();
  owned->node.Set(e.nav(), e.errors());
  owned->front_C_n_b = e.nav().C_n_b();
  owned->seed = history_;
  owned->records = std::move(pending_);
  pending_.clear();
  AddNodeBlocks(owned.get());
  return owned;
}

void SlidingWindowSmoother::StartWindow(const ekf::WheelInsFilter& f) {
  auto owned = NewNode(f);
  WNode* n = owned.get();
  const ekf::ErrorStateEkf& e = f.ekf();
  Eigen::Matrix<double, factors::kFull, factors::kFull> P0 =
      0.5 * (e.P() + e.P().transpose()).topLeftCorner<factors::kFull, factors::kFull>();
  for (int k = 0; k < layout_.dim; ++k) P0(k, k) = std::max(P0(k, k), kPriorVarianceFloor);
  NodePrior::SqrtInfo S;
  if (!NodePrior::SqrtInformationFromCovariance(P0, layout_.dim, &S)) {
    throw InputError(run_.config_path, GraphTimeString(n->node.t),
                     "sliding window: the EKF's covariance is not positive definite (window "
                     "prior)");
  }
  Node& x = n->node;
  ceres::CostFunction* prior = NodePrior::Create(e.nav(), e.errors(), S);
  problem_->AddResidualBlock(prior, nullptr, x.p_n, x.q_n_b, x.v_n, x.bg, x.ba, x.sg, x.sa);
  labels_[prior] = "window prior (EKF state and covariance) at " + GraphTimeString(x.t);
  n->costs.push_back(prior);
  prior_cost_ = nullptr;
  prior_x0_.clear();
  AddMeasurements(n);
  nodes_.push_back(std::move(owned));
  ++stats_.nodes;
  preint_.reset();
  interval_samples_.clear();
  interval_after_gap_.clear();
  since_solve_ = 0;
}

void SlidingWindowSmoother::AddMeasurements(WNode* n) {
  Node& x = n->node;
  for (const ekf::UpdateRecord& r : n->records) {
    if (!r.accepted && !options_.use_rejected_updates) continue;
    ceres::CostFunction* cost = NewMeasurementCost(r, run_);
    problem_->AddResidualBlock(cost, NewMeasurementLoss(options_), x.p_n, x.q_n_b, x.v_n, x.bg, x.sg);
    labels_[cost] = UpdateModelName(r.model) + " factor at " + GraphTimeString(x.t);
    n->costs.push_back(cost);
  }
}

void SlidingWindowSmoother::AddNode(const ekf::WheelInsFilter& f) {
  WNode& a = *nodes_.back();
  if (!preint_ || preint_->num_samples() == 0) {
    throw InputError(run_.config_path, GraphTimeString(a.node.t),
                     "sliding window: degenerate interval (no IMU sample before the next node)");
  }
  a.samples = std::move(interval_samples_);
  a.after_gap = std::move(interval_after_gap_);
  a.closed = true;
  interval_samples_.clear();
  interval_after_gap_.clear();

  if (interval_gap_ > 0.0) ++stats_.gaps;
  if (interval_gap_ > options_.max_bridged_gap) {
    Split(f);
    return;
  }
  auto owned = NewNode(f);
  WNode* b = owned.get();
  Node& x = a.node;
  Node& y = b->node;
  IntervalGap gap;
  gap.seconds = interval_gap_;
  if (gap.seconds > 0.0) {
    if (a.seed.size > 0) gap.gyro_a_b = x.Errors().Correct(a.seed.prev).gyro;
    if (b->seed.size > 0) gap.gyro_b_b = y.Errors().Correct(b->seed.prev).gyro;
    gap.heading_change = GapHeadingChange(a.front_C_n_b, b->front_C_n_b,
                                          GapDirection(run_, ekf_options_.mode));
  }
  AddIntervalFactors(problem_.get(), &x, &y, preint_, gap, run_, ekf_options_.mode, layout_,
                     [&](const ceres::CostFunction* c, FactorKind, const std::string& name) {
                       labels_[c] = name;
                       a.costs.push_back(c);
                     });
  AddMeasurements(b);
  nodes_.push_back(std::move(owned));
  ++stats_.nodes;
  stats_.max_window_nodes = std::max(stats_.max_window_nodes, nodes_.size());
  preint_.reset();
  interval_gap_ = 0.0;

  if (++since_solve_ < window_.solve_every) return;
  since_solve_ = 0;
  std::string failure;
  // Warm started: every node is re-solved at each solve while it is in the
  // window, so a few iterations per solve reach the converged window
  // (WindowOptions::iterations).
  if (!Solve(window_.iterations, &failure)) {
    Restart(f, failure);
    return;
  }
  try {
    LeaveOldNodes();
  } catch (const MarginalizationError& err) {
    Restart(f, GraphTimeString(y.t) + ": " + err.what());
  }
}

bool SlidingWindowSmoother::Solve(int max_iterations, std::string* failure) {
  // Values before the solve: a failed solve is undone.
  std::vector<Node> backup;
  backup.reserve(nodes_.size());
  for (const auto& n : nodes_) backup.push_back(n->node);
  ceres::Solver::Options so = SolverOptions(options_);
  so.max_num_iterations = max_iterations;
  // Warm started from the previous solve (and the EKF for the newest node):
  // start Levenberg-Marquardt with almost no damping, i.e. Gauss-Newton
  // steps (LM still shrinks the region after a step that does not reduce
  // the cost). Ceres' default radius (1e4) damps the first steps of every
  // solve; with 2 iterations per solve that left car-track3's first 1200 s
  // at a heading RMS of 0.314 deg instead of the converged 0.259 deg.
  so.initial_trust_region_radius = kWarmStartTrustRegionRadius;
  if (solve_hook_) solve_hook_(SolvePhase::kBefore, &nodes_.back()->node);
  ceres::Solver::Summary summary;
  ceres::Solve(so, problem_.get(), &summary);
  if (solve_hook_) solve_hook_(SolvePhase::kAfter, &nodes_.back()->node);
  ++stats_.solves;
  stats_.iterations += summary.iterations.empty() ? 0 : summary.iterations.size() - 1;
  stats_.solve_seconds.push_back(summary.total_time_in_seconds);
  stats_.solve_preprocess_seconds += summary.preprocessor_time_in_seconds;
  stats_.solve_evaluation_seconds +=
      summary.residual_evaluation_time_in_seconds + summary.jacobian_evaluation_time_in_seconds;
  stats_.solve_linear_seconds += summary.linear_solver_time_in_seconds;
  if (summary.termination_type == ceres::NO_CONVERGENCE) ++stats_.no_convergence;
  const double t = nodes_.back()->node.t;
  std::string cause;
  if (summary.termination_type == ceres::FAILURE || !summary.IsSolutionUsable()) {
    cause = "the window solve failed (" +
            std::string(ceres::TerminationTypeToString(summary.termination_type)) +
            "): " + DescribeSolverMessage(summary.message);
  } else if (!std::isfinite(summary.final_cost)) {
    cause = "the window cost is not finite after the solve";
  }
  for (const auto& n : nodes_) {
    if (const char* block = NonFiniteBlock(Blocks(n.get()))) {
      // After a failed solve too: names the node (and its state) that holds the NaN.
      cause += (cause.empty() ? "" : "; ") + std::string("the node at ") +
               GraphTimeString(n->node.t) + " is not finite after the solve (" + block + ")";
      break;
    }
  }
  if (cause.empty()) return true;
  const std::string bad = FindBadFactor();
  for (std::size_t i = 0; i < nodes_.size(); ++i) nodes_[i]->node = backup[i];
  *failure = GraphTimeString(t) + ": " + cause + (bad.empty() ? "" : "; " + bad);
  return false;
}

std::string SlidingWindowSmoother::DescribeSolverMessage(const std::string& message) const {
  std::string text = message.substr(0, message.find('\n'));
  if (!text.empty() && text.back() == '.') text.pop_back();  // the caller goes on with "; "
  // "ParameterBlock: 0x55d0cbe67c30 with size 3 has at least one invalid value."
  const std::string key = "ParameterBlock: ";
  const std::size_t at = text.find(key);
  if (at == std::string::npos) return text;
  const std::size_t begin = at + key.size();
  std::size_t end = text.find(' ', begin);
  if (end == std::string::npos) end = text.size();
  std::string block = "a node state";
  try {
    const auto address = static_cast<std::uintptr_t>(std::stoull(text.substr(begin, end - begin), nullptr, 16));
    for (const auto& n : nodes_) {
      const std::vector<double*> blocks = Blocks(n.get());
      for (std::size_t i = 0; i < blocks.size(); ++i) {
        if (reinterpret_cast<std::uintptr_t>(blocks[i]) == address)
          block = std::string(kNodeBlocks[i].name) + " of the node at " + GraphTimeString(n->node.t);
      }
    }
  } catch (const std::exception&) {
    // Not an address: the generic name.
  }
  const std::string size_part = " with size ";
  std::size_t after = end;
  if (text.compare(end, size_part.size(), size_part) == 0) after = text.find(' ', end + size_part.size());
  if (after == std::string::npos) after = text.size();
  return text.substr(0, at) + block + text.substr(after);
}

std::string SlidingWindowSmoother::FindBadFactor() const {
  std::vector<ceres::ResidualBlockId> ids;
  problem_->GetResidualBlocks(&ids);
  std::vector<double> r;
  for (ceres::ResidualBlockId id : ids) {
    const ceres::CostFunction* c = problem_->GetCostFunctionForResidualBlock(id);
    r.assign(static_cast<std::size_t>(c->num_residuals()), 0.0);
    double cost = 0.0;
    const auto it = labels_.find(c);
    const std::string name = it == labels_.end() ? "a factor" : it->second;
    if (!problem_->EvaluateResidualBlock(id, false, &cost, r.data(), nullptr)) {
      return name + " cannot be evaluated";
    }
    if (!std::isfinite(cost)) return name + " has a non-finite (NaN/Inf) residual";
  }
  return "";
}

void SlidingWindowSmoother::Restart(const ekf::WheelInsFilter& f, const std::string& failure) {
  LOG(WARNING) << "sliding window: " << failure
               << "; the window restarts from the EKF front end's state and covariance";
  stats_.failures.push_back(failure);
  ++stats_.restarts;
  AddEvent(f.ekf().nav().t, RunEventKind::kRestart, failure);
  // Every node leaves (as it is: restored to its last good values); the
  // newest one's measurements start the new window.
  std::vector<ekf::UpdateRecord> records = std::move(nodes_.back()->records);
  EndWindow(/*emit_newest=*/false);
  pending_ = std::move(records);
  --stats_.nodes;  // the newest node is made again by StartWindow (counted once)
  StartWindow(f);
}

void SlidingWindowSmoother::Split(const ekf::WheelInsFilter& f) {
  std::ostringstream detail;
  detail << "IMU gap of " << std::fixed << std::setprecision(3) << interval_gap_
         << " s, longer than smoother.max_bridged_gap = " << options_.max_bridged_gap
         << " s: the window is split, the navigation after it starts from the EKF front end's "
            "state and covariance";
  LOG(WARNING) << "sliding window: " << GraphTimeString(f.ekf().nav().t) << ": " << detail.str();
  AddEvent(f.ekf().nav().t, RunEventKind::kSplit, detail.str());
  ++stats_.splits;
  if (since_solve_ > 0) {
    std::string failure;
    if (!Solve(window_.iterations, &failure)) stats_.failures.push_back(failure);
  }
  EndWindow(/*emit_newest=*/true);  // every node before the gap leaves as it is
  StartWindow(f);
}

void SlidingWindowSmoother::EndWindow(bool emit_newest) {
  while (!nodes_.empty()) {
    WNode& n = *nodes_.front();
    if (emit_newest || nodes_.size() > 1) EmitSmoothed(n);
    for (double* b : Blocks(&n)) {
      if (problem_->HasParameterBlock(b)) problem_->RemoveParameterBlock(b);
    }
    for (const ceres::CostFunction* c : n.costs) labels_.erase(c);
    nodes_.pop_front();
  }
  if (prior_cost_ != nullptr) labels_.erase(prior_cost_);
  prior_cost_ = nullptr;
  preint_.reset();
  interval_gap_ = 0.0;
}

void SlidingWindowSmoother::LeaveOldNodes() {
  const double t_new = nodes_.back()->node.t;
  while (nodes_.size() > 1 &&
         nodes_.front()->node.t < t_new - window_.window - kWindowTimeTolerance) {
    Leave(window_.marginalization);
  }
}

void SlidingWindowSmoother::Leave(bool marginalize) {
  WNode& old = *nodes_.front();
  EmitSmoothed(old);
  const auto t0 = std::chrono::steady_clock::now();
  std::vector<double*> blocks = Blocks(&old);
  if (marginalize) {
    Marginalizer mz;
    mz.AddFromProblem(*problem_, blocks, [this](const ceres::CostFunction* c) {
      const auto it = labels_.find(c);
      return it == labels_.end() ? std::string("a factor") : it->second;
    });
    if (window_.first_estimates) {
      for (const auto& fe : prior_x0_) mz.SetFirstEstimate(fe.first, fe.second);
    }
    MarginalizationOptions mo;
    mo.first_estimates = window_.first_estimates;
    const MarginalPrior mp = mz.Compute(mo);
    for (double* b : blocks) problem_->RemoveParameterBlock(b);
    if (prior_cost_ != nullptr) labels_.erase(prior_cost_);
    prior_cost_ = nullptr;
    prior_x0_.clear();
    if (!mp.empty()) {
      auto* cost = new MarginalPriorCost(mp);
      problem_->AddResidualBlock(cost, nullptr, mp.ParameterBlocks());
      labels_[cost] = "marginalization prior (from the node at " + GraphTimeString(old.node.t) + ")";
      prior_cost_ = cost;
      for (const MarginalPrior::Block& b : mp.blocks) prior_x0_[b.values] = b.x0;
    }
    ++stats_.marginalizations;
    stats_.marginalization_seconds.push_back(Seconds(t0));
  } else {
    for (double* b : blocks) problem_->RemoveParameterBlock(b);
    ++stats_.dropped_nodes;
    // Gauge of the window: the new oldest node is held at its estimate.
    WNode& next = *nodes_[1];
    for (double* b : Blocks(&next)) problem_->SetParameterBlockConstant(b);
    next.held_constant = true;
  }
  for (const ceres::CostFunction* c : old.costs) labels_.erase(c);
  nodes_.pop_front();
}

NodeCovariance SlidingWindowSmoother::NewestCovariance() {
  if (!window_.covariance_by_elimination) {
    NodeCovariance P;
    if (NewestCovarianceByCholesky(&P)) return P;
  }
  return NewestCovarianceByElimination();
}

// The newest node's marginal covariance from one evaluation of the window's
// Jacobian J at the current estimate (on the tangent spaces, robust losses
// corrected as Ceres does), H = J^T J with the nodes in window order and
// the newest last, Jacobi-scaled (D H D, D = diag(H)^-1/2), and a sparse
// Cholesky factor L L^T of it in that natural order: the covariance of the
// last block is (L_bb L_bb^T)^-1 (L is block lower triangular). The window's
// H is block tridiagonal (every factor links a node to the next one; the
// marginalization prior is on the oldest node), so the natural order makes
// no fill-in. Returns false (the caller then eliminates along the chain,
// with pseudo-inverses) when the Cholesky factorisation fails.
bool SlidingWindowSmoother::NewestCovarianceByCholesky(NodeCovariance* P_out) {
  std::vector<double*> blocks;
  std::vector<int> tangent;
  for (const auto& n : nodes_) {
    for (double* b : Blocks(n.get())) {
      if (!problem_->HasParameterBlock(b) || problem_->IsParameterBlockConstant(b)) continue;
      blocks.push_back(b);
      tangent.push_back(problem_->ParameterBlockTangentSize(b));
    }
  }
  ceres::Problem::EvaluateOptions eo;
  eo.parameter_blocks = blocks;
  eo.apply_loss_function = true;
  eo.num_threads = options_.threads;
  ceres::CRSMatrix crs;
  double cost = 0.0;
  if (!problem_->Evaluate(eo, &cost, nullptr, nullptr, &crs) || !std::isfinite(cost)) return false;
  using Sparse = Eigen::SparseMatrix<double>;
  const Eigen::Map<const Eigen::SparseMatrix<double, Eigen::RowMajor>> J(
      crs.num_rows, crs.num_cols, static_cast<Eigen::Index>(crs.values.size()), crs.rows.data(),
      crs.cols.data(), crs.values.data());
  const Sparse J_col = J;
  Sparse H = J_col.transpose() * J_col;
  const Eigen::Index n = H.rows();
  Eigen::VectorXd d(n);
  for (Eigen::Index k = 0; k < n; ++k) {
    const double h = H.coeff(k, k);
    if (!(h > 0.0) || !std::isfinite(h)) return false;
    d(k) = 1.0 / std::sqrt(h);
  }
  H = d.asDiagonal() * H * d.asDiagonal();
  Eigen::SimplicialLLT<Sparse, Eigen::Lower, Eigen::NaturalOrdering<int>> llt(H);
  if (llt.info() != Eigen::Success) return false;
  // The newest node's blocks: the last columns.
  const Node& x = nodes_.back()->node;
  const std::vector<double*> newest = Blocks(nodes_.back().get());
  int m = 0;
  std::vector<std::pair<const double*, int>> offsets;  // block, its column in the last m
  for (std::size_t k = 0; k < blocks.size(); ++k) {
    if (std::find(newest.begin(), newest.end(), blocks[k]) == newest.end()) continue;
    offsets.push_back({blocks[k], m});
    m += tangent[k];
  }
  const Eigen::MatrixXd L_bb = Eigen::MatrixXd(llt.matrixL()).bottomRightCorner(m, m);
  const Eigen::MatrixXd L_inv =
      L_bb.triangularView<Eigen::Lower>().solve(Eigen::MatrixXd::Identity(m, m));
  const Eigen::VectorXd d_b = d.tail(m);
  const Eigen::MatrixXd T = d_b.asDiagonal() * (L_inv.transpose() * L_inv) * d_b.asDiagonal();
  *P_out = NodeCovariance::Zero();
  const auto place = [&](const double* b, int* index, double* unit) {
    const std::pair<const double*, std::pair<int, double>> entries[] = {
        {x.p_n, {factors::kPos, 1.0}}, {x.v_n, {factors::kVel, 1.0}},
        {x.q_n_b, {factors::kAtt, kPhiPerQuatTangent}}, {x.bg, {factors::kBg, 1.0}},
        {x.ba, {factors::kBa, 1.0}}, {x.sg, {factors::kSg, 1.0}}, {x.sa, {factors::kSa, 1.0}}};
    for (const auto& e : entries) {
      if (e.first == b) {
        *index = e.second.first;
        *unit = e.second.second;
        return;
      }
    }
  };
  for (const auto& a : offsets) {
    int ia = 0, ib = 0;
    double ua = 1.0, ub = 1.0;
    place(a.first, &ia, &ua);
    for (const auto& b : offsets) {
      place(b.first, &ib, &ub);
      P_out->block<kBlock, kBlock>(ia, ib) = ua * ub * T.block<kBlock, kBlock>(a.second, b.second);
    }
  }
  return P_out->allFinite();
}

NodeCovariance SlidingWindowSmoother::NewestCovarianceByElimination() {
  const std::size_t N = nodes_.size();
  std::unordered_map<const double*, std::size_t> owner;
  for (std::size_t i = 0; i < N; ++i) {
    for (double* b : Blocks(nodes_[i].get())) owner[b] = i;
  }
  const auto label = [this](const ceres::CostFunction* c) {
    const auto it = labels_.find(c);
    return it == labels_.end() ? std::string("a factor") : it->second;
  };
  // Forward elimination along the chain: node i's factors that touch no
  // older node, with the running prior, are marginalised onto node i + 1.
  std::unique_ptr<MarginalPriorCost> running;
  MarginalPrior last;
  for (std::size_t i = 0; i < N; ++i) {
    Marginalizer mz;
    if (running) {
      mz.AddResidualBlock(running.get(), nullptr, running->prior().ParameterBlocks(),
                          "running marginal");
      for (const MarginalPrior::Block& b : running->prior().blocks) {
        if (b.geometry == BlockGeometry::kEigenQuaternion) {
          mz.SetManifold(b.values, quaternion_manifold_.get());
        }
      }
    }
    std::unordered_set<ceres::ResidualBlockId> seen;
    std::vector<double*> blocks = Blocks(nodes_[i].get());
    for (double* b : blocks) {
      if (problem_->IsParameterBlockConstant(b)) mz.SetConstant(b);
      std::vector<ceres::ResidualBlockId> ids;
      problem_->GetResidualBlocksForParameterBlock(b, &ids);
      for (ceres::ResidualBlockId id : ids) {
        if (!seen.insert(id).second) continue;
        std::vector<double*> pbs;
        problem_->GetParameterBlocksForResidualBlock(id, &pbs);
        bool older = false;
        for (double* p : pbs) {
          const auto it = owner.find(p);
          if (it != owner.end() && it->second < i) older = true;
        }
        if (older) continue;
        const ceres::CostFunction* cost = problem_->GetCostFunctionForResidualBlock(id);
        mz.AddResidualBlock(cost, problem_->GetLossFunctionForResidualBlock(id), pbs, label(cost));
        for (double* p : pbs) {
          mz.SetManifold(p, problem_->GetManifold(p));
          if (problem_->IsParameterBlockConstant(p)) mz.SetConstant(p);
        }
      }
    }
    if (i + 1 == N) {
      if (mz.num_residual_blocks() == 0) break;
      last = mz.Linearize();
      break;
    }
    for (double* b : blocks) mz.Marginalize(b);
    if (mz.num_residual_blocks() == 0) {
      running.reset();
      continue;
    }
    MarginalPrior mp = mz.Compute();
    if (mp.empty()) {
      running.reset();
    } else {
      running = std::make_unique<MarginalPriorCost>(std::move(mp));
    }
  }
  NodeCovariance P = NodeCovariance::Zero();
  if (last.empty()) return P;
  const Eigen::MatrixXd H = last.Information();
  const Eigen::MatrixXd T = H.completeOrthogonalDecomposition().pseudoInverse();
  Node& x = nodes_.back()->node;
  struct Entry {
    const double* block;
    int index;
    double unit;
  };
  const Entry entries[] = {{x.p_n, factors::kPos, 1.0},       {x.v_n, factors::kVel, 1.0},
                           {x.q_n_b, factors::kAtt, kPhiPerQuatTangent},
                           {x.bg, factors::kBg, 1.0},         {x.ba, factors::kBa, 1.0},
                           {x.sg, factors::kSg, 1.0},         {x.sa, factors::kSa, 1.0}};
  const auto find = [&](const double* b, int* index, double* unit) {
    for (const Entry& e : entries) {
      if (e.block == b) {
        *index = e.index;
        *unit = e.unit;
        return true;
      }
    }
    return false;
  };
  for (const MarginalPrior::Block& a : last.blocks) {
    int ia = 0;
    double ua = 1.0;
    if (!find(a.values, &ia, &ua)) continue;
    for (const MarginalPrior::Block& b : last.blocks) {
      int ib = 0;
      double ub = 1.0;
      if (!find(b.values, &ib, &ub)) continue;
      P.block<kBlock, kBlock>(ia, ib) =
          ua * ub * T.block(a.tangent_offset, b.tangent_offset, kBlock, kBlock);
    }
  }
  return P;
}

void SlidingWindowSmoother::EmitSmoothed(const WNode& n) {
  if (!smoothed_sink_) return;
  const ImuErrors errors = n.node.Errors();
  NavState nav = n.node.Nav();
  Mechanization mech(run_.mechanization);
  SeedMechanization(n, &mech);
  ekf::OutputEpoch e;
  e.errors = errors;
  e.std = n.node.std;
  if (n.seed.size >= 1) {
    e.nav = nav;
    e.vehicle = ekf::VehiclePoint(nav, errors, errors.Correct(n.seed.prev), run_, ekf_options_.mode);
    smoothed_sink_(e);
  }
  const std::size_t end = n.closed && !n.samples.empty() ? n.samples.size() - 1 : n.samples.size();
  for (std::size_t k = 0; k < end; ++k) {
    if (n.after_gap[k]) mech.Reset();
    const ImuSample corrected = errors.Correct(n.samples[k]);
    mech.Propagate(corrected, &nav);
    e.nav = nav;
    e.vehicle = ekf::VehiclePoint(nav, errors, corrected, run_, ekf_options_.mode);
    smoothed_sink_(e);
  }
}

void SlidingWindowSmoother::Finish() {
  filter_->Finish();
  while (!buffer_.empty()) {  // samples after the front end's last epoch
    const auto [raw, after_gap] = buffer_.front();
    buffer_.pop_front();
    Consume(raw, after_gap);
    EmitCausal(raw, after_gap);
  }
  if (nodes_.empty()) return;
  WNode& last = *nodes_.back();
  last.samples = std::move(interval_samples_);
  last.after_gap = std::move(interval_after_gap_);
  last.closed = false;
  if (since_solve_ > 0) {
    std::string failure;
    // The last solve: to convergence (smoother.max_iterations).
    if (!Solve(options_.max_iterations, &failure)) {
      LOG(WARNING) << "sliding window: final solve: " << failure
                   << "; the nodes leave at their last good values";
      stats_.failures.push_back(failure);
    }
    since_solve_ = 0;
  }
  while (!nodes_.empty()) {
    EmitSmoothed(*nodes_.front());
    nodes_.pop_front();
  }
}

namespace {

std::string Timing(const std::vector<double>& v) {
  const TimingSummary t = SummarizeTimings(v);
  std::ostringstream os;
  os.precision(3);
  os << std::fixed << "mean " << t.mean * 1e3 << " ms, p99 " << t.p99 * 1e3 << " ms, max "
     << t.max * 1e3 << " ms (" << v.size() << ")";
  return os.str();
}

std::string WindowSummary(const SlidingWindowSmoother& s, const SmootherOptions& o,
                          const WindowOptions& w, std::size_t epochs, std::size_t smoothed) {
  std::ostringstream os;
  const auto line = [&os](const char* key, const std::string& value) {
    os << "  " << key << ": " << value << "\n";
  };
  const RunConfig& run = s.run();
  const WindowStats& st = s.stats();
  const ekf::FilterStats& fs = s.ekf_stats();
  os << "wheelins_run summary\n";
  line("config", run.config_path + (run.original_layout ? " (original Wheel-INS layout)" : ""));
  line("estimator", "sliding-window smoother, mode " + ekf::ModeName(s.mode()) +
                        ", front end and initial guesses: the EKF's run");
  line("imu samples", std::to_string(fs.imu_samples));
  line("time span [s]", std::to_string(fs.first_time) + " .. " + std::to_string(fs.last_time));
  std::ostringstream win;
  win << w.window << " s, solved every " << w.solve_every << " node(s), marginalization "
      << (w.marginalization ? "on" : "off (oldest kept node held constant)")
      << (w.first_estimates ? ", first-estimate Jacobians" : "") << ", at most "
      << st.max_window_nodes << " nodes";
  line("window", win.str());
  line("nodes", std::to_string(st.nodes) + " (" + std::to_string(st.gaps) +
                    " IMU intervals with a gap: " + std::to_string(st.gaps - st.splits) +
                    " bridged by gap factors, " + std::to_string(st.splits) + " split)");
  line("robust loss", RobustLossName(o.loss));
  line("solves", std::to_string(st.solves) + ", " + std::to_string(st.iterations) +
                     " iterations, " + std::to_string(st.no_convergence) +
                     " ended at the iteration limit (smoother.window_iterations; used)");
  line("covariance", w.covariance ? std::string("the newest node's marginal std in the window")
                                  : std::string("not computed (zeros in std.txt)"));
  line("marginalizations", std::to_string(st.marginalizations) + ", " +
                               std::to_string(st.dropped_nodes) + " nodes dropped");
  line("failures", std::to_string(st.failures.size()) + " (" + std::to_string(st.restarts) +
                       " window restarts)");
  for (const std::string& f : st.failures) line("failure", f);
  line("epochs written", std::to_string(epochs) + " causal (traj.txt ...), " +
                             std::to_string(smoothed) + " smoothed (traj_smoothed.txt)");
  return os.str();
}

// The wall-clock figures (timing.txt; out of the summary, which is then the
// same in every run of the same data and config).
std::string WindowTiming(const SlidingWindowSmoother& s, const WindowOptions& w, double seconds) {
  std::ostringstream os;
  const auto line = [&os](const char* key, const std::string& value) {
    os << "  " << key << ": " << value << "\n";
  };
  const WindowStats& st = s.stats();
  os << "wheelins_run timing (wall clock, differs from run to run)\n";
  line("solve time", Timing(st.solve_seconds));
  std::ostringstream split;
  split.precision(3);
  split << std::fixed << "set-up " << st.solve_preprocess_seconds << " s, evaluation "
        << st.solve_evaluation_seconds << " s, linear solver " << st.solve_linear_seconds
        << " s (sums over the solves)";
  line("solve time split", split.str());
  line("marginalization time", Timing(st.marginalization_seconds));
  if (w.covariance) line("covariance time", Timing(st.covariance_seconds));
  line("run time", std::to_string(seconds) + " s (EKF front end, window and I/O)");
  return os.str();
}

}  // namespace

WindowRunResult RunWindow(const ConfigReader& root, const RunConfig& run,
                          const std::string& out_dir, ProgressReporter* progress,
                          const VehicleSink& causal_vehicle, const VehicleSink& smoothed_vehicle) {
  const auto t_start = std::chrono::steady_clock::now();
  const ekf::EkfOptions ekf_options = ekf::ReadEkfOptions(root.Child("ekf"));
  const SmootherOptions options = ReadSmootherOptions(root.Child("smoother"));
  const WindowOptions window = ReadWindowOptions(root.Child("smoother"));
  root.CheckNoUnknownKeys();
  // The IMU is streamed (wheelins/core/imu_stream.h) and the outputs are
  // written as they come: with the window's bounded state, memory does not
  // grow with the recording.
  ImuStream imu(run.imu);
  SlidingWindowSmoother smoother(run, ekf_options, options, window);
  if (smoother.mode() == ekf::Mode::kOdoIns) {
    if (run.odometer_path.empty()) {
      throw InputError(run.config_path, "key odometer.path", "ODO/INS mode needs an odometer file");
    }
    smoother.SetOdometer(ReadOdometer(run.odometer_path));
  }
  WindowRunResult result;
  ekf::RunOutputs outputs(out_dir);
  TrajectoryWriter smoothed(out_dir + "/traj_smoothed.txt", TrajectoryFormat::kWheelInsTraj);
  TrajectoryWriter smoothed_vehicle_file(out_dir + "/vehicle_smoothed.txt",
                                         TrajectoryFormat::kWheelInsTraj);
  smoother.SetCausalSink([&](const ekf::OutputEpoch& e) {
    outputs.Write(e);
    if (causal_vehicle) causal_vehicle(e.vehicle);
  });
  smoother.SetSmoothedSink([&](const ekf::OutputEpoch& e) {
    ekf::CheckPlausibleEpoch(e);
    smoothed.Write(e.nav);
    smoothed_vehicle_file.Write(e.vehicle);
    if (smoothed_vehicle) smoothed_vehicle(e.vehicle);
  });
  ImuSample sample;
  bool after_gap = false;
  while (imu.Next(&sample, &after_gap)) {
    smoother.AddImu(sample, after_gap);
    if (progress != nullptr) progress->Update(static_cast<double>(imu.samples() + imu.dropped()));
  }
  if (progress != nullptr) progress->Finish();
  smoother.Finish();
  outputs.Close();
  smoothed.Close();
  smoothed_vehicle_file.Close();
  const double seconds = Seconds(t_start);
  result.summary = WindowSummary(smoother, options, window, outputs.epochs(), smoothed.rows());
  result.timing = WindowTiming(smoother, window, seconds);
  result.label = "smoother " + ekf::ModeName(smoother.mode());
  result.mode = smoother.mode();
  result.events = smoother.events();
  return result;
}

}  // namespace smoother
}  // namespace wheelins
