// Issue 21, item 5: a gap, a divergence, a re-acquisition, a window restart
// and a graph split are reported with their time for every estimator
// (wheelins/core/run_events.h):
//   - events.csv round trip, counts, JSON, and bad events files (InputError
//     naming the file and the line);
//   - wheelins_run on the simulated smoke route (data/smoke/simulation.yaml)
//     with a 1.5 s gap cut while driving (tests/support/gap_runs.h CutGap),
//     and with a burst of corrupt accelerometer data that the EKF's
//     divergence monitor sees: summary.txt, events.csv and scores.json name
//     the events with their times, for the EKF (Wheel-IMU and ODO/INS), the
//     batch smoother and the sliding window;
//   - wheelins_score reads the events.csv next to --estimate into --json.
// (The window's restart event: tests/test_smoother_window.cc.)
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include "support/gap_runs.h"
#include "support/run_program.h"
#include "support/test_temp_path.h"
#include "wheelins/core/config.h"
#include "wheelins/core/error.h"
#include "wheelins/core/io.h"
#include "wheelins/core/run_events.h"
#include "wheelins/simulator/dataset_writer.h"
#include "wheelins/simulator/simulation.h"
#include "wheelins/simulator/simulation_config.h"

#ifndef WHEELINS_RUN_BIN
#error "WHEELINS_RUN_BIN (path of wheelins_run) must be defined"
#endif
#ifndef WHEELINS_SCORE_BIN
#error "WHEELINS_SCORE_BIN (path of wheelins_score) must be defined"
#endif

