// The `gnss` block of a simulation definition (gnss_model.h); keys, units and
// defaults in docs/datasets.md.
#include <cmath>

#include "wheelins/simulator/gnss_model.h"

namespace wheelins::simulator {

namespace {
constexpr double kMinRate = 1.0, kMaxRate = 10.0;  // [Hz]
constexpr double kMaxLeverArm = 10.0;              // [m]
constexpr double kMaxStd = 100.0;                  // [m]
constexpr double kMaxGmTime = 1e6;                 // [s]
constexpr double kMaxDisplacement = 1e4;           // [m]
constexpr double kMaxWindow = 1e4;                 // [s]
constexpr double kMaxHeight = 1e5;                 // [m]
constexpr int kPair = 2;
// Defaults of the displacement sizes (issue 19 item 6) [m].
constexpr double kOutlierMin = 0.3, kOutlierMax = 50.0;
constexpr double kMultipathMin = 0.5, kMultipathMax = 3.0;

// `size: [min, max]` and `direction` of a displacement.
DisplacementSpec ReadDisplacement(const ConfigReader& r, double min, double max) {
  DisplacementSpec d;
  d.min = min;
  d.max = max;
  if (r.Has("size")) {
    const std::vector<double> v = r.Numbers("size", kPair);
    if (!(v[0] >= 0.0 && v[1] >= v[0] && v[1] <= kMaxDisplacement)) {
      throw r.Error("size", "expected [min, max] with 0 <= min <= max <= " +
                                std::to_string(kMaxDisplacement) + " m");
    }
    d.min = v[0];
    d.max = v[1];
  }
  d.direction = r.Choice("direction", "horizontal", {"horizontal", "3d"}) == "3d"
                    ? DisplacementDirection::k3d
                    : DisplacementDirection::kHorizontal;
  return d;
}

// `key: [horizontal, vertical]` [m], each in [0, kMaxStd].
void ReadPair(const ConfigReader& r, const std::string& key, double* horizontal, double* vertical) {
  if (!r.Has(key)) return;
  const std::vector<double> v = r.Numbers(key, kPair);
  if (!(v[0] >= 0.0 && v[0] <= kMaxStd && v[1] >= 0.0 && v[1] <= kMaxStd)) {
    throw r.Error(key, "expected [horizontal, vertical] stds in [0, " + std::to_string(kMaxStd) + "] m");
  }
  *horizontal = v[0];
  *vertical = v[1];
}
}  // namespace

GnssSpec ReadGnssSpec(const ConfigReader& g, double latitude) {
  GnssSpec s;
  s.enabled = true;
  s.rate = g.Number("rate", s.rate, kMinRate, kMaxRate);
  s.lever_arm_v = g.Vector3("lever_arm", Vec3::Zero(), -kMaxLeverArm, kMaxLeverArm);
  if (g.Has("origin")) {
    const std::vector<double> o = g.Numbers("origin", 3);
    if (!(std::abs(o[0]) <= 90.0 && std::abs(o[1]) <= 180.0 && std::abs(o[2]) <= kMaxHeight)) {
      throw g.Error("origin", "expected [lat, lon, height]: |lat| <= 90 deg, |lon| <= 180 deg, "
                              "|height| <= 1e5 m");
    }
    s.origin = {o[0] * kDegToRad, o[1] * kDegToRad, o[2]};
  } else {
    s.origin = {latitude, 0.0, 0.0};
  }
  s.class_name = g.Choice("class", s.class_name, {"rtk_fixed", "rtk_float", "single"});
  s.noise = GnssNoiseSpec::Class(s.class_name);
  ReadPair(g, "white_std", &s.noise.white_horizontal, &s.noise.white_vertical);
  ReadPair(g, "gm_std", &s.noise.gm_horizontal, &s.noise.gm_vertical);
  s.noise.gm_time = g.Number("gm_time", s.noise.gm_time, 1e-3, kMaxGmTime);
  const Vec3 total = s.noise.TotalStd();
  if (!(total.x() > 0.0 && total.z() > 0.0)) {
    throw g.Error(g.Has("gm_std") ? "gm_std" : "white_std",
                  "the total std (white and gm combined) must be > 0 on every axis");
  }
  s.outages = ReadOutageSchedule(g, "outages");

  const ConfigReader o = g.Child("outliers");
  GnssOutlierSpec& out = s.outliers;
  out.fraction = o.Number("fraction", 0.0, 0.0, 1.0);
  out.size = ReadDisplacement(o, kOutlierMin, kOutlierMax);
  const ConfigReader mp = o.Child("multipath");
  out.multipath_runs = ReadOutageSchedule(mp, "runs");
  out.multipath_size = ReadDisplacement(mp, kMultipathMin, kMultipathMax);
  const ConfigReader after = o.Child("after_outages");
  out.after_outages = ReadOutageSchedule(after, "outages");
  out.after_window = after.Number("window", out.after_window, 0.0, kMaxWindow);
  out.after_fraction = after.Number("fraction", out.after_fraction, 0.0, 1.0);
  out.after_size = ReadDisplacement(after, kOutlierMin, kOutlierMax);
  return s;
}

}  // namespace wheelins::simulator
