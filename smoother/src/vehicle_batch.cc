// The several-IMU batch; the design is in vehicle_batch.h.
#include "wheelins/smoother/vehicle_batch.h"

#include <ceres/ceres.h>
#include <glog/logging.h>

#include <algorithm>
#include <cmath>
#include <exception>
#include <sstream>
#include <thread>

#include "wheelins/core/error.h"
#include "wheelins/estimation/vehicle_geometry.h"
#include "wheelins/factors/cost.h"
#include "wheelins/factors/rigid_axle.h"
#include "wheelins/smoother/solve_passes.h"

namespace wheelins {
namespace smoother {
namespace {

// The prior on a track width block: (w - w0) / sigma.
struct TrackWidthPrior {
  double w0, sigma;
  template <typename T>
  bool operator()(const T* w, T* r) const {
    r[0] = (w[0] - T(w0)) / T(sigma);
    return true;
  }
};

// A scalar held at or above a bound: Plus(x, delta) = max(lo, x + delta),
// Minus(y, x) = y - x, both Jacobians 1 (the step is that of the free
// scalar, clamped: what Ceres does with a parameter bound, without its
// projected line search).
class LowerBounded : public ceres::Manifold {
 public:
  explicit LowerBounded(double lo) : lo_(lo) {}
  int AmbientSize() const override { return 1; }
  int TangentSize() const override { return 1; }
  bool Plus(const double* x, const double* delta, double* x_plus_delta) const override {
    x_plus_delta[0] = std::max(lo_, x[0] + delta[0]);
    return true;
  }
  bool PlusJacobian(const double*, double* jacobian) const override {
    jacobian[0] = 1.0;
    return true;
  }
  bool Minus(const double* y, const double* x, double* y_minus_x) const override {
    y_minus_x[0] = y[0] - x[0];
    return true;
  }
  bool MinusJacobian(const double*, double* jacobian) const override {
    jacobian[0] = 1.0;
    return true;
  }

