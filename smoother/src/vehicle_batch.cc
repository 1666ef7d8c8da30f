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
#include "wheelins/smoother/vehicle_ties.h"

namespace wheelins {
namespace smoother {

std::vector<std::pair<std::size_t, std::size_t>> AxlePairs(
    const std::vector<VehicleChainSpec>& chains) {
  return estimation::AxlePairsOfChains(chains);
}

VehicleBatch::VehicleBatch(std::vector<VehicleChainSpec> chains, const SmootherOptions& options,
                           const RigidTieOptions& ties)
    : specs_(std::move(chains)), options_(options), tie_options_(ties) {
  CheckVehicleChains(specs_, options_, tie_options_);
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
    chain->SetSplitPriorTiltOnly(true);  // the ties bridge its gaps (header)
    std::unique_ptr<InstallationBlocks> blocks = RadiusScaleBlocks(specs_, i, tie_options_);
    if (blocks) chain->SetInstallationBlocks(blocks.get());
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
    HoldInstallation(problem_.get(), installation_[i].get());
  }
  tie_counts_.clear();
  track_blocks_.clear();
  track_manifolds_.clear();
  for (const auto& [a, b] : AxlePairs(specs_)) AddTies(a, b);
}

void VehicleBatch::AddTies(std::size_t a, std::size_t b) {
  std::vector<Node>& na = chains_[a]->mutable_nodes();
  std::vector<Node>& nb = chains_[b]->mutable_nodes();
  const AxleTie tie = MakeAxleTie(specs_, a, b, tie_options_);
  TieCount count;
  count.a = a;
  count.b = b;
  count.track_width = tie.track_width;
  track_blocks_.push_back(std::make_unique<double>(tie.track_width));
  double* track = track_blocks_.back().get();
  count.estimated_track = track;
  // The lower bound through the block's manifold (vehicle_ties.h): a
  // bounded Ceres problem runs a projected line search after every
  // trust-region step, one more Jacobian evaluation of the whole graph per
  // iteration (car2w-track3: factor evaluation 1.7 x, docs/vehicle.md "Speed").
  AddTrackWidthBlock(problem_.get(), tie, tie_options_, track, &track_manifolds_);
  for (Node& x : na) {
    const auto best = NearestWithin(nb.begin(), nb.end(), x.t, tie_options_.max_lag,
                                    [](const Node& n) { return n.t; });
    if (best == nb.end()) {
      ++count.untied;
      continue;
    }
    AddAxleTie(problem_.get(), tie, &x, &*best, track);
    ++count.ties;
    count.max_lag = std::max(count.max_lag, std::abs(best->t - x.t));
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
