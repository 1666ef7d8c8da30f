// The full-batch smoother (smoother/batch_smoother.h): Jacobians of its
// node factors against numeric differentiation, end to end on simulated
// data against the exact truth (noise-free: within 0.01 % of the distance;
// MEMS errors: at least as good as the EKF it starts from), the outputs of
// wheelins_run --estimator batch (native and original layout), and the bad
// inputs (a NaN in a factor, a degenerate window, a solve that does not
// converge), each an InputError naming the time and the factor.
#include <gtest/gtest.h>

#include <ceres/gradient_checker.h>
#include <ceres/manifold.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>
#include <sstream>
#include <string>

#include "wheelins/ekf/navigator.h"
#include "wheelins/ekf/wheel_ins_filter.h"
#include "wheelins/core/config.h"
#include "wheelins/core/error.h"
#include "wheelins/core/io.h"
#include "wheelins/evaluation/score.h"
#include "wheelins/factors/wheel_measurement.h"
#include "wheelins/simulator/dataset_writer.h"
#include "wheelins/simulator/simulation.h"
#include "wheelins/simulator/simulation_config.h"
#include "wheelins/smoother/batch_smoother.h"
#include "wheelins/smoother/node_factors.h"

namespace wheelins {
namespace smoother {
namespace {

constexpr double kJacobianPrecision = 1e-6;  // relative, GradientChecker
constexpr double kSmokeNoiseFreeFraction = 1e-3;  // 0.1 % of the distance
constexpr double kRobotNoiseFreeFraction = 1e-4;  // 0.01 % (issue 8)
constexpr double kExactRestSpeed = 0.002;         // [m/s] detector speed_max for exact data
constexpr double kDistanceMin = 50.0;        // [m] the smoke route is longer

std::string TempDir(const std::string& name) {
  return (std::filesystem::temp_directory_path() / ("wheelins_test_smoother_batch_" + name))
      .string();
}

// A dataset simulated from a committed definition and written with its run
// configs (wheel_imu.yaml native, wheelins_original.yaml original layout).
struct Written {
  simulator::Dataset data;
  std::string dir;
};

Written Simulate(const std::string& definition, bool errors, std::uint64_t seed,
                 const std::string& name) {
  simulator::SimulationConfig sim = simulator::LoadSimulationConfig(
      std::string(WHEELINS_SOURCE_DIR) + "/data/" + definition + "/simulation.yaml");
  sim.seed = seed;
  if (!errors) sim.DisableErrors();
  Written w;
  w.data = simulator::Simulate(sim);
  w.dir = TempDir(name);
  simulator::WriteDataset(sim, w.data, w.dir);
  return w;
}

// Largest horizontal error of the vehicle point against the truth at every
// sample (the truth holds every sample in memory).
double MaxHorizontalError(const Trajectory& vehicle, const TruthSeries& truth) {
  const double rate = 1.0 / (truth[1].t - truth[0].t);
  double worst = 0.0;
  for (const TrajectoryPoint& p : vehicle) {
    const auto k = static_cast<std::size_t>(std::llround((p.t - truth.front().t) * rate));
    if (k >= truth.size()) continue;
    const Vec3 e = p.p_n - truth[k].p_wheel_n;
    worst = std::max(worst, std::hypot(e.x(), e.y()));
  }
  return worst;
}

struct BatchRun {
  Trajectory vehicle;  // batch, at the IMU rate
  Trajectory ekf;      // the EKF's, every sample
  GraphCounts counts;
  SolveReport report;
};

BatchRun RunBoth(const RunConfig& run, const ekf::EkfOptions& eo, const SmootherOptions& so) {
  const ImuData imu = ReadImu(run.imu);
  BatchRun out;
  ekf::WheelInsFilter filter(run, eo);
  filter.SetEpochCallback([&](const ekf::WheelInsFilter& f) { out.ekf.push_back(f.Vehicle()); });
  for (std::size_t i = 0; i < imu.samples.size(); ++i) filter.AddImu(imu.samples[i], imu.AfterGap(i));
  filter.Finish();
  BatchSmoother s(run, eo, so);
  s.Build(imu);
  out.report = s.Solve();
  out.counts = s.counts();
  s.Epochs([&](const estimation::OutputEpoch& e) { out.vehicle.push_back(e.vehicle); });
  return out;
}

// ---------------------------------------------------------------------------
// Node factors: Jacobians against numeric differentiation.
// ---------------------------------------------------------------------------

TEST(SmootherNodeFactors, PriorJacobianMatchesNumericDifferentiation) {
  NavState nav0;
  nav0.p_n = Vec3(1.0, -2.0, 0.5);
  nav0.v_n = Vec3(0.3, 0.1, -0.05);
  nav0.q_n_b = QuatFromRotVec(Vec3(0.2, -0.4, 1.1));
  ImuErrors e0;
  e0.bg = Vec3(1e-3, -2e-3, 5e-4);
  e0.ba = Vec3(0.02, -0.01, 0.03);
  Eigen::Matrix<double, factors::kFull, factors::kFull> P0 =
      Eigen::Matrix<double, factors::kFull, factors::kFull>::Identity() * 0.01;
  P0(0, 1) = P0(1, 0) = 0.004;  // a correlation
  NodePrior::SqrtInfo S;
  ASSERT_TRUE(NodePrior::SqrtInformationFromCovariance(P0, factors::kFull, &S));
  std::unique_ptr<ceres::CostFunction> cost(NodePrior::Create(nav0, e0, S));
  // Away from the prior's mean (the attitude error is not small).
  double p[3] = {1.3, -1.8, 0.4}, v[3] = {0.2, 0.2, 0.0};
  Quat q = QuatFromRotVec(Vec3(0.05, 0.1, -0.2)) * nav0.q_n_b;
  double qd[4] = {q.x(), q.y(), q.z(), q.w()};
  double bg[3] = {2e-3, 0, 0}, ba[3] = {0, 0.05, 0}, sg[3] = {1e-3, 0, 0}, sa[3] = {0, 0, 2e-3};
  std::vector<double*> params = {p, qd, v, bg, ba, sg, sa};
  ceres::EigenQuaternionManifold qm;
  std::vector<const ceres::Manifold*> manifolds = {nullptr, &qm, nullptr, nullptr,
                                                   nullptr, nullptr, nullptr};
  ceres::NumericDiffOptions nd;
  ceres::GradientChecker checker(cost.get(), &manifolds, nd);
  ceres::GradientChecker::ProbeResults results;
  EXPECT_TRUE(checker.Probe(params.data(), kJacobianPrecision, &results)) << results.error_log;
  // The residual is S (x - x0): zero at the prior's mean.
  double p0[3] = {nav0.p_n.x(), nav0.p_n.y(), nav0.p_n.z()};
  double v0[3] = {nav0.v_n.x(), nav0.v_n.y(), nav0.v_n.z()};
  double q0[4] = {nav0.q_n_b.x(), nav0.q_n_b.y(), nav0.q_n_b.z(), nav0.q_n_b.w()};
  double bg0[3] = {e0.bg.x(), e0.bg.y(), e0.bg.z()}, ba0[3] = {e0.ba.x(), e0.ba.y(), e0.ba.z()};
  double z[3] = {0, 0, 0};
  const double* at_mean[] = {p0, q0, v0, bg0, ba0, z, z};
  Eigen::Matrix<double, factors::kFull, 1> r;
  ASSERT_TRUE(cost->Evaluate(at_mean, r.data(), nullptr));
  EXPECT_LT(r.norm(), 1e-12);
}

TEST(SmootherNodeFactors, ShiftedWheelModelJacobianAndShift) {
  RunConfig run;
  run.installation.wheel_radius = 0.3;
  run.installation.lever_arm_b = Vec3(0.01, -0.02, 0.005);
  run.installation.mount_pitch = 1.0 * kDegToRad;
  run.mechanization.earth_rotation = true;
  run.mechanization.latitude = 0.5;
  const Vec3 gyro(12.0, 0.3, -0.2);  // spinning about the x axle
  frontend::ShiftedModel<factors::WheelNhcModel> m;
  m.model = factors::WheelMeasurement(gyro, run, 3.0 * kDegToRad);
  m.shift = Vec3(0.07, 0.0, 0.0);
  using Cost = factors::ModelCost<frontend::ShiftedModel<factors::WheelNhcModel>>;
  std::unique_ptr<ceres::CostFunction> cost(Cost::Create(m, run.installation));
  const Quat q = QuatFromRotVec(Vec3(0.3, 0.05, 1.2));
  double p[3] = {0, 0, 0}, v[3] = {3.0, 2.0, 0.1}, qd[4] = {q.x(), q.y(), q.z(), q.w()};
  double bg[3] = {1e-3, 2e-4, 0}, sg[3] = {1e-3, 0, -1e-3};
  std::vector<double*> params = {p, qd, v, bg, sg};
  ceres::EigenQuaternionManifold qm;
  std::vector<const ceres::Manifold*> manifolds = {nullptr, &qm, nullptr, nullptr, nullptr};
  ceres::NumericDiffOptions nd;
  ceres::GradientChecker checker(cost.get(), &manifolds, nd);
  ceres::GradientChecker::ProbeResults results;
  EXPECT_TRUE(checker.Probe(params.data(), kJacobianPrecision, &results)) << results.error_log;
  // The shift is subtracted from the whitened speed row only.
  std::unique_ptr<ceres::CostFunction> plain(
      factors::ModelCost<factors::WheelNhcModel>::Create(m.model, run.installation));
  Vec3 r_shifted, r_plain;
  const double* cp[] = {p, qd, v, bg, sg};
  ASSERT_TRUE(cost->Evaluate(cp, r_shifted.data(), nullptr));
  ASSERT_TRUE(plain->Evaluate(cp, r_plain.data(), nullptr));
  const Vec3 expected = r_plain - m.model.SqrtInformation() * m.shift;
  EXPECT_NEAR((r_shifted - expected).norm(), 0.0, 1e-12);
  EXPECT_GT(std::abs(r_shifted.x() - r_plain.x()), 0.0);
}

// ---------------------------------------------------------------------------
// End to end.
// ---------------------------------------------------------------------------

// Noise-free smoke route (65 s, figure-eight, 8 deg hill, stops): the batch
// smoother tracks the truth within 0.1 % of the distance (the EKF's
// noise-free criterion, test_ekf_smoke.cc) and at least as well as the EKF,
// with the 21- and 15-state node blocks. Noise-free data are not
// model-exact here: the level-vehicle NHC cannot see the hill's pitch
// (factors/wheel_nhc.h), which limits both estimators alike
// (docs/smoother.md).
TEST(SmootherBatch, NoiseFreeSmokeRouteTracksTheTruth) {
  const Written w = Simulate("smoke", /*errors=*/false, 1, "smoke_exact");
  const RunConfig run = LoadRunConfig(w.dir + "/wheel_imu.yaml");
  const double distance = w.data.wheel.truth.back().distance;
  ASSERT_GT(distance, kDistanceMin);
  for (int dim : {factors::kFull, factors::kDimNoScale}) {
    ekf::EkfOptions eo;
    eo.state_dim = dim;
    const BatchRun r = RunBoth(run, eo, SmootherOptions());
    const double batch = MaxHorizontalError(r.vehicle, w.data.wheel.truth);
    const double ekf = MaxHorizontalError(r.ekf, w.data.wheel.truth);
    std::printf("noise-free smoke, %d states: batch max %.4f m, EKF %.4f m, over %.1f m; %d "
                "iterations, cost %.3g -> %.3g\n",
                dim, batch, ekf, distance, r.report.iterations, r.report.initial_cost,
                r.report.final_cost);
    if (dim == factors::kFull) {
      EXPECT_LT(batch, kSmokeNoiseFreeFraction * distance);
    }
    EXPECT_LE(batch, ekf) << dim << " states";
    EXPECT_EQ(r.vehicle.size(), r.ekf.size()) << "outputs at the IMU rate, like the EKF's";
    EXPECT_GT(r.counts.wheel, 50u);
    EXPECT_GT(r.counts.zupt, 0u) << "the route stops";
    EXPECT_EQ(r.report.termination, "CONVERGENCE");
  }
}

// Noise-free robot-track1 (1.29 km, flat, 983 s, 1968 nodes): the batch
// smoother within 0.01 % of the distance (issue 8). With the detector's
// default speed_max (0.02 m/s) a ZUPT still fires at the onset of motion
// and both estimators end at 0.022-0.024 % (docs/smoother.md); with 2 mm/s
// the data are model-exact and the batch reaches 0.005 %.
// ctest: test_smoother_batch_long (label long, tests/smoother.cmake).
TEST(SmootherBatchLong, DISABLED_NoiseFreeRobotTrack1) {
  const Written w = Simulate("robot-track1", /*errors=*/false, 1, "robot1_exact");
  const RunConfig run = LoadRunConfig(w.dir + "/wheel_imu.yaml");
  const double distance = w.data.wheel.truth.back().distance;
  SmootherOptions so;
  so.covariance = false;
  ekf::EkfOptions eo;
  eo.stationary.speed_max = kExactRestSpeed;
  const BatchRun r = RunBoth(run, eo, so);
  const double batch = MaxHorizontalError(r.vehicle, w.data.wheel.truth);
  const double ekf = MaxHorizontalError(r.ekf, w.data.wheel.truth);
  std::printf("noise-free robot-track1: batch max %.4f m (%.4f %%), EKF %.4f m (%.4f %%), over "
              "%.1f m\n",
              batch, 100 * batch / distance, ekf, 100 * ekf / distance, distance);
  EXPECT_LT(batch, kRobotNoiseFreeFraction * distance);
}

// The route is shorter than the drift rate's 100 m increment: its
// horizontal RMS error instead.
double HorizontalRms(const Trajectory& vehicle, const TruthSeries& truth) {
  const evaluation::Scores s = evaluation::Score(vehicle, truth, evaluation::ScoreOptions());
  return s.horizontal.rms;
}

// MEMS errors (the smoke definition's sensor class), several seeds: the
// batch smoother's horizontal RMS error, summed over the seeds, is at most
// the EKF's.
TEST(SmootherBatch, MemsSmokeBeatsOrMatchesTheEkf) {
  constexpr int kSeeds = 3;
  double sum_batch = 0.0, sum_ekf = 0.0;
  for (int seed = 1; seed <= kSeeds; ++seed) {
    const Written w = Simulate("smoke", /*errors=*/true, static_cast<std::uint64_t>(seed),
                               "smoke_mems");
    const RunConfig run = LoadRunConfig(w.dir + "/wheel_imu.yaml");
    const BatchRun r = RunBoth(run, ekf::EkfOptions(), SmootherOptions());
    const double batch = HorizontalRms(r.vehicle, w.data.wheel.truth);
    const double ekf = HorizontalRms(r.ekf, w.data.wheel.truth);
    std::printf("MEMS smoke seed %d: horizontal RMS batch %.4f m, EKF %.4f m\n", seed, batch, ekf);
    sum_batch += batch;
    sum_ekf += ekf;
  }
  EXPECT_LE(sum_batch, sum_ekf);
}

// The evidence of docs/smoother.md ("Why 0.8 x is out of reach") rests on
// this property of the shared measurement model: linearised at (almost)
// the truth, the batch's marginal std (all data) is never clearly above the
// EKF's filtered std at the same epoch (data up to it), and at the last node
// (the same data for both) they are equal. Noise-free smoke data with the
// MEMS noise model of the smoke definition, so that both estimators
// linearise at the truth and the covariances are the model's information,
// not an estimate's linearisation errors (with MEMS errors the EKF's heading
// std ends 10-30 % below it, docs/smoother.md). Horizontal position (N, E)
// and heading (phi_d) std at every node.
constexpr double kStdAboveEkfMax = 0.02;  // batch / EKF - 1, any node
constexpr double kStdLastNodeTolerance = 0.005;  // |batch / EKF - 1| at the last node
constexpr double kSmoothedFirstVelocityMax = 0.9;  // batch / EKF velocity std at the first node

TEST(SmootherBatch, MarginalStdNeverAboveTheEkfsAndEqualAtTheLastNode) {
  const Written mems = Simulate("smoke", /*errors=*/true, 1, "smoke_std_mems");
  const Written exact = Simulate("smoke", /*errors=*/false, 1, "smoke_std_exact");
  RunConfig run = LoadRunConfig(exact.dir + "/wheel_imu.yaml");
  run.imu_noise = LoadRunConfig(mems.dir + "/wheel_imu.yaml").imu_noise;
  const ImuData imu = ReadImu(run.imu);
  const ekf::EkfOptions eo;
  struct EkfStd {
    double t;
    double std[4];  // N, E position [m], heading [rad], N velocity [m/s]
  };
  constexpr int kCompared = 3;  // the first three rows are compared at every node
  constexpr int kRows[4] = {factors::kPos, factors::kPos + 1, factors::kAtt + 2, factors::kVel};
  std::vector<EkfStd> filtered;
  ekf::WheelInsFilter filter(run, eo);
  filter.SetEpochCallback([&](const ekf::WheelInsFilter& f) {
    EkfStd e{f.Vehicle().t, {}};
    for (int k = 0; k < 4; ++k) e.std[k] = std::sqrt(f.ekf().P()(kRows[k], kRows[k]));
    filtered.push_back(e);
  });
  for (std::size_t i = 0; i < imu.samples.size(); ++i) filter.AddImu(imu.samples[i], imu.AfterGap(i));
  filter.Finish();
  BatchSmoother s(run, eo, SmootherOptions());
  s.Build(imu);
  ASSERT_EQ(s.Solve().termination, "CONVERGENCE");
  ASSERT_GT(s.nodes().size(), 50u);
  const char* kNames[kCompared] = {"north position", "east position", "heading"};
  double worst[kCompared] = {0, 0, 0}, last[kCompared] = {0, 0, 0};
  double v0_ratio = 0.0;
  std::size_t e = 0;
  for (const Node& n : s.nodes()) {
    while (e < filtered.size() && filtered[e].t < n.t - 1e-9) ++e;
    ASSERT_LT(e, filtered.size());
    ASSERT_NEAR(filtered[e].t, n.t, 1e-9) << "an EKF epoch at every node";
    if (&n == &s.nodes().front()) v0_ratio = n.std[kRows[3]] / filtered[e].std[3];
    for (int k = 0; k < kCompared; ++k) {
      const double ratio = n.std[kRows[k]] / filtered[e].std[k];
      worst[k] = std::max(worst[k], ratio);
      last[k] = ratio;
    }
  }
  for (int k = 0; k < kCompared; ++k) {
    std::printf("noise-free smoke, MEMS noise, %s: batch / EKF std at most %.4f, last node %.5f\n",
                kNames[k], worst[k], last[k]);
    EXPECT_LE(worst[k], 1.0 + kStdAboveEkfMax) << kNames[k];
    EXPECT_NEAR(last[k], 1.0, kStdLastNodeTolerance) << kNames[k];
  }
  // The batch's std are its own marginals, not the EKF's: the first node's
  // velocity (observable, and seen by the later data) is smoothed below the
  // EKF's filtered std there.
  std::printf("first node: batch / EKF north velocity std %.3f\n", v0_ratio);
  EXPECT_LT(v0_ratio, kSmoothedFirstVelocityMax);
}

// wheelins_run --estimator batch writes the EKF's files, one row per IMU
// sample from the initialisation on, from a native and an original-layout
// config, and reports its progress (the front end's lines, a line per
// solver iteration, one per pass).
TEST(SmootherBatch, RunBatchWritesTheOutputsForBothLayouts) {
  const Written w = Simulate("smoke", /*errors=*/true, 5, "smoke_layouts");
  for (const char* file : {"wheel_imu.yaml", "wheelins_original.yaml"}) {
    const ConfigReader root = ConfigReader::Load(w.dir + "/" + file);
    const RunConfig run = LoadRunConfig(root, {"ekf", "smoother"});
    const ekf::EkfOptions eo = ekf::ReadEkfOptions(root.Child("ekf"));
    const SmootherOptions so = ReadSmootherOptions(root.Child("smoother"));
    root.CheckNoUnknownKeys();
    const std::string out = w.dir + "/out_" + file;
    std::filesystem::remove_all(out);
    std::ostringstream lines;
    ProgressReporter front_end("test front end", 1.0, ProgressReporter::Style::kLines, &lines);
    BatchProgress progress;
    progress.front_end = &front_end;
    progress.solve_lines = &lines;
    progress.label = "test";
    const BatchRunResult r = RunBatch(run, eo, so, out, progress);
    EXPECT_NE(r.summary.find("termination: CONVERGENCE"), std::string::npos) << r.summary;
    const std::string p = lines.str();
    EXPECT_NE(p.find("test front end: done"), std::string::npos) << p;
    EXPECT_NE(p.find("test solve: pass 1, iteration 0 (at most " +
                     std::to_string(so.max_iterations) + "): cost "),
              std::string::npos)
        << p;
    EXPECT_NE(p.find("test solve: pass 1, iteration 1 "), std::string::npos) << p;
    EXPECT_NE(p.find("test solve: pass 1 done: "), std::string::npos) << p;
    EXPECT_NE(p.find(", CONVERGENCE, "), std::string::npos) << p;
    EXPECT_NE(r.summary.find("iterations"), std::string::npos);
    ASSERT_GT(r.vehicle.size(), 1000u);
    for (const char* f : {"traj.txt", "traj_tum.txt", "vehicle.txt", "vehicle_tum.txt",
                          "imuerror.txt", "std.txt"}) {
      std::ifstream in(out + "/" + f);
      ASSERT_TRUE(in.good()) << out << "/" << f;
      std::size_t rows = 0;
      std::string line;
      while (std::getline(in, line)) {
        if (!line.empty() && line[0] != '#') ++rows;
      }
      EXPECT_EQ(rows, r.vehicle.size()) << file << ": " << f;
    }
    // The marginal std is written (non-zero position std after the start).
    std::ifstream in(out + "/std.txt");
    std::string line, last;
    while (std::getline(in, line)) last = line;
    std::istringstream row(last);
    double t = 0.0, sx = 0.0;
    row >> t >> sx;
    EXPECT_GT(sx, 0.0) << file;
  }
}

// ---------------------------------------------------------------------------
// Bad input.
// ---------------------------------------------------------------------------

struct Smoke {
  Written w;
  RunConfig run;
  ImuData imu;
};

const Smoke& SmokeMems() {
  static const Smoke s = [] {
    Smoke out;
    out.w = Simulate("smoke", /*errors=*/true, 2, "smoke_bad");
    out.run = LoadRunConfig(out.w.dir + "/wheel_imu.yaml");
    out.imu = ReadImu(out.run.imu);
    return out;
  }();
  return s;
}

std::string TimeText(double t) {
  char buf[64];
  std::snprintf(buf, sizeof(buf), "t = %.6f s", t);
  return buf;
}

TEST(SmootherBatchBadInput, NanInAFactorNamesTheTimeAndTheFactor) {
  const Smoke& d = SmokeMems();
  BatchSmoother s(d.run, ekf::EkfOptions(), SmootherOptions());
  s.Build(d.imu);
  const std::size_t k = s.nodes().size() / 2;
  s.mutable_nodes()[k].v_n[0] = std::numeric_limits<double>::quiet_NaN();
  try {
    s.Solve();
    FAIL() << "a NaN velocity must not be solved";
  } catch (const InputError& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("non-finite"), std::string::npos) << what;
    EXPECT_NE(what.find("IMU"), std::string::npos) << what;
    // The IMU factor into the node: named by its interval's start time.
    EXPECT_NE(what.find(TimeText(s.nodes()[k - 1].t)), std::string::npos) << what;
  }
}

TEST(SmootherBatchBadInput, DegenerateWindowNamesTheTime) {
  const Smoke& d = SmokeMems();
  // A configured attitude without a static period initialises at the first
  // sample; the data end half an update interval later: no update epoch
  // after t0.
  RunConfig run = d.run;
  run.initial.static_duration = 0.0;
  ASSERT_TRUE(run.initial.attitude_rpy.has_value());
  const double t0 = d.imu.samples.front().t;
  ImuData cut = d.imu;
  const double t_end = t0 + 0.5 * run.update_interval;
  while (!cut.samples.empty() && cut.samples.back().t > t_end) cut.samples.pop_back();
  cut.gaps.clear();
  BatchSmoother s(run, ekf::EkfOptions(), SmootherOptions());
  try {
    s.Build(cut);
    FAIL() << "a window without a second node must not be built";
  } catch (const InputError& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("degenerate window"), std::string::npos) << what;
    EXPECT_NE(what.find(TimeText(t0)), std::string::npos) << what;
  }
}

TEST(SmootherBatchBadInput, NonConvergedSolveIsAnError) {
  const Smoke& d = SmokeMems();
  SmootherOptions so;
  so.max_iterations = 1;
  BatchSmoother s(d.run, ekf::EkfOptions(), so);
  s.Build(d.imu);
  for (Node& n : s.mutable_nodes()) n.v_n[1] += 0.5;  // far from the optimum
  try {
    s.Solve();
    FAIL() << "one iteration from a perturbed guess must not count as converged";
  } catch (const InputError& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("did not converge"), std::string::npos) << what;
    EXPECT_NE(what.find("smoother.max_iterations"), std::string::npos) << what;
  }
}

TEST(SmootherBatchBadInput, UnknownSmootherKeyIsAnError) {
  const std::string dir = TempDir("keys");
  std::filesystem::create_directories(dir);
  const std::string path = dir + "/s.yaml";
  std::ofstream(path) << "smoother:\n  loss: huber\n  los_scale: 2\n";
  const ConfigReader root = ConfigReader::Load(path);
  const SmootherOptions so = ReadSmootherOptions(root.Child("smoother"));
  EXPECT_EQ(so.loss, RobustLoss::kHuber);
  EXPECT_THROW(root.CheckNoUnknownKeys(), InputError);
  std::ofstream(path) << "smoother:\n  loss: tukey\n";
  EXPECT_THROW(ReadSmootherOptions(ConfigReader::Load(path).Child("smoother")), InputError);
}

}  // namespace
}  // namespace smoother
}  // namespace wheelins
