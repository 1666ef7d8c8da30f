// RunWindow (sliding_window.h): the sliding-window smoother run over a
// whole IMU file, its window options, and its summary and timing texts
// (docs/smoother.md). The window itself is in sliding_window.cc, its
// newest-node covariance in window_covariance.cc.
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
#include "wheelins/estimation/summary.h"
#include "wheelins/smoother/graph_factors.h"
#include "wheelins/smoother/node_factors.h"
#include "wheelins/smoother/preintegration.h"

namespace wheelins {
namespace smoother {
namespace {

constexpr double kMaxWindow = 1e9;      // [s] ("as long as the data")
constexpr int kMaxSolveEvery = 100000;
constexpr int kMaxWindowIterations = 100000;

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

namespace {

std::string Timing(const std::vector<double>& v) {
  const TimingSummary t = SummarizeTimings(v);
  std::ostringstream os;
  os.precision(3);
  os << std::fixed << "mean " << t.mean * 1e3 << " ms, p99 " << t.p99 * 1e3 << " ms, max "
     << t.max * 1e3 << " ms (" << v.size() << ")";
  return os.str();
}

}  // namespace

std::string WindowSummary(const SlidingWindowSmoother& s, const SmootherOptions& o,
                          const WindowOptions& w, std::size_t epochs, std::size_t smoothed) {
  const WindowStats& st = s.stats();
  const frontend::NavigationStats& fs = s.navigation_stats();
  estimation::SummaryWriter text = estimation::SummaryWriter::Run(
      s.run(), "sliding-window smoother, mode " + estimation::ModeName(s.mode()) +
                   ", front end and initial guesses: " + s.navigator_description());
  const auto line = [&text](const char* key, const std::string& value) { text.Line(key, value); };
  text.Span(fs.imu_samples, fs.first_time, fs.last_time);
  std::ostringstream win;
  win << w.window << " s, solved every " << w.solve_every << " node(s), marginalization "
      << (w.marginalization ? "on" : "off (oldest kept node held constant)")
      << (w.first_estimates ? ", first-estimate Jacobians" : "") << ", at most "
      << st.max_window_nodes << " nodes";
  line("window", win.str());
  line("nodes", std::to_string(st.nodes) + " (" + std::to_string(st.gaps) +
                    " IMU intervals with a gap: " + std::to_string(st.gaps - st.splits) +
                    " bridged by gap factors, " + std::to_string(st.splits) + " split)");
  if (o.decisions == Decisions::kOwn) {
    line("decisions", "own: the window's front end on its causal estimate, every measurement "
                      "used (the navigator's state for the initialisation, splits and restarts)");
  }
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
  return text.str();
}

// The wall-clock figures (timing.txt; out of the summary, which is then the
// same in every run of the same data and config).
std::string WindowTiming(const SlidingWindowSmoother& s, const WindowOptions& w, double seconds) {
  estimation::SummaryWriter text = estimation::SummaryWriter::Timing();
  const auto line = [&text](const char* key, const std::string& value) { text.Line(key, value); };
  const WindowStats& st = s.stats();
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
  return text.str();
}

WindowRunResult RunWindow(const ConfigReader& root, const RunConfig& run,
                          const frontend::NavigatorFactory& navigator, const std::string& out_dir,
                          ProgressReporter* progress, const VehicleSink& causal_vehicle,
                          const VehicleSink& smoothed_vehicle,
                          std::vector<std::shared_ptr<frontend::MeasurementSource>> sources) {
  const auto t_start = std::chrono::steady_clock::now();
  const SmootherOptions options = ReadSmootherOptions(root.Child("smoother"));
  const WindowOptions window = ReadWindowOptions(root.Child("smoother"));
  root.CheckNoUnknownKeys();
  // The IMU is streamed (wheelins/core/imu_stream.h) and the outputs are
  // written as they come: with the window's bounded state, memory does not
  // grow with the recording.
  ImuStream imu(run.imu);
  SlidingWindowSmoother smoother(run, navigator, options, window);
  for (auto& source : sources) smoother.AddSource(std::move(source));
  if (smoother.mode() == estimation::Mode::kOdoIns) {
    if (run.odometer_path.empty()) {
      throw InputError(run.config_path, "key odometer.path", "ODO/INS mode needs an odometer file");
    }
    smoother.SetOdometer(ReadOdometer(run.odometer_path));
  }
  WindowRunResult result;
  estimation::RunOutputs outputs(out_dir);
  TrajectoryWriter smoothed(out_dir + "/traj_smoothed.txt", TrajectoryFormat::kWheelInsTraj);
  TrajectoryWriter smoothed_vehicle_file(out_dir + "/vehicle_smoothed.txt",
                                         TrajectoryFormat::kWheelInsTraj);
  smoother.SetCausalSink([&](const estimation::OutputEpoch& e) {
    outputs.Write(e);
    if (causal_vehicle) causal_vehicle(e.vehicle);
  });
  smoother.SetSmoothedSink([&](const estimation::OutputEpoch& e) {
    estimation::CheckPlausibleEpoch(e);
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
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - t_start).count();
  result.summary = WindowSummary(smoother, options, window, outputs.epochs(), smoothed.rows());
  result.timing = WindowTiming(smoother, window, seconds);
  result.label = "smoother " + estimation::ModeName(smoother.mode());
  result.mode = smoother.mode();
  result.events = smoother.events();
  return result;
}

}  // namespace smoother
}  // namespace wheelins
