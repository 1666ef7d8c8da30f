// Tests of the simulated GNSS receiver (simulator/gnss_model.h, issue 19
// item 1):
//  - the error classes: per-axis RMS of the fix errors equals the class's
//    total std, and the autocorrelation at lags 1 s and tau shows the
//    Gauss-Markov part (gm^2 / std^2 e^{-lag/tau});
//  - gnss.txt parses (KF-GINS format), round-trips through LocalNed to the
//    true antenna of gnss_truth.txt, and the true antenna is p_v + C_n_v l
//    with the true attitude (pitch of the hills included);
//  - the run configs' gnss section: the wheel's lever arm in v, the body
//    IMU's in b (checked against the body truth), the origin;
//  - outages leave no epoch; outliers, multipath runs and after-outage
//    outliers as configured, their std left as the class's;
//  - the same seed gives a byte-identical gnss.txt, GNSS settings change no
//    other file (the configs only gain their gnss section);
//  - bad keys are InputErrors naming the file, line and key.
// The generated configs are read with ConfigReader, not LoadRunConfig: the
// run config's gnss registration is not part of this change.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <map>
#include <sstream>

#include "support/test_temp_path.h"
#include "wheelins/core/config.h"
#include "wheelins/core/error.h"
#include "wheelins/core/geodesy.h"
#include "wheelins/simulator/dataset_writer.h"
#include "wheelins/simulator/simulation.h"

