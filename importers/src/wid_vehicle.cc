// Several WID IMUs as one vehicle; the models, the alignment and the checks
// are in wid_vehicle.h (frames and signs: wheelins/core/conventions.h).
#include "wheelins/importers/wid_vehicle.h"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <iomanip>
#include <map>
#include <sstream>

#include "wheelins/core/error.h"
#include "wheelins/core/gnss_io.h"
#include "wheelins/core/io.h"
#include "wheelins/core/output_file.h"

namespace wheelins {
namespace importers {
namespace {

constexpr const char* kRadialSuffix = "_radial";
constexpr const char* kVehicleConfig = "vehicle.yaml";
constexpr const char* kVehicleTruth = "vehicle_truth.txt";
constexpr const char* kVehicleSummary = "vehicle_summary.txt";
constexpr double kHalf = 0.5;
constexpr double kMillimetre = 1e-3;       // estimates are written rounded to it [m]
constexpr int kPrecision = 4;

// One window of the geometry fits (reference clock).
struct Window {
  double t0 = 0.0, t1 = 0.0;
  double dpsi = 0.0;  // [rad] heading change of the reference
  double dt() const { return t1 - t0; }
};

// y = p1 x1 + p2 x2 by least squares; std of p2 from the residuals.
struct Fit2 {
  bool ok = false;
  double p1 = 0.0, p2 = 0.0, p2_std = 0.0;
};
Fit2 LeastSquares2(const std::vector<double>& x1, const std::vector<double>& x2,
                   const std::vector<double>& y) {
  constexpr std::size_t kParams = 2;
  Fit2 f;
  if (y.size() <= kParams) return f;
  double a11 = 0, a12 = 0, a22 = 0, b1 = 0, b2 = 0;
  for (std::size_t k = 0; k < y.size(); ++k) {
    a11 += x1[k] * x1[k];
    a12 += x1[k] * x2[k];
    a22 += x2[k] * x2[k];
    b1 += x1[k] * y[k];
    b2 += x2[k] * y[k];
  }
  const double det = a11 * a22 - a12 * a12;
  if (!(std::abs(det) > 0.0)) return f;
  f.p1 = (a22 * b1 - a12 * b2) / det;
  f.p2 = (a11 * b2 - a12 * b1) / det;
  double ss = 0.0;
  for (std::size_t k = 0; k < y.size(); ++k) {
    const double r = y[k] - f.p1 * x1[k] - f.p2 * x2[k];
    ss += r * r;
  }
  f.p2_std = std::sqrt(ss / static_cast<double>(y.size() - kParams) * a11 / det);
  f.ok = true;
  return f;
}

// Horizontal reference position at t (linear between epochs; t inside).
Vec3 PositionAt(const TruthSeries& ref, double t) {
  const auto it = std::partition_point(ref.begin(), ref.end(), [&](const TruthRecord& r) { return r.t < t; });
  if (it == ref.begin()) return ref.front().p_wheel_n;
  if (it == ref.end()) return ref.back().p_wheel_n;
  const TruthRecord& a = *std::prev(it);
  const double u = (t - a.t) / (it->t - a.t);
  return a.p_wheel_n + u * (it->p_wheel_n - a.p_wheel_n);
}

// Direction [rad] and length [m] of the reference track's chord centred at t.
std::pair<double, double> Chord(const TruthSeries& ref, double t) {
  const Vec3 d = PositionAt(ref, t + kHalf * kGeometryChord) - PositionAt(ref, t - kHalf * kGeometryChord);
  return {std::atan2(d.y(), d.x()), d.head<2>().norm()};
}

std::vector<Window> GeometryWindows(const TruthSeries& ref) {
  std::vector<Window> w;
  const double min_chord = kGeometryMinSpeed * kGeometryChord;
  for (double t0 = ref.front().t + kGeometryChord; t0 + kGeometryWindow + kGeometryChord < ref.back().t;
       t0 += kGeometryWindow) {
    const double t1 = t0 + kGeometryWindow;
    const auto [h0, l0] = Chord(ref, t0);
    const auto [h1, l1] = Chord(ref, t1);
    if (l0 >= min_chord && l1 >= min_chord) w.push_back({t0, t1, std::remainder(h1 - h0, 2.0 * kPi)});
  }
  return w;
}

// Distance of an odometer over (t0, t1] [m].
double Distance(const OdoSeries& odo, double t0, double t1) {
  const auto after = [](const OdoSample& s, double t) { return s.t <= t; };
  auto it = std::partition_point(odo.begin(), odo.end(), [&](const OdoSample& s) { return after(s, t0); });
  double d = 0.0;
  for (; it != odo.end() && it->t <= t1; ++it)
    if (it != odo.begin()) d += it->speed * (it->t - std::prev(it)->t);
  return d;
}

struct Hub {
  std::size_t index;
  OdoSeries odo;  // vehicle clock
};

GeometryEstimate FitTrackWidth(const std::vector<Window>& windows, const Hub& left, const Hub& right,
                               const std::vector<std::string>& names) {
  std::vector<double> x1, x2, y;
  for (const Window& w : windows) {
    const double dl = Distance(left.odo, w.t0, w.t1), dr = Distance(right.odo, w.t0, w.t1);
    x1.push_back(0.5 * (dl + dr));
    x2.push_back(w.dpsi);
    y.push_back(dl - dr);
  }
  GeometryEstimate e;
  e.from = names[left.index] + " - " + names[right.index];
  e.windows = static_cast<int>(y.size());
  const Fit2 f = LeastSquares2(x1, x2, y);
  e.value = f.p2;
  e.std = f.p2_std;
  e.valid = f.ok && e.windows >= kGeometryMinWindows && e.std < kGeometryMaxRelativeStd * e.value;
  e.nuisance = f.p1;
  return e;
}

GeometryEstimate FitWheelbase(const std::vector<Window>& windows, const Hub& front, const Hub& rear,
                              double y_front, double y_rear, const std::vector<std::string>& names) {
  std::vector<double> x1, x2, y;
  for (const Window& w : windows) {
    const double vf = Distance(front.odo, w.t0, w.t1) / w.dt();
    const double vr = Distance(rear.odo, w.t0, w.t1) / w.dt();
    const double rate = w.dpsi / w.dt();
    const double lateral = vr + rate * (y_rear - y_front);
    x1.push_back(vr * vr);
    x2.push_back(rate * rate);
    y.push_back(vf * vf - lateral * lateral);
  }
  GeometryEstimate e;
  e.from = names[front.index] + " vs " + names[rear.index];
  e.windows = static_cast<int>(y.size());
  const Fit2 f = LeastSquares2(x1, x2, y);
  e.value = f.ok && f.p2 > 0.0 ? std::sqrt(f.p2) : 0.0;
  e.std = e.value > 0.0 ? f.p2_std / (2.0 * e.value) : f.p2_std;
  e.valid = f.ok && e.windows >= kGeometryMinWindows && e.value > 0.0 &&
            e.std < kGeometryMaxRelativeStd * e.value;
  e.nuisance = f.p1;
  return e;
}

double RoundToMillimetre(double x) { return std::round(x / kMillimetre) * kMillimetre; }

std::string ImuList(const WidVehicleOptions& o) {
  std::string s;
  for (const std::string& n : o.imus) s += (s.empty() ? "" : ",") + n;
  return "--imu " + s;
}

// The wheel speed |omega_axle| r of a hub in the reference clock.
ScalarSeries HubSpeedInReference(const WidImuImport& imp, double radius) {
  ScalarSeries s = WheelSpeedMagnitude(imp.imu.samples, imp.axle.axle_b, radius);
  for (double& t : s.t) t -= imp.alignment.offset;
  return s;
}

void AlignHubs(WidVehicleImport* v, const WidVehicleOptions& vo, const WidImportOptions& o) {
  std::optional<std::size_t> anchor;
  AlignmentOptions hub_options = o.alignment;
  hub_options.max_lag = kHubMaxLag;
  for (std::size_t i = 0; i < v->imus.size(); ++i) {
    if (v->wheels[i] == VehicleWheel::kBody) continue;
    if (!anchor) {
      anchor = i;
      continue;
    }
    const WidImuImport& a = v->imus[*anchor];
    const WidImuImport& h = v->imus[i];
    HubOffset off;
    off.imu = vo.imus[i];
    off.anchor = vo.imus[*anchor];
    off.gnss_difference = h.alignment.offset - a.alignment.offset;
    off.hubs = EstimateTimeOffset(HubSpeedInReference(h, o.radius), HubSpeedInReference(a, o.radius),
                                  hub_options);
    if (!(off.hubs.peak_correlation >= o.alignment.min_peak_correlation)) {
      std::ostringstream msg;
      msg << "the wheel speeds of " << off.imu << " and " << off.anchor << " do not correlate (peak "
          << off.hubs.peak_correlation << " below " << o.alignment.min_peak_correlation
          << "): not the same drive?";
      throw InputError(h.imu_path, "", msg.str());
    }
    v->time_offset[i] = -off.hubs.offset;
    v->offsets.push_back(off);
  }
}

void CheckOverlap(WidVehicleImport* v, const WidVehicleOptions& vo) {
  std::size_t latest = 0, earliest = 0;
  std::vector<double> first(v->imus.size()), last(v->imus.size());
  for (std::size_t i = 0; i < v->imus.size(); ++i) {
    const WidImuImport& imp = v->imus[i];
    const double shift = imp.TimeOffset() + v->time_offset[i];
    first[i] = std::max(imp.imu.samples.front().t + shift, imp.reference.front().t);
    last[i] = std::min(imp.imu.samples.back().t + shift, imp.reference.back().t);
    if (first[i] > first[latest]) latest = i;
    if (last[i] < last[earliest]) earliest = i;
  }
  v->overlap_begin = first[latest];
  v->overlap_end = last[earliest];
  if (v->overlap_begin < v->overlap_end) return;
  std::ostringstream msg;
  msg << "does not overlap in time with " << vo.imus[earliest] << ": it covers [" << first[latest]
      << ", " << last[latest] << "] s and " << vo.imus[earliest] << " [" << first[earliest] << ", "
      << last[earliest] << "] s of the reference clock (after the time alignment)";
  throw InputError(v->imus[latest].imu_path, "", msg.str());
}

void EstimateGeometry(WidVehicleImport* v, const WidVehicleOptions& vo, const WidImportOptions& o) {
  std::map<VehicleWheel, Hub> hubs;
  for (std::size_t i = 0; i < v->imus.size(); ++i) {
    if (v->wheels[i] == VehicleWheel::kBody) continue;
    Hub h{i, WheelOdometer(v->imus[i], o.radius)};
    for (OdoSample& s : h.odo) s.t += v->time_offset[i];
    hubs.emplace(v->wheels[i], std::move(h));
  }
  const std::vector<Window> windows = GeometryWindows(v->imus.front().reference);
  const auto pair = [&](VehicleWheel l, VehicleWheel r) { return hubs.count(l) && hubs.count(r); };
  const bool rear = pair(VehicleWheel::kRearLeft, VehicleWheel::kRearRight);
  if (rear || pair(VehicleWheel::kFrontLeft, VehicleWheel::kFrontRight)) {
    const VehicleWheel l = rear ? VehicleWheel::kRearLeft : VehicleWheel::kFrontLeft;
    const VehicleWheel r = rear ? VehicleWheel::kRearRight : VehicleWheel::kFrontRight;
    v->track_width = FitTrackWidth(windows, hubs.at(l), hubs.at(r), vo.imus);
    const GeometryEstimate& t = v->track_width;
    if (t.windows >= kGeometryMinWindows && t.value < -kSideSigma * t.std) {
      std::ostringstream msg;
      msg << "the hubs' sides contradict the reference's yaw rate: the track width fitted from "
          << t.from << " is " << t.value << " m (std " << t.std << ", " << t.windows
          << " windows): " << vo.imus[hubs.at(l).index] << ", given as " << VehicleWheelName(l)
          << ", is the slower wheel in left turns (swap the wheels)";
      throw InputError(v->trial_dir, ImuList(vo), msg.str());
    }
  }
  v->track_width_given = vo.track_width.has_value();
  v->wheelbase_given = vo.wheelbase.has_value();
  v->geometry.track_width = vo.track_width;
  if (!vo.track_width && v->track_width.valid) v->geometry.track_width = RoundToMillimetre(v->track_width.value);

  const auto find = [&](bool front, bool left) -> const Hub* {
    for (const auto& [w, h] : hubs)
      if (IsFrontWheel(w) == front && IsLeftWheel(w) == left) return &h;
    return nullptr;
  };
  for (const bool left : {true, false}) {  // a same-side pair first, then a diagonal one
    const Hub* f = find(true, left);
    const Hub* r = find(false, left);
    if (!f || !r) r = find(false, !left);
    if (!f || !r || v->wheelbase.valid) continue;
    const bool same_side = IsLeftWheel(v->wheels[f->index]) == IsLeftWheel(v->wheels[r->index]);
    if (!same_side && !v->geometry.track_width) continue;
    const double yf = NominalWheelCentre(v->wheels[f->index], v->geometry).y();
    const double yr = NominalWheelCentre(v->wheels[r->index], v->geometry).y();
    v->wheelbase = FitWheelbase(windows, *f, *r, same_side ? 0.0 : yf, same_side ? 0.0 : yr, vo.imus);
  }
  v->geometry.wheelbase = vo.wheelbase;
  if (!vo.wheelbase && v->wheelbase.valid) v->geometry.wheelbase = RoundToMillimetre(v->wheelbase.value);

  const auto missing = [&](std::size_t i, const char* flag, const char* pairs, const GeometryEstimate& e) {
    std::ostringstream msg;
    msg << std::setprecision(kPrecision) << "needed for " << vo.imus[i] << " ("
        << VehicleWheelName(v->wheels[i]) << "): ";
    if (e.windows > 0)
      msg << "the fit from " << e.from << " (" << e.value << " m, std " << e.std << ", " << e.windows
          << " windows) is not reliable (std above " << 100.0 * kGeometryMaxRelativeStd
          << " % of the value, or fewer than " << kGeometryMinWindows << " windows)";
    else
      msg << "no " << pairs << " to estimate it from";
    return InputError(v->trial_dir, flag, msg.str() + " (" + ImuList(vo) + ")");
  };
  for (std::size_t i = 0; i < v->imus.size(); ++i) {
    const VehicleWheel w = v->wheels[i];
    if (w != VehicleWheel::kBody && !v->geometry.track_width)
      throw missing(i, "--track_width", "two hubs of one axle", v->track_width);
    if (IsFrontWheel(w) && !v->geometry.wheelbase)
      throw missing(i, "--wheelbase", "rear hub (of the same side, or of the other with the track width)",
                    v->wheelbase);
  }
}

std::string Describe(const char* what, bool given, const std::optional<double>& used,
                     const GeometryEstimate& e) {
  std::ostringstream os;
  os << std::setprecision(kPrecision) << what << ": ";
  if (!used) os << "not needed (not written)";
  else if (given) os << *used << " m given";
  else os << *used << " m ESTIMATED from the hubs' wheel speeds against the reference's yaw rate "
                      "(WID does not document it)";
  if (e.windows > 0)
    os << "; fit from " << e.from << ": " << e.value << " m (std " << e.std << ", " << e.windows
       << " windows of " << kGeometryWindow << " s, radius mismatch term " << e.nuisance << ")";
  return os.str();
}

}  // namespace

VehicleWheel WidDefaultWheel(const std::string& imu_name) {
  std::string hub = imu_name;
  const std::string suffix = kRadialSuffix;
  if (hub.size() > suffix.size() && hub.compare(hub.size() - suffix.size(), suffix.size(), suffix) == 0)
    hub.resize(hub.size() - suffix.size());
  static const std::map<std::string, VehicleWheel> kWheels = {
      {"IMU1", VehicleWheel::kFrontRight}, {"IMU2", VehicleWheel::kRearRight},
      {"IMU3", VehicleWheel::kFrontLeft},  {"IMU4", VehicleWheel::kRearLeft},
      {"CAR", VehicleWheel::kBody}};
  const auto it = kWheels.find(hub);
  if (it == kWheels.end())
    throw InputError("", "--imu " + imu_name,
                     "no default wheel for this IMU (IMU1..IMU4, IMUk_radial, CAR): give --wheels");
  return it->second;
}

WidImuImport ImportWidOdometerHub(const std::string& trial_dir, const std::string& imu_name,
                                  const WidImportOptions& options) {
  WidImportOptions wheel_options = options;
  wheel_options.kind = ImuKind::kWheel;
  wheel_options.axle_axis.reset();
  wheel_options.axle_direction.reset();
  return ImportWidImu(trial_dir, imu_name, wheel_options);
}

WidVehicleImport ImportWidVehicle(const std::string& trial_dir, const WidVehicleOptions& vo,
                                  const WidImportOptions& o) {
  WidVehicleImport v;
  v.trial_dir = trial_dir;
  if (vo.imus.empty()) throw InputError(trial_dir, "--imu", "no IMU given");
  if (!vo.wheels.empty() && vo.wheels.size() != vo.imus.size())
    throw InputError(trial_dir, "--wheels", "give one wheel per IMU of " + ImuList(vo));
  std::map<std::string, std::size_t> names;
  std::map<VehicleWheel, std::size_t> wheels;
  for (std::size_t i = 0; i < vo.imus.size(); ++i) {
    const std::string& name = vo.imus[i];
    if (!names.emplace(name, i).second) throw InputError(trial_dir, ImuList(vo), name + " given twice");
    const VehicleWheel w = vo.wheels.empty() ? WidDefaultWheel(name) : vo.wheels[i];
    if (!wheels.emplace(w, i).second)
      throw InputError(trial_dir, ImuList(vo),
                       vo.imus[wheels[w]] + " and " + name + " are both given as " + VehicleWheelName(w));
    v.wheels.push_back(w);
  }
  for (std::size_t i = 0; i < vo.imus.size(); ++i) {
    v.imus.push_back(ImportWidImu(trial_dir, vo.imus[i], o));
    const WidImuImport& imp = v.imus.back();
    const VehicleWheel w = v.wheels[i];
    const bool body = w == VehicleWheel::kBody;
    if (body != (imp.kind == ImuKind::kBody))
      throw InputError(imp.imu_path, "", std::string("given as ") + VehicleWheelName(w) + " but it is a " +
                                             (body ? "wheel" : "body") + " IMU (wid_trial.h kind)");
    if (!body && vo.hubs_face_outward && (imp.axle.direction == AxleDirection::kLeft) != IsLeftWheel(w)) {
      std::ostringstream msg;
      msg << "given as " << VehicleWheelName(w) << " but its measured axle points "
          << (imp.axle.direction == AxleDirection::kLeft ? "left" : "right") << " (net wheel angle "
          << imp.axle.net_angle << " rad): a hub facing outward points its axle to its own side";
      throw InputError(imp.imu_path, "", msg.str());
    }
  }
  v.time_offset.assign(v.imus.size(), 0.0);
  CheckOverlap(&v, vo);  // before the hub-to-hub alignment needs it, and after
  AlignHubs(&v, vo, o);
  CheckOverlap(&v, vo);
  EstimateGeometry(&v, vo, o);
  if (wheels.count(VehicleWheel::kBody)) v.odometer = ImportWidOdometerHub(trial_dir, vo.odometer_imu, o);
  return v;
}

std::string VehicleSummary(const WidVehicleImport& v) {
  std::ostringstream os;
  os << std::setprecision(kPrecision);
  os << "vehicle       " << v.imus.size() << " IMUs of " << v.trial_dir
     << " (v origin: rear axle centre, x forward, y right, z down)\n";
  for (std::size_t i = 0; i < v.imus.size(); ++i)
    os << "  " << v.imus[i].imu_path << ": " << VehicleWheelName(v.wheels[i]) << ", L = "
       << v.imus[i].alignment.offset << " s against GNSS.csv, time_offset " << v.time_offset[i]
       << " s\n";
  for (const HubOffset& h : v.offsets)
    os << "hub offset    " << h.imu << " - " << h.anchor << ": from GNSS.csv " << h.gnss_difference
       << " s; hub-to-hub wheel speeds residual R = " << h.hubs.offset << " s (peak "
       << h.hubs.peak_correlation << ", halves " << h.hubs.offset_first_half << " / "
       << h.hubs.offset_second_half << "), written as time_offset -R\n";
  os << "overlap       [" << v.overlap_begin << ", " << v.overlap_end << "] s reference clock\n";
  os << Describe("track width", v.track_width_given, v.geometry.track_width, v.track_width) << "\n";
  os << Describe("wheelbase", v.wheelbase_given, v.geometry.wheelbase, v.wheelbase) << "\n";
  return os.str();
}

WidVehicleFiles WriteWidVehicleDataset(const WidVehicleImport& v, const WidDatasetOptions& o,
                                       const std::string& output_dir) {
  namespace fs = std::filesystem;
  WidVehicleFiles files;
  VehicleConfigText text;
  const WidImuImport& first = v.imus.front();
  for (std::size_t i = 0; i < v.imus.size(); ++i) {
    const std::string name = fs::path(v.imus[i].imu_path).stem().string();
    WidDatasetOptions sub = o;
    sub.trial_label = o.trial_label + " " + name;
    sub.odometer = v.wheels[i] == VehicleWheel::kBody && v.odometer ? &*v.odometer : nullptr;
    files.imus.push_back(WriteWidDataset(v.imus[i], sub, (fs::path(output_dir) / name).string()));
    std::ostringstream comment;
    comment << std::setprecision(kPrecision) << "L = " << v.imus[i].alignment.offset
            << " s against GNSS.csv (imu.time_offset of its config)";
    text.imus.push_back({name, v.wheels[i], name + "/" + fs::path(files.imus.back().config).filename().string(), v.time_offset[i], std::nullopt,
                         comment.str()});
  }
  const fs::path dir(output_dir);
  files.config = (dir / kVehicleConfig).string();
  files.truth = (dir / kVehicleTruth).string();
  files.gnss = (dir / kWidGnssFileName).string();
  files.summary = (dir / kVehicleSummary).string();
  const std::vector<GnssFix> gnss = ToGnssFixes(first.gnss, o.gnss_std);
  WriteGnssFile(files.gnss, gnss);
  TruthDescription truth_description;
  truth_description.point = "GNSS antenna";
  truth_description.has_heading = false;
  WriteTruth(files.truth, first.reference, truth_description);

  std::ostringstream header;
  header << std::setprecision(kPrecision)
         << "Several IMUs on one vehicle written by wheelins_import_wid (docs/config.md \"Vehicle "
            "runs\", docs/wid.md).\n"
         << "Source: " << v.trial_dir << (o.trial_label.empty() ? "" : " (" + o.trial_label + ")") << "\n"
         << "Each IMU's folder is its single-IMU dataset; its config's imu.time_offset = -L aligns it to "
            "GNSS.csv.\n"
         << "time_offset: the hubs aligned to each other (wheel-speed cross-correlation against "
         << (v.offsets.empty() ? std::string("the first hub") : v.offsets.front().anchor) << ").\n"
         << "vehicle_truth.txt is the GNSS antenna (WID has no truth of the rear axle centre).";
  text.header_comment = header.str();
  text.geometry = v.geometry;
  const auto origin = [](bool given, const std::optional<double>& value) {
    return !value ? "none" : (given ? "given" : "ESTIMATED");
  };
  text.geometry_comment = std::string("track width ") + origin(v.track_width_given, v.geometry.track_width) +
                          ", wheelbase " + origin(v.wheelbase_given, v.geometry.wheelbase) +
                          " (vehicle_summary.txt)";
  text.truth_path = kVehicleTruth;
  text.extra_sections =
      (o.gnss_section ? WidGnssSection(first, o.gnss_std, gnss.size(), "the v origin (rear axle centre)")
                      : std::string()) +
      WidSharedSections(first);
  WriteTextFile(files.config, FormatVehicleConfig(text));
  WriteTextFile(files.summary, VehicleSummary(v));
  return files;
}

}  // namespace importers
}  // namespace wheelins
