// The `smoother:` configuration section; keys, units and defaults in
// docs/config.md ("Smoother") and smoother_options.h.
#include "wheelins/smoother/smoother_options.h"

namespace wheelins {
namespace smoother {
namespace {
constexpr double kMaxLossScale = 1e6;
constexpr int kMaxIterations = 100000;
constexpr int kMaxThreads = 256;
constexpr int kMaxReintegrations = 100;
constexpr double kMaxBridgedGap = 1e6;  // [s]
}  // namespace

std::string DecisionsName(Decisions decisions) {
  return decisions == Decisions::kOwn ? "own" : "shared";
}

SmootherOptions ReadSmootherOptions(const ConfigReader& s) {
  SmootherOptions o;
  frontend::RobustLossFromName(s.Choice("loss", "none", frontend::RobustLossNames()), &o.loss);
  o.loss_scale = s.Number("loss_scale", o.loss_scale, 1e-6, kMaxLossScale);
  o.use_rejected_updates = s.Bool("use_rejected_updates", o.use_rejected_updates);
  o.decisions = s.Choice("decisions", "shared", {"shared", "own"}) == "own" ? Decisions::kOwn
                                                                          : Decisions::kShared;
  o.max_iterations = s.Integer("max_iterations", o.max_iterations, 1, kMaxIterations);
  o.threads = s.Integer("threads", o.threads, 1, kMaxThreads);
  o.function_tolerance = s.Number("function_tolerance", o.function_tolerance, 0.0, 1.0);
  o.gradient_tolerance = s.Number("gradient_tolerance", o.gradient_tolerance, 0.0, 1.0);
  o.parameter_tolerance = s.Number("parameter_tolerance", o.parameter_tolerance, 0.0, 1.0);
  o.max_reintegrations =
      s.Integer("max_reintegrations", o.max_reintegrations, 0, kMaxReintegrations);
  o.max_bridged_gap = s.Number("max_bridged_gap", o.max_bridged_gap, 0.0, kMaxBridgedGap);
  o.covariance = s.Choice("std", "covariance", {"covariance", "none"}) == "covariance";
  return o;
}

ceres::Solver::Options SolverOptions(const SmootherOptions& options) {
  ceres::Solver::Options so;
  so.linear_solver_type = ceres::SPARSE_NORMAL_CHOLESKY;
  so.sparse_linear_algebra_library_type =
      ceres::IsSparseLinearAlgebraLibraryTypeAvailable(ceres::SUITE_SPARSE) ? ceres::SUITE_SPARSE
                                                                            : ceres::EIGEN_SPARSE;
  so.max_num_iterations = options.max_iterations;
  // One thread, whatever `threads` says: Ceres' residual evaluation with n
  // threads sums the cost and the gradient per thread over the residual
  // blocks each thread happened to take (ParallelFor's dynamic work blocks),
  // so the cost's last bits depend on the number of threads and on the
  // scheduling (robot-track1 batch: final cost 0x1.73ea659b70e4bp+10 with 1
  // thread, ...e4ep+10 with 2), and with them the trust-region radius, the
  // step, and a convergence test near its tolerance. `threads` is used where
  // the result does not depend on the scheduling: the Jacobian evaluations of
  // the covariances (each entry written in its own place; batch std.txt, the
  // window's std.txt, the calibration's HAC). Issue 21 item 4, docs/config.md.
  so.num_threads = 1;
  so.function_tolerance = options.function_tolerance;
  so.gradient_tolerance = options.gradient_tolerance;
  so.parameter_tolerance = options.parameter_tolerance;
  so.minimizer_progress_to_stdout = false;
  so.logging_type = ceres::SILENT;
  return so;
}

}  // namespace smoother
}  // namespace wheelins
