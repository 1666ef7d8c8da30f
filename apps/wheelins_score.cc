// wheelins_score: scores a trajectory against truth and prints the table of
// wheelins/evaluation/score.h (the paper's drift rate, horizontal RMS / MAX /
// final error, vehicle heading RMS / MAX, KITTI segment drift).
//
//   wheelins_score --estimate traj.txt --truth truth.txt [--align start]
//                  [--estimate_frame imu --config run.yaml] [--json out.json]
//                  [--csv table.csv --label run1] [--events auto|none|events.csv]
//                  [--outages gnss_outages.txt]
//
// Files (readers of wheelins/core/io.h, docs/formats.md):
//   --estimate_format auto|traj|tum: auto reads the first data line: 10
//     columns = Wheel-INS traj.txt (t, x y z, vx vy vz, roll pitch yaw deg),
//     8 = TUM (t x y z qx qy qz qw); anything else is an error.
//   --truth_format auto|truth|nav: auto = the project's truth file when its
//     first line is "# wheelins-truth", else the i2Nav .nav layout.
//     Both trajectories must be in the same n frame (NED); the default
//     alignment (--align auto = evaluation::DefaultScoreOptions, the one
//     wheelins_run uses) is start when the truth has a heading: the start
//     position and heading from the reference, so an n origin elsewhere is
//     no problem; without a heading (a truth file with "# heading: none",
//     e.g. a GNSS antenna track) it is none, and heading is not scored.
// Which point is compared (see association.h): the estimate's positions
//   (optionally moved by --lever_arm, in the estimate's frame x:
//   p + C_n_x l_x) against the truth's point p_wheel_n (--truth_point wheel,
//   the default: the wheel centre, or what the file's "# point:" line names,
//   e.g. the GNSS antenna) or the truth's IMU position (--truth_point imu). For a
//   Wheel-IMU trajectory either pass its lever arm (IMU -> wheel centre, as
//   WheelLA) or compare with the truth's IMU.
// Vehicle heading of the estimate (--estimate_frame):
//   imu      (default; Wheel-INS traj.txt describes the IMU) the attitude is
//            a Wheel-IMU's C_n_b; the vehicle heading is recovered with
//            WheelImuVehicleHeading and the installation of --config (axle
//            direction, mounting angles) or of --axle right|left with zero
//            mounting angles.
//   vehicle  the attitude is the vehicle's C_n_v (or a body IMU aligned
//            with the vehicle).
// Run events (--events, wheelins/core/run_events.h): the run's gaps,
//   divergences, re-acquisitions, window restarts and graph splits with
//   their times, from wheelins_run's events.csv (auto: the one in the folder
//   of --estimate, when there is one), are printed after the table and put
//   into --json as "events" (counts by kind and the list).
// GNSS outages (--outages, the outage file a GNSS-aided run writes,
//   wheelins/core/outage_schedule.h): per outage the largest horizontal
//   error, the error at its end and the distance driven in it, their RMS /
//   max and sum(largest) / sum(distance), and the horizontal and heading
//   RMS outside the outages (evaluation/outages.h), printed after the table,
//   put into --json as "outages" and into --csv as outage_* columns. They are
//   scored on the estimate as written (not aligned, whatever --align): a
//   GNSS-aided estimate is in the truth's absolute frame.
// Exit status: 0 on success, 1 on bad input (the message names the file,
// the record and the key), 2 on bad flags.
#include <gflags/gflags.h>
#include <glog/logging.h>

#include "app_flags.h"

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <sstream>
#include <string>
#include <vector>

#include "wheelins/core/config.h"
#include "wheelins/core/error.h"
#include "wheelins/core/io.h"
#include "wheelins/core/outage_schedule.h"
#include "wheelins/core/output_file.h"
#include "wheelins/core/run_events.h"
#include "wheelins/evaluation/score.h"