namespace wheelins {
namespace {

namespace fs = std::filesystem;

constexpr double kTimeTolerance = 1e-6;  // [s] events.csv holds 9 decimals
constexpr int kExitDiverged = 3;         // wheelins_run: the EKF diverged
// The cut: 0.5 s from the first time after +16 s (the 1.5 m/s phase of the
// smoke route) with 1.5 s of driving at >= 1 m/s (test_ekf_gaps.cc). (On
// main afcfaca the smoothers predicted a 1.5 s gap of the spinning wheel to
// an impossible speed: the run stopped before its summary.)
constexpr double kGapSearch = 16.0;      // [s] after the start
constexpr double kGapDuration = 1.5;     // [s]
constexpr double kMinSpeedAtGap = 1.0;   // [m/s]
constexpr double kSettle = 1.0;          // [s]
// The corrupt burst of test_ekf_gaps.cc: accelerometer values replaced by
// 60 m/s^2 on every axis for 2 s from +18 s; the monitor reports it within
// 5 s.
constexpr double kBurstStart = 18.0;     // [s] after the start
constexpr double kBurstDuration = 2.0;   // [s]
constexpr double kBurstAccel = 60.0;     // [m/s^2]
constexpr double kReportedWithin = 5.0;  // [s]

std::string ReadAll(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

bool Contains(const std::string& s, const std::string& part) {
  return s.find(part) != std::string::npos;
}

std::string TimeText(double t) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.9f", t);
  return buf;
}

// ---------------------------------------------------------------------------
// The type and its file.
// ---------------------------------------------------------------------------

TEST(RunEvents, FileRoundTripCountsAndJson) {
  const RunEvents events = {
      {1021.5, RunEventKind::kGap, "IMU gap of 1.500000 s (1020.000000 .. 1021.500000 s)"},
      {1021.5, RunEventKind::kReacquisition, "after a gap, speed 1.5 m/s"},
      {1030.25, RunEventKind::kRestart, "t = 1030.25 s: the window solve failed, \"quoted\""},
      {1040.0, RunEventKind::kSplit, "two chains\nsecond line"},
      {1042.0, RunEventKind::kDivergence, "impossible speed (|v| 120.000 m/s)"}};
  const std::string path = test::TestTempPath("events.csv");
  WriteRunEvents(path, events);
  const RunEvents back = ReadRunEvents(path);
  ASSERT_EQ(back.size(), events.size());
  for (std::size_t i = 0; i < events.size(); ++i) {
    EXPECT_NEAR(back[i].t, events[i].t, kTimeTolerance) << i;
    EXPECT_EQ(back[i].kind, events[i].kind) << i;
  }
  EXPECT_EQ(back[2].detail, events[2].detail);  // commas and quotes kept
  EXPECT_EQ(back[3].detail, "two chains second line");  // one line
  const auto n = CountRunEvents(events);
  for (std::size_t k = 0; k < kRunEventKinds; ++k) EXPECT_EQ(n[k], 1u) << k;
  EXPECT_EQ(RunEventCountsText(events), "1 gap, 1 divergence, 1 reacquisition, 1 restart, 1 split");
  EXPECT_EQ(RunEventCountsText({}), "none");
  const std::string json = RunEventsJson(events);
  EXPECT_TRUE(Contains(json, "\"total\": 5")) << json;
  EXPECT_TRUE(Contains(json, "\"split\": 1")) << json;
  EXPECT_TRUE(Contains(json, "{\"t_s\": " + TimeText(1030.25) + ", \"kind\": \"restart\"")) << json;
  EXPECT_TRUE(Contains(json, "\\\"quoted\\\"")) << json;
  EXPECT_FALSE(Contains(json, "\n")) << json;
  const std::string summary = FormatRunEvents(events);
  EXPECT_TRUE(Contains(summary, "  events: 5 (1 gap, 1 divergence"));
  EXPECT_TRUE(Contains(summary, "  event: t = " + TimeText(1042.0) + " s, divergence: impossible"))
      << summary;
  // Merged in time order, stably.
  const RunEvents merged = MergeRunEvents({events[4], events[0]}, {events[2]});
  ASSERT_EQ(merged.size(), 3u);
  EXPECT_EQ(merged[0].kind, RunEventKind::kGap);
  EXPECT_EQ(merged[1].kind, RunEventKind::kRestart);
  EXPECT_EQ(merged[2].kind, RunEventKind::kDivergence);
  fs::remove(path);
}

TEST(RunEvents, LongListsAreCutInTheSummaryAndJsonButCounted) {
  RunEvents events;
  for (std::size_t i = 0; i < kMaxListedRunEvents + 7; ++i)
    events.push_back({static_cast<double>(i), RunEventKind::kGap, "gap"});
  EXPECT_TRUE(Contains(FormatRunEvents(events), "... 7 more in events.csv"));
  const std::string json = RunEventsJson(events);
  EXPECT_TRUE(Contains(json, "\"total\": " + std::to_string(events.size())));
  EXPECT_TRUE(Contains(json, "\"listed\": " + std::to_string(kMaxListedRunEvents)));
}

TEST(RunEvents, BadEventsFileNamesTheFileAndTheLine) {
  const std::string path = test::TestTempPath("bad_events.csv");
  struct Case {
    std::string text, expected;
  };
  const Case cases[] = {
      {"t,kind\n", "line 1"},
      {"t_s,kind,detail\n12.5,gap\n", "line 2"},
      {"t_s,kind,detail\n12.5,gap,x\nnan,gap,x\n", "line 3, key t_s"},
      {"t_s,kind,detail\n12.5x,gap,x\n", "line 2, key t_s"},
      {"t_s,kind,detail\n12.5,meteor,x\n", "line 2, key kind"},
  };
  for (const Case& c : cases) {
    std::ofstream(path) << c.text;
    try {
      ReadRunEvents(path);
      ADD_FAILURE() << "accepted: " << c.text;
    } catch (const InputError& e) {
      EXPECT_TRUE(Contains(e.what(), path)) << e.what();
      EXPECT_TRUE(Contains(e.what(), c.expected)) << e.what();
    }
  }
  fs::remove(path);
  EXPECT_THROW(ReadRunEvents(path), InputError);  // missing
}

// ---------------------------------------------------------------------------
// wheelins_run, every estimator.
// ---------------------------------------------------------------------------

// The simulated smoke route (seed 7) written into a folder of the test,
// its Wheel-IMU (or body-IMU) samples then replaced by `mutate`'s.
class SmokeRun {
 public:
  explicit SmokeRun(const std::string& name) : dir_(test::TestTempPath(name)) {
    fs::remove_all(dir_);
    sim_ = simulator::LoadSimulationConfig(std::string(WHEELINS_SOURCE_DIR) +
                                           "/data/smoke/simulation.yaml");
    data_ = simulator::Simulate(sim_);
    simulator::WriteDataset(sim_, data_, dir_);
  }
  ~SmokeRun() { fs::remove_all(dir_); }
  const simulator::Dataset& data() const { return data_; }
  std::string Path(const std::string& name) const { return dir_ + "/" + name; }
  // Writes `samples` as the IMU file of `config` (wheel_imu.yaml, body_imu.yaml).
  void WriteImu(const std::string& config, const ImuSeries& samples) const {
    const RunConfig run = LoadRunConfig(Path(config));
    WriteWheelInsImuBinary(run.imu.path, samples);
  }
  test::ProgramResult Run(const std::string& config, const std::string& estimator,
                          const std::string& out) const {
    return test::RunProgram(std::string(WHEELINS_RUN_BIN) + " --config " + Path(config) +
                            " --estimator " + estimator + " --output " + out +
                            " --progress off --minloglevel=2");
  }

