// The GNSS source and its registration (gnss_source.h).
#include "wheelins/gnss/gnss_source.h"

#include <algorithm>
#include <iomanip>
#include <memory>
#include <sstream>
#include <vector>

#include "wheelins/core/error.h"
#include "wheelins/core/geodesy.h"
#include "wheelins/core/gnss_io.h"
#include "wheelins/core/outage_schedule.h"
#include "wheelins/factors/gnss_position.h"

namespace wheelins {
namespace gnss {
namespace {

using factors::GnssPositionModel;

// A fix in n, ready to become a measurement.
struct Fix {
  double t = 0.0;
  Vec3 p_ant_n = Vec3::Zero();
  Vec3 sigma = Vec3::Zero();
};

struct GnssSettings {
  std::string path;
  GnssPositionModel::LeverArmFrame frame = GnssPositionModel::LeverArmFrame::kVehicle;
  Vec3 lever_arm = Vec3::Zero();
  bool origin_given = false;
  Geodetic origin;
  OutageSchedule outages;
  frontend::LossSpec loss{frontend::RobustLoss::kHuber, 1.0};
  double std_scale = 1.0;
};

class GnssSource final : public frontend::MeasurementSource {
 public:
  GnssSource(GnssSettings settings, std::vector<Fix> fixes, const RunConfig& run,
             const frontend::MeasurementKind& kind)
      : settings_(std::move(settings)),
        fixes_(std::move(fixes)),
        omega_ie_n_(run.mechanization.omega_ie_n()),
        kind_(kind) {}

  void Poll(const ImuSample& raw,
            std::vector<std::shared_ptr<const frontend::Measurement>>* out) override {
    // The first sample polled follows the run's first (its interval starts there).
    if (!started_) Start(raw.t - raw.dt);
    last_t_ = raw.t;
    for (; next_ < fixes_.size() && fixes_[next_].t <= raw.t; ++next_) {
      const Fix& f = fixes_[next_];
      if (InOutage(outages_, f.t)) {
        ++withheld_;
        continue;
      }
      if (raw.t - f.t > kMaxLag) {
        ++in_gaps_;
        continue;
      }
      GnssPositionModel m;
      m.p_ant_n = f.p_ant_n;
      m.frame = settings_.frame;
      m.lever_arm = settings_.lever_arm;
      m.sigma = f.sigma;
      m.gyro_raw_b = raw.gyro;
      m.omega_ie_n = omega_ie_n_;
      m.dt = raw.t - f.t;
      auto measurement =
          std::make_shared<frontend::ModelMeasurement<GnssPositionModel>>(kind_, raw.t, m,
                                                                          Vec3::Zero());
      measurement->set_loss(settings_.loss);
      out->push_back(std::move(measurement));
      ++used_;
    }
  }

  const frontend::MeasurementKind& kind() const override { return kind_; }

  std::string Report() const override {
    std::ostringstream os;
    os << "  gnss: " << fixes_.size() << " fixes in " << settings_.path << ", " << used_
       << " used, " << withheld_ << " withheld in " << Outages().size() << " outages, "
       << before_ << " before the first IMU sample, " << in_gaps_ << " in IMU gaps, "
       << (fixes_.size() - next_) << " after the last\n";
    os << std::setprecision(10) << "  gnss origin: " << settings_.origin.lat / kDegToRad
       << " deg, " << settings_.origin.lon / kDegToRad << " deg, " << std::setprecision(6)
       << settings_.origin.h << " m (" << (settings_.origin_given ? "gnss.origin" : "first fix")
       << "); loss " << frontend::RobustLossName(settings_.loss.type);
    if (settings_.loss.type != frontend::RobustLoss::kNone) os << " (scale " << settings_.loss.scale << ")";
    os << "\n";
    return os.str();
  }

  void WriteFiles(const std::string& out_dir) const override {
    const std::vector<TimeInterval> outages = Outages();
    if (!outages.empty()) WriteOutageFile(out_dir + "/gnss_outages.txt", outages);
  }

  // The outages applied, clipped to the IMU samples polled.
  std::vector<TimeInterval> Outages() const override {
    if (!started_) return {};
    std::vector<TimeInterval> clipped;
    for (TimeInterval i : outages_) {
      if (i.start >= last_t_) break;
      i.end = std::min(i.end, last_t_);
      clipped.push_back(i);
    }
    return clipped;
  }