DEFINE_string(estimate, "", "trajectory to score (Wheel-INS traj.txt or TUM)");
DEFINE_string(truth, "", "truth file (project truth format or i2Nav .nav)");
DEFINE_string(estimate_format, "auto", "auto | traj | tum");
DEFINE_string(truth_format, "auto", "auto | truth | nav");
DEFINE_string(estimate_frame, "imu", "frame the estimate's attitude describes: imu | vehicle");
DEFINE_string(config, "", "run config (native or original Wheel-INS YAML) giving the "
                          "installation for --estimate_frame imu");
DEFINE_string(axle, "right", "axle direction when no --config: right | left");
DEFINE_string(truth_point, "wheel", "truth point compared: wheel (p_wheel_n: the wheel centre, or "
                                    "the point the truth file names) | imu");
DEFINE_string(lever_arm, "", "x,y,z [m] in the estimate's frame added to its positions; "
                             "'config' = the lever arm of --config");
DEFINE_string(align, "auto", "auto (start when the truth has a heading, else none; "
                             "wheelins_run's default too) | none | start (paper: start "
                             "position and heading from the "
                              "reference) | yaw (fit about the start) | se3 (Umeyama fit)");
DEFINE_double(increment, 100.0, "drift-rate distance increment l [m]");
DEFINE_double(kitti_step, 10.0, "KITTI start epochs every this distance [m]");
DEFINE_int32(kitti_step_frames, 0, "> 0: KITTI start epochs every N epochs instead");
DEFINE_double(max_truth_gap, 1.0, "truth intervals longer than this [s] are not interpolated");
DEFINE_double(min_interval, wheelins::evaluation::kDefaultScoreInterval,
              "score estimate epochs at least this far apart [s] (0: every epoch; the default "
              "is wheelins_run's)");
DEFINE_string(json, "", "write the figures as JSON to this file");
DEFINE_string(csv, "", "append a row of figures to this CSV file (header if new)");
DEFINE_string(label, "", "name of the run in the outputs (default: the estimate path)");
DEFINE_string(outages, "",
              "GNSS outage file (a run's gnss_outages.txt: '#' comments, \"start end\" [s] a "
              "line): score the outages (not aligned; \"outages\" in --json, outage_* in --csv)");
DEFINE_string(events, "auto",
              "the run's events file (wheelins_run's events.csv) put into --json: auto = "
              "events.csv next to --estimate when there is one | none | a path");

