// Simulation driver; see simulation.h.
#include "wheelins/simulator/simulation.h"

#include <glog/logging.h>

#include <cmath>

#include "wheelins/core/error.h"
#include "wheelins/core/io.h"
#include "wheelins/simulator/random.h"

namespace wheelins::simulator {

namespace {
// Random streams of the simulation (random.h).
enum SimulationStream : std::uint64_t {
  kStreamWheelImu = 1,
  kStreamBodyImu = 2,
  kStreamWheelImus = 10,  // + WheelImuSpec::index: one stream per named wheel
  kStreamOdometer = 1000,
  kStreamRoughness = 1001,
  kStreamNhc = 1002,
};

void AddRandomSinusoids(SmoothProfile* p, double amplitude, const std::vector<double>& wavelengths,
                        Rng* rng) {
  if (amplitude <= 0.0) return;
  for (double w : wavelengths) p->AddSinusoid(amplitude, w, rng->Uniform(0.0, 2.0 * kPi));
}

Route BuildRoute(const SimulationConfig& c, double distance) {
  const RouteSpec& rs = c.route;
  Route route;
  const double k = 1.0 / rs.radius;
  switch (rs.type) {
    case RouteType::kKml: {
      const auto ne = LonLatToNorthEast(ReadKmlLineString(rs.kml_path));
      double polyline = 0.0;
      route = RouteFromPolyline(ne, rs.smoothing, distance, &polyline);
      LOG(INFO) << rs.kml_path << ": polyline " << polyline << " m scaled to the driven "
                << distance << " m (factor " << distance / polyline << ")";
      break;
    }
    case RouteType::kStraight:
      route = RouteFromSegments({{std::max(rs.length, distance), 0.0, 0.0}}, {}, rs.initial_heading);
      break;
    case RouteType::kCircle:
      route = RouteFromSegments({{rs.lead_in, 0.0, 0.0}, {rs.transition, 0.0, k}},
                                {{2.0 * kPi * rs.radius, k, k}}, rs.initial_heading);
      break;
    case RouteType::kFigureEight: {
      // Lobes of heading change 2 pi between the inflection points.
      const double arc = 2.0 * kPi * rs.radius - rs.transition / 2.0;
      if (!(arc > 0.0)) throw InputError(c.file, "key route.transition", "too long for the radius");
      route = RouteFromSegments({{rs.lead_in, 0.0, 0.0}, {rs.transition / 2.0, 0.0, k}},
                                {{arc, k, k}, {rs.transition, k, -k}, {arc, -k, -k},
                                 {rs.transition, -k, k}},
                                rs.initial_heading);
      break;
    }
    case RouteType::kSegments:
      route = rs.loop_segments ? RouteFromSegments({{rs.lead_in, 0.0, 0.0}}, rs.segments,
                                                   rs.initial_heading)
                               : RouteFromSegments(rs.segments, {}, rs.initial_heading);
      break;
  }
  for (std::size_t i = 0; i < rs.hill_start.size(); ++i) {
    route.pitch().AddBump(rs.hill_start[i], rs.hill_length[i], rs.hill_pitch[i]);
  }
  for (std::size_t i = 0; i < rs.bank_start.size(); ++i) {
    route.roll().AddBump(rs.bank_start[i], rs.bank_length[i], rs.bank_roll[i]);
  }
  Rng rough(c.seed, kStreamRoughness);
  AddRandomSinusoids(&route.pitch(), rs.rough_pitch, rs.rough_wavelengths, &rough);
  AddRandomSinusoids(&route.roll(), rs.rough_roll, rs.rough_wavelengths, &rough);
  Rng nhc(c.seed, kStreamNhc);
  AddRandomSinusoids(&route.lateral(), rs.nhc_lateral, rs.nhc_wavelengths, &nhc);
  AddRandomSinusoids(&route.vertical(), rs.nhc_vertical, rs.nhc_wavelengths, &nhc);
  return route;
}

SensedEnvironment Environment(const SimulationConfig& c) {
  SensedEnvironment env;
  env.g_n = Vec3(0.0, 0.0, c.gravity);
  if (c.earth_rotation) {
    env.omega_ie_n = kEarthRate * Vec3(std::cos(c.latitude), 0.0, -std::sin(c.latitude));
  }
  return env;
}

// The truth of an IMU: its reference point, the vehicle attitude (a steered
// wheel: the attitude of its own turned v, C_n_v Rz(delta)), the IMU.
TruthRecord MakeTruth(const VehicleState& vs, const ImuKinematics& k) {
  TruthRecord r;
  r.t = vs.t;
  r.p_wheel_n = k.p_ref_n;
  r.v_wheel_n = k.v_ref_n;
  r.rpy_vehicle = k.steer != 0.0 ? MatrixToEuler<double>(vs.C_n_v * Rz(k.steer)) : vs.rpy;
  r.rpy_imu = MatrixToEuler<double>(k.C_n_b);
  r.p_imu_n = k.p_n;
  r.distance = k.distance;
  return r;
}

// The truth of the v origin (several-wheel vehicle): the IMU columns hold
// the v origin and C_n_v too.
TruthRecord MakeVehicleTruth(const VehicleState& vs) {
  TruthRecord r;
  r.t = vs.t;
  r.p_wheel_n = r.p_imu_n = vs.p_n;
  r.v_wheel_n = vs.v_n;
  r.rpy_vehicle = r.rpy_imu = vs.rpy;
  r.distance = vs.speed.s;
  return r;
}

// One simulated IMU of the run and its error model.
struct SimulatedSensor {
  SimulatedImu* out;
  ImuErrorModel errors;
};
}  // namespace

VehicleMotion BuildMotion(const SimulationConfig& c) {
  const SpeedSpec& ss = c.speed;
  SpeedProfile speed;
  if (ss.type == SpeedType::kRecord) {
    const OdoSeries record = ReadOdometer(ss.record_path, OdoFileFormat::kBinary);
    speed = SpeedProfileFromRecord(record, ss.stop_threshold, ss.static_start, ss.static_end,
                                   c.start_time, ss.stops, ss.max_accel);
  } else {
    std::vector<SpeedPhase> phases = ss.phases;
    if (ss.static_start > 0.0) phases.insert(phases.begin(), {0.0, ss.static_start});
    if (ss.static_end > 0.0) phases.push_back({0.0, ss.static_end});
    speed = SpeedProfileFromPhases(phases, ss.max_accel, c.start_time);
  }
  const double end = ss.duration > 0.0 ? c.start_time + ss.duration : speed.t_end();
  const double distance = speed.Evaluate(end).s;
  Route route = BuildRoute(c, distance);
  route.Prepare(distance + 1.0);
  return VehicleMotion(std::move(route), std::move(speed));
}

NavState ExactImuState(const VehicleMotion& motion, const ImuMount& mount, double t,
                       double gravity) {
  const VehicleState vs = motion.Evaluate(t, true);
  const ImuKinematics k = EvaluateImu(vs, mount, gravity);
  NavState s;
  s.t = t;
  s.p_n = k.p_n;
  s.v_n = k.v_n;
  s.q_n_b = Quat(k.C_n_b).normalized();
  return s;
}

ImuSample ExactImuSample(const VehicleMotion& motion, const ImuMount& mount,
                         const SensedEnvironment& env, double t, double dt, int substeps,
                         double gravity) {
  const Quadrature quad(substeps);
  ImuSample s;
  s.t = t;
  s.dt = dt;
  for (std::size_t q = 0; q < quad.nodes.size(); ++q) {
    const VehicleState vs = motion.Evaluate(t - dt + quad.nodes[q] * dt, false);
    Vec3 gyro, accel;
    SensedRates(EvaluateImu(vs, mount, gravity), env, &gyro, &accel);
    s.gyro += quad.weights[q] * gyro;
    s.accel += quad.weights[q] * accel;
  }
  return s;
}

Dataset Simulate(const SimulationConfig& c, const SimulationOptions& options) {
  const VehicleMotion motion = BuildMotion(c);
  const SensedEnvironment env = Environment(c);
  const double t0 = c.start_time;
  const double t_end = c.speed.duration > 0.0 ? t0 + c.speed.duration : motion.t_end();
  const double dt = 1.0 / c.imu_rate;
  const long n = static_cast<long>(std::floor((t_end - t0) * c.imu_rate + 1e-9)) + 1;

  Dataset d;
  d.t_begin = t0;
  d.duration = (n - 1) * dt;
  d.distance = motion.speed().Evaluate(t0 + d.duration).s;
  // The IMUs: the single wheel, or the named wheels in kWheelNames order;
  // then the body IMU.
  std::vector<SimulatedSensor> sensors;
  if (c.several_wheels()) {
    d.wheels.resize(c.wheel_imus.size());
    for (std::size_t i = 0; i < c.wheel_imus.size(); ++i) {
      const WheelImuSpec& w = c.wheel_imus[i];
      d.wheels[i].mount = ImuMount::WheelOnTrack(
          w.installation, w.slip_gain,
          std::make_shared<const WheelTrack>(motion.route(), w.position_v, w.steered,
                                             d.distance + 1.0));
      sensors.push_back({&d.wheels[i], ImuErrorModel(w.errors, c.seed, kStreamWheelImus + w.index)});
    }
  } else {
    d.wheel.mount = ImuMount::Wheel(c.wheel, c.slip_gain);
    sensors.push_back({&d.wheel, ImuErrorModel(c.wheel_errors, c.seed, kStreamWheelImu)});
  }
  if (c.body_enabled) {
    d.body.emplace();
    d.body->mount = ImuMount::Body(c.body, c.odometer_point_v);
    sensors.push_back({&*d.body, ImuErrorModel(c.body_errors, c.seed, kStreamBodyImu)});
  }
  for (SimulatedSensor& s : sensors) {
    s.out->gyro_errors = s.errors.gyro().current();
    s.out->accel_errors = s.errors.accel().current();
    s.out->samples.reserve(n);
    if (options.keep_truth) s.out->truth.reserve(n);
  }
  if (options.keep_truth && c.several_wheels()) d.vehicle_truth.reserve(n);
  const Quadrature quad(c.substeps);

  std::vector<ImuSample> exact(sensors.size());
  for (long k = 0; k < n; ++k) {
    const double t = t0 + k * dt;
    for (ImuSample& e : exact) {
      e = ImuSample();
      e.t = t;
      e.dt = dt;
    }
    for (std::size_t q = 0; q < quad.nodes.size(); ++q) {
      const VehicleState vs = motion.Evaluate(t - dt + quad.nodes[q] * dt, false);
      for (std::size_t i = 0; i < sensors.size(); ++i) {
        Vec3 gyro, accel;
        SensedRates(EvaluateImu(vs, sensors[i].out->mount, c.gravity), env, &gyro, &accel);
        exact[i].gyro += quad.weights[q] * gyro;
        exact[i].accel += quad.weights[q] * accel;
      }
    }
    for (std::size_t i = 0; i < sensors.size(); ++i) {
      sensors[i].out->samples.push_back(sensors[i].errors.Apply(exact[i]));
    }
    if (options.keep_truth) {
      const VehicleState vs = motion.Evaluate(t, true);
      for (SimulatedSensor& s : sensors) {
        s.out->truth.push_back(MakeTruth(vs, EvaluateImu(vs, s.out->mount, c.gravity)));
      }
      if (c.several_wheels()) d.vehicle_truth.push_back(MakeVehicleTruth(vs));
    }
  }

  // Odometer: forward speed of the odometer point averaged over its interval.
  {
    OdometerErrorModel odo_errors(c.odometer, c.seed, kStreamOdometer);
    const double dt_odo = 1.0 / c.odometer.rate;
    const long m = static_cast<long>(std::floor(d.duration * c.odometer.rate + 1e-9));
    const Vec3& r = c.odometer_point_v;
    for (long j = 1; j <= m; ++j) {
      const double t = t0 + j * dt_odo;
      double v = 0.0;
      for (std::size_t q = 0; q < quad.nodes.size(); ++q) {
        const VehicleState vs = motion.Evaluate(t - dt_odo + quad.nodes[q] * dt_odo, false);
        const Vec3 v_ref_v = vs.C_n_v.transpose() * vs.v_n + vs.omega_nv_v.cross(r);
        v += quad.weights[q] * v_ref_v.x();
      }
      d.odometer.push_back({t, odo_errors.Apply(v)});
    }
  }
  if (c.gnss.enabled) d.gnss = SimulateGnss(c.gnss, motion, t0, t0 + d.duration, c.seed);
  return d;
}

}  // namespace wheelins::simulator
