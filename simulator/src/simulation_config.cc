// Simulation definition reader; keys and units in docs/datasets.md.
#include "wheelins/simulator/simulation_config.h"

#include <climits>
#include <cmath>

#include "wheelins/core/config.h"
#include "wheelins/core/error.h"

namespace wheelins::simulator {

namespace {
constexpr double kMaxRate = 10000.0;        // [Hz]
constexpr double kMaxAbsTime = 1e7;         // [s]
constexpr double kMaxLength = 1e6;          // [m]
constexpr double kMaxCurvature = 100.0;     // [1/m]
constexpr double kMaxAngleDeg = 360.0;
constexpr double kMaxSlopeDeg = 30.0;
constexpr double kMaxSpeed = 100.0;         // [m/s]
constexpr double kMaxAccel = 20.0;          // [m/s^2]
constexpr double kMaxDuration = 1e6;        // [s]
constexpr double kMaxLeverArm = 5.0;        // [m]
constexpr double kMinWheelRadius = 0.01;    // [m]
constexpr double kMaxWheelRadius = 5.0;     // [m]
constexpr double kMaxOffset = 1.0;          // [m]
constexpr int kMaxSubsteps = 64;
constexpr double kMinTrackWidth = 0.05;     // [m] (track width, wheelbase)
constexpr double kMaxTrackWidth = 20.0;     // [m]
constexpr double kMaxVehicleSize = 20.0;    // [m] |wheel position| in v
constexpr int kFirstFrontWheel = 2;         // kWheelNames: rear_left, rear_right, front_*
constexpr int kSegmentStride = 3;           // length, curvature_begin, curvature_end
constexpr int kBumpStride = 3;              // start, length, peak angle
constexpr int kPhaseStride = 2;             // speed, duration
constexpr int kStopStride = 2;              // time, duration
constexpr double kMinOdoRate = 1.0, kMaxOdoRate = 1000.0;
constexpr double kMaxGyroBias = 36000.0;    // [deg/h] (10 deg/s)
constexpr double kMaxAccelBias = 1e6;       // [mGal] (10 m/s^2)
constexpr double kMaxScalePpm = 1e5;        // [ppm] (10 %)
constexpr double kMaxNonOrthogonalityDeg = 5.0;  // |N(i, j)| of a given matrix

std::vector<double> Strided(const ConfigReader& r, const std::string& key, int stride,
                            const char* what) {
  if (!r.Has(key)) return {};
  std::vector<double> v = r.Numbers(key);
  if (v.size() % stride != 0) {
    throw r.Error(key, std::string("expected groups of ") + std::to_string(stride) + " numbers (" +
                           what + "), got " + std::to_string(v.size()) + " numbers");
  }
  return v;
}

void ReadBumps(const ConfigReader& r, const std::string& key, std::vector<double>* start,
               std::vector<double>* length, std::vector<double>* peak) {
  const std::vector<double> v = Strided(r, key, kBumpStride, "start [m], length [m], peak [deg]");
  for (std::size_t i = 0; i < v.size(); i += kBumpStride) {
    if (!(v[i + 1] > 0.0) || std::abs(v[i + 2]) > kMaxSlopeDeg) {
      throw r.Error(key, "group " + std::to_string(i / kBumpStride) +
                             ": length must be > 0 and |peak| <= " + std::to_string(kMaxSlopeDeg) +
                             " deg");
    }
    start->push_back(v[i]);
    length->push_back(v[i + 1]);
    peak->push_back(v[i + 2] * kDegToRad);
  }
}

// `key`: a given non-orthogonality matrix N [deg] (zero diagonal) replacing
// the one the sensor class draws (sensor_model.h).
void ReadNonOrthogonality(const ConfigReader& r, const std::string& key, TriadErrorSpec* triad) {
  if (!r.Has(key)) return;
  const Mat3 N = r.Matrix3(key);
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 3; ++j) {
      if (i == j && N(i, j) != 0.0) {
        throw r.Error(key, "the diagonal must be 0 (a diagonal entry is a scale factor), got " +
                               std::to_string(N(i, j)) + " at row " + std::to_string(i));
      }
      if (std::abs(N(i, j)) > kMaxNonOrthogonalityDeg) {
        throw r.Error(key, "|entry| must be <= " + std::to_string(kMaxNonOrthogonalityDeg) +
                               " deg, got " + std::to_string(N(i, j)));
      }
    }
  }
  triad->nonorthogonality_value = N * kDegToRad;
}