namespace {

using namespace wheelins;
using namespace wheelins::evaluation;

constexpr int kExitBadFlags = 2;
constexpr std::size_t kVectorFields = 3;

// Fields of the first data line (not blank, not a '#' comment): whitespace
// and/or comma separated, as io.h's text files.
std::size_t FirstDataLineColumns(const std::string& path, std::size_t* line_number) {
  std::ifstream in(path);
  if (!in) throw InputError(path, "", "cannot open the file");
  std::string line;
  *line_number = 0;
  while (std::getline(in, line)) {
    ++*line_number;
    const std::size_t hash = line.find('#');
    if (hash != std::string::npos) line.erase(hash);
    for (char& c : line)
      if (c == ',') c = ' ';
    std::istringstream fields(line);
    std::size_t n = 0;
    std::string f;
    while (fields >> f) ++n;
    if (n > 0) return n;
  }
  throw InputError(path, "", "no data line");
}

TrajectoryFormat EstimateFormat(const std::string& path) {
  if (FLAGS_estimate_format != "auto") return ParseTrajectoryFormat(FLAGS_estimate_format, path);
  std::size_t line = 0;
  const std::size_t n = FirstDataLineColumns(path, &line);
  if (n == kWheelInsTrajColumns) return TrajectoryFormat::kWheelInsTraj;
  if (n == kTumColumns) return TrajectoryFormat::kTum;
  throw InputError(path, "line " + std::to_string(line),
                   std::to_string(n) + " columns: neither Wheel-INS traj.txt (" +
                       std::to_string(kWheelInsTrajColumns) + ") nor TUM (" +
                       std::to_string(kTumColumns) + "); set --estimate_format");
}

TruthSeries ReadTruthFile(const std::string& path) {
  std::string format = FLAGS_truth_format;
  if (format == "auto") {
    std::ifstream in(path);
    if (!in) throw InputError(path, "", "cannot open the file");
    std::string first;
    std::getline(in, first);
    format = first.rfind("# wheelins-truth", 0) == 0 ? "truth" : "nav";
  }
  if (format == "truth") return ReadTruth(path);
  if (format == "nav") return ReadI2NavReference(path).records;
  throw InputError("--truth_format", "", "'" + format + "': expected auto, truth or nav");
}

Vec3 ParseVector(const std::string& text, const std::string& flag) {
  std::string s = text;
  for (char& c : s)
    if (c == ',') c = ' ';
  std::istringstream in(s);
  Vec3 v;
  for (std::size_t i = 0; i < kVectorFields; ++i)
    if (!(in >> v[i])) throw InputError(flag, "", "'" + text + "': expected x,y,z in m");
  std::string rest;
  if (in >> rest) throw InputError(flag, "", "'" + text + "': expected exactly 3 numbers");
  return v;
}

// A file flag that names a folder is an error naming the flag and the path.
void RequireNotFolder(const std::string& flag, const std::string& path) {
  std::error_code ec;
  if (!path.empty() && std::filesystem::is_directory(path, ec)) {
    throw InputError(flag, "", "'" + path + "' is a folder, not a file");
  }
}

// The events file of --events ("" for none).
std::string EventsPath() {
  if (FLAGS_events == "none") return "";
  if (FLAGS_events != "auto") {
    RequireNotFolder("--events", FLAGS_events);
    if (!std::filesystem::exists(FLAGS_events)) {
      throw InputError("--events", "", "'" + FLAGS_events + "' does not exist");
    }
    return FLAGS_events;
  }
  const std::filesystem::path next_to =
      std::filesystem::path(FLAGS_estimate).parent_path() / kRunEventsFile;
  std::error_code ec;
  return std::filesystem::is_regular_file(next_to, ec) ? next_to.string() : "";
}

int Run() {
  if (FLAGS_estimate.empty() || FLAGS_truth.empty()) {
    std::cerr << "wheelins_score: --estimate and --truth are required (--help)\n";
    return kExitBadFlags;
  }
  RequireNotFolder("--estimate", FLAGS_estimate);
  RequireNotFolder("--truth", FLAGS_truth);
  RequireNotFolder("--config", FLAGS_config);
  // The defaults wheelins_run uses too (evaluation/score.h).
  const TruthDescription truth_description = ReadTruthDescription(FLAGS_truth);
  ScoreOptions options = DefaultScoreOptions(FLAGS_truth, truth_description);
  AssociationOptions& assoc = options.association;
  assoc.estimate_name = FLAGS_estimate;
  assoc.truth_name = FLAGS_truth;
  assoc.max_truth_gap = FLAGS_max_truth_gap;
  if (!(FLAGS_min_interval >= 0.0))
    throw InputError("--min_interval", "", "must be >= 0 [s], got " + std::to_string(FLAGS_min_interval));
  assoc.min_interval = FLAGS_min_interval;
  if (FLAGS_truth_point == "wheel") {
    assoc.truth_point = TruthPoint::kWheelCentre;
  } else if (FLAGS_truth_point == "imu") {
    assoc.truth_point = TruthPoint::kImu;
  } else {
    throw InputError("--truth_point", "", "'" + FLAGS_truth_point + "': expected wheel or imu");
  }

  WheelInstallation installation;
  if (!FLAGS_config.empty()) {
    // Only the installation is read; gnss is the GNSS measurement's section.
    installation = LoadRunConfig(FLAGS_config, {"ekf", "smoother", "simulator", "evaluation", "gnss"})
                       .installation;
  } else if (FLAGS_axle == "left") {
    installation.axle = AxleDirection::kLeft;
  } else if (FLAGS_axle != "right") {
    throw InputError("--axle", "", "'" + FLAGS_axle + "': expected right or left");
  }
  if (FLAGS_estimate_frame == "imu") {
    assoc.vehicle_heading = [installation](const TrajectoryPoint& p) {
      return WheelImuVehicleHeading(p.q_n_x, installation);
    };
  } else if (FLAGS_estimate_frame != "vehicle") {
    throw InputError("--estimate_frame", "",
                     "'" + FLAGS_estimate_frame + "': expected imu or vehicle");
  }
  if (FLAGS_lever_arm == "config") {
    if (FLAGS_config.empty()) throw InputError("--lever_arm", "", "'config' needs --config");
    assoc.lever_arm_x = installation.lever_arm_b;
  } else if (!FLAGS_lever_arm.empty()) {
    assoc.lever_arm_x = ParseVector(FLAGS_lever_arm, "--lever_arm");
  }
  if (!FLAGS_outages.empty()) {
    RequireNotFolder("--outages", FLAGS_outages);
    options.score_outages = true;
    options.outages = ReadOutageFile(FLAGS_outages);
  }
  if (FLAGS_align != "auto") options.alignment = ParseAlignmentMode(FLAGS_align, "--align");
  options.drift_increment = FLAGS_increment;
  options.kitti.step_distance = FLAGS_kitti_step;
  options.kitti.step_frames = FLAGS_kitti_step_frames;

  const Trajectory estimate = ReadTrajectory(FLAGS_estimate, EstimateFormat(FLAGS_estimate));
  const TruthSeries truth = ReadTruthFile(FLAGS_truth);
  const Scores scores = Score(estimate, truth, options);
  const std::string label = FLAGS_label.empty() ? FLAGS_estimate : FLAGS_label;
  const std::string events_path = EventsPath();
  const RunEvents events = events_path.empty() ? RunEvents() : ReadRunEvents(events_path);

  std::cout << FormatTable(scores, label);
  std::cout << "  (estimate frame " << FLAGS_estimate_frame << ", compared with the truth's "
            << (assoc.truth_point == TruthPoint::kImu ? std::string("IMU")
                                                      : truth_description.point)
            << (assoc.lever_arm_x.isZero() ? "" : ", estimate moved by the lever arm") << ")\n";

  // Checked writes (output_file.h): a full disk is an error naming the file.
  if (!events_path.empty()) std::cout << "  (" << events_path << ")\n" << FormatRunEvents(events);
  if (!FLAGS_json.empty()) {
    WriteTextFile(FLAGS_json,
                  ToJson(scores, label, events_path.empty() ? nullptr : &events) + "\n");
  }
  if (!FLAGS_csv.empty()) {
    const std::string header = CsvHeader(options.score_outages);
    bool need_header = true;
    {
      std::ifstream existing(FLAGS_csv);
      need_header = !existing || existing.peek() == std::ifstream::traits_type::eof();
      std::string first;
      // Rows with and without outage_* columns do not share a table.
      if (!need_header && std::getline(existing, first) && first != header)
        throw InputError(FLAGS_csv, "line 1",
                         "the header is not this row's (" +
                             std::string(options.score_outages ? "with" : "without") +
                             " --outages' outage_* columns); append to another file");
    }
    WriteTextFile(FLAGS_csv, (need_header ? header + "\n" : std::string()) +
                                 CsvRow(scores, label) + "\n",
                  /*append=*/true);
  }
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  return wheelins::apps::RunMain(
      "wheelins_score",
      "wheelins_score --estimate traj.txt --truth truth.txt [flags]: the paper's drift rate, "
      "RMS, heading and KITTI errors of a trajectory against truth",
      argc, argv, Run);
}
