// wheelins_calibrate: offline calibration of the wheel IMU's installation
// (mount pitch/heading, lever arm, wheel radius, optionally the reference's
// time offset) with the full-batch smoother, smoother/calibration.h and
// docs/calibration.md. Thin front end: reads the config (native or original
// layout), the IMU data and the optional reference, writes
// DIR/calibration.json and DIR/calibrated.yaml (and the wall-clock figures
// to DIR/timing.txt).
// Frames, signs, units: wheelins/core/conventions.h.
#include <gflags/gflags.h>
#include <glog/logging.h>

#include <filesystem>
#include <iostream>
#include <sstream>

#include "app_flags.h"
#include "wheelins/ekf/navigator.h"
#include "wheelins/core/config.h"
#include "wheelins/core/error.h"
#include "wheelins/core/io.h"
#include "wheelins/core/output_file.h"
#include "wheelins/core/progress.h"
#include "wheelins/ekf/ekf_options.h"
#include "wheelins/smoother/calibration.h"
#include "wheelins/smoother/smoother_options.h"

DEFINE_string(config, "", "run configuration (native or original Wheel-INS YAML)");
DEFINE_string(reference, "",
              "wheel-centre reference: TUM 't x y z qx qy qz qw' (local NED axes, any origin) or "
              "the project's truth file (auto-detected by its '# wheelins-truth' line); empty: "
              "self-calibration from the data alone");
DEFINE_bool(estimate_time_offset, false,
            "also estimate the reference clock's offset (reference time + t_d = IMU time)");
DEFINE_bool(align_guess, true,
            "with a reference: move the front end's (drifting) nodes onto the reference before "
            "the solve (docs/calibration.md); false: solve from the front end's nodes");
DEFINE_double(reference_std, 0.02, "reference position noise per axis [m]");
DEFINE_string(output, "", "output folder (calibration.json, calibrated.yaml)");
DEFINE_string(progress, "auto", wheelins::apps::kProgressFlagHelp);

namespace {

int Run() {
  if (FLAGS_config.empty() || FLAGS_output.empty()) {
    std::cerr << "wheelins_calibrate: --config and --output are required\n";
    return 2;
  }
  using namespace wheelins;
  const ConfigReader root = ConfigReader::Load(FLAGS_config);
  // gnss: the GNSS measurement's section (wheelins_import_wid writes it), not used here.
  const RunConfig run = LoadRunConfig(root, {"ekf", "smoother", "calibration", "gnss"});
  const ekf::EkfOptions ekf_options = ekf::ReadEkfOptions(root.Child("ekf"));
  const smoother::SmootherOptions smoother_options =
      smoother::ReadSmootherOptions(root.Child("smoother"));
  smoother::CalibrationOptions options =
      smoother::ReadCalibrationOptions(root.Child("calibration"));
  root.CheckNoUnknownKeys();
  options.estimate_time_offset = FLAGS_estimate_time_offset;
  options.reference_sigma = FLAGS_reference_std;
  options.align_guess = FLAGS_align_guess;
  if (!(options.reference_sigma > 0.0)) {
    throw InputError("--reference_std", "", "must be > 0");
  }
  TruthSeries reference;
  if (!FLAGS_reference.empty()) reference = smoother::ReadWheelCentreReference(FLAGS_reference);
  const ProgressReporter::Style style = ProgressReporter::ParseStyle(FLAGS_progress);
  const ImuData imu = ReadImu(run.imu);
  // The EKF front end over the samples, then a line per solver iteration.
  ProgressReporter front_end("wheelins_calibrate front end", static_cast<double>(imu.samples.size()),
                             style);
  smoother::BatchProgress progress;
  progress.front_end = &front_end;
  progress.solve_lines = style == ProgressReporter::Style::kOff ? nullptr : &std::cerr;
  progress.label = "wheelins_calibrate";
  const smoother::CalibrationResult result = smoother::Calibrate(
      run, ekf_options, smoother_options, options, imu,
      FLAGS_reference.empty() ? nullptr : &reference, FLAGS_reference, progress);
  std::filesystem::create_directories(FLAGS_output);
  const std::string json = smoother::CalibrationJson(result);
  WriteTextFile(FLAGS_output + "/calibration.json", json);  // checked (output_file.h)
  smoother::WriteCalibratedConfig(run, result, FLAGS_output + "/calibrated.yaml");
  // The wall-clock figures: out of calibration.json, which is then the same
  // in every run of the same data and config (docs/formats.md "Reproducible
  // outputs").
  std::ostringstream timing;
  timing << "wheelins_calibrate timing (wall clock, differs from run to run)\n"
         << "  solve time [s]: " << result.solve_seconds << "\n"
         << "  covariance time [s]: " << result.covariance_seconds << "\n";
  WriteTextFile(FLAGS_output + "/" + kTimingFile, timing.str());
  LOG(INFO) << "calibration: solve " << result.solve_seconds << " s, covariance "
            << result.covariance_seconds << " s (" << FLAGS_output << "/" << kTimingFile << ")";
  std::cout << json;
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  return wheelins::apps::RunMain(
      "wheelins_calibrate", "wheelins_calibrate --config FILE [--reference FILE] --output DIR", argc,
      argv, Run);
}
