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
#include "wheelins/gnss/gnss_source.h"
#include "wheelins/smoother/calibration.h"
#include "wheelins/smoother/smoother_options.h"

DEFINE_string(config, "", "run configuration (native or original Wheel-INS YAML)");
DEFINE_string(reference, "",
              "the reference: the wheel centre's trajectory (TUM 't x y z qx qy qz qw', local NED "
              "axes, any origin, or the project's truth file) or the GNSS antenna's fixes (the "
              "KF-GINS file 't lat lon h std_n std_e std_d', 7 or 13 columns, e.g. a WID import's "
              "gnss.txt); empty: self-calibration from the data alone");
DEFINE_string(reference_format, "auto",
              "auto (the truth file by its '# wheelins-truth' line, else by the first data line's "
              "field count: 8 TUM, 7 or 13 GNSS), truth, tum or gnss");
DEFINE_string(antenna_lever_arm, "",
              "GNSS reference: the antenna from the wheel centre in v 'x,y,z' [m] (forward, right, "
              "down); default the config's gnss.lever_arm, else 0,0,0");
DEFINE_bool(estimate_antenna_lever_arm, false,
            "GNSS reference: estimate the antenna lever arm (starting from the value above)");
DEFINE_bool(estimate_time_offset, false,
            "also estimate the reference clock's offset (reference time + t_d = IMU time)");
DEFINE_bool(align_guess, true,
            "with a reference: move the front end's (drifting) nodes onto the reference before "
            "the solve (docs/calibration.md); false: solve from the front end's nodes");
DEFINE_bool(gnss_front_end, true,
            "GNSS reference: the EKF front end applies the fixes as position updates (its "
            "starting guess does not drift); false: it does not (a drifting guess, for "
            "comparison)");
DEFINE_double(reference_std, 0.02,
              "reference position noise per axis [m]; a GNSS reference takes its file's std "
              "columns unless this flag is given");
DEFINE_string(output, "", "output folder (calibration.json, calibrated.yaml)");
DEFINE_string(progress, "auto", wheelins::apps::kProgressFlagHelp);

namespace {

// The GNSS reference (calibration.h step 3g) of --reference: the antenna
// lever arm from the flag, else the config's gnss.lever_arm; the origin of
// n the config's gnss.origin, else the first fix.
wheelins::smoother::GnssReference OpenGnssReference(const wheelins::ConfigReader& root,
                                                    const wheelins::RunConfig& run) {
  using namespace wheelins;
  smoother::GnssReference g;
  const ConfigReader section = root.Child("gnss");
  g.lever_arm_v = section.Vector3("lever_arm", Vec3::Zero(), -100.0, 100.0);
  if (!FLAGS_antenna_lever_arm.empty()) {
    g.lever_arm_v = apps::ParseVec3(FLAGS_antenna_lever_arm, "antenna_lever_arm");
  }
  g.estimate_lever_arm = FLAGS_estimate_antenna_lever_arm;
  Geodetic origin;
  if (section.Has("origin")) {
    const Vec3 o = section.Vector3("origin");
    origin = Geodetic{o.x() * kDegToRad, o.y() * kDegToRad, o.z()};
  }
  for (const std::string& key : section.Keys()) section.Ignore(key);  // wheelins_run's
  if (!gflags::GetCommandLineFlagInfoOrDie("reference_std").is_default) g.sigma = FLAGS_reference_std;
  // Its span against the IMU's: checked by the calibration (step 1).
  g.source = gnss::OpenGnssFile(FLAGS_reference, g.lever_arm_v,
                                section.Has("origin") ? &origin : nullptr, run, &g.track);
  return g;
}

int Run() {
  if (FLAGS_config.empty() || FLAGS_output.empty()) {
    std::cerr << "wheelins_calibrate: --config and --output are required\n";
    return 2;
  }
  using namespace wheelins;
  const ConfigReader root = ConfigReader::Load(FLAGS_config);
  // gnss: the GNSS measurement's section (wheelins_import_wid writes it):
  // its lever_arm and origin serve a GNSS reference, its file is not used.
  const RunConfig run = LoadRunConfig(root, {"ekf", "smoother", "calibration", "gnss"});
  const ekf::EkfOptions ekf_options = ekf::ReadEkfOptions(root.Child("ekf"));
  const smoother::SmootherOptions smoother_options =
      smoother::ReadSmootherOptions(root.Child("smoother"));
  smoother::CalibrationOptions options =
      smoother::ReadCalibrationOptions(root.Child("calibration"));
  options.estimate_time_offset = FLAGS_estimate_time_offset;
  options.reference_sigma = FLAGS_reference_std;
  options.align_guess = FLAGS_align_guess;
  options.gnss_front_end_updates = FLAGS_gnss_front_end;
  if (!(options.reference_sigma > 0.0)) {
    throw InputError("--reference_std", "", "must be > 0");
  }
  smoother::ReferenceFormat format =
      smoother::ParseReferenceFormat(FLAGS_reference_format, "--reference_format");
  if (!FLAGS_reference.empty() && format == smoother::ReferenceFormat::kAuto) {
    format = smoother::DetectReferenceFormat(FLAGS_reference);
  }
  const bool gnss_reference = !FLAGS_reference.empty() && format == smoother::ReferenceFormat::kGnss;
  TruthSeries reference;
  if (!FLAGS_reference.empty() && !gnss_reference) {
    reference = smoother::ReadWheelCentreReference(FLAGS_reference);
  }
  const ProgressReporter::Style style = ProgressReporter::ParseStyle(FLAGS_progress);
  const ImuData imu = ReadImu(run.imu);
  smoother::GnssReference gnss;
  if (gnss_reference) gnss = OpenGnssReference(root, run);
  root.CheckNoUnknownKeys();
  // The EKF front end over the samples, then a line per solver iteration.
  ProgressReporter front_end("wheelins_calibrate front end", static_cast<double>(imu.samples.size()),
                             style);
  smoother::BatchProgress progress;
  progress.front_end = &front_end;
  progress.solve_lines = style == ProgressReporter::Style::kOff ? nullptr : &std::cerr;
  progress.label = "wheelins_calibrate";
  const smoother::CalibrationResult result =
      gnss_reference
          ? smoother::Calibrate(run, ekf_options, smoother_options, options, imu, gnss,
                                FLAGS_reference, progress)
          : smoother::Calibrate(run, ekf_options, smoother_options, options, imu,
                                FLAGS_reference.empty() ? nullptr : &reference, FLAGS_reference,
                                progress);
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