 private:
  void Start(double t_first) {
    started_ = true;
    // Up to the last fix (a schedule repeats without end).
    outages_ = settings_.outages.Resolve(t_first, std::max(t_first, fixes_.back().t) + 1.0);
    // Fixes before the run are not used.
    while (next_ < fixes_.size() && fixes_[next_].t < t_first) {
      ++next_;
      ++before_;
    }
    if (next_ == fixes_.size()) {
      throw InputError(settings_.path, "",
                       "no GNSS epoch inside the IMU's span (the last fix is before the first "
                       "IMU sample at t = " + std::to_string(t_first) + " s)");
    }
  }
  GnssSettings settings_;
  std::vector<Fix> fixes_;
  Vec3 omega_ie_n_;
  const frontend::MeasurementKind& kind_;
  bool started_ = false;
  double last_t_ = 0.0;
  std::vector<TimeInterval> outages_;
  std::size_t next_ = 0;
  std::size_t used_ = 0, withheld_ = 0, before_ = 0, in_gaps_ = 0;
};

GnssSettings ReadSettings(const ConfigReader& s) {
  GnssSettings g;
  g.path = s.Path("path");
  g.lever_arm = s.Vector3("lever_arm", Vec3::Zero(), -100.0, 100.0);
  g.frame = s.Choice("lever_arm_frame", "vehicle", {"vehicle", "imu"}) == "imu"
                ? GnssPositionModel::LeverArmFrame::kBody
                : GnssPositionModel::LeverArmFrame::kVehicle;
  if (s.Has("origin")) {
    const Vec3 o = s.Vector3("origin");
    if (o.x() < -90.0 || o.x() > 90.0) throw s.Error("origin", "latitude outside [-90, 90] deg");
    if (o.y() < -180.0 || o.y() > 180.0) {
      throw s.Error("origin", "longitude outside [-180, 180] deg");
    }
    g.origin_given = true;
    g.origin = Geodetic{o.x() * kDegToRad, o.y() * kDegToRad, o.z()};
  }
  g.outages = ReadOutageSchedule(s, "outages");
  frontend::RobustLossFromName(s.Choice("loss", "huber", frontend::RobustLossNames()),
                               &g.loss.type);
  g.loss.scale = s.Number("loss_scale", 1.0, 1e-6, 1e6);
  g.std_scale = s.Number("std_scale", 1.0, 1e-6, 1e6);
  return g;
}

// The source of the file settings.path (its fixes in the NED frame about
// settings.origin, or the first fix); `track`: see OpenGnssFile.
std::shared_ptr<frontend::MeasurementSource> MakeSource(GnssSettings settings,
                                                        const RunConfig& run,
                                                        const frontend::MeasurementKind& kind,
                                                        TruthSeries* track = nullptr) {
  const std::vector<GnssFix> raw = ReadGnssFile(settings.path);
  if (raw.empty()) throw InputError(settings.path, "", "no GNSS epoch in the file");
  if (!settings.origin_given) settings.origin = raw.front().position;
  const LocalNed ned(settings.origin);
  std::vector<Fix> fixes;
  fixes.reserve(raw.size());
  for (const GnssFix& r : raw) {
    fixes.push_back({r.t, ned.ToNed(r.position), settings.std_scale * r.std_ned});
    if (track != nullptr) {
      TruthRecord rec;
      rec.t = r.t;
      rec.p_wheel_n = fixes.back().p_ant_n;
      track->push_back(rec);
    }
  }
  return std::make_shared<GnssSource>(std::move(settings), std::move(fixes), run, kind);
}

std::shared_ptr<frontend::MeasurementSource> Open(const ConfigReader& section,
                                                  const RunConfig& run,
                                                  const frontend::MeasurementKind& kind) {
  return MakeSource(ReadSettings(section), run, kind);
}

}  // namespace

frontend::MeasurementRegistration GnssRegistration() {
  frontend::MeasurementRegistration r;
  r.kind.name = "GNSS position";
  r.kind.count_key = "gnss";
  r.kind.gated = true;                           // ekf.gate_probability, chi2(3)
  r.kind.inflation = frontend::Inflation::kNever;  // a rejected streak is an outlier run
  r.kind.loss = frontend::SmootherLoss::kOwn;      // gnss.loss, gnss.loss_scale
  r.kind.absolute = true;                          // scored without alignment
  r.section = "gnss";
  r.keys = {"path", "lever_arm", "lever_arm_frame", "origin", "outages",
            "loss", "loss_scale", "std_scale"};
  r.open = Open;
  return r;
}

const frontend::MeasurementKind& GnssKind() {
  static const frontend::MeasurementKind& kind =
      frontend::MeasurementRegistry::Global().Register(GnssRegistration());
  return kind;
}

std::shared_ptr<frontend::MeasurementSource> OpenGnssFile(const std::string& path,
                                                          const Vec3& lever_arm_v,
                                                          const Geodetic* origin,
                                                          const RunConfig& run, TruthSeries* track) {
  GnssSettings settings;
  settings.path = path;
  settings.lever_arm = lever_arm_v;
  if (origin != nullptr) {
    settings.origin_given = true;
    settings.origin = *origin;
  }
  return MakeSource(std::move(settings), run, GnssKind(), track);
}

}  // namespace gnss
}  // namespace wheelins
