// The several-IMU sliding window; the design is in vehicle_window.h.
#include "wheelins/smoother/vehicle_window.h"

#include <ceres/ceres.h>
#include <glog/logging.h>

#include <algorithm>
#include <cmath>
#include <deque>
#include <limits>

#include "wheelins/smoother/graph_factors.h"
#include "window_node.h"

namespace wheelins {
namespace smoother {
namespace {

constexpr double kTimeTolerance = 1e-9;  // [s]
// The joint solve's sparse Cholesky: Eigen's. Measured on robot2w-track1
// (two chains, 535 parameters, a busy 2-core machine): SuiteSparse's
// CHOLMOD (the single window's default) 14.7 ms per linear solve, Eigen's
// 3.7 ms; on one chain both take the same (1.6-1.7 s in all).
constexpr ceres::SparseLinearAlgebraLibraryType kJointLibrary = ceres::EIGEN_SPARSE;

}  // namespace

// An axle's tie model, its track width block and the nodes of its first
// chain not tied yet (with their times: a node that has left is no longer
// in its window).
struct VehicleWindow::Axle {
  AxleTie tie;
  double track = 0.0;
  std::size_t count = 0;  // its TieCount
  std::deque<std::pair<SlidingWindowSmoother::WNode*, double>> pending;
  double last_pending = -std::numeric_limits<double>::infinity();  // the newest one's time
};

VehicleWindow::VehicleWindow(std::vector<VehicleChainSpec> chains, const SmootherOptions& options,
                             const WindowOptions& window, const RigidTieOptions& ties)
    : specs_(std::move(chains)), options_(options), window_(window), tie_options_(ties) {
  CheckVehicleChains(specs_, options_, tie_options_);
  ceres::Problem::Options po;
  po.manifold_ownership = ceres::DO_NOT_TAKE_OWNERSHIP;
  po.enable_fast_removal = false;  // deterministic residual order (sliding_window.cc)
  problem_ = std::make_unique<ceres::Problem>(po);
  for (std::size_t i = 0; i < specs_.size(); ++i) {
    auto w = std::make_unique<SlidingWindowSmoother>(specs_[i].run, specs_[i].navigator, options_,
                                                     window_);
    for (const auto& source : specs_[i].sources) w->AddSource(source);
    w->ShareProblem(problem_.get(), [this] { SolveShared(/*final=*/false); });
    installation_.push_back(RadiusScaleBlocks(specs_, i, tie_options_));
    w->SetInstallationBlocks(installation_.back().get());
    windows_.push_back(std::move(w));
  }
  for (const auto& [a, b] : AxlePairs(specs_)) {
    auto axle = std::make_unique<Axle>();
    axle->tie = MakeAxleTie(specs_, a, b, tie_options_);
    AddTrackWidthBlock(problem_.get(), axle->tie, tie_options_, &axle->track);
    TieCount count;
    count.a = a;
    count.b = b;
    count.track_width = axle->tie.track_width;
    count.estimated_track = &axle->track;
    axle->count = tie_counts_.size();
    tie_counts_.push_back(count);
    axles_.push_back(std::move(axle));
  }
}

VehicleWindow::~VehicleWindow() = default;

double VehicleWindow::radius_scale(std::size_t i) const {
  return i < installation_.size() && installation_[i] ? installation_[i]->radius_scale[0] : 1.0;
}

void VehicleWindow::AddImu(std::size_t i, const ImuSample& raw, bool after_gap) {
  windows_.at(i)->AddImu(raw, after_gap);
}

void VehicleWindow::TiePending(bool all) {
  for (auto& axle : axles_) {
    SlidingWindowSmoother& wa = *windows_[axle->tie.a];
    SlidingWindowSmoother& wb = *windows_[axle->tie.b];
    TieCount& count = tie_counts_[axle->count];
    // The first chain's nodes since the last call (a restart may have
    // replaced its window) wait for their partner.
    const double t_last = axle->last_pending;
    for (const auto& n : wa.nodes_) {
      if (n->node.t > t_last + kTimeTolerance) {
        axle->pending.push_back({n.get(), n->node.t});
        axle->last_pending = n->node.t;
      }
    }
    while (!axle->pending.empty()) {
      const auto [x, t] = axle->pending.front();
      const double t_b_newest = wb.nodes_.empty() ? -std::numeric_limits<double>::infinity()
                                                  : wb.nodes_.back()->node.t;
      // B's later nodes are at its navigator's later epochs (once started:
      // before, its static start may still be replayed into the past).
      const bool known = all || t_b_newest >= t - kTimeTolerance ||
                         (wb.started_ && wb.filter_->nav().t > t + tie_options_.max_lag);
      if (!known) break;
      axle->pending.pop_front();
      const bool alive = std::any_of(wa.nodes_.begin(), wa.nodes_.end(), [&](const auto& n) {
        return n.get() == x && n->node.t == t;
      });
      if (!alive) {  // left (a short window, a restart) before its partner was known
        ++count.untied;
        continue;
      }
      const auto best = NearestWithin(wb.nodes_.begin(), wb.nodes_.end(), t, tie_options_.max_lag,
                                      [](const auto& n) { return n->node.t; });
      if (best == wb.nodes_.end()) {
        ++count.untied;
        continue;
      }
      Node* y = &(*best)->node;
      const ceres::CostFunction* cost = AddAxleTie(problem_.get(), axle->tie, &x->node, y,
                                                   &axle->track);
      wa.labels_[cost] = "rigid axle tie " + specs_[axle->tie.a].name + " at " +
                         GraphTimeString(t) + " - " + specs_[axle->tie.b].name + " at " +
                         GraphTimeString(y->t);
      x->costs.push_back(cost);
      ++count.ties;
      count.max_lag = std::max(count.max_lag, std::abs(y->t - t));
      tied_since_solve_ = true;
    }
  }
}

void VehicleWindow::EndEpoch() {
  const bool awaiting = std::any_of(windows_.begin(), windows_.end(),
                                    [](const auto& w) { return w->awaiting_solve_; });
  if (awaiting) SolveShared(/*final=*/false);
}

void VehicleWindow::SolveShared(bool final) {
  if (solving_) return;  // a window's callback from inside this solve's restarts
  solving_ = true;
  for (const auto& blocks : installation_) HoldInstallation(problem_.get(), blocks.get());
  TiePending(final);
  bool due = false;
  for (const auto& w : windows_) {
    if (w->nodes_.empty()) continue;
    if (final ? w->since_solve_ > 0 || tied_since_solve_
              : w->awaiting_solve_ && w->since_solve_ >= window_.solve_every) {
      due = true;
    }
  }
  if (due) {
    std::vector<std::vector<Node>> backup;
    for (const auto& w : windows_) backup.push_back(w->NodeValues());
    SlidingWindowSmoother* runner = nullptr;  // the first chain with nodes (its solve hook)
    for (const auto& w : windows_) {
      if (runner == nullptr && !w->nodes_.empty()) runner = w.get();
    }
    const ceres::Solver::Summary summary =
        runner->RunSolver(final ? options_.max_iterations : window_.iterations, kJointLibrary);
    VLOG(1) << "vehicle window solve: " << problem_->NumParameterBlocks() << " parameter blocks, "
            << problem_->NumResidualBlocks() << " residual blocks, " << problem_->NumParameters()
            << " parameters; linear solver " << summary.linear_solver_time_in_seconds * 1e3
            << " ms";
    std::string failure;
    for (const auto& w : windows_) {
      w->RecordSolve(summary);
      const std::string f = w->SolveFailure(summary);
      if (failure.empty() && !f.empty()) failure = f;
    }
    tied_since_solve_ = false;
    for (const auto& w : windows_) w->since_solve_ = 0;
    if (!failure.empty()) {
      for (std::size_t i = 0; i < windows_.size(); ++i) windows_[i]->RestoreNodes(backup[i]);
      for (const auto& w : windows_) {
        if (w->awaiting_solve_) {
          w->Restart(*w->filter_, failure);
        } else if (final) {
          LOG(WARNING) << "vehicle window: final solve: " << failure
                       << "; the nodes leave at their last good values";
          w->stats_.failures.push_back(failure);
        }
      }
    } else if (!final) {
      for (std::size_t i = 0; i < windows_.size(); ++i) {
        SlidingWindowSmoother& w = *windows_[i];
        if (!w.awaiting_solve_) continue;
        const std::size_t before = w.stats_.marginalizations;
        try {
          w.LeaveOldNodes();
          if (w.stats_.marginalizations > before) CountPrior(i);
        } catch (const MarginalizationError& err) {
          w.Restart(*w.filter_, GraphTimeString(w.nodes_.back()->node.t) + ": " + err.what());
        }
      }
    }
  }
  for (const auto& w : windows_) {
    if (!w->awaiting_solve_) continue;
    w->awaiting_solve_ = false;
    w->NodeAdded(w->awaiting_emit_causal_);
  }
  solving_ = false;
}

void VehicleWindow::CountPrior(std::size_t i) {
  // The chain's current prior was made by the marginalization just done
  // (it is alive: no other chain has marginalised since).
  const auto* prior = dynamic_cast<const MarginalPriorCost*>(windows_[i]->prior_cost_);
  if (prior == nullptr) return;
  ++prior_counts_.priors;
  VLOG(2) << "vehicle window: chain " << i << " prior over " << prior->prior().blocks.size()
          << " blocks, rank " << prior->prior().rank() << " of " << prior->prior().tangent_dim();
  bool cross = false, track = false;
  for (const MarginalPrior::Block& b : prior->prior().blocks) {
    for (const auto& axle : axles_) track = track || b.values == &axle->track;
    for (std::size_t j = 0; j < windows_.size(); ++j) {
      if (j == i) continue;
      for (const auto& n : windows_[j]->nodes_) cross = cross || NodeBlockIndex(n->node, b.values) >= 0;
    }
  }
  if (cross) ++prior_counts_.cross_chain;
  if (track) ++prior_counts_.track_width;
}

void VehicleWindow::Run(const std::vector<SampleSource>& next) {
  const std::size_t n = std::min(next.size(), windows_.size());
  std::vector<ImuSample> sample(n);
  std::vector<char> gap(n, 0), more(n, 0);
  const auto pull = [&](std::size_t i) {
    bool g = false;
    more[i] = next[i](&sample[i], &g);
    gap[i] = g;
  };
  for (std::size_t i = 0; i < n; ++i) pull(i);
  for (;;) {
    double t = std::numeric_limits<double>::infinity();
    for (std::size_t i = 0; i < n; ++i) {
      if (more[i]) t = std::min(t, sample[i].t);
    }
    if (!std::isfinite(t)) break;
    for (std::size_t i = 0; i < n; ++i) {
      while (more[i] && sample[i].t <= t + kTimeTolerance) {
        AddImu(i, sample[i], gap[i]);
        pull(i);
      }
    }
    EndEpoch();
  }
  Finish();
}

void VehicleWindow::Finish() {
  for (const auto& w : windows_) w->FinishData();
  SolveShared(/*final=*/true);
  for (const auto& w : windows_) w->EmitRemaining();
}

}  // namespace smoother
}  // namespace wheelins
