// The sliding window's solve (sliding_window.h): Levenberg-Marquardt warm
// started from the previous solve, its statistics, and the checks that make
// a failed solve a window restart ("Failures"). In pieces, so that the
// vehicle window (vehicle_window.h) solves several windows of one problem
// at once. The rest of the window is in sliding_window.cc.
#include <ceres/ceres.h>

#include <cmath>
#include <optional>
#include <string>
#include <vector>

#include "wheelins/smoother/graph_factors.h"
#include "wheelins/smoother/sliding_window.h"
#include "window_node.h"

namespace wheelins {
namespace smoother {
namespace {

constexpr double kWarmStartTrustRegionRadius = 1e10;  // Ceres' LM: 1 / initial damping

// The first block of `blocks` (in Blocks() order, that of kNodeBlocks,
// graph_factors.h) holding a non-finite value; null if none.
const char* NonFiniteBlock(const std::vector<double*>& blocks) {
  for (std::size_t i = 0; i < blocks.size(); ++i) {
    for (int k = 0; k < kNodeBlocks[i].size; ++k)
      if (!std::isfinite(blocks[i][k])) return kNodeBlocks[i].name;
  }
  return nullptr;
}
}  // namespace

bool SlidingWindowSmoother::Solve(int max_iterations, std::string* failure) {
  const std::vector<Node> backup = NodeValues();  // a failed solve is undone
  const ceres::Solver::Summary summary = RunSolver(max_iterations);
  RecordSolve(summary);
  *failure = SolveFailure(summary);
  if (failure->empty()) return true;
  RestoreNodes(backup);
  return false;
}

std::vector<Node> SlidingWindowSmoother::NodeValues() const {
  std::vector<Node> values;
  for (const auto& n : nodes_) values.push_back(n->node);
  return values;
}

void SlidingWindowSmoother::RestoreNodes(const std::vector<Node>& values) {
  for (std::size_t i = 0; i < nodes_.size() && i < values.size(); ++i) nodes_[i]->node = values[i];
}

ceres::Solver::Summary SlidingWindowSmoother::RunSolver(
    int max_iterations, std::optional<ceres::SparseLinearAlgebraLibraryType> library) {
  ceres::Solver::Options so = SolverOptions(options_);
  so.max_num_iterations = max_iterations;
  // Warm started from the previous solve (and the navigator for the newest node):
  // start Levenberg-Marquardt with almost no damping, i.e. Gauss-Newton
  // steps (LM still shrinks the region after a step that does not reduce
  // the cost). Ceres' default radius (1e4) damps the first steps of every
  // solve; with 2 iterations per solve that left car-track3's first 1200 s
  // at a heading RMS of 0.314 deg instead of the converged 0.259 deg.
  so.initial_trust_region_radius = kWarmStartTrustRegionRadius;
  if (library) so.sparse_linear_algebra_library_type = *library;
  const bool hook = solve_hook_ && !nodes_.empty();
  if (hook) solve_hook_(SolvePhase::kBefore, &nodes_.back()->node);
  ceres::Solver::Summary summary;
  ceres::Solve(so, problem_, &summary);
  if (hook) solve_hook_(SolvePhase::kAfter, &nodes_.back()->node);
  return summary;
}

void SlidingWindowSmoother::RecordSolve(const ceres::Solver::Summary& summary) {
  ++stats_.solves;
  stats_.iterations += summary.iterations.empty() ? 0 : summary.iterations.size() - 1;
  stats_.solve_seconds.push_back(summary.total_time_in_seconds);
  stats_.solve_preprocess_seconds += summary.preprocessor_time_in_seconds;
  stats_.solve_evaluation_seconds +=
      summary.residual_evaluation_time_in_seconds + summary.jacobian_evaluation_time_in_seconds;
  stats_.solve_linear_seconds += summary.linear_solver_time_in_seconds;
  if (summary.termination_type == ceres::NO_CONVERGENCE) ++stats_.no_convergence;
}

std::string SlidingWindowSmoother::SolveFailure(const ceres::Solver::Summary& summary) const {
  if (nodes_.empty()) return "";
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
  if (cause.empty()) return "";
  const std::string bad = FindBadFactor();
  return GraphTimeString(nodes_.back()->node.t) + ": " + cause + (bad.empty() ? "" : "; " + bad);
}

}  // namespace smoother
}  // namespace wheelins