namespace wheelins::simulator {
namespace {

const std::string kSmoke = std::string(WHEELINS_SOURCE_DIR) + "/data/smoke/simulation.yaml";
// gnss.txt columns.
enum GnssColumn { kTime, kLat, kLon, kHeight, kStdNorth, kStdEast, kStdDown, kGnssColumns };
// gnss_truth.txt columns after time, lat, lon, height.
enum TruthColumn { kNorth = 4, kDisplacement = 7, kFlags = 10, kTruthColumns };
constexpr int kMinDegreeDecimals = 9;
constexpr double kRoundTripTol = 1e-3;  // [m]
constexpr double kRmsRelTol = 0.08;      // class RMS, over 40000 s (~330 correlation times)
constexpr double kAcfTol = 0.08;         // autocorrelation
constexpr double kMaxSigmas = 6.0;       // a clean epoch's error bound
constexpr double kPrintTol = 1e-5;       // [m], the files' 5 decimals

std::string ReadAll(const std::string& p) {
  std::ifstream f(p, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(f), {});
}

std::string WriteText(const std::string& name, const std::string& text) {
  const std::string p = test::TestTempPath(name);
  std::ofstream(p) << text;
  return p;
}

// The smoke definition without its gnss block, and with `gnss` instead.
std::string SmokeWith(const std::string& gnss) {
  std::string text = ReadAll(kSmoke);
  const std::size_t at = text.find("\ngnss:");
  if (at != std::string::npos) text.resize(at + 1);
  return text + gnss;
}

struct Rows {
  std::vector<std::vector<double>> values;
  std::vector<std::vector<std::string>> tokens;
};
Rows ReadRows(const std::string& path, std::size_t columns) {
  Rows r;
  std::ifstream f(path);
  std::string line;
  while (std::getline(f, line)) {
    if (line.empty() || line[0] == '#') continue;
    std::istringstream in(line);
    std::vector<std::string> tok{std::istream_iterator<std::string>(in), {}};
    EXPECT_EQ(tok.size(), columns) << path << ": " << line;
    std::vector<double> v;
    for (const auto& t : tok) v.push_back(std::stod(t));
    r.values.push_back(v);
    r.tokens.push_back(tok);
  }
  return r;
}

struct Written {
  SimulationConfig config;
  Dataset dataset;
  std::string dir;
};
Written Generate(const std::string& name, const std::string& definition) {
  Written w;
  w.config = LoadSimulationConfig(WriteText(name + ".yaml", definition));
  w.dataset = Simulate(w.config);
  w.dir = test::TestTempPath(name);
  std::filesystem::remove_all(w.dir);
  WriteDataset(w.config, w.dataset, w.dir);
  return w;
}

// Errors of the clean fixes (outliers none) over a long straight drive.
std::vector<Vec3> ClassErrors(const std::string& cls, GnssNoiseSpec* noise) {
  const SimulationConfig c = LoadSimulationConfig(WriteText(
      cls + ".yaml",
      "name: g\nseed: 3\nimu_rate: 10\nroute: {type: straight, length: 50000}\n"
      "speed: {type: phases, phases: [1, 40000]}\nvehicle: {wheel_side: right}\n"
      "wheel_imu: {wheel_radius: 0.3}\ngnss: {rate: 1, class: " + cls + "}\n"));
  *noise = c.gnss.noise;
  const VehicleMotion motion = BuildMotion(c);
  std::vector<Vec3> e;
  for (const GnssEpoch& g : SimulateGnss(c.gnss, motion, c.start_time, motion.t_end(), c.seed)) {
    e.push_back(g.p_meas_n - g.p_true_n);
  }
  return e;
}

double Autocorrelation(const std::vector<Vec3>& e, int axis, std::size_t lag) {
  double num = 0.0, den = 0.0;
  for (std::size_t i = 0; i < e.size(); ++i) {
    den += e[i][axis] * e[i][axis];
    if (i + lag < e.size()) num += e[i][axis] * e[i + lag][axis];
  }
  return num / den;
}

TEST(GnssModel, ClassRmsAndGaussMarkovCorrelation) {
  for (const std::string cls : {"rtk_fixed", "rtk_float", "single"}) {
    GnssNoiseSpec n;
    const std::vector<Vec3> e = ClassErrors(cls, &n);
    ASSERT_GT(e.size(), 30000u);
    const Vec3 std = n.TotalStd();
    Vec3 ms = Vec3::Zero();
    for (const Vec3& x : e) ms += x.cwiseProduct(x) / e.size();
    const double rms_h = std::sqrt((ms.x() + ms.y()) / 2.0);
    const double rms_v = std::sqrt(ms.z());
    EXPECT_NEAR(rms_h, std.x(), kRmsRelTol * std.x()) << cls;
    EXPECT_NEAR(rms_v, std.z(), kRmsRelTol * std.z()) << cls;
    const double gm_share = n.gm_horizontal * n.gm_horizontal / (std.x() * std.x());
    for (const double lag : {1.0, n.gm_time}) {
      const double expected = gm_share * std::exp(-lag / n.gm_time);
      const double acf = (Autocorrelation(e, 0, std::lround(lag)) + Autocorrelation(e, 1, std::lround(lag))) / 2.0;
      EXPECT_NEAR(acf, expected, kAcfTol) << cls << " lag " << lag;
    }
    std::printf("%s: rms_h %.4f (std %.4f) rms_v %.4f (std %.4f) acf(1 s) %.3f (%.3f)\n",
                cls.c_str(), rms_h, std.x(), rms_v, std.z(),
                (Autocorrelation(e, 0, 1) + Autocorrelation(e, 1, 1)) / 2.0,
                gm_share * std::exp(-1.0 / n.gm_time));
  }
  GnssNoiseSpec n;
  ClassErrors("rtk_fixed", &n);
  EXPECT_NEAR(n.TotalStd().x(), 0.02, 1e-12);  // the documented class values
  EXPECT_NEAR(n.TotalStd().z(), 0.03, 1e-12);
}

TEST(GnssFiles, ParseAndRoundTripToTheTrueAntenna) {
  const Written w = Generate("files", SmokeWith(
      "gnss: {rate: 2, class: rtk_float, lever_arm: [0.4, -0.3, -1.2], origin: [30.5, 114.3, 21.5]}\n"));
  const Rows g = ReadRows(w.dir + "/gnss.txt", kGnssColumns);
  const Rows t = ReadRows(w.dir + "/gnss_truth.txt", kTruthColumns);
  ASSERT_EQ(g.values.size(), t.values.size());
  const double t0 = w.dataset.t_begin, t1 = t0 + w.dataset.duration;
  ASSERT_EQ(g.values.size(), static_cast<std::size_t>(std::floor(t1 * 2) - std::ceil(t0 * 2) + 1));
  const LocalNed ned(w.config.gnss.origin);
  const VehicleMotion motion = BuildMotion(w.config);
  const Vec3 std = w.config.gnss.noise.TotalStd();
  const Vec3& l = w.config.gnss.lever_arm_v;
  double max_attitude_effect = 0.0;
  for (std::size_t i = 0; i < g.values.size(); ++i) {
    const auto& gv = g.values[i];
    const auto& tv = t.values[i];
    ASSERT_EQ(gv[kTime], tv[kTime]);
    EXPECT_NEAR(gv[kTime] * 2.0, std::round(gv[kTime] * 2.0), 1e-9);  // on the 0.5 s grid
    for (int c : {kLat, kLon}) {
      const std::string& tok = g.tokens[i][c];
      EXPECT_GE(static_cast<int>(tok.size() - tok.find('.') - 1), kMinDegreeDecimals) << tok;
    }
    EXPECT_LT((Vec3(gv[kStdNorth], gv[kStdEast], gv[kStdDown]) - std).norm(), kPrintTol);
    const Vec3 p_true(tv[kNorth], tv[kNorth + 1], tv[kNorth + 2]);
    const Vec3 p_true_geo = ned.ToNed({tv[kLat] * kDegToRad, tv[kLon] * kDegToRad, tv[kHeight]});
    EXPECT_LT((p_true_geo - p_true).norm(), kRoundTripTol);
    const Vec3 p_fix = ned.ToNed({gv[kLat] * kDegToRad, gv[kLon] * kDegToRad, gv[kHeight]});
    EXPECT_LT((p_fix - w.dataset.gnss[i].p_meas_n).norm(), kRoundTripTol);
    const Vec3 err = p_fix - p_true;
    EXPECT_TRUE((err.cwiseAbs().array() < kMaxSigmas * std.array()).all()) << err.transpose();
    EXPECT_EQ(tv[kFlags], 0.0);
    // The true antenna with the true attitude.
    const VehicleState vs = motion.Evaluate(gv[kTime], true);
    EXPECT_LT((vs.p_n + vs.C_n_v * l - p_true).norm(), kRoundTripTol);
    const Mat3 yaw_only = EulerToMatrix<double>(Vec3(0.0, 0.0, vs.rpy.z()));
    max_attitude_effect = std::max(max_attitude_effect, (vs.C_n_v * l - yaw_only * l).norm());
  }
  EXPECT_GT(max_attitude_effect, 0.1);  // the smoke hill's 8 deg pitch moves a 1.2 m mast
}

TEST(GnssFiles, RunConfigSectionsHoldTheLeverArmsAndTheOrigin) {
  const Written w = Generate("configs", SmokeWith(
      "gnss: {lever_arm: [0.4, -0.3, -1.2], origin: [30.5, 114.3, 21.5]}\n"));
  const GnssSpec& s = w.config.gnss;
  // The dead-reckoning config stays without the receiver; its GNSS-aided
  // twin has the section.
  EXPECT_FALSE(ConfigReader::Load(w.dir + "/wheel_imu.yaml").Has("gnss"));
  EXPECT_FALSE(ConfigReader::Load(w.dir + "/body_imu.yaml").Has("gnss"));
  const ConfigReader wheel =
      ConfigReader::Load(w.dir + "/wheel_imu_gnss.yaml").Child("gnss", true);
  EXPECT_EQ(wheel.String("path"), "gnss.txt");
  EXPECT_EQ(wheel.Vector3("lever_arm"), s.lever_arm_v);
  EXPECT_EQ(wheel.String("loss"), "huber");
  EXPECT_EQ(wheel.Number("loss_scale", 0.0, 100.0), 1.0);
  EXPECT_FALSE(wheel.Has("outages"));
  const Vec3 origin = wheel.Vector3("origin");
  EXPECT_NEAR(origin.x(), 30.5, 1e-12);
  EXPECT_NEAR(origin.y(), 114.3, 1e-12);
  EXPECT_NEAR(origin.z(), 21.5, 1e-12);
  EXPECT_FALSE(ConfigReader::Load(w.dir + "/wheelins_original.yaml").Has("gnss"));
  // Body IMU: antenna = p_imu + C_n_b l_b at every epoch (body truth at the
  // IMU rate, the epochs on its grid).
  const ConfigReader body =
      ConfigReader::Load(w.dir + "/body_imu_gnss.yaml").Child("gnss", true);
  EXPECT_EQ(body.String("lever_arm_frame"), "imu");
  const Vec3 l_b = body.Vector3("lever_arm");
  ASSERT_TRUE(w.dataset.body.has_value());
  const TruthSeries& bt = w.dataset.body->truth;
  for (const GnssEpoch& e : w.dataset.gnss) {
    const std::size_t k = static_cast<std::size_t>(std::lround((e.t - bt.front().t) * w.config.imu_rate));
    ASSERT_LT(k, bt.size());
    ASSERT_NEAR(bt[k].t, e.t, 1e-9);
    const Vec3 p = bt[k].p_imu_n + EulerToMatrix<double>(bt[k].rpy_imu) * l_b;
    EXPECT_LT((p - e.p_true_n).norm(), 1e-9);
  }
}

TEST(GnssFiles, OutagesLeaveNoEpochs) {
  for (const std::string outages : {"{length: 12, period: 30, first: 5}", "[[1010, 1020.5], [1040, 1042]]"}) {
    const Written w = Generate("outages", SmokeWith("gnss: {rate: 10, outages: " + outages + "}\n"));
    const Rows g = ReadRows(w.dir + "/gnss.txt", kGnssColumns);
    const double t0 = w.dataset.t_begin, t1 = t0 + w.dataset.duration;
    ConfigReader r = ConfigReader::Load(WriteText("schedule.yaml", "o: " + outages + "\n"));
    const std::vector<TimeInterval> out = ReadOutageSchedule(r, "o").Resolve(t0, t1);
    ASSERT_FALSE(out.empty());
    std::size_t expected = 0;
    for (long j = std::lround(std::ceil(t0 * 10)); j <= std::lround(std::floor(t1 * 10)); ++j) {
      if (!InOutage(out, j / 10.0)) ++expected;
    }
    EXPECT_EQ(g.values.size(), expected) << outages;
    for (const auto& v : g.values) EXPECT_FALSE(InOutage(out, v[kTime])) << v[kTime];
  }
}

TEST(GnssFiles, OutliersMultipathAndAfterOutageAsConfigured) {
  const Written w = Generate("outliers", SmokeWith(
      "gnss:\n  rate: 10\n  outliers:\n    fraction: 0.05\n    size: [0.3, 50]\n"
      "    multipath: {runs: {length: 10, period: 25, first: 3}, size: [0.5, 3]}\n"
      "    after_outages: {outages: {length: 8, period: 30, first: 10}, window: 5, "
      "size: [2, 4], direction: 3d}\n"));
  const Rows t = ReadRows(w.dir + "/gnss_truth.txt", kTruthColumns);
  const Rows g = ReadRows(w.dir + "/gnss.txt", kGnssColumns);
  const GnssOutlierSpec& o = w.config.gnss.outliers;
  const double t0 = w.dataset.t_begin, t1 = t0 + w.dataset.duration;
  const std::vector<TimeInterval> runs = o.multipath_runs.Resolve(t0, t1);
  std::vector<TimeInterval> windows;
  for (const TimeInterval& i : o.after_outages.Resolve(t0, t1)) windows.push_back({i.end, i.end + 5.0});
  std::size_t outliers = 0;
  std::map<std::size_t, Vec3> run_bias;
  for (std::size_t i = 0; i < t.values.size(); ++i) {
    const auto& v = t.values[i];
    const int flags = static_cast<int>(v[kFlags]);
    const Vec3 d(v[kDisplacement], v[kDisplacement + 1], v[kDisplacement + 2]);
    EXPECT_LT((Vec3(g.values[i][kStdNorth], g.values[i][kStdEast], g.values[i][kStdDown]) -
               w.config.gnss.noise.TotalStd()).norm(), kPrintTol);
    const bool in_run = InOutage(runs, v[kTime]);
    EXPECT_EQ((flags & kGnssMultipath) != 0, in_run) << v[kTime];
    EXPECT_EQ((flags & kGnssAfterOutage) != 0, InOutage(windows, v[kTime])) << v[kTime];  // fraction 1
    if (flags == kGnssOutlier) {
      EXPECT_GE(d.norm(), 0.3 - kPrintTol);
      EXPECT_LE(d.norm(), 50.0 + kPrintTol);
      EXPECT_EQ(d.z(), 0.0);  // horizontal
    }
    if (flags == kGnssAfterOutage) {
      EXPECT_GE(d.norm(), 2.0 - kPrintTol);
      EXPECT_LE(d.norm(), 4.0 + kPrintTol);
    }
    if (flags == kGnssMultipath) {
      EXPECT_GE(d.norm(), 0.5 - kPrintTol);
      EXPECT_LE(d.norm(), 3.0 + kPrintTol);
      for (std::size_t r = 0; r < runs.size(); ++r) {
        if (!InOutage({runs[r]}, v[kTime])) continue;
        if (run_bias.count(r)) {
          EXPECT_LT((run_bias[r] - d).norm(), 1e-9);  // held in the run
        }
        run_bias[r] = d;
      }
    }
    if (flags == 0) {
      EXPECT_EQ(d, Vec3::Zero());
    }
    if (flags & kGnssOutlier) ++outliers;
  }
  EXPECT_EQ(outliers, static_cast<std::size_t>(std::llround(0.05 * t.values.size())));
  EXPECT_GE(run_bias.size(), 2u);
  bool vertical_after = false;
  for (const GnssEpoch& e : w.dataset.gnss) {
    if (e.flags == kGnssAfterOutage && std::abs(e.displacement_n.z()) > 1e-3) vertical_after = true;
  }
  EXPECT_TRUE(vertical_after);  // direction 3d
}

TEST(GnssFiles, SameSeedSameFileAndNoOtherFileChanges) {
  const Written none = Generate("none", SmokeWith(""));
  EXPECT_FALSE(std::filesystem::exists(none.dir + "/gnss.txt"));
  EXPECT_FALSE(std::filesystem::exists(none.dir + "/wheel_imu_gnss.yaml"));
  const Written a = Generate("a", SmokeWith("gnss: {class: single, outliers: {fraction: 0.1}}\n"));
  const Written b = Generate("b", SmokeWith("gnss: {class: single, outliers: {fraction: 0.1}}\n"));
  const Written c = Generate("c", SmokeWith("gnss: {rate: 5, class: rtk_fixed, outages: [[1020, 1030]]}\n"));
  EXPECT_EQ(ReadAll(a.dir + "/gnss.txt"), ReadAll(b.dir + "/gnss.txt"));
  EXPECT_EQ(ReadAll(a.dir + "/gnss_truth.txt"), ReadAll(b.dir + "/gnss_truth.txt"));
  EXPECT_NE(ReadAll(a.dir + "/gnss.txt"), ReadAll(c.dir + "/gnss.txt"));
  for (const auto& entry : std::filesystem::directory_iterator(none.dir)) {
    const std::string f = entry.path().filename().string();
    const std::string base = ReadAll(entry.path().string());
    for (const Written* w : {&a, &c}) {
      EXPECT_EQ(ReadAll(w->dir + "/" + f), base) << f;
      // The GNSS-aided twin of a run config is it and the gnss section.
      if (f == "wheel_imu.yaml" || f == "body_imu.yaml") {
        const std::string twin = ReadAll(w->dir + "/" + f.substr(0, f.size() - 5) + "_gnss.yaml");
        ASSERT_GT(twin.size(), base.size()) << f;
        EXPECT_EQ(twin.substr(0, base.size()), base) << f;
        EXPECT_EQ(twin.substr(base.size(), 5), "gnss:") << f;
      }
    }
  }
  // Another seed, another gnss.txt.
  SimulationConfig other = a.config;
  other.seed += 1;
  EXPECT_NE(SimulateGnss(other.gnss, BuildMotion(other), 1000, 1060, other.seed)[0].p_meas_n,
            SimulateGnss(a.config.gnss, BuildMotion(a.config), 1000, 1060, a.config.seed)[0].p_meas_n);
}

TEST(GnssFiles, ExactFixesWithoutErrors) {
  SimulationConfig c = LoadSimulationConfig(WriteText("exact.yaml", SmokeWith(
      "gnss: {class: single, outliers: {fraction: 0.5}}\n")));
  c.DisableErrors();
  const Dataset d = Simulate(c);
  ASSERT_FALSE(d.gnss.empty());
  for (const GnssEpoch& e : d.gnss) {
    EXPECT_EQ(e.p_meas_n, e.p_true_n);
    EXPECT_EQ(e.flags, 0);
    EXPECT_EQ(e.std_ned, c.gnss.noise.TotalStd());  // the std stays the class's
  }
}

TEST(GnssConfig, BadKeysNameFileLineAndKey) {
  const std::pair<const char*, const char*> cases[] = {
      {"gnss: {rate: 20}", "gnss.rate"},
      {"gnss: {class: ppp}", "gnss.class"},
      {"gnss: {lever_arm: [1, 2]}", "gnss.lever_arm"},
      {"gnss: {origin: [95, 0, 0]}", "gnss.origin"},
      {"gnss: {white_std: [0, 0], gm_std: [0, 0]}", "gnss.gm_std"},
      {"gnss: {gm_time: 0}", "gnss.gm_time"},
      {"gnss: {outages: {length: 60, period: 30}}", "gnss.outages.period"},
      {"gnss: {outliers: {fraction: 1.5}}", "gnss.outliers.fraction"},
      {"gnss: {outliers: {size: [3, 1]}}", "gnss.outliers.size"},
      {"gnss: {outliers: {direction: up}}", "gnss.outliers.direction"},
      {"gnss: {outliers: {multipath: {runs: [[5, 1]]}}}", "gnss.outliers.multipath.runs"},
      {"gnss: {outliers: {after_outages: {window: -1}}}", "gnss.outliers.after_outages.window"},
      {"gnss: {rtk: fixed}", "gnss.rtk"},
  };
  for (const auto& [text, key] : cases) {
    const std::string path = WriteText("bad.yaml", SmokeWith(std::string(text) + "\n"));
    try {
      LoadSimulationConfig(path);
      ADD_FAILURE() << "no error for " << text;
    } catch (const InputError& e) {
      const std::string m = e.what();
      EXPECT_NE(m.find(path), std::string::npos) << m;
      EXPECT_NE(m.find("line"), std::string::npos) << m;
      EXPECT_NE(m.find(key), std::string::npos) << text << ": " << m;
    }
  }
}

}  // namespace
}  // namespace wheelins::simulator