 private:
  std::string dir_;
  simulator::SimulationConfig sim_;
  simulator::Dataset data_;
};

// The first sample after the cut (the gap event's time and length).
ImuSample FirstAfterGap(const test::FlaggedImu& imu) {
  for (std::size_t i = 0; i < imu.samples.size(); ++i)
    if (imu.after_gap[i]) return imu.samples[i];
  ADD_FAILURE() << "no gap";
  return ImuSample();
}

const RunEvent* Find(const RunEvents& events, RunEventKind kind) {
  for (const RunEvent& e : events)
    if (e.kind == kind) return &e;
  return nullptr;
}

// The event of `kind` at `t` is in events.csv, in the summary with its time
// and in scores.json (counts and list).
void ExpectReported(const std::string& out, RunEventKind kind, double t, double tolerance,
                    const std::string& label) {
  const RunEvents events = ReadRunEvents(out + "/events.csv");
  const RunEvent* e = Find(events, kind);
  ASSERT_NE(e, nullptr) << label << ": no " << RunEventKindName(kind) << " in events.csv\n"
                        << ReadAll(out + "/events.csv");
  EXPECT_NEAR(e->t, t, tolerance) << label;
  EXPECT_FALSE(e->detail.empty()) << label;
  const std::string summary = ReadAll(out + "/summary.txt");
  EXPECT_TRUE(Contains(summary, "  event: t = " + TimeText(e->t) + " s, " +
                                    RunEventKindName(kind) + ": " + e->detail))
      << label << ":\n" << summary;
  const std::string json = ReadAll(out + "/scores.json");
  EXPECT_TRUE(Contains(json, "\"events\": {\"total\": " + std::to_string(events.size())))
      << label << ": " << json;
  EXPECT_TRUE(Contains(json, "\"" + std::string(RunEventKindName(kind)) + "\": " +
                                 std::to_string(CountRunEvents(events)[static_cast<std::size_t>(kind)])))
      << label << ": " << json;
  EXPECT_TRUE(Contains(json, "{\"t_s\": " + TimeText(e->t) + ", \"kind\": \"" +
                                 RunEventKindName(kind) + "\""))
      << label << ": " << json;
  std::printf("%s: %s at t = %.6f s: %s\n", label.c_str(), RunEventKindName(kind), e->t,
              e->detail.c_str());
}

TEST(RunEventsApp, CutGapIsReportedWithItsTimeByEveryEstimator) {
  const SmokeRun s("gap");
  const RunConfig wheel = LoadRunConfig(s.Path("wheel_imu.yaml"));
  const ImuSeries& imu = s.data().wheel.samples;
  const double t_gap = test::FindMovingStart(imu, wheel.installation, imu.front().t + kGapSearch,
                                             kMinSpeedAtGap, kGapDuration + kSettle);
  ASSERT_FALSE(std::isnan(t_gap));
  const test::FlaggedImu cut = test::CutGap(imu, t_gap, kGapDuration);
  const ImuSample after = FirstAfterGap(cut);
  const double t_after = after.t;
  char length[64];
  std::snprintf(length, sizeof length, "IMU gap of %.6f s", after.dt);
  s.WriteImu("wheel_imu.yaml", cut.samples);
  for (const char* estimator : {"ekf", "batch", "smoother"}) {
    const std::string out = s.Path(std::string("out_") + estimator);
    const test::ProgramResult r = s.Run("wheel_imu.yaml", estimator, out);
    ASSERT_EQ(r.status, 0) << estimator << ": " << r.output;
    ExpectReported(out, RunEventKind::kGap, t_after, kTimeTolerance, estimator);
    // The Wheel-IMU re-acquires at the first sample after the gap.
    ExpectReported(out, RunEventKind::kReacquisition, t_after, kTimeTolerance, estimator);
    // The smoothers split their graph there (smoother.max_bridged_gap 0,
    // docs/smoother.md "Gaps"), at the node after the gap.
    if (std::string(estimator) != "ekf") {
      ExpectReported(out, RunEventKind::kSplit, t_after, kTimeTolerance, estimator);
    }
    const RunEvents events = ReadRunEvents(out + "/events.csv");
    EXPECT_TRUE(Contains(Find(events, RunEventKind::kGap)->detail, length))
        << Find(events, RunEventKind::kGap)->detail;
    EXPECT_EQ(Find(events, RunEventKind::kDivergence), nullptr) << estimator;
    if (std::string(estimator) == "smoother") {  // the smoothed scores too
      EXPECT_TRUE(Contains(ReadAll(out + "/scores_smoothed.json"), "\"gap\": 1"));
    }
  }
  // ODO/INS (the body IMU and the odometer): the same cut, predicted across.
  ASSERT_TRUE(s.data().body.has_value());
  const ImuSeries& body = s.data().body->samples;
  const test::FlaggedImu body_cut = test::CutGap(body, t_gap, kGapDuration);
  s.WriteImu("body_imu.yaml", body_cut.samples);
  const std::string out = s.Path("out_odo_ins");
  const test::ProgramResult r = s.Run("body_imu.yaml", "ekf", out);
  ASSERT_EQ(r.status, 0) << r.output;
  ASSERT_TRUE(Contains(ReadAll(out + "/summary.txt"), "mode odo_ins")) << ReadAll(out + "/summary.txt");
  ExpectReported(out, RunEventKind::kGap, FirstAfterGap(body_cut).t, kTimeTolerance, "ekf odo_ins");
}

TEST(RunEventsApp, DivergenceIsReportedWithItsTimeByEveryEstimator) {
  const SmokeRun s("divergence");
  ImuSeries bad = s.data().wheel.samples;
  const double t_burst = bad.front().t + kBurstStart;
  for (ImuSample& x : bad) {
    if (x.t > t_burst && x.t <= t_burst + kBurstDuration) x.accel = Vec3::Constant(kBurstAccel);
  }
  s.WriteImu("wheel_imu.yaml", bad);
  const double mid = t_burst + 0.5 * (kBurstDuration + kReportedWithin);
  const double within = 0.5 * (kBurstDuration + kReportedWithin);
  for (const char* estimator : {"ekf", "batch", "smoother"}) {
    const std::string out = s.Path(std::string("out_") + estimator);
    const test::ProgramResult r = s.Run("wheel_imu.yaml", estimator, out);
    // The EKF exits 3 when it diverged (the outputs are written); the
    // smoothers finish their own estimate.
    ASSERT_EQ(r.status, std::string(estimator) == "ekf" ? kExitDiverged : 0)
        << estimator << ": " << r.output;
    ExpectReported(out, RunEventKind::kDivergence, mid, within, estimator);
    ExpectReported(out, RunEventKind::kReacquisition, mid, within + 1.0, estimator);
  }
}

TEST(RunEventsApp, ScoreReadsTheEventsNextToTheEstimate) {
  const std::string dir = test::TestTempPath("score");
  fs::remove_all(dir);
  fs::create_directories(dir);
  // A straight drive at 1 m/s, truth and estimate equal.
  Trajectory traj;
  TruthSeries truth;
  for (int k = 0; k <= 200; ++k) {
    TrajectoryPoint p;
    p.t = 0.1 * k;
    p.p_n = Vec3(0.1 * k, 0.0, 0.0);
    p.v_n = Vec3(1.0, 0.0, 0.0);
    traj.push_back(p);
    TruthRecord r;
    r.t = p.t;
    r.p_wheel_n = r.p_imu_n = p.p_n;
    r.v_wheel_n = p.v_n;
    r.distance = 0.1 * k;
    truth.push_back(r);
  }
  WriteTrajectory(dir + "/vehicle.txt", traj, TrajectoryFormat::kWheelInsTraj);
  WriteTruth(dir + "/truth.txt", truth);
  WriteRunEvents(dir + "/events.csv", {{7.25, RunEventKind::kGap, "IMU gap of 0.5 s"}});
  const std::string base = std::string(WHEELINS_SCORE_BIN) + " --estimate " + dir +
                           "/vehicle.txt --estimate_frame vehicle --truth " + dir + "/truth.txt";
  const test::ProgramResult r = test::RunProgram(base + " --json " + dir + "/auto.json");
  ASSERT_EQ(r.status, 0) << r.output;
  EXPECT_TRUE(Contains(r.output, "event: t = " + TimeText(7.25) + " s, gap")) << r.output;
  EXPECT_TRUE(Contains(ReadAll(dir + "/auto.json"), "{\"t_s\": " + TimeText(7.25) + ", \"kind\": \"gap\""));
  const test::ProgramResult none = test::RunProgram(base + " --events none --json " + dir + "/none.json");
  ASSERT_EQ(none.status, 0) << none.output;
  EXPECT_FALSE(Contains(ReadAll(dir + "/none.json"), "\"events\""));
  const test::ProgramResult missing = test::RunProgram(base + " --events " + dir + "/nothing.csv");
  EXPECT_EQ(missing.status, 1) << missing.output;
  EXPECT_TRUE(Contains(missing.output, "--events")) << missing.output;
  fs::remove_all(dir);
}

}  // namespace
}  // namespace wheelins
