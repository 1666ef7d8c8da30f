// The sliding-window smoother; the design is in sliding_window.h.
#include "wheelins/smoother/sliding_window.h"

#include <ceres/ceres.h>
#include <glog/logging.h>

#include <Eigen/SparseCholesky>

#include <algorithm>
#include <chrono>
#include <cmath>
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
#include "window_node.h"

namespace wheelins {
namespace smoother {
namespace {

constexpr double kWindowTimeTolerance = 1e-9;  // [s]

double Seconds(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

}  // namespace

SlidingWindowSmoother::SlidingWindowSmoother(const RunConfig& run,
                                             const frontend::NavigatorFactory& navigator,
                                             const SmootherOptions& options,
                                             const WindowOptions& window)
    : run_(run), options_(options), window_(window), filter_(navigator(run)) {
  mode_ = filter_->mode();
  layout_ = filter_->layout();
  if (options_.decisions == Decisions::kOwn) {
    // The window's own front end, asked about its causal estimate
    // (smoother_options.h); the navigator's measurements are not used.
    own_front_ = std::make_unique<frontend::FrontEnd>(run_, filter_->front_end_options());
    causal_estimate_ = std::make_unique<CausalEstimate>(this);
  } else {
    filter_->SetMeasurementCallback(
        [this](const frontend::AppliedMeasurement& m) { pending_.push_back(m); });
  }
  filter_->SetEpochCallback([this](const frontend::Navigator& f) { OnEpoch(f); });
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
  own_problem_ = std::make_unique<ceres::Problem>(po);
  problem_ = own_problem_.get();
}

SlidingWindowSmoother::~SlidingWindowSmoother() = default;

void SlidingWindowSmoother::ShareProblem(ceres::Problem* problem,
                                         std::function<void()> solve_pending) {
  own_problem_.reset();
  problem_ = problem;
  solve_pending_ = std::move(solve_pending);
}

void SlidingWindowSmoother::SetOdometer(const OdoSeries& odo) {
  filter_->SetOdometer(odo);
  if (own_front_) own_front_->SetOdometer(odo);
}

void SlidingWindowSmoother::AddSource(std::shared_ptr<frontend::MeasurementSource> source) {
  if (own_front_) {
    own_front_->AddSource(std::move(source));
  } else {
    filter_->AddSource(std::move(source));
  }
}

// The window's causal estimate as the own front end's Estimate
// (frontend/front_end.h): the newest node propagated to the current sample.
class SlidingWindowSmoother::CausalEstimate final : public frontend::Estimate {
 public:
  explicit CausalEstimate(const SlidingWindowSmoother* w) : w_(w) {}
  const NavState& nav() const override { return w_->causal_nav_; }
  const ImuErrors& errors() const override { return w_->causal_errors_; }
  Vec3 VehicleVelocity() const override {
    return estimation::VehiclePoint(w_->causal_nav_, w_->causal_errors_, w_->causal_corrected_,
                                    w_->run_, w_->mode_)
        .v_n;
  }