// `key`: the error terms that reach the samples, comma-separated names of
// TriadErrorSpec::Terms ("all" default, "none"; docs/datasets.md).
void ReadErrorTerms(const ConfigReader& r, const std::string& key, TriadErrorSpec::Terms* terms) {
  if (!r.Has(key)) return;
  const std::string list = r.String(key);
  TriadErrorSpec::Terms t;
  const std::pair<const char*, bool*> names[] = {
      {"bias_turn_on", &t.bias_turn_on}, {"bias_drift", &t.bias_drift},
      {"scale_turn_on", &t.scale_turn_on}, {"scale_drift", &t.scale_drift},
      {"nonorthogonality", &t.nonorthogonality}, {"white_noise", &t.white_noise}};
  if (list == "all") return;
  for (const auto& n : names) *n.second = false;
  if (list == "none") {
    *terms = t;
    return;
  }
  std::size_t begin = 0;
  while (begin <= list.size()) {
    std::size_t end = list.find(',', begin);
    if (end == std::string::npos) end = list.size();
    std::string name = list.substr(begin, end - begin);
    name.erase(0, name.find_first_not_of(' '));
    name.erase(name.find_last_not_of(' ') + 1);
    bool found = false;
    for (const auto& n : names) {
      if (name == n.first) *n.second = found = true;
    }
    if (!found) {
      throw r.Error(key, "unknown error term '" + name +
                             "' (all, none, or a comma-separated list of bias_turn_on, "
                             "bias_drift, scale_turn_on, scale_drift, nonorthogonality, "
                             "white_noise)");
    }
    begin = end + 1;
  }
  *terms = t;
}

// The sensor class, and optionally the realised turn-on biases
// (`gyro_bias` [deg/h], `accel_bias` [mGal]), scale factors
// (`gyro_scale`, `accel_scale` [ppm]) and non-orthogonality matrices
// (`gyro_nonorthogonality`, `accel_nonorthogonality` [deg]) instead of
// random draws.
ImuErrorSpec ReadSensor(const ConfigReader& r, std::string* name) {
  *name = r.Choice("sensor", "none", {"none", "mems", "tactical"});
  ImuErrorSpec spec = SensorClass(*name);
  if (r.Has("gyro_bias")) {
    spec.gyro.bias_turn_on_value =
        r.Vector3("gyro_bias", Vec3::Zero(), -kMaxGyroBias, kMaxGyroBias) * kDegPerHourToRadPerSec;
  }
  if (r.Has("accel_bias")) {
    spec.accel.bias_turn_on_value =
        r.Vector3("accel_bias", Vec3::Zero(), -kMaxAccelBias, kMaxAccelBias) * kMilliGalToMPerSec2;
  }
  for (auto [key, triad] : {std::pair{"gyro_scale", &spec.gyro}, {"accel_scale", &spec.accel}}) {
    if (r.Has(key)) {
      triad->scale_turn_on_value = r.Vector3(key, Vec3::Zero(), -kMaxScalePpm, kMaxScalePpm) * kPpm;
    }
  }
  ReadNonOrthogonality(r, "gyro_nonorthogonality", &spec.gyro);
  ReadNonOrthogonality(r, "accel_nonorthogonality", &spec.accel);
  ReadErrorTerms(r, "gyro_error_terms", &spec.gyro.terms);
  ReadErrorTerms(r, "accel_error_terms", &spec.accel.terms);
  return spec;
}
// The installation keys of wheel_imu (and of each wheel_imus entry).
WheelInstallation ReadWheelInstallation(const ConfigReader& wi) {
  WheelInstallation w;
  w.axle = wi.Choice("axle_direction", "right", {"right", "left"}) == "right" ? AxleDirection::kRight
                                                                            : AxleDirection::kLeft;
  if (wi.Has("C_w0_b") && wi.Has("rpy_w0_b")) throw wi.Error("C_w0_b", "give only one of C_w0_b, rpy_w0_b");
  if (wi.Has("C_w0_b")) {
    w.C_w0_b = wi.Matrix3("C_w0_b");
    if ((w.C_w0_b.transpose() * w.C_w0_b - Mat3::Identity()).cwiseAbs().maxCoeff() > 1e-9 ||
        w.C_w0_b.determinant() < 0.0) {
      throw wi.Error("C_w0_b", "not a rotation matrix");
    }
  } else {
    w.C_w0_b = EulerToMatrix<double>(
        wi.Vector3("rpy_w0_b", Vec3::Zero(), -kMaxAngleDeg, kMaxAngleDeg) * kDegToRad);
  }
  w.mount_pitch = wi.Number("mount_pitch", 0.0, -kMaxSlopeDeg, kMaxSlopeDeg) * kDegToRad;
  w.mount_heading = wi.Number("mount_heading", 0.0, -kMaxSlopeDeg, kMaxSlopeDeg) * kDegToRad;
  w.lever_arm_b = wi.Vector3("lever_arm", Vec3::Zero(), -kMaxLeverArm, kMaxLeverArm);
  w.wheel_radius = wi.Number("wheel_radius", kMinWheelRadius, kMaxWheelRadius);
  return w;
}

