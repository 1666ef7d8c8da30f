// wheelins_run: runs an estimator over a configured dataset and writes its
// outputs (docs/ekf.md "Running", docs/config.md).
//
//   wheelins_run --config FILE --estimator ekf --output DIR
//
// The config may be the native layout (docs/config.md, with an optional
// `ekf:` section) or an original Wheel-INS YAML as it is (then DIR/traj.txt
// has the original program's columns and frame: origin at the start,
// initial attitude from the data). Outputs (estimation/outputs.h): traj.txt,
// traj_tum.txt, vehicle.txt, vehicle_tum.txt, imuerror.txt, std.txt, and a
// summary printed and written to summary.txt (plus scores.json when the
// config names a truth file: the paper's drift rate and heading errors of
// the vehicle trajectory, evaluation/score.h). The wall-clock figures are
// printed after the summary and written to timing.txt, not to summary.txt,
// so that two runs of the same data and config write byte-identical files
// (docs/formats.md "Reproducible outputs"). Every estimator also writes
// events.csv: the run's gaps, divergences, re-acquisitions, window restarts
// and graph splits with their times (wheelins/core/run_events.h), listed in
// the summary and counted in scores.json.
#include <gflags/gflags.h>
#include <glog/logging.h>

#include "app_flags.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <exception>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <memory>
#include <sstream>
#include <utility>
#include <vector>

#include "wheelins/ekf/navigator.h"
#include "wheelins/core/config.h"
#include "wheelins/core/error.h"
#include "wheelins/core/imu_stream.h"
#include "wheelins/core/io.h"
#include "wheelins/core/output_file.h"
#include "wheelins/core/progress.h"
#include "wheelins/core/run_events.h"
#include "wheelins/ekf/ekf_options.h"
#include "wheelins/estimation/outputs.h"
#include "wheelins/estimation/summary.h"
#include "wheelins/ekf/wheel_ins_filter.h"
#include "wheelins/evaluation/score.h"
#include "wheelins/frontend/registry.h"
#include "wheelins/smoother/sliding_window.h"
#include "wheelins/smoother/batch_smoother.h"
#include "wheelins/smoother/vehicle_batch.h"
#include "wheelins/smoother/vehicle_window.h"
#include "wheelins/ekf/vehicle_ekf.h"
#include "wheelins/estimation/vehicle_geometry.h"
#include "wheelins/core/vehicle_config.h"

DEFINE_string(config, "", "run configuration (native or original Wheel-INS YAML)");
DEFINE_string(estimator, "ekf",
              "estimator: ekf, or batch (the full-batch smoother, smoother/batch_smoother.h), or "
              "smoother (the sliding window, smoother/sliding_window.h)");
DEFINE_string(output, "", "output folder (default: the config's output folder)");
DEFINE_string(progress, "auto", wheelins::apps::kProgressFlagHelp);

