// Simulated GNSS receiver; the model is in gnss_model.h.
#include "wheelins/simulator/gnss_model.h"

#include <cmath>
#include <cstdio>
#include <fstream>
#include <numeric>
#include <stdexcept>

#include "wheelins/core/error.h"
#include "wheelins/simulator/random.h"

namespace wheelins::simulator {

namespace {
// Random streams of the receiver (random.h), apart from the simulation's
// (simulation.cc) so that GNSS settings change no other sensor's noise.
enum GnssStream : std::uint64_t {
  kStreamGnssNoise = 2000,
  kStreamGnssOutliers = 2001,
  kStreamGnssMultipath = 2002,
  kStreamGnssAfterOutage = 2003,
};
constexpr double kGridTolerance = 1e-9;  // [grid steps]

// Class values: horizontal total 2 cm / 0.3 m / 2 m and vertical 1.5 x,
// 1.67 x, 1.75 x of it, split 60 % white / 80 % Gauss-Markov in std
// (0.6^2 + 0.8^2 = 1); correlation times of an RTK fix's residual
// (ambiguity-fixed, minutes), a float solution's and a single-point
// solution's (atmosphere and orbits, several minutes).
constexpr double kWhiteShare = 0.6;
constexpr double kGmShare = 0.8;
struct ClassValues {
  const char* name;
  double horizontal, vertical, gm_time;  // [m], [m], [s]
};
constexpr ClassValues kClasses[] = {
    {"rtk_fixed", 0.02, 0.03, 60.0},
    {"rtk_float", 0.3, 0.5, 120.0},
    {"single", 2.0, 3.5, 300.0},
};

Vec3 Direction(DisplacementDirection d, Rng* rng) {
  const double angle = rng->Uniform(0.0, 2.0 * kPi);
  const double z = d == DisplacementDirection::k3d ? rng->Uniform(-1.0, 1.0) : 0.0;
  const double r = std::sqrt(1.0 - z * z);
  return Vec3(r * std::cos(angle), r * std::sin(angle), z);
}

Vec3 Displacement(const DisplacementSpec& s, Rng* rng) {
  const double size = rng->Uniform(s.min, s.max);
  return size * Direction(s.direction, rng);
}

// Multipath: one displacement per run, held on its epochs.
void AddMultipath(const GnssSpec& spec, double t_begin, double t_end, std::uint64_t seed,
                  std::vector<GnssEpoch>* grid) {
  const GnssOutlierSpec& o = spec.outliers;
  if (o.multipath_runs.empty()) return;
  Rng rng(seed, kStreamGnssMultipath);
  for (const TimeInterval& run : o.multipath_runs.Resolve(t_begin, t_end)) {
    const Vec3 d = Displacement(o.multipath_size, &rng);
    for (GnssEpoch& e : *grid) {
      if (e.t >= run.start && e.t < run.end) {
        e.displacement_n += d;
        e.flags |= kGnssMultipath;
      }
    }
  }
}

// Outliers in the first `after_window` s after each outage of the protocol.
void AddAfterOutage(const GnssSpec& spec, double t_begin, double t_end, std::uint64_t seed,
                    std::vector<GnssEpoch>* grid) {
  const GnssOutlierSpec& o = spec.outliers;
  if (o.after_outages.empty()) return;
  std::vector<TimeInterval> windows;
  for (const TimeInterval& out : o.after_outages.Resolve(t_begin, t_end)) {
    windows.push_back({out.end, out.end + o.after_window});
  }
  Rng rng(seed, kStreamGnssAfterOutage);
  for (GnssEpoch& e : *grid) {
    if (!InOutage(windows, e.t)) continue;
    // Three draws per window epoch whatever the outcome (a fixed pattern).
    const bool hit = rng.Uniform01() < o.after_fraction;
    const Vec3 d = Displacement(o.after_size, &rng);
    if (!hit) continue;
    e.displacement_n += d;
    e.flags |= kGnssAfterOutage;
  }
}

// round(fraction * n) of the written epochs (partial Fisher-Yates).
void AddOutliers(const GnssSpec& spec, std::uint64_t seed, std::vector<GnssEpoch>* epochs) {
  const GnssOutlierSpec& o = spec.outliers;
  const std::size_t n = epochs->size();
  const std::size_t k = static_cast<std::size_t>(std::llround(o.fraction * n));
  if (k == 0) return;
  Rng rng(seed, kStreamGnssOutliers);
  std::vector<std::size_t> index(n);
  std::iota(index.begin(), index.end(), 0);
  for (std::size_t i = 0; i < k; ++i) {
    const std::size_t j = i + std::min(n - i - 1, static_cast<std::size_t>(rng.Uniform01() * (n - i)));
    std::swap(index[i], index[j]);
    GnssEpoch& e = (*epochs)[index[i]];
    e.displacement_n += Displacement(o.size, &rng);
    e.flags |= kGnssOutlier;
  }
}

std::string Fixed(double x, int decimals) {
  char buf[64];
  std::snprintf(buf, sizeof(buf), "%.*f", decimals, x);
  return buf;
}
constexpr int kDegreeDecimals = 11;
constexpr int kMetreDecimals = 5;
constexpr int kTimeDecimals = 6;  // 1 / 3 Hz to 0.5 us
}  // namespace

Vec3 GnssNoiseSpec::TotalStd() const {
  const double h = std::hypot(white_horizontal, gm_horizontal);
  return Vec3(h, h, std::hypot(white_vertical, gm_vertical));
}

GnssNoiseSpec GnssNoiseSpec::Class(const std::string& name) {
  for (const ClassValues& c : kClasses) {
    if (name != c.name) continue;
    GnssNoiseSpec s;
    s.white_horizontal = kWhiteShare * c.horizontal;
    s.gm_horizontal = kGmShare * c.horizontal;
    s.white_vertical = kWhiteShare * c.vertical;
    s.gm_vertical = kGmShare * c.vertical;
    s.gm_time = c.gm_time;
    return s;
  }
  throw std::invalid_argument("unknown GNSS class '" + name + "'");
}

std::vector<GnssEpoch> SimulateGnss(const GnssSpec& spec, const VehicleMotion& motion,
                                    double t_begin, double t_end, std::uint64_t seed) {
  const long j0 = static_cast<long>(std::ceil(t_begin * spec.rate - kGridTolerance));
  const long j1 = static_cast<long>(std::floor(t_end * spec.rate + kGridTolerance));
  const double dt = 1.0 / spec.rate;
  const GnssNoiseSpec& n = spec.noise;
  const Vec3 std_ned = n.TotalStd();
  Rng noise(seed, kStreamGnssNoise);
  // Unit-std Gauss-Markov state, scaled per axis.
  Vec3 gm_unit = GaussianVec3(&noise, 1.0);
  const Vec3 white_std(n.white_horizontal, n.white_horizontal, n.white_vertical);
  const Vec3 gm_std(n.gm_horizontal, n.gm_horizontal, n.gm_vertical);

  std::vector<GnssEpoch> grid;
  grid.reserve(j1 >= j0 ? static_cast<std::size_t>(j1 - j0 + 1) : 0);
  for (long j = j0; j <= j1; ++j) {
    GnssEpoch e;
    e.t = j * dt;
    const VehicleState vs = motion.Evaluate(e.t, true);
    e.p_true_n = vs.p_n + vs.C_n_v * spec.lever_arm_v;
    if (j > j0) AdvanceGaussMarkov(&gm_unit, 1.0, n.gm_time, dt, &noise);
    const Vec3 white = GaussianVec3(&noise, 1.0);
    e.p_meas_n = white.cwiseProduct(white_std) + gm_unit.cwiseProduct(gm_std);
    e.std_ned = std_ned;
    grid.push_back(e);
  }
  if (spec.errors) {
    AddMultipath(spec, t_begin, t_end, seed, &grid);
    AddAfterOutage(spec, t_begin, t_end, seed, &grid);
  }
  const std::vector<TimeInterval> outages = spec.outages.Resolve(t_begin, t_end);
  std::vector<GnssEpoch> written;
  written.reserve(grid.size());
  for (const GnssEpoch& e : grid) {
    if (!InOutage(outages, e.t)) written.push_back(e);
  }
  if (spec.errors) AddOutliers(spec, seed, &written);
  for (GnssEpoch& e : written) {
    // p_meas_n held the noise so far.
    const Vec3 error = spec.errors ? Vec3(e.p_meas_n + e.displacement_n) : Vec3::Zero();
    e.p_meas_n = e.p_true_n + error;
  }
  return written;
}

void WriteGnssFiles(const GnssSpec& spec, const std::vector<GnssEpoch>& epochs,
                    const std::string& gnss_path, const std::string& truth_path,
                    const std::string& header) {
  const LocalNed ned(spec.origin);
  auto geodetic = [&ned](const Vec3& p_n) {
    const Geodetic g = ned.FromNed(p_n);
    return Fixed(g.lat * kRadToDeg, kDegreeDecimals) + ' ' +
           Fixed(g.lon * kRadToDeg, kDegreeDecimals) + ' ' + Fixed(g.h, kMetreDecimals);
  };
  auto metres = [](const Vec3& v) {
    return Fixed(v.x(), kMetreDecimals) + ' ' + Fixed(v.y(), kMetreDecimals) + ' ' +
           Fixed(v.z(), kMetreDecimals);
  };
  std::ofstream gnss(gnss_path, std::ios::binary);
  std::ofstream truth(truth_path, std::ios::binary);
  truth << header
        << "# time[s] lat[deg] lon[deg] height[m] north east down [m] (true antenna) "
           "d_north d_east d_down [m] (outlier displacement) flags (1 outlier, 2 multipath, "
           "4 after an outage)\n";
  for (const GnssEpoch& e : epochs) {
    const std::string t = Fixed(e.t, kTimeDecimals);
    gnss << t << ' ' << geodetic(e.p_meas_n) << ' ' << metres(e.std_ned) << '\n';
    truth << t << ' ' << geodetic(e.p_true_n) << ' ' << metres(e.p_true_n) << ' '
          << metres(e.displacement_n) << ' ' << e.flags << '\n';
  }
  gnss.close();
  truth.close();
  if (!gnss) throw InputError(gnss_path, "", "cannot write the file");
  if (!truth) throw InputError(truth_path, "", "cannot write the file");
}

}  // namespace wheelins::simulator
