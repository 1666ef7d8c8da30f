// The full-batch smoother's outputs (batch_smoother.h): the node marginals
// (ComputeStd), the output epochs between the nodes (Epochs), and the run
// over a whole file with its summary and timing texts (RunBatch). The
// graph and its solve are in batch_smoother.cc.
#include "wheelins/smoother/batch_smoother.h"

#include <ceres/ceres.h>
#include <glog/logging.h>

#include <algorithm>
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
#include "wheelins/estimation/summary.h"
#include "wheelins/factors/cost.h"
#include "wheelins/smoother/graph_factors.h"
#include "wheelins/smoother/imu_error_factor.h"
#include "wheelins/smoother/imu_factor.h"
#include "wheelins/smoother/node_factors.h"
#include "wheelins/smoother/preintegration.h"

namespace wheelins {
namespace smoother {
namespace {

constexpr int kBlock = 3;  // tangent size of every node block

}  // namespace

void BatchSmoother::ComputeStd() {
  const auto t0 = std::chrono::steady_clock::now();
  // The graph is a chain: every factor touches one node or two consecutive
  // ones, so the Gauss-Newton information H = J^T J at the solution (on the
  // tangent spaces, robust losses applied as Ceres applies them) is block
  // tridiagonal, with diagonal blocks A_i and off-diagonal blocks
  // B_i = H_{i,i+1}. Its inverse's diagonal blocks, the node marginals, by
  // the forward Schur recursion and the backward (RTS) pass:
  //   S_0 = A_0,  S_{i+1} = A_{i+1} - B_i^T S_i^-1 B_i,
  //   Sigma_N = S_N^-1,  Sigma_i = S_i^-1 + S_i^-1 B_i Sigma_{i+1} B_i^T S_i^-1.
  // Exact (the same numbers as ceres::Covariance) in O(N d^3) instead of a
  // sparse QR of the whole Jacobian.
  // The estimated blocks (kNodeBlocks indices, graph_factors.h).
  std::vector<std::size_t> estimated;
  for (std::size_t k = 0; k < static_cast<std::size_t>(kNodeBlockCount); ++k) {
    if (!problem_->IsParameterBlockConstant(NodeBlocks(&nodes_[0])[k])) estimated.push_back(k);
  }
  const int d = kBlock * static_cast<int>(estimated.size());
  ceres::Problem::EvaluateOptions eo;
  for (Node& n : nodes_) {
    const std::array<double*, kNodeBlockCount> blocks = NodeBlocks(&n);
    for (std::size_t k : estimated) eo.parameter_blocks.push_back(blocks[k]);
  }
  // This chain's own factors only (a shared problem, vehicle_batch.h, also
  // holds the other chains' and the ties).
  if (shared_problem_ != nullptr) {
    eo.residual_blocks = OwnResidualBlocks();
  }
  eo.apply_loss_function = true;
  eo.num_threads = options_.threads;
  ceres::CRSMatrix J;
  if (!problem_->Evaluate(eo, nullptr, nullptr, nullptr, &J)) {
    throw InputError(run_.config_path, "key smoother.std",
                     "the Jacobian at the solution cannot be evaluated for the marginal std");
  }
  const std::size_t N = nodes_.size();
  if (J.num_cols != static_cast<int>(N) * d) {
    throw std::logic_error("BatchSmoother::ComputeStd: unexpected Jacobian columns");
  }
  using Block = Eigen::MatrixXd;
  std::vector<Block> A(N, Block::Zero(d, d)), B(N, Block::Zero(d, d));
  // H = sum over rows of J of j^T j; a row touches at most two nodes.
  for (int r = 0; r < J.num_rows; ++r) {
    const int b = J.rows[static_cast<std::size_t>(r)], e = J.rows[static_cast<std::size_t>(r) + 1];
    for (int a = b; a < e; ++a) {
      const int ca = J.cols[static_cast<std::size_t>(a)];
      const double va = J.values[static_cast<std::size_t>(a)];
      for (int c = b; c < e; ++c) {
        const int cc = J.cols[static_cast<std::size_t>(c)];
        const std::size_t na = static_cast<std::size_t>(ca / d), nc = static_cast<std::size_t>(cc / d);
        const double v = va * J.values[static_cast<std::size_t>(c)];
        if (na == nc) {
          A[na](ca % d, cc % d) += v;
        } else if (nc == na + 1) {
          B[na](ca % d, cc % d) += v;
        } else if (na > nc + 1) {
          throw std::logic_error("BatchSmoother::ComputeStd: a factor spans non-adjacent nodes");
        }
      }
    }
  }
  std::vector<Block> S_inv(N);
  Block S = A[0];
  for (std::size_t i = 0; i < N; ++i) {
    if (i > 0) S = A[i] - B[i - 1].transpose() * S_inv[i - 1] * B[i - 1];
    Eigen::LLT<Block> llt(0.5 * (S + S.transpose()));
    if (llt.info() != Eigen::Success) {
      throw InputError(run_.config_path, GraphTimeString(nodes_[i].t),
                       "marginal std: the information of this node is not positive definite "
                       "(an unobservable state); set smoother.std: none to skip it");
    }
    S_inv[i] = llt.solve(Block::Identity(d, d));
  }
  Block Sigma = S_inv[N - 1];
  for (std::size_t i = N; i-- > 0;) {
    if (i + 1 < N) {
      const Block G = S_inv[i] * B[i];
      Sigma = S_inv[i] + G * Sigma * G.transpose();
    }
    Node& n = nodes_[i];
    n.std.fill(0.0);
    for (std::size_t k = 0; k < estimated.size(); ++k) {
      const NodeBlock& block = kNodeBlocks[estimated[k]];
      for (int j = 0; j < kBlock; ++j) {
        const int c = kBlock * static_cast<int>(k) + j;
        n.std[static_cast<std::size_t>(block.error_index + j)] =
            block.error_per_tangent * std::sqrt(std::max(0.0, Sigma(c, c)));
      }
    }
  }
  report_.covariance_seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

void BatchSmoother::Epochs(const std::function<void(const estimation::OutputEpoch&)>& sink) const {
  EmitEpochs(sink, /*predicted_at_nodes=*/false);
}

void BatchSmoother::EmitEpochs(const std::function<void(const estimation::OutputEpoch&)>& sink,
                               bool predicted_at_nodes) const {
  if (nodes_.empty()) return;
  const std::size_t n_samples = imu_->samples.size();
  for (std::size_t i = 0; i < nodes_.size(); ++i) {
    const Node& node = nodes_[i];
    const ImuErrors errors = node.Errors();
    // predicted_at_nodes: a node's own sample (but the first's) is the
    // previous interval's end, propagated from the previous node.
    const std::size_t k_begin = predicted_at_nodes && i > 0 ? node.sample + 1 : node.sample;
    const std::size_t k_end = i + 1 < nodes_.size()
                                  ? nodes_[i + 1].sample + (predicted_at_nodes ? 1 : 0)
                                  : n_samples;
    NavState nav = node.Nav();
    // The mechanization's coning memory from the node's sample and the one
    // before (graph_factors.h).
    Mechanization mech(run_.mechanization);
    SeedConing(Coning(node.sample), errors, nav, &mech);
    for (std::size_t k = node.sample; k < k_end; ++k) {
      const ImuSample corrected = errors.Correct(Raw(k));
      if (k > node.sample) {
        if (imu_->AfterGap(k)) mech.Reset();
        mech.Propagate(corrected, &nav);
      }
      if (k < k_begin) continue;
      sink(estimation::MakeOutputEpoch(nav, errors, node.std, corrected, run_, mode_));
    }
  }
}

std::string BatchSummary(const BatchSmoother& s, const SmootherOptions& o, std::size_t epochs) {
  const GraphCounts& c = s.counts();
  const SolveReport& r = s.report();
  const frontend::NavigationStats& st = s.navigation_stats();
  estimation::SummaryWriter w = estimation::SummaryWriter::Run(
      s.run(), "batch smoother, mode " + estimation::ModeName(s.mode()) +
                   ", front end and initial guess: " + s.navigator_description());
  const auto line = [&w](const char* key, const std::string& value) { w.Line(key, value); };
  w.Span(st.imu_samples, st.first_time, st.last_time);
  w.Initialisation(st.alignment);
  line("nodes", std::to_string(c.nodes));
  if (!s.held_ng().isZero(0.0)) {
    line("gyro axle coupling",
         "held at the front end's final estimate (not a parameter block): " +
             estimation::AxleCouplingText(
                 factors::AxleCoupling::ForAxle(s.run().installation.C_w0_b.transpose() * Vec3::UnitX()),
                 s.held_ng()));
  }
  std::ostringstream f;
  f << c.imu << " IMU, " << c.imu_error << " IMU-error process, " << c.wheel
    << (s.mode() == estimation::Mode::kWheelImu ? " wheel-speed/NHC, " : " odometer/NHC, ") << c.zupt
    << " ZUPT, " << c.zihr << " ZIHR, ";
  for (const auto& [kind, n] : c.extension) f << n << " " << kind->name << ", ";
  f << "1 prior (" << c.rejected_by_ekf
    << " measurements rejected by the EKF's gate are used, " << c.dropped_rejected
    << " left out); " << c.gaps << " IMU intervals with a gap (" << c.gap_factors
    << " bridged by gap factors, " << c.splits << " split)";
  line("factors", f.str());
  if (o.decisions == Decisions::kOwn) {
    line("decisions", "own: a second graph from the batch's own front end over the solution "
                      "with the navigator's decisions, every measurement used (passes, "
                      "iterations and times of both)");
  }
  line("robust loss", "smoother.loss " + RobustLossName(o.loss) +
                          (o.loss == RobustLoss::kNone ? "" : " (scale " + std::to_string(o.loss_scale) + ")"));
  for (const auto& [kind, n] : r.robust) {
    std::size_t down = 0;
    for (const auto& [k, d] : r.down_weighted) {
      if (k == kind) down = d;
    }
    line(("down-weighted " + kind->count_key).c_str(), std::to_string(down) + " of the " + std::to_string(n) +
                                                 " " + kind->name +
                                                 " factors beyond their robust loss's scale");
  }
  line("linear solver", r.linear_solver);
  line("solver passes", std::to_string(r.passes) + " (1 + IMU re-integrations)");
  line("iterations", std::to_string(r.iterations));
  std::ostringstream cost;
  cost.precision(9);
  cost << r.initial_cost << " -> " << r.final_cost;
  line("cost (initial -> final)", cost.str());
  line("termination", r.termination);
  line("IMU re-integrations", std::to_string(r.reintegrations));
  line("std", o.covariance ? "node marginals of the information at the solution, held between nodes"
                           : "not computed (smoother.std: none), zeros");
  line("solver report", r.brief);
  line("epochs written", std::to_string(epochs));
  return w.str();
}

// The wall-clock figures (timing.txt; out of the summary, which is then the
// same in every run of the same data and config).
std::string BatchTiming(const BatchSmoother& s, const SmootherOptions& o, double seconds) {
  const SolveReport& r = s.report();
  estimation::SummaryWriter w = estimation::SummaryWriter::Timing();
  w.Line("solver time [s]", std::to_string(r.solve_seconds) + " (factor evaluation " +
                                std::to_string(r.evaluation_seconds) + ", linear solver " +
                                std::to_string(r.linear_solver_seconds) + ")");
  if (o.covariance) w.Line("std time [s]", std::to_string(r.covariance_seconds));
  w.Line("run time", std::to_string(seconds) + " s (EKF front end, solve and I/O)");
  return w.str();
}

BatchRunResult RunBatch(const RunConfig& run, const frontend::NavigatorFactory& navigator,
                        const SmootherOptions& options, const std::string& out_dir,
                        const BatchProgress& progress,
                        std::vector<std::shared_ptr<frontend::MeasurementSource>> sources) {
  const auto t_start = std::chrono::steady_clock::now();
  const ImuData imu = ReadImu(run.imu);
  BatchSmoother smoother(run, navigator, options);
  for (auto& source : sources) smoother.AddSource(std::move(source));
  smoother.SetProgress(progress);
  OdoSeries odo;
  if (smoother.mode() == estimation::Mode::kOdoIns && !run.odometer_path.empty()) {
    odo = ReadOdometer(run.odometer_path);
  }
  smoother.Build(imu, odo.empty() ? nullptr : &odo);
  smoother.Solve();
  BatchRunResult result;
  estimation::RunOutputs outputs(out_dir);
  result.vehicle.reserve(imu.samples.size());
  smoother.Epochs([&](const estimation::OutputEpoch& e) {
    outputs.Write(e);
    result.vehicle.push_back(e.vehicle);
  });
  outputs.Close();
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - t_start).count();
  result.summary = BatchSummary(smoother, options, outputs.epochs());
  result.timing = BatchTiming(smoother, options, seconds);
  result.label = "batch " + estimation::ModeName(smoother.mode());
  result.mode = smoother.mode();
  result.events = smoother.events();
  return result;
}

}  // namespace smoother
}  // namespace wheelins