namespace {

using namespace wheelins;

// Records of a binary IMU file, the total of the progress report (a text
// file: 0, unknown, only the elapsed time is shown).
double ImuRecordsInFile(const ImuSource& source) {
  const bool binary = source.format == "wheelins_bin" ||
                      (source.format == "auto" && std::filesystem::path(source.path).extension() == ".bin");
  std::error_code error;
  const std::uintmax_t bytes = std::filesystem::file_size(source.path, error);
  return binary && !error ? static_cast<double>(bytes / kWheelInsImuRecordBytes) : 0.0;
}

// The config sections other modules read: the estimators' and those of the
// registered measurement kinds (frontend/registry.h).
std::vector<std::string> ModuleSections() {
  std::vector<std::string> sections = {"ekf", "smoother", "ties"};
  for (const std::string& s : frontend::MeasurementRegistry::Global().sections())
    sections.push_back(s);
  return sections;
}

// `ties:` belongs to a vehicle config (docs/vehicle.md): in a single-IMU
// config nothing would read it.
void RejectVehicleSections(const ConfigReader& root) {
  if (root.Has("ties")) {
    throw root.Error("ties", "the rigid ties of a vehicle config (several IMUs, docs/vehicle.md); "
                             "a single-IMU run has none");
  }
}

// Exit status of a run in which the divergence monitor fired (the outputs
// are written; the summary lists the times).
constexpr int kExitDiverged = 3;

// The estimated gyro axle coupling (ekf/error_state_ekf.h, kNg) with its std.
std::string AxleCouplingText(const ekf::ErrorStateEkf& e) {
  double sd[factors::kNgDim];
  for (int k = 0; k < factors::kNgDim; ++k) {
    sd[k] = std::sqrt(std::max(0.0, e.P()(factors::kNg + k, factors::kNg + k)));
  }
  return estimation::AxleCouplingText(e.layout().coupling, e.errors().ng, sd);
}

std::string Summary(const RunConfig& run, estimation::Mode mode, const ekf::ErrorStateEkf& ekf,
                    const ekf::FilterStats& st, std::size_t epochs) {
  estimation::SummaryWriter w = estimation::SummaryWriter::Run(
      run, "ekf, mode " + ekf::ModeName(mode) + ", " + std::to_string(ekf.layout().dim) +
               " states" + (ekf.layout().has_axle_coupling ? " (21 + gyro axle coupling)" : ""));
  if (ekf.layout().has_axle_coupling) w.Line("gyro axle coupling", AxleCouplingText(ekf));
  w.Span(st.imu_samples, st.first_time, st.last_time);
  w.Line("distance (estimate) [m]", std::to_string(st.distance));
  w.Initialisation(st.alignment);
  const auto counts = [](const ekf::UpdateCounts& c) {
    std::ostringstream s;
    s << c.accepted << " accepted (" << c.forced << " forced after a rejection streak, "
      << c.inflated << " after inflating P";
    if (c.inflated > 0) s << " by up to " << c.max_inflation;
    s << "), " << c.rejected << " rejected by the gate, " << c.degenerate << " degenerate";
    if (c.accepted > 0) s << ", mean NIS " << c.nis_sum / static_cast<double>(c.accepted);
    return s.str();
  };
  w.Line(mode == estimation::Mode::kWheelImu ? "wheel-speed/NHC updates" : "odometer/NHC updates",
         counts(st.wheel));
  w.Line("ZUPT", counts(st.zupt));
  w.Line("ZIHR", counts(st.zihr));
  for (const auto& [kind, c] : st.extension) w.Line(kind->name, counts(c));
  w.Line("gaps", std::to_string(st.gaps) + " (" + std::to_string(st.gap_time) + " s)");
  w.Line("re-acquisitions", std::to_string(st.reacquisitions) +
                                " (attitude about the axle from gravity, speed from the gyro)");
  if (st.Diverged()) {
    std::ostringstream d;
    d << "DIVERGED " << st.divergences.size() << " time(s), recovered by re-initialisation; the "
      << "trajectory is not trustworthy there:";
    for (const ekf::DivergenceEvent& e : st.divergences) {
      d << " t = " << e.t << " s (" << ekf::DivergenceReasonName(e.reason) << ", " << e.value
        << ");";
    }
    w.Line("divergence", d.str() + " exit status " + std::to_string(kExitDiverged));
  } else {
    w.Line("divergence", "none detected");
  }
  w.Line("epochs written", std::to_string(epochs));
  return w.str();
}

// The EKF run's wall-clock time (timing.txt).
std::string EkfTiming(const ekf::FilterStats& st, double seconds) {
  std::ostringstream run_time;
  run_time << seconds << " s (" << static_cast<double>(st.imu_samples) / seconds
           << " IMU samples/s, I/O included)";
  estimation::SummaryWriter w = estimation::SummaryWriter::Timing();
  w.Line("run time", run_time.str());
  return w.str();
}

// The summary, printed and written to summary.txt, and the run's wall-clock
// figures, printed after it and written to timing.txt (they differ from run
// to run; summary.txt and every other output file do not).
void WriteSummary(const std::string& out_dir, const std::string& summary,
                  const std::string& timing) {
  std::cout << summary << timing;
  WriteTextFile(out_dir + "/summary.txt", summary);
  WriteTextFile(out_dir + "/" + kTimingFile, timing);
}

// The run's truth file for scoring (none: path empty): its description
// read once (the point it holds, whether it has a heading) and the options
// of wheelins_score (evaluation::DefaultScoreOptions).
struct TruthScoring {
  // With an absolute aid among the sources (MeasurementKind::absolute, e.g.
  // GNSS) the outputs are in the aid's frame: scored without alignment.
  TruthScoring(const RunConfig& run, const frontend::MeasurementSources& sources)
      : path(run.truth_path) {
    if (path.empty()) return;
    description = ReadTruthDescription(path);
    options = evaluation::DefaultScoreOptions(path, description);
    for (const auto& s : sources) {
      if (s->kind().absolute) options.alignment = evaluation::AlignmentMode::kNone;
    }
  }
  // After the run: the sources' outages (MeasurementSource::Outages) are
  // scored apart, unaligned (scores.json "outages", evaluation/outages.h).
  void ScoreOutages(const frontend::MeasurementSources& sources) {
    options.outages = frontend::SourceOutages(sources);
    options.score_outages = !options.outages.empty();
  }
  bool enabled() const { return !path.empty(); }
  std::string path;
  TruthDescription description;
  evaluation::ScoreOptions options;
};

// The run's events (wheelins/core/run_events.h): written to events.csv in
// the output folder, and their lines for the summary.
std::string EventsText(const RunEvents& events, const std::string& out_dir) {
  WriteRunEvents(out_dir + "/" + kRunEventsFile, events);
  return FormatRunEvents(events);
}

// With a truth file: the scores of the vehicle trajectory and the run's
// events, written to scores.json, and the scores' table for the summary
// (else empty).
std::string ScoresText(const TruthScoring& truth, const evaluation::Scores& scores,
                       const std::string& label, estimation::Mode mode, const std::string& out_dir,
                       const RunEvents& events) {
  if (!truth.enabled()) return "";
  std::string summary = evaluation::FormatTable(scores, label);
  summary += "  (vehicle point of vehicle.txt: " +
             std::string(mode == estimation::Mode::kWheelImu ? "wheel centre" : "odometer point") +
             ", compared with the truth's " + truth.description.point +
             "; the same figures: wheelins_score --estimate " + out_dir +
             "/vehicle.txt --estimate_frame vehicle --truth " + truth.path + ")\n";
  WriteTextFile(out_dir + "/scores.json", evaluation::ToJson(scores, label, &events) + "\n");
  return summary;
}

// The scores of a trajectory held in memory (the batch smoother).
evaluation::Scores ScoreTrajectory(const TruthScoring& truth, const Trajectory& vehicle) {
  return evaluation::Score(vehicle, ReadTruthFile(truth.path), truth.options);
}

// With a truth file, the vehicle epochs of one or more trajectories of the
// run (the sliding window: causal and smoothed) scored as they come, against
// the truth read once, as needed (evaluation::SharedTruthAssociation):
// memory does not grow with the estimates or the truth, only with the
// decimated scored epochs (evaluation::kDefaultScoreInterval) and the lag
// between the trajectories. An estimate the scoring rejects (e.g. not
// finite) ends the scoring, not the run; the error is raised by Finish(),
// after the outputs are written, as for a whole series. Without a truth file
// Add() does nothing.
class StreamingScore {
 public:
  StreamingScore(const TruthScoring& truth, std::size_t trajectories) : truth_(truth) {
    if (!truth.enabled()) return;
    association_ = std::make_unique<evaluation::SharedTruthAssociation>(
        evaluation::OpenTruthSource(truth.path), truth.options.association, trajectories);
  }
  bool enabled() const { return association_ != nullptr; }
  void Add(std::size_t trajectory, const TrajectoryPoint& p) {
    if (!association_ || error_) return;
    try {
      association_->Add(trajectory, p);
    } catch (const InputError&) {
      error_ = std::current_exception();
    }
  }
  // The scores of each trajectory, in order.
  std::vector<evaluation::Scores> Finish() {
    if (error_) std::rethrow_exception(error_);
    std::vector<evaluation::Association> associations = association_->Finish();
    VLOG(1) << truth_.path << ": " << association_->truth_records()
            << " truth records read once, at most " << association_->max_held() << " held";
    std::vector<evaluation::Scores> scores;
    for (evaluation::Association& a : associations)
      scores.push_back(evaluation::Score(std::move(a), truth_.options));
    return scores;
  }