// wheel_imus: one entry per wheel (kWheelNames), each with the keys of
// wheel_imu plus slip_gain, position and steered; the vehicle's track_width
// (and wheelbase with a front wheel).
void ReadWheelImus(const ConfigReader& root, const ConfigReader& veh, SimulationConfig* c) {
  if (root.Has("wheel_imu")) throw root.Error("wheel_imu", "give only one of wheel_imu, wheel_imus");
  for (const char* key : {"wheel_side", "odometer_point"}) {
    if (veh.Has(key)) {
      throw veh.Error(key, "not with wheel_imus (the route is the path of the rear axle centre, "
                           "where the odometer is; each wheel is named)");
    }
  }
  const ConfigReader wheels = root.Child("wheel_imus");
  if (!root.IsMapping("wheel_imus") || wheels.Keys().empty()) {
    throw root.Error("wheel_imus", "expected a mapping of wheel names (rear_left, rear_right, "
                                   "front_left, front_right) to wheel IMUs");
  }
  for (const std::string& key : wheels.Keys()) {
    bool known = false;
    for (const char* name : kWheelNames) known = known || key == name;
    if (!known) {
      throw wheels.Error(key, "unknown wheel '" + key +
                                  "' (rear_left, rear_right, front_left, front_right)");
    }
  }
  c->track_width = veh.Number("track_width", kMinTrackWidth, kMaxTrackWidth);
  const bool has_front = wheels.Has("front_left") || wheels.Has("front_right");
  c->wheelbase = has_front ? veh.Number("wheelbase", kMinTrackWidth, kMaxTrackWidth)
                           : veh.Number("wheelbase", 0.0, 0.0, kMaxTrackWidth);
  for (int i = 0; i < kWheelCount; ++i) {
    if (!wheels.Has(kWheelNames[i])) continue;
    const ConfigReader wi = wheels.Child(kWheelNames[i], true);
    WheelImuSpec w;
    w.name = kWheelNames[i];
    w.index = i;
    const bool front = i >= kFirstFrontWheel;
    const double side = (i % 2 == 0) ? -1.0 : 1.0;  // left wheels at y < 0 (v is right-handed FRD)
    w.position_v = wi.Vector3("position", Vec3(front ? c->wheelbase : 0.0, side * c->track_width / 2.0, 0.0),
                              -kMaxVehicleSize, kMaxVehicleSize);
    w.steered = wi.Bool("steered", front);
    w.installation = ReadWheelInstallation(wi);
    w.slip_gain = wi.Number("slip_gain", c->slip_gain, 0.0, 1.0);
    w.errors = ReadSensor(wi, &w.sensor);
    c->wheel_imus.push_back(w);
  }
}
}  // namespace

ImuErrorSpec SensorClass(const std::string& name) {
  if (name == "mems") return ImuErrorSpec::Mems();
  if (name == "tactical") return ImuErrorSpec::Tactical();
  return ImuErrorSpec::None();
}

void SimulationConfig::DisableErrors() {
  wheel_errors = ImuErrorSpec::None();
  body_errors = ImuErrorSpec::None();
  wheel_sensor = body_sensor = "none";
  earth_rotation = false;
  slip_gain = 0.0;
  route.nhc_lateral = route.nhc_vertical = 0.0;
  odometer.noise_std = 0.0;
  odometer.scale = 0.0;
  gnss.errors = false;
  for (WheelImuSpec& w : wheel_imus) {
    w.errors = ImuErrorSpec::None();
    w.sensor = "none";
    w.slip_gain = 0.0;
  }
}