 private:
  const SlidingWindowSmoother* w_;
};

const frontend::NavigationStats& SlidingWindowSmoother::navigation_stats() const {
  return filter_->navigation_stats();
}

std::string SlidingWindowSmoother::navigator_description() const {
  return filter_->description();
}

std::vector<double*> SlidingWindowSmoother::Blocks(WNode* n) const {
  const std::array<double*, kNodeBlockCount> blocks = NodeBlocks(&n->node);
  return {blocks.begin(), blocks.end()};
}


void SlidingWindowSmoother::AddNodeBlocks(WNode* n) {
  smoother::AddNodeBlocks(problem_, &n->node, layout_, quaternion_manifold_.get());
}

void SlidingWindowSmoother::AddImu(const ImuSample& raw_in, bool after_gap) {
  ImuSample raw = raw_in;
  raw.gyro += filter_->raw_gyro_offset();
  // A node at the last sample before a gap (docs/smoother.md, "Gaps"): the
  // front end's state is still that sample's epoch (unless it is
  // re-acquiring after an earlier gap: then the gap factor spans the
  // samples since the newest node too), and its samples are consumed.
  if (after_gap && started_ && buffer_.empty() && pending_.empty() && history_.size > 0 &&
      std::abs(filter_->nav().t - history_.prev.t) <= kWindowTimeTolerance &&
      nodes_.back()->node.t < history_.prev.t - kWindowTimeTolerance) {
    if (awaiting_solve_) solve_pending_();
    AddNode(*filter_);
    AfterAddNode(/*emit_causal=*/false);  // its sample's causal epoch is out already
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
                                                 after_gap ? ImuHistory() : coning_);
      interval_gap_ = 0.0;
    }
    preint_->Add(raw);
    if (after_gap) interval_gap_ += raw.dt;
    interval_samples_.push_back(raw);
    interval_after_gap_.push_back(after_gap);
  }
  if (after_gap) history_ = ImuHistory();
  history_.Push(raw);
  if (after_gap) {
    coning_ = ImuHistory();  // a sample after a gap is no coning predecessor
  } else {
    coning_.Push(raw);
  }
}

void SlidingWindowSmoother::EmitCausal(const ImuSample& raw, bool after_gap) {
  if (!have_causal_ || !causal_sink_) return;
  causal_sink_(PropagateCausal(raw, after_gap));
}

estimation::OutputEpoch SlidingWindowSmoother::PropagateCausal(const ImuSample& raw,
                                                               bool after_gap) {
  if (after_gap) causal_mech_->Reset();
  causal_corrected_ = causal_errors_.Correct(raw);
  causal_mech_->Propagate(causal_corrected_, &causal_nav_);
  return estimation::MakeOutputEpoch(causal_nav_, causal_errors_, causal_std_, causal_corrected_,
                                     run_, mode_);
}

void SlidingWindowSmoother::ConsumeOwn(double t, bool gap_epoch) {
  // Every buffered sample up to this epoch: consumed, propagated by the
  // causal estimate and seen by the own front end; its measurements are
  // used, none gated. The last sample's causal epoch waits when it becomes
  // a node (NodeAdded emits it from the solved node).
  while (!buffer_.empty() && buffer_.front().first.t <= t + kWindowTimeTolerance) {
    const auto [raw, after_gap] = buffer_.front();
    buffer_.pop_front();
    Consume(raw, after_gap);
    if (!have_causal_) continue;
    const Vec3 v_prev = causal_estimate_->VehicleVelocity();
    const estimation::OutputEpoch e = PropagateCausal(raw, after_gap);
    if (after_gap) {
      own_front_->ClearWindows();
      own_front_->MarkClock(raw.t);
    } else {
      for (auto& m : own_front_->Add(raw, v_prev, *causal_estimate_).measurements) {
        pending_.push_back({std::move(m), true});
      }
    }
    const bool node = std::abs(raw.t - t) <= kWindowTimeTolerance &&
                      (!pending_.empty() || gap_epoch);
    if (!node && causal_sink_) causal_sink_(e);
  }
}

void SlidingWindowSmoother::OnEpoch(const frontend::Navigator& f) {
  if (awaiting_solve_) solve_pending_();  // the shared solve of the previous node first
  const double t = f.nav().t;
  // A node at every update epoch and at the first sample after an IMU gap
  // (the front end's state after its re-acquisition; docs/smoother.md,
  // "Gaps").
  bool gap_epoch = false;
  for (const auto& [raw, after_gap] : buffer_) {
    if (raw.t > t + kWindowTimeTolerance) break;
    if (after_gap && std::abs(raw.t - t) <= kWindowTimeTolerance) gap_epoch = started_;
  }
  if (own_front_) ConsumeOwn(t, gap_epoch);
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
    if (own_front_) {  // its clock and rest statistics from the initialisation
      own_front_->Start(t);
      const estimation::AlignmentResult& a = f.navigation_stats().alignment;
      if (a.from_static) own_front_->SetRestStatistics(a.rest_gyro_rms, a.rest_accel_std);
    }
    NodeAdded(/*emit_causal=*/true);
  } else {
    AddNode(f);
    AfterAddNode(/*emit_causal=*/true);
  }
}

void SlidingWindowSmoother::AfterAddNode(bool emit_causal) {
  if (awaiting_solve_) {  // after the owner's solve (ShareProblem)
    awaiting_emit_causal_ = emit_causal;
    return;
  }
  NodeAdded(emit_causal);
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
  if (history_.size > 0) causal_corrected_ = causal_errors_.Correct(history_.prev);
  if (emit_causal && causal_sink_ && history_.size > 0) {
    const ImuSample corrected = causal_errors_.Correct(history_.prev);
    causal_sink_(estimation::MakeOutputEpoch(causal_nav_, causal_errors_, causal_std_, corrected,
                                             run_, mode_));
  }
}

void SlidingWindowSmoother::SeedMechanization(const WNode& n, Mechanization* mech) const {
  // The coning memory from the node's sample and the one before, as the
  // batch smoother's Epochs() (graph_factors.h).
  SeedConing(n.coning, n.node.Errors(), n.node.Nav(), mech);
}

std::unique_ptr<SlidingWindowSmoother::WNode> SlidingWindowSmoother::NewNode(
    const frontend::Navigator& f) {
  auto owned = std::make_unique<WNode>();
  // The initial guess: the navigator's state, or with own decisions the
  // window's causal estimate (the newest node propagated to this sample;
  // a new window starts from the navigator's, StartWindow).
  if (own_front_ && have_causal_ && !nodes_.empty()) {
    owned->node.Set(causal_nav_, causal_errors_);
  } else {
    owned->node.Set(f.nav(), f.errors());
  }
  owned->front_C_n_b = f.nav().C_n_b();
  owned->seed = history_;
  owned->coning = coning_;
  owned->records = std::move(pending_);
  pending_.clear();
  AddNodeBlocks(owned.get());
  return owned;
}