 private:
  double lo_;
};

}  // namespace

std::vector<std::pair<std::size_t, std::size_t>> AxlePairs(
    const std::vector<VehicleChainSpec>& chains) {
  std::vector<Vec3> p_v_wheel;
  std::vector<bool> steered;
  for (const VehicleChainSpec& c : chains) {
    p_v_wheel.push_back(c.p_v_wheel);
    steered.push_back(c.steered);
  }
  return estimation::AxlePairs(p_v_wheel, steered);
}

VehicleBatch::VehicleBatch(std::vector<VehicleChainSpec> chains, const SmootherOptions& options,
                           const RigidTieOptions& ties)
    : specs_(std::move(chains)), options_(options), tie_options_(ties) {
  if (specs_.size() < 2) {
    throw InputError(specs_.empty() ? std::string() : specs_.front().run.config_path, "key imus",
                     "a vehicle run needs at least two IMUs (one IMU: run its own config)");
  }
  if (options_.decisions == Decisions::kOwn) {
    throw InputError(specs_.front().run.config_path, "key smoother.decisions",
                     "own decisions are not available for a vehicle run (the chains run on their "
                     "front ends' decisions): use shared");
  }
  if (!(tie_options_.position_std > 0.0) || !(tie_options_.axle_std > 0.0) ||
      !(tie_options_.max_lag >= 0.0)) {
    throw InputError(specs_.front().run.config_path, "key vehicle",
                     "the rigid tie's std must be > 0 and its max lag >= 0");
  }
  const auto pairs = AxlePairs(specs_);
  for (std::size_t i = 0; i < specs_.size(); ++i) {
    const bool tied = std::any_of(pairs.begin(), pairs.end(),
                                  [i](const auto& p) { return p.first == i || p.second == i; });
    if (!tied) {
      throw InputError(specs_[i].run.config_path, "key imus." + specs_[i].name,
                       std::string("IMU '") + specs_[i].name + "' is tied to no other IMU (" +
                           (specs_[i].steered ? "a steered wheel"
                                              : "no other non-steered wheel on its axle") +
                           "): it would run alone");
    }
  }
}

VehicleBatch::~VehicleBatch() = default;

void VehicleBatch::Build(const std::vector<const ImuData*>& imu) {
  if (imu.size() != specs_.size()) {
    throw std::invalid_argument("VehicleBatch::Build: one ImuData per chain");
  }
  ceres::Problem::Options po;
  po.manifold_ownership = ceres::DO_NOT_TAKE_OWNERSHIP;
  problem_.reset();
  chains_.clear();
  installation_.clear();
  problem_ = std::make_unique<ceres::Problem>(po);
  for (std::size_t i = 0; i < specs_.size(); ++i) {
    auto chain = std::make_unique<BatchSmoother>(specs_[i].run, specs_[i].navigator, options_);
    for (const auto& source : specs_[i].sources) chain->AddSource(source);
    BatchProgress progress = progress_;
    progress.label = progress_.label + " " + specs_[i].name;
    chain->SetProgress(progress);
    chain->ShareProblem(problem_.get());
    std::unique_ptr<InstallationBlocks> blocks;
    if (tie_options_.estimate_radius_ratio && i > 0) {
      const WheelInstallation& w = specs_[i].run.installation;
      blocks = std::make_unique<InstallationBlocks>();
      Eigen::Map<Vec3>(blocks->lever_arm_b) = w.lever_arm_b;
      blocks->mount[factors::kMountPitch] = w.mount_pitch;
      blocks->mount[factors::kMountHeading] = w.mount_heading;
      blocks->radius_scale[0] = 1.0;
      chain->SetInstallationBlocks(blocks.get());
    }
    installation_.push_back(std::move(blocks));
    chains_.push_back(std::move(chain));
  }
  // The chains' front ends and preintegration touch only their own chain:
  // one thread per chain (the results are those of one thread: nothing is
  // shared; a shared front-end progress reporter keeps them in turn). The
  // factors then go into the one problem in chain order.
  std::vector<std::exception_ptr> failed(chains_.size());
  const auto prepare = [&](std::size_t i) {
    try {
      chains_[i]->PrepareGraph(*imu[i]);
    } catch (...) {
      failed[i] = std::current_exception();
    }
  };
  if (progress_.front_end == nullptr) {
    std::vector<std::thread> threads;
    for (std::size_t i = 1; i < chains_.size(); ++i) threads.emplace_back(prepare, i);
    prepare(0);
    for (std::thread& t : threads) t.join();
  } else {
    for (std::size_t i = 0; i < chains_.size(); ++i) prepare(i);
  }
  for (const std::exception_ptr& e : failed) {
    if (e) std::rethrow_exception(e);
  }
  for (std::size_t i = 0; i < chains_.size(); ++i) {
    chains_[i]->AddGraph();
    if (InstallationBlocks* blocks = installation_[i].get()) {
      // Only the radius scale is free (header); a chain with no wheel
      // factor has none of the blocks.
      for (double* b : {blocks->lever_arm_b, blocks->mount}) {
        if (problem_->HasParameterBlock(b)) problem_->SetParameterBlockConstant(b);
      }
    }
  }
  tie_counts_.clear();
  track_blocks_.clear();
  track_manifolds_.clear();
  for (const auto& [a, b] : AxlePairs(specs_)) AddTies(a, b);
}

void VehicleBatch::AddTies(std::size_t a, std::size_t b) {
  std::vector<Node>& na = chains_[a]->mutable_nodes();
  std::vector<Node>& nb = chains_[b]->mutable_nodes();
  TieCount count;
  count.a = a;
  count.b = b;
  const WheelInstallation& inst_a = specs_[a].run.installation;
  const WheelInstallation& inst_b = specs_[b].run.installation;
  factors::RigidAxleModel model;
  model.d = (specs_[b].p_v_wheel - specs_[a].p_v_wheel).y();
  model.sigma_p = tie_options_.position_std;
  model.sigma_a = tie_options_.axle_std;
  const double side = model.d > 0.0 ? 1.0 : -1.0;
  count.track_width = std::abs(model.d);
  track_blocks_.push_back(std::make_unique<double>(count.track_width));
  double* track = track_blocks_.back().get();
  count.estimated_track = track;
  problem_->AddParameterBlock(track, 1);
  if (tie_options_.track_width_std > 0.0) {
    problem_->AddResidualBlock(new ceres::AutoDiffCostFunction<TrackWidthPrior, 1, 1>(
                                   new TrackWidthPrior{count.track_width,
                                                       tie_options_.track_width_std}),
                               nullptr, track);
    // The lower bound through the block's manifold, not
    // Problem::SetParameterLowerBound: a bounded Ceres problem runs a
    // projected line search after every trust-region step, one more
    // Jacobian evaluation of the whole graph per iteration (car2w-track3:
    // factor evaluation 1.7 x, docs/vehicle.md "Speed").
    track_manifolds_.push_back(std::make_unique<LowerBounded>(0.5 * count.track_width));
    problem_->SetManifold(track, track_manifolds_.back().get());
  } else {
    problem_->SetParameterBlockConstant(track);
  }
  for (Node& x : na) {
    const auto it = std::lower_bound(nb.begin(), nb.end(), x.t,
                                     [](const Node& n, double t) { return n.t < t; });
    Node* best = nullptr;
    if (it != nb.end()) best = &*it;
    if (it != nb.begin() && (best == nullptr || x.t - (it - 1)->t < best->t - x.t)) {
      best = &*(it - 1);
    }
    if (best == nullptr || std::abs(best->t - x.t) > tie_options_.max_lag) {
      ++count.untied;
      continue;
    }
    model.dt = best->t - x.t;
    problem_->AddResidualBlock(
        factors::RigidAxleTrackCost::Create(model, side, inst_a, inst_b), nullptr, x.p_n,
        x.q_n_b, x.v_n, best->p_n, best->q_n_b, best->v_n, track);
    ++count.ties;
    count.max_lag = std::max(count.max_lag, std::abs(model.dt));
  }
  VLOG(1) << "vehicle batch: " << count.ties << " rigid-axle ties " << specs_[a].name << " - "
          << specs_[b].name << ", " << count.untied << " nodes untied";
  tie_counts_.push_back(count);
}

double VehicleBatch::radius_scale(std::size_t i) const {
  return i < installation_.size() && installation_[i] ? installation_[i]->radius_scale[0] : 1.0;
}

const SolveReport& VehicleBatch::Solve() {
  if (!problem_) throw std::logic_error("VehicleBatch::Solve before Build");
  for (const auto& c : chains_) c->CheckFactors("at the initial guess");
  SolvePassHooks hooks;
  hooks.check = [this] {
    for (const auto& c : chains_) c->CheckFactors("after the solve");
  };
  hooks.reintegrations = [this] {
    int total = 0;
    for (const auto& c : chains_) total += c->reintegrations();
    return total;
  };
  hooks.config_path = specs_.front().run.config_path;
  SolvePasses(problem_.get(), options_, progress_, hooks, &report_);
  for (const auto& c : chains_) c->FinishSharedSolve(report_);
  return report_;
}

}  // namespace smoother
}  // namespace wheelins