SimulationConfig LoadSimulationConfig(const std::string& path) {
  const ConfigReader root = ConfigReader::Load(path);
  SimulationConfig c;
  c.file = path;
  c.name = root.String("name");
  c.seed = static_cast<std::uint64_t>(root.Integer("seed", 1, 0, INT_MAX));
  c.imu_rate = root.Number("imu_rate", c.imu_rate, 1.0, kMaxRate);
  c.substeps = root.Integer("substeps", c.substeps, 1, kMaxSubsteps);
  c.truth_rate = root.Number("truth_rate", c.imu_rate, 0.0, c.imu_rate);
  const double ratio = c.imu_rate / c.truth_rate;
  if (c.truth_rate > 0.0 && std::abs(ratio - std::round(ratio)) > 1e-9) {
    throw root.Error("truth_rate", "must divide imu_rate (" + std::to_string(c.imu_rate) + " Hz)");
  }
  c.start_time = root.Number("start_time", 0.0, -kMaxAbsTime, kMaxAbsTime);
  c.gravity = root.Number("gravity", c.gravity, 9.0, 10.5);
  c.earth_rotation = root.Bool("earth_rotation", c.earth_rotation);
  c.latitude = root.Number("latitude", 0.0, -90.0, 90.0) * kDegToRad;

  // Route.
  const ConfigReader route = root.Child("route", true);
  RouteSpec& rs = c.route;
  const std::string type =
      route.Choice("type", "straight", {"kml", "straight", "circle", "figure_eight", "segments"});
  rs.type = type == "kml"            ? RouteType::kKml
            : type == "circle"       ? RouteType::kCircle
            : type == "figure_eight" ? RouteType::kFigureEight
            : type == "segments"     ? RouteType::kSegments
                                     : RouteType::kStraight;
  if (rs.type == RouteType::kKml) {
    rs.kml_path = route.Path("kml");
    rs.smoothing.resample_step = route.Number("resample_step", rs.smoothing.resample_step, 0.01, 10.0);
    rs.smoothing.smoothing_sigma = route.Number("smoothing_sigma", rs.smoothing.smoothing_sigma, 0.0, 100.0);
    rs.smoothing.heading_sigma = route.Number("heading_sigma", rs.smoothing.heading_sigma, 0.0, 100.0);
  }
  rs.length = route.Number("length", rs.length, 1.0, kMaxLength);
  rs.radius = route.Number("radius", rs.radius, 0.1, kMaxLength);
  rs.transition = route.Number("transition", rs.transition, 0.01, kMaxLength);
  rs.lead_in = route.Number("lead_in", rs.lead_in, 0.01, kMaxLength);
  rs.initial_heading = route.Number("initial_heading", 0.0, -kMaxAngleDeg, kMaxAngleDeg) * kDegToRad;
  rs.loop_segments = route.Bool("loop", false);
  const std::vector<double> seg =
      Strided(route, "segments", kSegmentStride, "length [m], curvature begin, end [1/m]");
  for (std::size_t i = 0; i < seg.size(); i += kSegmentStride) {
    if (!(seg[i] > 0.0) || std::abs(seg[i + 1]) > kMaxCurvature || std::abs(seg[i + 2]) > kMaxCurvature) {
      throw route.Error("segments", "segment " + std::to_string(i / kSegmentStride) +
                                        ": length must be > 0, |curvature| <= 100 1/m");
    }
    rs.segments.push_back({seg[i], seg[i + 1], seg[i + 2]});
  }
  if (rs.type == RouteType::kSegments && rs.segments.empty()) {
    throw route.Error("segments", "route type 'segments' needs at least one segment");
  }
  ReadBumps(route, "hills", &rs.hill_start, &rs.hill_length, &rs.hill_pitch);
  ReadBumps(route, "banks", &rs.bank_start, &rs.bank_length, &rs.bank_roll);
  const ConfigReader rough = route.Child("roughness");
  rs.rough_pitch = rough.Number("pitch", 0.0, 0.0, kMaxSlopeDeg) * kDegToRad;
  rs.rough_roll = rough.Number("roll", 0.0, 0.0, kMaxSlopeDeg) * kDegToRad;
  if (rough.Has("wavelengths")) rs.rough_wavelengths = rough.Numbers("wavelengths");
  const ConfigReader nhc = route.Child("nhc");
  rs.nhc_lateral = nhc.Number("lateral", 0.0, 0.0, kMaxOffset);
  rs.nhc_vertical = nhc.Number("vertical", 0.0, 0.0, kMaxOffset);
  if (nhc.Has("wavelengths")) rs.nhc_wavelengths = nhc.Numbers("wavelengths");
  for (const auto* list : {&rs.rough_wavelengths, &rs.nhc_wavelengths}) {
    for (double w : *list) {
      if (!(w > 0.0)) throw route.Error("wavelengths", "wavelengths must be > 0 m");
    }
  }

  // Speed.
  const ConfigReader speed = root.Child("speed", true);
  SpeedSpec& ss = c.speed;
  ss.type = speed.Choice("type", "phases", {"record", "phases"}) == "record" ? SpeedType::kRecord
                                                                           : SpeedType::kPhases;
  if (ss.type == SpeedType::kRecord) {
    ss.record_path = speed.Path("record");
    ss.stop_threshold = speed.Number("stop_threshold", ss.stop_threshold, 0.0, 1.0);
    const std::vector<double> st =
        Strided(speed, "stops", kStopStride, "time after the first record [s], duration [s]");
    for (std::size_t i = 0; i < st.size(); i += kStopStride) {
      if (st[i] < 0.0 || !(st[i + 1] > 0.0) || st[i + 1] > kMaxDuration) {
        throw speed.Error("stops", "stop " + std::to_string(i / kStopStride) +
                                       ": time >= 0 s, duration > 0 s");
      }
      ss.stops.push_back({st[i], st[i + 1]});
    }
  } else {
    const std::vector<double> ph = Strided(speed, "phases", kPhaseStride, "speed [m/s], duration [s]");
    for (std::size_t i = 0; i < ph.size(); i += kPhaseStride) {
      if (ph[i] < 0.0 || ph[i] > kMaxSpeed || ph[i + 1] < 0.0 || ph[i + 1] > kMaxDuration) {
        throw speed.Error("phases", "phase " + std::to_string(i / kPhaseStride) +
                                        ": speed in [0, 100] m/s, duration >= 0 s");
      }
      ss.phases.push_back({ph[i], ph[i + 1]});
    }
    if (ss.phases.empty()) throw speed.Error("phases", "speed type 'phases' needs at least one phase");
  }
  ss.max_accel = speed.Number("max_accel", ss.max_accel, 1e-3, kMaxAccel);
  ss.static_start = speed.Number("static_start", 0.0, 0.0, kMaxDuration);
  ss.static_end = speed.Number("static_end", 0.0, 0.0, kMaxDuration);
  ss.duration = speed.Number("duration", -1.0, -1.0, kMaxDuration);

  // Vehicle and Wheel-IMU.
  const ConfigReader veh = root.Child("vehicle", true);
  c.slip_gain = veh.Number("slip_gain", 0.0, 0.0, 1.0);
  if (!root.Has("wheel_imus")) {
    c.wheel_side = veh.Choice("wheel_side", "right", {"left", "right"}) == "left"
                       ? WheelSide::kLeft
                       : WheelSide::kRight;
    c.odometer_point_v = veh.Vector3("odometer_point", Vec3::Zero(), -kMaxLeverArm, kMaxLeverArm);
  }

  if (root.Has("wheel_imus")) {
    ReadWheelImus(root, veh, &c);
  } else {
    for (const char* key : {"track_width", "wheelbase"}) {
      if (veh.Has(key)) throw veh.Error(key, "only with wheel_imus (several wheel IMUs)");
    }
    const ConfigReader wi = root.Child("wheel_imu", true);
    c.wheel = ReadWheelInstallation(wi);
    c.wheel_errors = ReadSensor(wi, &c.wheel_sensor);
  }

  // Body IMU (optional).
  const ConfigReader bi = root.Child("body_imu");
  c.body_enabled = bi.Bool("enabled", root.Has("body_imu"));
  c.body.C_v_b = EulerToMatrix<double>(
      bi.Vector3("rpy_v_b", Vec3::Zero(), -kMaxAngleDeg, kMaxAngleDeg) * kDegToRad);
  c.body.lever_arm_b = bi.Vector3("lever_arm", Vec3::Zero(), -kMaxLeverArm, kMaxLeverArm);
  c.body_errors = ReadSensor(bi, &c.body_sensor);

  const ConfigReader odo = root.Child("odometer");
  c.odometer.rate = odo.Number("rate", c.odometer.rate, kMinOdoRate, kMaxOdoRate);
  c.odometer.noise_std = odo.Number("noise_std", 0.0, 0.0, 10.0);
  c.odometer.scale = odo.Number("scale", 0.0, -0.5, 0.5);

  const ConfigReader est = root.Child("estimator");
  c.wheel_speed_std = est.Vector3("wheel_speed_std", c.wheel_speed_std, 0.0, 10.0);
  c.update_interval = est.Number("update_interval", c.update_interval, 0.0, 100.0);

  if (root.Has("gnss")) c.gnss = ReadGnssSpec(root.Child("gnss"), c.latitude);

  root.CheckNoUnknownKeys();
  return c;
}

}  // namespace wheelins::simulator
