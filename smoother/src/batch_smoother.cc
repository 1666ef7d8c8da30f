// The full-batch smoother; the design is in batch_smoother.h.
#include "wheelins/smoother/batch_smoother.h"

#include <ceres/ceres.h>
#include <glog/logging.h>

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <iomanip>
#include <memory>
#include <sstream>
#include <tuple>
#include <unordered_map>
#include <variant>

#include "wheelins/core/error.h"
#include "wheelins/core/io.h"
#include "wheelins/core/mechanization.h"
#include "wheelins/factors/cost.h"
#include "wheelins/smoother/graph_factors.h"
#include "wheelins/smoother/imu_error_factor.h"
#include "wheelins/smoother/imu_factor.h"
#include "wheelins/smoother/node_factors.h"
#include "wheelins/smoother/preintegration.h"
#include "wheelins/smoother/solve_passes.h"
#include "replay_navigator.h"

namespace wheelins {
namespace smoother {
namespace {

// Node times are the navigator's epoch times, copied from the IMU timestamps.
constexpr double kSampleTimeTolerance = 1e-9;  // [s]

}  // namespace

struct BatchSmoother::Measurement {
  std::size_t node = 0;
  frontend::AppliedMeasurement applied;
};

void GraphCounts::Count(const frontend::MeasurementKind& kind) {
  if (&kind == &frontend::WheelNhcKind() || &kind == &frontend::OdoNhcKind()) {
    ++wheel;
  } else if (&kind == &frontend::ZuptKind()) {
    ++zupt;
  } else if (&kind == &frontend::ZihrKind()) {
    ++zihr;
  } else {
    CountMeasurement(kind, &extension);
  }
}

struct BatchSmoother::FactorInfo {
  ceres::ResidualBlockId id = nullptr;
  const ceres::CostFunction* cost = nullptr;
  FactorKind kind = FactorKind::kPrior;
  const frontend::MeasurementKind* measurement = nullptr;  // kMeasurement: its kind
  double t = 0.0;       // node time (IMU factors: the interval's start)
  double t_end = -1.0;  // IMU factors: the interval's end
  int residuals = 0;
  double loss_scale = 0.0;  // kMeasurement under a robust loss: its scale (0: none)
};

NavState Node::Nav() const {
  NavState s;
  s.t = t;
  s.p_n = Eigen::Map<const Vec3>(p_n);
  s.v_n = Eigen::Map<const Vec3>(v_n);
  s.q_n_b = Eigen::Map<const Quat>(q_n_b).normalized();
  return s;
}

ImuErrors Node::Errors() const {
  ImuErrors e;
  e.bg = Eigen::Map<const Vec3>(bg);
  e.ba = Eigen::Map<const Vec3>(ba);
  e.sg = Eigen::Map<const Vec3>(sg);
  e.sa = Eigen::Map<const Vec3>(sa);
  e.ng = ng;
  return e;
}

void Node::Set(const NavState& nav, const ImuErrors& e) {
  t = nav.t;
  const auto put = [](const Vec3& x, double* block) { Eigen::Map<Vec3>{block} = x; };
  put(nav.p_n, p_n);
  put(nav.v_n, v_n);
  Eigen::Map<Eigen::Vector4d>{q_n_b} = nav.q_n_b.normalized().coeffs();
  put(e.bg, bg);
  put(e.ba, ba);
  put(e.sg, sg);
  put(e.sa, sa);
  ng = e.ng;
}

BatchSmoother::BatchSmoother(const RunConfig& run, const frontend::NavigatorFactory& navigator,
                             const SmootherOptions& options)
    : run_(run), navigator_(navigator), options_(options) {
  // What the graph takes from its navigator before it runs (a fresh one
  // runs in Build).
  const std::unique_ptr<frontend::Navigator> probe = navigator_(run_);
  mode_ = probe->mode();
  layout_ = probe->layout();
  raw_gyro_offset_ = probe->raw_gyro_offset();
  navigator_description_ = probe->description();
  front_end_options_ = probe->front_end_options();
  P0_.setZero();
}

void BatchSmoother::AddSource(std::shared_ptr<frontend::MeasurementSource> source) {
  sources_.push_back(std::move(source));
}

BatchSmoother::~BatchSmoother() = default;

ImuSample BatchSmoother::Raw(std::size_t k) const {
  ImuSample s = imu_->samples[k];
  s.gyro += raw_gyro_offset_;
  return s;
}

ImuHistory BatchSmoother::Coning(std::size_t k) const {
  ImuHistory history;
  for (std::size_t h = (k >= 1 ? k - 1 : 0); h <= k; ++h) {
    if (imu_->AfterGap(h)) {  // its interval is the gap: no coning predecessor
      history = ImuHistory();
      continue;
    }
    history.Push(Raw(h));
  }
  return history;
}

std::size_t BatchSmoother::SampleAt(double t) const {
  const ImuSeries& s = imu_->samples;
  auto it = std::lower_bound(s.begin(), s.end(), t - kSampleTimeTolerance,
                             [](const ImuSample& a, double x) { return a.t < x; });
  if (it == s.end() || std::abs(it->t - t) > kSampleTimeTolerance) {
    throw InputError(imu_->file, GraphTimeString(t),
                     "internal: the navigator's epoch has no IMU sample at its time");
  }
  return static_cast<std::size_t>(it - s.begin());
}

void BatchSmoother::RunFrontEnd(const OdoSeries* odometer) {
  const std::unique_ptr<frontend::Navigator> navigator = navigator_(run_);
  frontend::Navigator& filter = *navigator;
  if (mode_ == estimation::Mode::kOdoIns) {
    if (odometer == nullptr) {
      throw InputError(run_.config_path, "key odometer.path", "ODO/INS mode needs an odometer file");
    }
    filter.SetOdometer(*odometer);
  }
  // With own decisions the registered sources go to the second pass's
  // front end (Redecide), whose measurements the graph keeps.
  if (options_.decisions == Decisions::kShared || redecided_) {
    for (auto& source : sources_) filter.AddSource(std::move(source));
    sources_.clear();
  }
  std::vector<frontend::AppliedMeasurement> pending;
  filter.SetMeasurementCallback(
      [&pending](const frontend::AppliedMeasurement& m) { pending.push_back(m); });
  // A node also at each end of an IMU gap (docs/smoother.md, "Gaps"): at
  // the last sample before it (added below, before the sample after the gap
  // reaches the front end) and at the first sample after it, the front end's
  // state there (after its re-acquisition), so that the interval between
  // them is the gap alone and no output propagates across it.
  std::size_t next_gap = 0;  // index into imu_->gaps
  const auto gap_sample_at = [&](double t) -> const ImuGap* {
    while (next_gap < imu_->gaps.size() && imu_->gaps[next_gap].t_end < t - kSampleTimeTolerance) {
      ++next_gap;
    }
    if (next_gap < imu_->gaps.size() &&
        std::abs(imu_->gaps[next_gap].t_end - t) <= kSampleTimeTolerance) {
      return &imu_->gaps[next_gap];
    }
    return nullptr;
  };
  filter.SetEpochCallback([&](const frontend::Navigator& e) {
    const ImuGap* gap = nodes_.empty() ? nullptr : gap_sample_at(e.nav().t);
    if (nodes_.empty()) {  // the initial epoch: the prior's state and P0
      P0_ = e.Covariance();
      nav0_ = e.nav();
      errors0_ = e.errors();
    } else if (pending.empty() && gap == nullptr) {
      return;
    }
    Node n;
    n.Set(e.nav(), e.errors());
    nodes_.push_back(n);
    if (gap != nullptr && gap->length() > options_.max_bridged_gap) {
      // Not bridged: the graph is split, the navigation after the gap starts
      // from the front end's state and covariance (Split in AddFactors).
      splits_.push_back({nodes_.size() - 1, e.Covariance().topLeftCorner<kNavDim, kNavDim>(),
                         gap->length(), e.nav(), e.errors()});
    }
    for (const frontend::AppliedMeasurement& r : pending) {
      if (!r.accepted && !options_.use_rejected_updates) {
        ++counts_.dropped_rejected;
        continue;
      }
      if (!r.accepted) ++counts_.rejected_by_ekf;
      measurements_.push_back({nodes_.size() - 1, r});
    }
    pending.clear();
  });
  for (std::size_t i = 0; i < imu_->samples.size(); ++i) {
    if (imu_->AfterGap(i) && i > 0 && !nodes_.empty() && pending.empty()) {
      // The front end's state is the epoch of the last sample before the
      // gap (unless it is re-acquiring after an earlier gap: then the gap
      // factor spans the samples since the last node too).
      const double t_before = imu_->samples[i - 1].t;
      const frontend::Navigator& e = filter;
      if (std::abs(e.nav().t - t_before) <= kSampleTimeTolerance &&
          nodes_.back().t < t_before - kSampleTimeTolerance) {
        Node n;
        n.Set(e.nav(), e.errors());
        nodes_.push_back(n);
      }
    }
    filter.AddImu(imu_->samples[i], imu_->AfterGap(i));
    if (progress_.front_end != nullptr) progress_.front_end->Update(static_cast<double>(i + 1));
  }
  if (progress_.front_end != nullptr) progress_.front_end->Finish();
  filter.Finish();
  navigation_stats_ = filter.navigation_stats();
  // The gyro non-orthogonality is held (Node::ng): at the front end's final
  // estimate, the best it has (zero unless it estimates the axle coupling).
  held_ng_ = filter.errors().ng;
  for (Node& n : nodes_) {
    n.sample = SampleAt(n.t);
    n.ng = held_ng_;
  }
}

void BatchSmoother::Build(const ImuData& imu, const OdoSeries* odometer) {
  PrepareGraph(imu, odometer);
  AddFactors();
}

void BatchSmoother::PrepareGraph(const ImuData& imu, const OdoSeries* odometer) {
  imu_ = &imu;
  odometer_ = odometer;
  nodes_.clear();
  splits_.clear();
  events_.clear();
  measurements_.clear();
  preint_.clear();
  factors_.clear();
  counts_ = GraphCounts();
  RunFrontEnd(odometer);
  if (nodes_.size() < 2) {
    throw InputError(run_.config_path, GraphTimeString(nodes_.empty() ? 0.0 : nodes_.front().t),
                     "degenerate window: no update epoch after the initialisation (the data "
                     "ends within updates.interval = " +
                         std::to_string(run_.update_interval) +
                         " s of it), nothing for the smoother to optimise");
  }
  counts_.nodes = nodes_.size();

  // Preintegration of every interval, linearised at the navigator's IMU
  // errors of its first node.
  PreintegrationParams params;
  params.mechanization = run_.mechanization;
  params.noise = run_.imu_noise;
  params.estimate_scale = layout_.has_scale;
  gap_seconds_.clear();
  for (std::size_t i = 0; i + 1 < nodes_.size(); ++i) {
    const std::size_t k0 = nodes_[i].sample, k1 = nodes_[i + 1].sample;
    if (k1 <= k0) {
      throw InputError(imu.file, GraphTimeString(nodes_[i].t),
                       "degenerate window: the IMU interval to the next node has no sample");
    }
    // The coning history of the node (none if the interval starts with a gap).
    ImuHistory history = Coning(k0);
    if (imu.AfterGap(k0 + 1)) history = ImuHistory();
    auto pre =
        std::make_shared<Preintegration>(params, nodes_[i].t, nodes_[i].Errors(), history);
    double gap = 0.0;
    for (std::size_t k = k0 + 1; k <= k1; ++k) {
      if (imu.AfterGap(k)) gap += imu.samples[k].dt;
      pre->Add(Raw(k));
    }
    gap_seconds_.push_back(gap);
    if (gap > 0.0) ++counts_.gaps;
    if (!(pre->dt() > 0.0)) {
      throw InputError(imu.file, GraphTimeString(nodes_[i].t),
                       "degenerate window: the IMU interval to the next node has zero length");
    }
    preint_.push_back(pre);
  }
}

void BatchSmoother::AddFactors() {
  if (shared_problem_ != nullptr) {
    problem_ = shared_problem_;
  } else {
    ceres::Problem::Options po;
    po.manifold_ownership = ceres::DO_NOT_TAKE_OWNERSHIP;
    own_problem_ = std::make_unique<ceres::Problem>(po);
    problem_ = own_problem_.get();
  }
  quaternion_manifold_ = std::make_unique<ceres::EigenQuaternionManifold>();
  imu_factors_.clear();
  ceres::Problem& P = *problem_;
  for (Node& n : nodes_) AddNodeBlocks(&P, &n, layout_, quaternion_manifold_.get());
  AddPrior(&nodes_[0], nav0_, errors0_, P0_, layout_.dim,
           "prior: the navigator's initial covariance is not positive definite");
  // IMU (or, across an IMU gap, gap) and IMU-error factors between
  // consecutive nodes (graph_factors.h); a gap longer than
  // smoother.max_bridged_gap splits the graph: the node after it gets a
  // prior on its navigation states from the front end instead.
  std::size_t next_split = 0;
  for (std::size_t i = 0; i + 1 < nodes_.size(); ++i) {
    Node& a = nodes_[i];
    Node& b = nodes_[i + 1];
    IntervalGap gap;
    gap.seconds = gap_seconds_[i];
    gap.split = next_split < splits_.size() && splits_[next_split].node == i + 1;
    if (gap.seconds > 0.0 && !gap.split) {  // the gap factor's data
      gap.gyro_a_b = a.Errors().Correct(Raw(a.sample)).gyro;
      gap.gyro_b_b = b.Errors().Correct(Raw(b.sample)).gyro;
      gap.heading_change = GapHeadingChange(a.Nav().C_n_b(), b.Nav().C_n_b(),
                                            GapDirection(run_, mode_));
    }
    std::vector<std::tuple<const ceres::CostFunction*, FactorKind, std::string>> added;
    AddIntervalFactors(&P, &a, &b, preint_[i], gap, run_, mode_, layout_,
                       [&added](const ceres::CostFunction* c, FactorKind kind,
                                const std::string& name) { added.emplace_back(c, kind, name); });
    for (const auto& [cost, kind, name] : added) {
      FactorInfo f;
      f.cost = cost;  // its residual block id is looked up below
      f.kind = kind;
      f.t = a.t;
      f.t_end = b.t;
      f.residuals = cost->num_residuals();
      factors_.push_back(f);
      if (kind == FactorKind::kImu) {
        imu_factors_.push_back(static_cast<const ImuFactor*>(cost));
        ++counts_.imu;
      } else if (kind == FactorKind::kImuGap) {
        ++counts_.gap_factors;
      } else {
        ++counts_.imu_error;
      }
    }
    if (gap.split) {
      AddSplitPrior(splits_[next_split]);
      ++next_split;
    }
  }
  // The residual block ids of the interval factors, by cost function.
  {
    std::unordered_map<const ceres::CostFunction*, ceres::ResidualBlockId> ids;
    std::vector<ceres::ResidualBlockId> all;
    P.GetResidualBlocks(&all);
    for (ceres::ResidualBlockId id : all) ids[P.GetCostFunctionForResidualBlock(id)] = id;
    for (FactorInfo& f : factors_) {
      if (f.id == nullptr) f.id = ids.at(f.cost);
    }
  }
  // Measurement factors: the navigator's measurements of each epoch.
  for (const Measurement& m : measurements_) {
    Node& n = nodes_[m.node];
    const frontend::Measurement& r = *m.applied.measurement;
    FactorInfo f;
    const ceres::CostFunction* cost =
        AddMeasurementFactor(&P, &n, r, run_, options_, installation_blocks_, &f.id);
    f.kind = FactorKind::kMeasurement;
    f.measurement = &r.kind();
    f.t = n.t;
    f.residuals = cost->num_residuals();
    const frontend::LossSpec loss = MeasurementLoss(options_, r);
    if (loss.type != RobustLoss::kNone) f.loss_scale = loss.scale;
    factors_.push_back(f);
    counts_.Count(r.kind());
  }
}

void BatchSmoother::AddPrior(Node* n, const NavState& nav, const ImuErrors& errors,
                             const frontend::ErrorCovariance& P, int dim, const char* what,
                             const std::array<bool, factors::kFull>* keep) {
  FactorInfo f;
  f.id = problem_->AddResidualBlock(
      NewNodePrior(nav, errors, P, dim, run_.config_path, GraphTimeString(n->t), what, keep),
      nullptr,
      n->p_n, n->q_n_b, n->v_n, n->bg, n->ba, n->sg, n->sa);
  f.kind = FactorKind::kPrior;
  f.t = n->t;
  f.residuals = NodePrior::kResidualDim;
  factors_.push_back(f);
}

void BatchSmoother::AddSplitPrior(const Split& split) {
  Node& n = nodes_[split.node];
  frontend::ErrorCovariance P = frontend::ErrorCovariance::Zero();
  P.topLeftCorner<kNavDim, kNavDim>() = split.P_nav;
  // SetSplitPriorTiltOnly: the vertical velocity and the tilt (phi north
  // and east) kept, the rest free.
  constexpr int kNorth = 0, kEast = 1, kDown = 2;  // axes of n (NED, conventions.h)
  std::array<bool, factors::kFull> tilt{};
  tilt[factors::kVel + kDown] = true;
  tilt[factors::kAtt + kNorth] = true;
  tilt[factors::kAtt + kEast] = true;
  AddPrior(&n, n.Nav(), n.Errors(), P, kNavDim,
           "split after an IMU gap: the navigator's covariance is not positive definite",
           split_prior_tilt_only_ ? &tilt : nullptr);
  ++counts_.splits;
  std::ostringstream detail;
  detail << "IMU gap of " << std::fixed << std::setprecision(3) << split.gap
         << " s, longer than smoother.max_bridged_gap = " << options_.max_bridged_gap
         << " s: the graph is split, the navigation after it starts from the state and "
            "covariance of the front end (" << navigator_description_ << ")"
         << (split_prior_tilt_only_ ? ", on its vertical velocity and tilt only (the ties to "
                                      "the other IMUs place the rest)"
                                    : "");
  AddEvent(n.t, RunEventKind::kSplit, detail.str());
  LOG(WARNING) << "batch: " << GraphTimeString(n.t) << ": " << detail.str();
}

std::vector<BatchSmoother::FactorTag> BatchSmoother::factor_tags() const {
  std::vector<FactorTag> tags;
  tags.reserve(factors_.size());
  for (const FactorInfo& f : factors_) {
    const auto it = std::lower_bound(nodes_.begin(), nodes_.end(), f.t,
                                     [](const Node& n, double t) { return n.t < t; });
    FactorTag tag;
    tag.id = f.id;
    tag.kind = f.kind;
    tag.measurement = f.measurement;
    tag.node = static_cast<std::size_t>(std::min<std::ptrdiff_t>(
        it - nodes_.begin(), static_cast<std::ptrdiff_t>(nodes_.size()) - 1));
    tags.push_back(tag);
  }
  return tags;
}

void BatchSmoother::CheckFactors(const char* when) const {
  std::vector<double> residuals;
  for (const FactorInfo& f : factors_) {
    residuals.assign(static_cast<std::size_t>(f.residuals), 0.0);
    double cost = 0.0;
    const std::string where =
        GraphTimeString(f.t) + (f.t_end >= 0.0 ? " .. " + std::to_string(f.t_end) + " s" : "");
    if (!problem_->EvaluateResidualBlock(f.id, /*apply_loss_function=*/false, &cost,
                                         residuals.data(), nullptr)) {
      throw InputError(run_.config_path, where,
                       FactorKindName(f.kind, f.measurement) + " factor cannot be evaluated " +
                           when + " (a non-finite state or residual, or a degenerate geometry)");
    }
    if (!std::isfinite(cost) ||
        !std::all_of(residuals.begin(), residuals.end(), [](double x) { return std::isfinite(x); })) {
      throw InputError(run_.config_path, where,
                       FactorKindName(f.kind, f.measurement) +
                           " factor has a non-finite (NaN/Inf) residual " + when);
    }
  }
  // The node states themselves (a block no factor reads would go unnoticed).
  for (const Node& n : nodes_) {
    const bool finite = n.Nav().p_n.allFinite() && n.Nav().v_n.allFinite() &&
                        Eigen::Map<const Eigen::Vector4d>(n.q_n_b).allFinite() &&
                        n.Errors().bg.allFinite() && n.Errors().ba.allFinite() &&
                        n.Errors().sg.allFinite() && n.Errors().sa.allFinite();
    if (!finite) {
      throw InputError(run_.config_path, GraphTimeString(n.t),
                       std::string("node state is not finite ") + when);
    }
  }
}

const SolveReport& BatchSmoother::Solve() {
  if (!problem_) throw std::logic_error("BatchSmoother::Solve before Build");
  SolveGraph();
  if (options_.decisions == Decisions::kOwn && !redecided_) Redecide();
  CountRobust();
  return report_;
}

void BatchSmoother::CountRobust() {
  for (const FactorInfo& f : factors_) {
    if (f.loss_scale <= 0.0) continue;
    CountMeasurement(*f.measurement, &report_.robust);
    if (DownWeighted(*problem_, f.id, f.loss_scale)) {
      CountMeasurement(*f.measurement, &report_.down_weighted);
    }
  }
}

std::vector<ceres::ResidualBlockId> BatchSmoother::OwnResidualBlocks() const {
  std::vector<ceres::ResidualBlockId> ids;
  ids.reserve(factors_.size());
  for (const FactorInfo& f : factors_) ids.push_back(f.id);
  return ids;
}

void BatchSmoother::FinishSharedSolve(const SolveReport& report) {
  report_ = report;
  if (options_.covariance && split_prior_tilt_only_) {
    // The std is that of the chain alone (vehicle_batch.h): after a split,
    // with the front end's full prior, as a single run has it (added after
    // the solve: the solution is the one with the tilt-only prior).
    for (const Split& split : splits_) {
      frontend::ErrorCovariance P = frontend::ErrorCovariance::Zero();
      P.topLeftCorner<kNavDim, kNavDim>() = split.P_nav;
      Node& n = nodes_[split.node];
      AddPrior(&n, split.nav, split.errors, P, kNavDim,
               "split after an IMU gap: the navigator's covariance is not positive definite");
    }
  }
  if (options_.covariance) ComputeStd();
  CountRobust();
}

void BatchSmoother::Redecide() {
  // The solution with the navigator's decisions, replayed (replay_navigator.h):
  // a second graph whose measurements the batch's own front end makes from
  // it, solved from it.
  auto trajectory = std::make_shared<ReplayedTrajectory>();
  trajectory->nav.reserve(imu_->samples.size());
  EmitEpochs([&](const estimation::OutputEpoch& e) { trajectory->Add(e); },
             /*predicted_at_nodes=*/true);
  trajectory->priors.push_back({nodes_.front().t, nav0_, errors0_, P0_});
  for (const Split& split : splits_) {
    ReplayedTrajectory::Prior prior;
    prior.t = nodes_[split.node].t;
    prior.nav = split.nav;
    prior.errors = split.errors;
    prior.P.topLeftCorner<kNavDim, kNavDim>() = split.P_nav;
    trajectory->priors.push_back(prior);
  }
  const SolveReport first = report_;
  ReplayNavigator::Identity identity;
  identity.mode = mode_;
  identity.layout = layout_;
  identity.raw_gyro_offset = raw_gyro_offset_;
  identity.front_end = front_end_options_;
  identity.description = navigator_description_;
  const frontend::NavigationStats stats = navigation_stats_;
  const frontend::NavigatorFactory shared = navigator_;
  navigator_ = frontend::NavigatorFactory([&](const RunConfig& run) {
    return std::make_unique<ReplayNavigator>(run, identity, trajectory, stats);
  });
  redecided_ = true;
  Build(*imu_, odometer_);
  navigator_ = shared;
  SolveGraph();
  report_.passes += first.passes;
  report_.iterations += first.iterations;
  report_.initial_cost = first.initial_cost;
  report_.solve_seconds += first.solve_seconds;
  report_.evaluation_seconds += first.evaluation_seconds;
  report_.linear_solver_seconds += first.linear_solver_seconds;
  report_.covariance_seconds += first.covariance_seconds;
}

void BatchSmoother::SolveGraph() {
  CheckFactors("at the initial guess");
  SolvePassHooks hooks;
  hooks.check = [this] { CheckFactors("after the solve"); };
  hooks.reintegrations = [this] { return reintegrations(); };
  hooks.config_path = run_.config_path;
  SolvePasses(problem_, options_, progress_, hooks, &report_);
  if (options_.covariance) ComputeStd();
}

int BatchSmoother::reintegrations() const {
  int total = 0;
  for (const ImuFactor* f : imu_factors_) total += f->num_reintegrations();
  return total;
}

}  // namespace smoother
}  // namespace wheelins
