// The batch solve's passes (solve_passes.h).
#include "wheelins/smoother/solve_passes.h"

#include <ceres/ceres.h>
#include <glog/logging.h>

#include <iomanip>
#include <memory>
#include <sstream>

#include "wheelins/core/error.h"
#include "wheelins/core/progress.h"

namespace wheelins {
namespace smoother {
namespace {

// BatchProgress::solve_lines: one line per iteration of a pass (rate
// limited by solve_line_seconds), the end of the pass by Done().
class SolveProgressLines : public ceres::IterationCallback {
 public:
  SolveProgressLines(const BatchProgress& progress, int pass, int max_iterations)
      : progress_(progress), pass_(pass), max_iterations_(max_iterations) {}

  ceres::CallbackReturnType operator()(const ceres::IterationSummary& s) override {
    const bool due = s.iteration == 0 ||
                     s.cumulative_time_in_seconds - last_line_ >= progress_.solve_line_seconds;
    if (!due) return ceres::SOLVER_CONTINUE;
    last_line_ = s.cumulative_time_in_seconds;
    std::ostringstream os;
    os << progress_.label << " solve: pass " << pass_ << ", iteration " << s.iteration
       << " (at most " << max_iterations_ << "): cost " << std::scientific << std::setprecision(6)
       << s.cost << std::defaultfloat;
    if (s.iteration == 0) {
      os << " (initial)";
    } else if (s.step_is_successful) {
      // cost_change = previous cost - this cost.
      const double before = s.cost + s.cost_change;
      os << " (" << std::setprecision(3) << (before > 0.0 ? -100.0 * s.cost_change / before : 0.0)
         << " %)";
    } else {
      os << " (step rejected)";
    }
    os << ", " << ProgressReporter::FormatDuration(s.cumulative_time_in_seconds) << "\n";
    *progress_.solve_lines << os.str() << std::flush;
    return ceres::SOLVER_CONTINUE;
  }

  void Done(const ceres::Solver::Summary& summary) const {
    std::ostringstream os;
    os << progress_.label << " solve: pass " << pass_ << " done: "
       << static_cast<int>(summary.iterations.size()) - 1 << " iterations, cost " << std::scientific
       << std::setprecision(6) << summary.initial_cost << " -> " << summary.final_cost
       << std::defaultfloat << ", " << ceres::TerminationTypeToString(summary.termination_type)
       << ", " << ProgressReporter::FormatDuration(summary.total_time_in_seconds) << "\n";
    *progress_.solve_lines << os.str() << std::flush;
  }

 private:
  const BatchProgress& progress_;
  int pass_;
  int max_iterations_;
  double last_line_ = 0.0;
};

}  // namespace

void SolvePasses(ceres::Problem* problem, const SmootherOptions& options,
                 const BatchProgress& progress, const SolvePassHooks& hooks, SolveReport* report) {
  const ceres::Solver::Options so = SolverOptions(options);
  *report = SolveReport();
  report->linear_solver = std::string("SPARSE_NORMAL_CHOLESKY (") +
                          ceres::SparseLinearAlgebraLibraryTypeToString(
                              so.sparse_linear_algebra_library_type) +
                          ")";
  for (int pass = 0; pass <= options.max_reintegrations; ++pass) {
    ceres::Solver::Summary summary;
    ceres::Solver::Options pass_options = so;
    std::unique_ptr<SolveProgressLines> lines;
    if (progress.solve_lines != nullptr) {
      lines = std::make_unique<SolveProgressLines>(progress, pass + 1, so.max_num_iterations);
      pass_options.callbacks.push_back(lines.get());
    }
    ceres::Solve(pass_options, problem, &summary);
    if (lines) lines->Done(summary);
    ++report->passes;
    report->iterations += static_cast<int>(summary.iterations.size()) - 1;
    if (pass == 0) report->initial_cost = summary.initial_cost;
    report->final_cost = summary.final_cost;
    report->solve_seconds += summary.total_time_in_seconds;
    report->evaluation_seconds +=
        summary.residual_evaluation_time_in_seconds + summary.jacobian_evaluation_time_in_seconds;
    report->linear_solver_seconds += summary.linear_solver_time_in_seconds;
    report->termination = ceres::TerminationTypeToString(summary.termination_type);
    report->brief = summary.BriefReport();
    if (summary.termination_type == ceres::NO_CONVERGENCE) {
      throw InputError(hooks.config_path, "key smoother.max_iterations",
                       "the batch solve did not converge in " +
                           std::to_string(options.max_iterations) + " iterations (pass " +
                           std::to_string(pass + 1) + "): " + summary.message);
    }
    if (summary.termination_type != ceres::CONVERGENCE || !summary.IsSolutionUsable()) {
      throw InputError(hooks.config_path, "",
                       "the batch solve failed (" + report->termination + "): " + summary.message);
    }
    hooks.check();
    // The IMU factors re-integrate themselves inside Evaluate when node i's
    // errors pass the preintegration's threshold (imu_factor.h): the cost
    // then changed during the solve, so solve again until a pass makes no
    // re-integration (at most smoother.max_reintegrations more passes).
    const int total = hooks.reintegrations();
    const int moved = total - report->reintegrations;
    report->reintegrations = total;
    if (moved == 0 || pass == options.max_reintegrations) break;
    VLOG(1) << "batch: " << moved << " IMU re-integrations in pass " << pass + 1;
  }
}

}  // namespace smoother
}  // namespace wheelins