void SlidingWindowSmoother::StartWindow(const frontend::Navigator& f) {
  auto owned = NewNode(f);
  WNode* n = owned.get();
  Node& x = n->node;
  ceres::CostFunction* prior = NewNodePrior(
      f.nav(), f.errors(), f.Covariance(), layout_.dim, run_.config_path, GraphTimeString(x.t),
      "sliding window: the navigator's covariance is not positive definite "
      "(window prior)");
  problem_->AddResidualBlock(prior, nullptr, x.p_n, x.q_n_b, x.v_n, x.bg, x.ba, x.sg, x.sa);
  labels_[prior] = "window prior (the navigator's state and covariance) at " +
                   GraphTimeString(x.t);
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
  for (const frontend::AppliedMeasurement& r : n->records) {
    if (!r.accepted && !options_.use_rejected_updates) continue;
    const frontend::Measurement& m = *r.measurement;
    const ceres::CostFunction* cost =
        AddMeasurementFactor(problem_, &x, m, run_, options_, installation_, nullptr);
    labels_[cost] = m.kind().name + " factor at " + GraphTimeString(x.t);
    CountMeasurement(m.kind(), &stats_.measurements);
    n->costs.push_back(cost);
  }
}

void SlidingWindowSmoother::AddNode(const frontend::Navigator& f) {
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
                                          GapDirection(run_, mode_));
  }
  AddIntervalFactors(problem_, &x, &y, preint_, gap, run_, mode_, layout_,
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
  if (solve_pending_) {  // a shared problem: its owner solves (ShareProblem)
    ++since_solve_;
    awaiting_solve_ = true;
    return;
  }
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

void SlidingWindowSmoother::Restart(const frontend::Navigator& f, const std::string& failure) {
  LOG(WARNING) << "sliding window: " << failure
               << "; the window restarts from the state and covariance of the front end ("
               << f.description() << ")";
  stats_.failures.push_back(failure);
  ++stats_.restarts;
  AddEvent(f.nav().t, RunEventKind::kRestart, failure);
  // Every node leaves (as it is: restored to its last good values); the
  // newest one's measurements start the new window.
  std::vector<frontend::AppliedMeasurement> records = std::move(nodes_.back()->records);
  EndWindow(/*emit_newest=*/false);
  pending_ = std::move(records);
  --stats_.nodes;  // the newest node is made again by StartWindow (counted once)
  StartWindow(f);
}

void SlidingWindowSmoother::Split(const frontend::Navigator& f) {
  std::ostringstream detail;
  detail << "IMU gap of " << std::fixed << std::setprecision(3) << interval_gap_
         << " s, longer than smoother.max_bridged_gap = " << options_.max_bridged_gap
         << " s: the window is split, the navigation after it starts from the state and "
            "covariance of the front end (" << f.description() << ")";
  LOG(WARNING) << "sliding window: " << GraphTimeString(f.nav().t) << ": " << detail.str();
  AddEvent(f.nav().t, RunEventKind::kSplit, detail.str());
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

void SlidingWindowSmoother::EmitSmoothed(const WNode& n) {
  if (!smoothed_sink_) return;
  const ImuErrors errors = n.node.Errors();
  NavState nav = n.node.Nav();
  Mechanization mech(run_.mechanization);
  SeedMechanization(n, &mech);
  if (n.seed.size >= 1) {
    smoothed_sink_(estimation::MakeOutputEpoch(nav, errors, n.node.std,
                                               errors.Correct(n.seed.prev), run_, mode_));
  }
  const std::size_t end = n.closed && !n.samples.empty() ? n.samples.size() - 1 : n.samples.size();
  for (std::size_t k = 0; k < end; ++k) {
    if (n.after_gap[k]) mech.Reset();
    const ImuSample corrected = errors.Correct(n.samples[k]);
    mech.Propagate(corrected, &nav);
    smoothed_sink_(estimation::MakeOutputEpoch(nav, errors, n.node.std, corrected, run_, mode_));
  }
}

void SlidingWindowSmoother::Finish() {
  FinishData();
  if (nodes_.empty()) return;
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
  EmitRemaining();
}

void SlidingWindowSmoother::FinishData() {
  filter_->Finish();
  if (awaiting_solve_) solve_pending_();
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
}

void SlidingWindowSmoother::EmitRemaining() {
  while (!nodes_.empty()) {
    EmitSmoothed(*nodes_.front());
    nodes_.pop_front();
  }
}

}  // namespace smoother
}  // namespace wheelins