 private:
  const TruthScoring& truth_;
  std::unique_ptr<evaluation::SharedTruthAssociation> association_;
  std::exception_ptr error_;
};

// --estimator smoother (smoother/sliding_window.h): the causal outputs as
// the EKF's, traj_smoothed.txt and vehicle_smoothed.txt; scores.json scores
// the causal vehicle.txt, scores_smoothed.json the smoothed one.
int RunSmoother() {
  const ConfigReader root = ConfigReader::Load(FLAGS_config);
  RejectVehicleSections(root);
  const RunConfig run = LoadRunConfig(root, ModuleSections());
  const std::string out_dir = !FLAGS_output.empty() ? FLAGS_output : run.output_dir;
  if (out_dir.empty()) {
    throw InputError(run.config_path, "key output.dir", "no output folder: give --output DIR");
  }
  const OutputFolderLock lock(out_dir);
  ProgressReporter progress("wheelins_run smoother", ImuRecordsInFile(run.imu),
                            ProgressReporter::ParseStyle(FLAGS_progress));
  // Both vehicle trajectories scored as they come, against one reading of
  // the truth (StreamingScore).
  const frontend::MeasurementSources sources = frontend::OpenSources(root, run);
  TruthScoring truth(run, sources);
  constexpr std::size_t kCausal = 0, kSmoothed = 1;
  StreamingScore score(truth, 2);
  const ekf::EkfOptions front_end = ekf::ReadEkfOptions(root.Child("ekf"));
  const smoother::WindowRunResult r = smoother::RunWindow(
      root, run, front_end, out_dir, &progress,
      [&](const TrajectoryPoint& p) { score.Add(kCausal, p); },
      [&](const TrajectoryPoint& p) { score.Add(kSmoothed, p); }, sources);
  frontend::WriteSourceFiles(sources, out_dir);
  truth.ScoreOutages(sources);
  std::string summary = r.summary + frontend::SourceReports(sources) + EventsText(r.events, out_dir);
  if (score.enabled()) {
    const std::vector<evaluation::Scores> both = score.Finish();
    summary += ScoresText(truth, both[kCausal], r.label + " causal", r.mode, out_dir, r.events);
    const evaluation::Scores& scores = both[kSmoothed];
    summary += evaluation::FormatTable(scores, r.label + " smoothed") +
               "  (smoothed: vehicle_smoothed.txt, scores_smoothed.json)\n";
    WriteTextFile(out_dir + "/scores_smoothed.json",
                  evaluation::ToJson(scores, r.label + " smoothed", &r.events) + "\n");
  }
  WriteSummary(out_dir, summary, r.timing);
  return 0;
}

// A vehicle config (several IMUs, wheelins/core/vehicle_config.h;
// docs/vehicle.md): the wheel IMUs fused, --estimator batch in one graph
// (smoother/vehicle_batch.h), ekf in the stacked EKF (ekf/vehicle_ekf.h),
// smoother in one sliding window (smoother/vehicle_window.h: also each
// wheel's traj_smoothed.txt, vehicle_smoothed.txt, scores_smoothed.json).
// Each wheel's outputs, summary.txt and scores.json (against its own
// wheel's truth) in DIR/<name>/; in DIR the vehicle's summary, vehicle.txt
// (the v origin: rear axle centre) and, with the vehicle's truth, its
// scores.json.
int RunVehicle() {
  const ConfigReader root = ConfigReader::Load(FLAGS_config);
  const VehicleRunConfig vehicle = LoadVehicleRunConfig(root, ModuleSections());
  if (FLAGS_estimator != "batch" && FLAGS_estimator != "ekf" && FLAGS_estimator != "smoother") {
    throw InputError(vehicle.config_path, "--estimator " + FLAGS_estimator,
                     "a vehicle config (several IMUs) runs with --estimator batch, ekf or smoother");
  }
  ekf::EkfOptions options = ekf::ReadEkfOptions(root.Child("ekf"));
  const smoother::SmootherOptions smoother_options =
      smoother::ReadSmootherOptions(root.Child("smoother"));
  const smoother::WindowOptions window_options = smoother::ReadWindowOptions(root.Child("smoother"));
  const smoother::RigidTieOptions ties = smoother::ReadRigidTieOptions(root.Child("ties"));
  std::string notes;
  // A vehicle run estimates every wheel gyro's axle coupling unless the
  // config says otherwise: the ties compare the wheels' attitudes, which the
  // spin-axis column of each gyro's non-orthogonality biases differently
  // (docs/vehicle.md "Measured").
  if (!root.Child("ekf").Has("estimate_gyro_axle_coupling") &&
      options.state_dim == factors::kFull) {
    options.estimate_gyro_axle_coupling = true;
    notes += "  gyro axle coupling: estimated in every wheel chain (the vehicle runs' default; "
             "ekf.estimate_gyro_axle_coupling: false holds it at zero)\n";
  }
  if (root.Has("gnss")) notes += "  gnss: not used by the vehicle runs yet (docs/vehicle.md)\n";
  root.CheckNoUnknownKeys();
  std::vector<smoother::VehicleChainSpec> chains;
  std::vector<ekf::VehicleEkfChain> ekf_chains;
  for (std::size_t i = 0; i < vehicle.imus.size(); ++i) {
    const VehicleImu& imu = vehicle.imus[i];
    if (imu.wheel == VehicleWheel::kBody || IsFrontWheel(imu.wheel)) {
      notes += "  imu " + imu.name + ": " +
               (imu.wheel == VehicleWheel::kBody ? "the chassis IMU" : "a steered front wheel") +
               ", not fused yet (docs/vehicle.md), left out\n";
      continue;
    }
    smoother::VehicleChainSpec c;
    c.name = imu.name;
    c.run = VehicleImuRun(vehicle, i);  // in the vehicle clock
    ekf::EkfOptions resolved = options;
    resolved.mode = ekf::ResolveMode(options, c.run);
    resolved.mode_auto = false;
    c.navigator = frontend::NavigatorFactory(resolved);
    c.p_v_wheel = imu.p_v_wheel;
    ekf_chains.push_back({c.name, c.run, resolved, c.p_v_wheel, false, 0.0});
    chains.push_back(std::move(c));
  }
  const std::string out_dir = !FLAGS_output.empty() ? FLAGS_output : vehicle.shared.output_dir;
  if (out_dir.empty()) {
    throw InputError(vehicle.config_path, "key output.dir", "no output folder: give --output DIR");
  }
  const OutputFolderLock lock(out_dir);
  struct Wheel {
    std::string name, out_dir, summary, label;
    const Trajectory* vehicle = nullptr;
    RunEvents events;
    const Trajectory* smoothed = nullptr;  // the window's smoothed wheel centre
  };
  std::vector<Wheel> wheels;
  std::string summary, timing;
  smoother::VehicleRunResult batch;
  ekf::VehicleEkfResult filter;
  if (FLAGS_estimator == "batch") {
    const ProgressReporter::Style style = ProgressReporter::ParseStyle(FLAGS_progress);
    smoother::BatchProgress progress;
    progress.solve_lines = style == ProgressReporter::Style::kOff ? nullptr : &std::cerr;
    progress.label = "wheelins_run vehicle batch";
    batch = smoother::RunVehicleBatch(chains, smoother_options, ties, out_dir, progress);
    summary = batch.summary;
    timing = batch.timing;
    for (const smoother::VehicleChainOutput& c : batch.chains)
      wheels.push_back({c.name, c.out_dir, c.summary, c.label, &c.vehicle, c.events});
  } else if (FLAGS_estimator == "smoother") {
    batch = smoother::RunVehicleWindow(chains, smoother_options, window_options, ties, out_dir);
    summary = batch.summary;
    timing = batch.timing;
    for (const smoother::VehicleChainOutput& c : batch.chains)
      wheels.push_back(
          {c.name, c.out_dir, c.summary, c.label, &c.vehicle, c.events, &c.vehicle_smoothed});
  } else {
    notes += "  ties: the stacked EKF holds the wheel radii and the track width (estimate_radius_ratio "
             "and track_width_std are the batch's)\n";
    filter = ekf::RunVehicleEkf(ekf_chains, ties, out_dir);
    summary = filter.summary;
    timing = "run time: " + std::to_string(filter.seconds) + " s\n";
    for (const ekf::VehicleEkfChainOutput& c : filter.chains)
      wheels.push_back({c.name, c.out_dir, c.summary, "ekf wheel_imu " + c.name, &c.vehicle, c.events});
  }
  summary += notes;
  std::vector<const Trajectory*> tracks;
  std::vector<Vec3> p_v;
  for (std::size_t i = 0; i < wheels.size(); ++i) {
    const Wheel& w = wheels[i];
    TruthScoring truth(chains[i].run, {});
    std::string wheel_summary = w.summary + EventsText(w.events, w.out_dir);
    if (truth.enabled()) {
      wheel_summary += ScoresText(truth, ScoreTrajectory(truth, *w.vehicle), w.label +
                                  (w.smoothed ? " causal" : ""), estimation::Mode::kWheelImu,
                                  w.out_dir, w.events);
      if (w.smoothed != nullptr) {  // as the single window: scores_smoothed.json
        const evaluation::Scores scores = ScoreTrajectory(truth, *w.smoothed);
        wheel_summary += evaluation::FormatTable(scores, w.label + " smoothed") +
                         "  (smoothed: vehicle_smoothed.txt, scores_smoothed.json)\n";
        WriteTextFile(w.out_dir + "/scores_smoothed.json",
                      evaluation::ToJson(scores, w.label + " smoothed", &w.events) + "\n");
      }
    }
    WriteTextFile(w.out_dir + "/summary.txt", wheel_summary);
    summary += wheel_summary;
    tracks.push_back(w.vehicle);
    p_v.push_back(chains[i].p_v_wheel);
  }
  // The outputs' largest regular spacing: a longer one is a gap of that
  // wheel, where the v origin goes on with the others.
  double max_spacing = options.output_interval;
  for (const smoother::VehicleChainSpec& c : chains) max_spacing = std::max(max_spacing, c.run.imu.max_gap);
  const Trajectory origin = estimation::VehicleOrigin(tracks, p_v, max_spacing);
  WriteTrajectory(out_dir + "/vehicle.txt", origin, TrajectoryFormat::kWheelInsTraj);
  if (!vehicle.shared.truth_path.empty()) {
    TruthScoring truth(vehicle.shared, {});
    const evaluation::Scores scores = ScoreTrajectory(truth, origin);
    const std::string label = FLAGS_estimator + " vehicle (v origin)";
    summary += evaluation::FormatTable(scores, label);
    WriteTextFile(out_dir + "/scores.json", evaluation::ToJson(scores, label, nullptr) + "\n");
  }
  WriteSummary(out_dir, summary, timing);
  return 0;
}

int Run() {
  if (FLAGS_config.empty()) {
    std::cerr << "wheelins_run: --config FILE is required\n";
    return 2;
  }
  if (IsVehicleConfig(FLAGS_config)) return RunVehicle();
  if (FLAGS_estimator == "smoother") return RunSmoother();
  if (FLAGS_estimator != "ekf" && FLAGS_estimator != "batch") {
    std::cerr << "wheelins_run: unknown --estimator '" << FLAGS_estimator
              << "' (available: ekf, batch, smoother)\n";
    return 2;
  }
  const auto t_start = std::chrono::steady_clock::now();
  const ConfigReader root = ConfigReader::Load(FLAGS_config);
  RejectVehicleSections(root);
  const RunConfig run = LoadRunConfig(root, ModuleSections());
  const ekf::EkfOptions options = ekf::ReadEkfOptions(root.Child("ekf"));
  // Read (and so checked) for either estimator.
  const smoother::SmootherOptions smoother_options =
      smoother::ReadSmootherOptions(root.Child("smoother"));
  smoother::ReadWindowOptions(root.Child("smoother"));  // the window keys: checked here too
  // The sources of the registered measurement kinds the config has
  // (frontend/registry.h), for either estimator.
  const frontend::MeasurementSources sources = frontend::OpenSources(root, run);
  root.CheckNoUnknownKeys();
  const estimation::Mode mode = ekf::ResolveMode(options, run);
  ekf::EkfOptions resolved = options;
  resolved.mode = mode;
  resolved.mode_auto = false;

  const std::string out_dir = !FLAGS_output.empty() ? FLAGS_output : run.output_dir;
  if (out_dir.empty()) {
    throw InputError(run.config_path, "key output.dir", "no output folder: give --output DIR");
  }
  // One run at a time per output folder (output_file.h); held to the end.
  const OutputFolderLock lock(out_dir);
  TruthScoring truth(run, sources);
  if (FLAGS_estimator == "batch") {
    const ProgressReporter::Style style = ProgressReporter::ParseStyle(FLAGS_progress);
    ProgressReporter front_end("wheelins_run batch front end", ImuRecordsInFile(run.imu), style);
    smoother::BatchProgress progress;
    progress.front_end = &front_end;
    progress.solve_lines = style == ProgressReporter::Style::kOff ? nullptr : &std::cerr;
    progress.label = "wheelins_run batch";
    const smoother::BatchRunResult batch =
        smoother::RunBatch(run, options, smoother_options, out_dir, progress, sources);
    frontend::WriteSourceFiles(sources, out_dir);
    truth.ScoreOutages(sources);
    std::string summary =
        batch.summary + frontend::SourceReports(sources) + EventsText(batch.events, out_dir);
    if (truth.enabled())
      summary += ScoresText(truth, ScoreTrajectory(truth, batch.vehicle), batch.label, batch.mode,
                            out_dir, batch.events);
    WriteSummary(out_dir, summary, batch.timing);
    return 0;
  }
  // The IMU is streamed (imu_stream.h): memory does not grow with the
  // recording's length.
  ImuStream imu(run.imu);
  ekf::WheelInsFilter filter(run, resolved);
  for (const auto& source : sources) filter.AddSource(source);
  if (mode == estimation::Mode::kOdoIns) {
    if (run.odometer_path.empty()) {
      throw InputError(run.config_path, "key odometer.path", "ODO/INS mode needs an odometer file");
    }
    filter.SetOdometer(ReadOdometer(run.odometer_path));
  }
  estimation::RunOutputs outputs(out_dir);
  StreamingScore score(truth, 1);
  filter.SetEpochCallback([&](const ekf::WheelInsFilter& f) {
    outputs.Write(ekf::FilterEpoch(f));
    score.Add(0, f.Vehicle());
  });
  ImuSample sample;
  bool after_gap = false;
  ProgressReporter progress("wheelins_run " + FLAGS_estimator, ImuRecordsInFile(run.imu),
                            ProgressReporter::ParseStyle(FLAGS_progress));
  while (imu.Next(&sample, &after_gap)) {
    filter.AddImu(sample, after_gap);
    progress.Update(static_cast<double>(imu.samples() + imu.dropped()));
  }
  progress.Finish();
  filter.Finish();
  outputs.Close();
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - t_start).count();

  const RunEvents events = MergeRunEvents(filter.stats().events, {});  // in time order
  frontend::WriteSourceFiles(sources, out_dir);
  truth.ScoreOutages(sources);
  std::string summary = Summary(run, mode, filter.ekf(), filter.stats(), outputs.epochs()) +
                        frontend::SourceReports(sources) + EventsText(events, out_dir);
  if (score.enabled()) {
    summary += ScoresText(truth, score.Finish().front(), "ekf " + ekf::ModeName(mode), mode,
                          out_dir, events);
  }
  WriteSummary(out_dir, summary, EkfTiming(filter.stats(), seconds));
  if (filter.stats().Diverged()) {
    std::cerr << "wheelins_run: the EKF DIVERGED " << filter.stats().divergences.size()
              << " time(s) (see the summary); exit status " << kExitDiverged << "\n";
    return kExitDiverged;
  }
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  return wheelins::apps::RunMain(
      "wheelins_run", "wheelins_run --config FILE --estimator ekf|smoother|batch --output DIR", argc,
      argv, Run);
}
