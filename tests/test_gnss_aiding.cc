// GNSS position aiding through the registry (gnss/gnss_source.h): the
// registration and its config keys, and the EKF, the batch smoother and the
// sliding window on the simulated smoke route with its RTK-fixed receiver
// (data/smoke/simulation.yaml): each uses the fixes, withholds those in an
// outage, writes the outages it applied, and the EKF's gate and the
// smoothers' robust loss keep a gross outlier out of the trajectory.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include "support/test_temp_path.h"
#include "wheelins/core/config.h"
#include "wheelins/core/error.h"
#include "wheelins/core/io.h"
#include "wheelins/core/outage_schedule.h"
#include "wheelins/ekf/navigator.h"
#include "wheelins/ekf/wheel_ins_filter.h"
#include "wheelins/gnss/gnss_source.h"
#include "wheelins/simulator/dataset_writer.h"
#include "wheelins/simulator/simulation.h"
#include "wheelins/simulator/simulation_config.h"
#include "wheelins/smoother/batch_smoother.h"
#include "wheelins/smoother/sliding_window.h"

namespace wheelins {
namespace {

namespace fs = std::filesystem;

std::string TempDir(const std::string& name) {
  const fs::path dir = test::TestTempPath(name);
  fs::remove_all(dir);
  fs::create_directories(dir);
  return dir.string();
}

std::string ReadAll(const std::string& path) {
  std::ifstream in(path);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

// --- the registration --------------------------------------------------------

TEST(GnssAiding, RegisteredWithItsSectionAndPolicies) {
  const frontend::MeasurementKind& kind = gnss::GnssKind();
  const frontend::MeasurementRegistration* r =
      frontend::MeasurementRegistry::Global().FindSection("gnss");
  ASSERT_NE(r, nullptr);
  EXPECT_EQ(&r->kind, &kind);
  EXPECT_EQ(kind.count_key, "gnss");
  EXPECT_TRUE(kind.gated);
  EXPECT_TRUE(kind.absolute);
  EXPECT_EQ(kind.loss, frontend::SmootherLoss::kOwn);
  EXPECT_EQ(&gnss::GnssKind(), &kind);  // registered once
}

std::string OpenError(const std::string& section) {
  const std::string dir = TempDir("keys");
  std::ofstream(dir + "/gnss.txt") << "100.0 30.5 114.3 20.0 0.02 0.02 0.03\n";
  std::ofstream(dir + "/run.yaml") << "gnss:\n  path: gnss.txt\n" << section;
  try {
    frontend::OpenSources(ConfigReader::Load(dir + "/run.yaml"), RunConfig());
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

TEST(GnssAiding, BadKeysNameTheKey) {
  EXPECT_EQ(OpenError(""), "");
  EXPECT_NE(OpenError("  lever: [0, 0, 0]\n").find("gnss.lever"), std::string::npos);
  EXPECT_NE(OpenError("  loss: tukey\n").find("gnss.loss"), std::string::npos);
  EXPECT_NE(OpenError("  origin: [95, 114, 0]\n").find("gnss.origin"), std::string::npos);
  EXPECT_NE(OpenError("  lever_arm_frame: body\n").find("gnss.lever_arm_frame"),
            std::string::npos);
  EXPECT_NE(OpenError("  outages: {length: 60, period: 30}\n").find("gnss.outages.period"),
            std::string::npos);
}

// --- through the three estimators ------------------------------------------

// The smoke dataset with its receiver; configs derived from wheel_imu_gnss.yaml.
struct GnssDataset {
  simulator::Dataset data;
  std::string dir;
  double t0 = 0.0;  // first IMU sample
};

const GnssDataset& Smoke() {
  static const GnssDataset d = [] {
    GnssDataset s;
    simulator::SimulationConfig sim = simulator::LoadSimulationConfig(
        std::string(WHEELINS_SOURCE_DIR) + "/data/smoke/simulation.yaml");
    sim.seed = 3;
    s.data = simulator::Simulate(sim);
    s.dir = TempDir("smoke");
    simulator::WriteDataset(sim, s.data, s.dir);
    s.t0 = s.data.wheel.samples.front().t;
    return s;
  }();
  return d;
}

// wheel_imu_gnss.yaml with `extra` lines added to its gnss section (the
// section is the file's last), under a name of its own.
std::string Config(const std::string& name, const std::string& extra) {
  const std::string path = Smoke().dir + "/" + name + ".yaml";
  std::ofstream(path) << ReadAll(Smoke().dir + "/wheel_imu_gnss.yaml") << extra;
  return path;
}

// Horizontal error of the wheel centre against the truth, over all epochs
// and the largest inside [a, b).
class HorizontalError {
 public:
  HorizontalError(const TruthSeries& truth, double a, double b) : truth_(truth), a_(a), b_(b) {}
  void Add(const TrajectoryPoint& p) {
    const auto it = std::lower_bound(truth_.begin(), truth_.end(), p.t - 1e-9,
                                     [](const TruthRecord& r, double t) { return r.t < t; });
    if (it == truth_.end() || std::abs(it->t - p.t) > 1e-9) return;
    const double d = (p.p_n - it->p_wheel_n).head<2>().norm();
    sum_ += d * d;
    ++n_;
    if (p.t >= a_ && p.t < b_) max_inside_ = std::max(max_inside_, d);
  }
  double Rms() const { return n_ > 0 ? std::sqrt(sum_ / static_cast<double>(n_)) : NAN; }
  double MaxInside() const { return max_inside_; }

 private:
  const TruthSeries& truth_;
  double a_, b_;
  double sum_ = 0.0;
  std::size_t n_ = 0;
  double max_inside_ = 0.0;
};

struct Run {
  explicit Run(const std::string& path)
      : root(ConfigReader::Load(path)),
        config(LoadRunConfig(root, {"ekf", "smoother", "gnss"})),
        ekf(ekf::ReadEkfOptions(root.Child("ekf"))),
        smoother(smoother::ReadSmootherOptions(root.Child("smoother"))),
        window(smoother::ReadWindowOptions(root.Child("smoother"))),
        sources(frontend::OpenSources(root, config)) {
    ekf.mode = ekf::ResolveMode(ekf, config);
    ekf.mode_auto = false;
  }
  ConfigReader root;
  RunConfig config;
  ekf::EkfOptions ekf;
  smoother::SmootherOptions smoother;
  smoother::WindowOptions window;
  frontend::MeasurementSources sources;
};

struct Outcome {
  double rms = NAN;         // [m] horizontal error
  double max_inside = 0.0;  // [m] largest inside the interval asked for
  std::size_t used = 0;     // GNSS measurements the estimator used
  std::size_t rejected = 0; // by the EKF's gate
  std::string report;       // the source's summary lines
  std::string out_dir;      // where its files went
};

// The interval scored by MaxInside: the outage of the configs below.
constexpr double kOutageStart = 25.0, kOutageLength = 20.0;  // [s] after t0

// The error over the run, and the largest inside the configs' outage.
HorizontalError OutageError() {
  const double t0 = Smoke().t0;
  return HorizontalError(Smoke().data.wheel.truth, t0 + kOutageStart,
                         t0 + kOutageStart + kOutageLength);
}

Outcome Finish(const Run& run, const HorizontalError& error, const std::string& name) {
  Outcome o;
  o.rms = error.Rms();
  o.max_inside = error.MaxInside();
  o.report = frontend::SourceReports(run.sources);
  static int runs = 0;  // one folder per run
  o.out_dir = TempDir(name + std::to_string(++runs));
  frontend::WriteSourceFiles(run.sources, o.out_dir);
  return o;
}

Outcome RunEkf(const std::string& path) {
  Run run(path);
  const ImuData imu = ReadImu(run.config.imu);
  HorizontalError error = OutageError();
  ekf::WheelInsFilter filter(run.config, run.ekf);
  for (const auto& source : run.sources) filter.AddSource(source);
  filter.SetEpochCallback([&](const ekf::WheelInsFilter& f) { error.Add(f.Vehicle()); });
  for (std::size_t i = 0; i < imu.samples.size(); ++i) filter.AddImu(imu.samples[i], imu.AfterGap(i));
  filter.Finish();
  Outcome o = Finish(run, error, "ekf_out");
  for (const auto& [kind, counts] : filter.stats().extension) {
    if (kind == &gnss::GnssKind()) {
      o.used = static_cast<std::size_t>(counts.accepted);
      o.rejected = static_cast<std::size_t>(counts.rejected);
    }
  }
  return o;
}

Outcome RunBatch(const std::string& path) {
  Run run(path);
  const ImuData imu = ReadImu(run.config.imu);
  smoother::BatchSmoother batch(run.config, run.ekf, run.smoother);
  for (const auto& source : run.sources) batch.AddSource(source);
  batch.Build(imu);
  batch.Solve();
  HorizontalError error = OutageError();
  batch.Epochs([&](const estimation::OutputEpoch& e) { error.Add(e.vehicle); });
  Outcome o = Finish(run, error, "batch_out");
  for (const auto& [kind, n] : batch.counts().extension) {
    if (kind == &gnss::GnssKind()) o.used = n;
  }
  return o;
}

Outcome RunWindow(const std::string& path) {
  Run run(path);
  const ImuData imu = ReadImu(run.config.imu);
  HorizontalError error = OutageError();
  smoother::SlidingWindowSmoother window(run.config, run.ekf, run.smoother, run.window);
  for (const auto& source : run.sources) window.AddSource(source);
  window.SetCausalSink([&](const estimation::OutputEpoch& e) { error.Add(e.vehicle); });
  for (std::size_t i = 0; i < imu.samples.size(); ++i) window.AddImu(imu.samples[i], imu.AfterGap(i));
  window.Finish();
  Outcome o = Finish(run, error, "window_out");
  for (const auto& [kind, n] : window.stats().measurements) {
    if (kind == &gnss::GnssKind()) o.used = n;
  }
  return o;
}

std::string OutageLines() {
  std::ostringstream s;
  s << "  outages: {length: " << kOutageLength << ", period: 1000, first: " << kOutageStart
    << "}\n";
  return s.str();
}

void ExpectUsedWithheldAndBetter(const char* estimator, Outcome (*run)(const std::string&)) {
  const Outcome plain = run(Smoke().dir + "/wheel_imu.yaml");
  const Outcome aided = run(Config("aided", ""));
  const Outcome outage = run(Config("outage", OutageLines()));
  std::printf("%-6s horizontal RMS without GNSS %.4f m, with %.4f m (%zu used), with a %.0f s "
              "outage %.4f m (largest inside %.4f m, %zu used)\n",
              estimator, plain.rms, aided.rms, aided.used, kOutageLength, outage.rms,
              outage.max_inside, outage.used);
  EXPECT_EQ(plain.used, 0u) << estimator;
  // 1 Hz over the route from its first sample (the static start included).
  const std::size_t epochs = Smoke().data.gnss.size();
  EXPECT_GE(aided.used + 1, epochs - 1) << estimator;
  EXPECT_LE(aided.used, epochs) << estimator;
  EXPECT_LT(aided.rms, 0.05) << estimator;  // RTK fixed: 2 cm
  EXPECT_LT(aided.rms, 0.5 * plain.rms) << estimator;
  // The outage's fixes withheld, counted and written.
  EXPECT_NEAR(static_cast<double>(aided.used - outage.used), kOutageLength, 1.0) << estimator;
  EXPECT_NE(outage.report.find("withheld in 1 outages"), std::string::npos) << outage.report;
  const std::vector<TimeInterval> written = ReadOutageFile(outage.out_dir + "/gnss_outages.txt");
  ASSERT_EQ(written.size(), 1u);
  EXPECT_NEAR(written[0].start, Smoke().t0 + kOutageStart, 1e-9);
  EXPECT_NEAR(written[0].end - written[0].start, kOutageLength, 1e-9);
  EXPECT_FALSE(fs::exists(aided.out_dir + "/gnss_outages.txt"));
  EXPECT_GT(outage.max_inside, aided.max_inside) << estimator;
}

TEST(GnssAiding, TheEkfUsesTheFixesAndWithholdsAnOutage) {
  ExpectUsedWithheldAndBetter("ekf", RunEkf);
}
TEST(GnssAiding, TheBatchUsesTheFixesAndWithholdsAnOutage) {
  ExpectUsedWithheldAndBetter("batch", RunBatch);
}
TEST(GnssAiding, TheWindowUsesTheFixesAndWithholdsAnOutage) {
  ExpectUsedWithheldAndBetter("window", RunWindow);
}

TEST(GnssAiding, TheBatchBridgesAnOutageBetterThanTheEkf) {
  const std::string path = Config("bridge", OutageLines());
  const Outcome ekf = RunEkf(path);
  const Outcome batch = RunBatch(path);
  std::printf("largest horizontal error inside the outage: ekf %.4f m, batch %.4f m\n",
              ekf.max_inside, batch.max_inside);
  EXPECT_LT(batch.max_inside, ekf.max_inside);
}

// A fix moved by 20 m (its std left at RTK's): the EKF's gate rejects it,
// the batch's Huber loss leaves the trajectory where the others put it.
TEST(GnssAiding, AGrossOutlierIsRejectedByTheGateAndDownWeightedByTheBatch) {
  const std::string dir = Smoke().dir;
  std::istringstream lines(ReadAll(dir + "/gnss.txt"));
  std::ostringstream moved;
  std::string line;
  int k = 0;
  double t_outlier = 0.0;
  while (std::getline(lines, line)) {
    std::istringstream f(line);
    double t, lat, lon, h, sn, se, sd;
    f >> t >> lat >> lon >> h >> sn >> se >> sd;
    if (++k == 40) {  // on the route, after the static start
      lat += 20.0 / 6.371e6 / kDegToRad;  // ~20 m north
      t_outlier = t;
    }
    moved << std::fixed;
    moved.precision(11);
    moved << t << ' ' << lat << ' ' << lon << ' ' << h << ' ' << sn << ' ' << se << ' ' << sd
          << '\n';
  }
  std::ofstream(dir + "/gnss_outlier.txt") << moved.str();
  std::string config = ReadAll(dir + "/wheel_imu_gnss.yaml");
  const std::string key = "path: gnss.txt";
  config.replace(config.find(key), key.size(), "path: gnss_outlier.txt");
  std::ofstream(dir + "/outlier.yaml") << config;
  const Outcome clean_ekf = RunEkf(Config("clean", ""));
  const Outcome ekf = RunEkf(dir + "/outlier.yaml");
  const Outcome batch = RunBatch(dir + "/outlier.yaml");
  std::printf("outlier at t = %.1f s: ekf rejected %zu, RMS %.4f m (clean %.4f m), batch RMS %.4f m\n",
              t_outlier, ekf.rejected, ekf.rms, clean_ekf.rms, batch.rms);
  EXPECT_GE(ekf.rejected, 1u);
  EXPECT_LT(ekf.rms, 1.5 * clean_ekf.rms + 0.01);
  EXPECT_LT(batch.rms, 0.05);
}

}  // namespace
}  // namespace wheelins
