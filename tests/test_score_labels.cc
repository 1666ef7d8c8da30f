// What wheelins_score says it compared (issue 12, failure 6): the point the
// truth file names (a WID import's truth is the GNSS antenna, not a wheel
// centre), no heading figures when the truth has no heading, and the same
// default alignment as wheelins_run (evaluation::DefaultScoreOptions).
#include <gtest/gtest.h>

#include <cstdlib>
#include <fstream>
#include <sstream>
#include <string>

#include "wheelins/core/io.h"
#include "wheelins/evaluation/score.h"
#include "support/run_program.h"
#include "support/test_temp_path.h"

namespace wheelins {
namespace {

// Files of the running test alone (tests run in parallel processes).
std::string TempPath(const std::string& name) { return test::TestTempPath(name); }

// An antenna track with a course over ground that is not a heading: the
// estimate's attitude is 60 deg off it.
TruthSeries AntennaTrack() {
  TruthSeries truth(201);
  for (std::size_t i = 0; i < truth.size(); ++i) {
    TruthRecord& r = truth[i];
    r.t = 0.2 * i;
    r.distance = 2.0 * r.t;
    r.p_wheel_n = Vec3(r.distance, 0.0, 0.0);
    r.v_wheel_n = Vec3(2.0, 0.0, 0.0);
    r.rpy_vehicle = Vec3(0.0, 0.0, 0.0);
    const double nan = std::nan("");
    r.rpy_imu = Vec3(nan, nan, nan);
    r.p_imu_n = Vec3(nan, nan, nan);
  }
  return truth;
}

// The truth file with the description lines after its first line, written
// as text (the layout of docs/formats.md).
std::string WriteDescribedTruth(const TruthSeries& truth) {
  const std::string path = TempPath("truth.txt");
  WriteTruth(path, truth);
  std::ifstream in(path);
  std::string first, rest;
  std::getline(in, first);
  std::stringstream ss;
  ss << in.rdbuf();
  in.close();
  std::ofstream(path) << first << "\n# point: GNSS antenna\n# heading: none\n" << ss.str();
  return path;
}

std::string RunScore(const std::string& args) {
  const test::ProgramResult r = test::RunProgram(std::string(WHEELINS_SCORE_BIN) + " " + args);
  EXPECT_EQ(r.status, 0) << args << ":\n" << r.output;
  return r.output;
}

TEST(ScoreLabels, AntennaTruthWithoutHeading) {
  const TruthSeries truth = AntennaTrack();
  const std::string truth_path = WriteDescribedTruth(truth);
  Trajectory est;
  for (const TruthRecord& r : truth) {
    TrajectoryPoint p;
    p.t = r.t;
    p.p_n = 1.01 * r.p_wheel_n;
    p.v_n = r.v_wheel_n;
    p.q_n_x = QuatFromEuler(Vec3(0.0, 0.0, 60.0 * kDegToRad));
    est.push_back(p);
  }
  const std::string est_path = TempPath("vehicle.txt");
  WriteTrajectory(est_path, est, TrajectoryFormat::kWheelInsTraj);
  const std::string json = TempPath("scores.json");
  const std::string out = RunScore("--estimate " + est_path + " --truth " + truth_path +
                              " --estimate_frame vehicle --json " + json);
  EXPECT_NE(out.find("compared with the truth's GNSS antenna"), std::string::npos) << out;
  EXPECT_EQ(out.find("wheel centre"), std::string::npos) << out;
  EXPECT_EQ(out.find("heading error RMS"), std::string::npos) << out;
  EXPECT_NE(out.find("not scored"), std::string::npos) << out;
  // Without a truth heading the default alignment fits nothing (start would
  // rotate the estimate by its 60 deg attitude offset).
  EXPECT_NE(out.find("alignment: none"), std::string::npos) << out;
  std::ifstream in(json);
  std::stringstream ss;
  ss << in.rdbuf();
  EXPECT_NE(ss.str().find("\"heading_rms_deg\": null"), std::string::npos) << ss.str();
  EXPECT_NE(ss.str().find("\"alignment\": \"none\""), std::string::npos) << ss.str();
  EXPECT_EQ(ss.str().find(": }"), std::string::npos) << "valid JSON: " << ss.str();
  EXPECT_EQ(ss.str().find(": ,"), std::string::npos) << "valid JSON: " << ss.str();
}

// wheelins_run scores with DefaultScoreOptions: what the file says decides.
TEST(ScoreLabels, DefaultOptionsFollowTheTruthFile) {
  const TruthSeries truth = AntennaTrack();
  const std::string described = WriteDescribedTruth(truth);
  const evaluation::ScoreOptions a = evaluation::DefaultScoreOptions(described);
  EXPECT_FALSE(a.score_heading);
  EXPECT_EQ(a.alignment, evaluation::AlignmentMode::kNone);
  EXPECT_EQ(ReadTruthDescription(described).point, "GNSS antenna");
  const std::string plain = TempPath("plain.txt");
  WriteTruth(plain, truth);
  const evaluation::ScoreOptions b = evaluation::DefaultScoreOptions(plain);
  EXPECT_TRUE(b.score_heading);
  EXPECT_EQ(b.alignment, evaluation::AlignmentMode::kStart);
  // WriteTruth writes the description; ReadTruth still reads the records.
  TruthDescription d;
  d.point = "GNSS antenna";
  d.has_heading = false;
  const std::string written = TempPath("written.txt");
  WriteTruth(written, truth, d);
  EXPECT_EQ(ReadTruthDescription(written).point, d.point);
  EXPECT_FALSE(ReadTruthDescription(written).has_heading);
  EXPECT_EQ(ReadTruth(written).size(), truth.size());
}

}  // namespace
}  // namespace wheelins
