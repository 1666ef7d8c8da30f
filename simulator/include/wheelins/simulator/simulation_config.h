// Simulation definition: what data/<dataset>/simulation.yaml describes,
// read through wheelins::ConfigReader (unknown keys are errors, every error
// names the file and the key). Keys and units: docs/datasets.md. Angles are
// written in degrees and converted here (SI in the struct). Frames and signs:
// wheelins/core/conventions.h.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "wheelins/core/types.h"
#include "wheelins/simulator/gnss_model.h"
#include "wheelins/simulator/route.h"
#include "wheelins/simulator/motion.h"
#include "wheelins/simulator/sensor_model.h"

namespace wheelins::simulator {

enum class RouteType { kKml, kStraight, kCircle, kFigureEight, kSegments };
enum class SpeedType { kRecord, kPhases };
enum class WheelSide { kLeft, kRight };

struct RouteSpec {
  RouteType type = RouteType::kStraight;
  std::string kml_path;                 // kKml
  PolylineSmoothing smoothing;          // kKml
  double length = 1000.0;               // kStraight [m]
  double radius = 10.0;                 // kCircle, kFigureEight [m]
  double transition = 5.0;              // clothoid length [m]
  double lead_in = 5.0;                 // straight before a loop [m]
  std::vector<CurvatureSegment> segments;  // kSegments (driven once)
  bool loop_segments = false;           // kSegments: repeat them without end
  double initial_heading = 0.0;         // procedural routes [rad]
  // Road shape: hills (start [m], length [m], peak pitch [rad]); roll bumps
  // the same way; roughness sinusoids of pitch and roll.
  std::vector<double> hill_start, hill_length, hill_pitch;
  std::vector<double> bank_start, bank_length, bank_roll;
  double rough_pitch = 0.0;             // amplitude of each term [rad]
  double rough_roll = 0.0;              // [rad]
  std::vector<double> rough_wavelengths;  // [m]
  // NHC breaking: lateral / vertical offsets of the vehicle origin,
  // sinusoids of these amplitudes [m] over nhc_wavelengths [m].
  double nhc_lateral = 0.0;
  double nhc_vertical = 0.0;
  std::vector<double> nhc_wavelengths;
};

struct SpeedSpec {
  SpeedType type = SpeedType::kPhases;
  std::string record_path;      // kRecord: odo.bin (float64 pairs t, v)
  double stop_threshold = 0.01; // [m/s]
  std::vector<SpeedPhase> phases;  // kPhases
  double max_accel = 0.5;       // [m/s^2]
  double static_start = 0.0;    // [s]
  double static_end = 0.0;      // [s]
  std::vector<InsertedStop> stops;  // kRecord: static periods along the route
  double duration = -1.0;       // [s] of the whole run; < 0: the profile's
};

// One wheel IMU of a several-wheel vehicle (definition key wheel_imus.<name>,
// docs/datasets.md): the wheel centre rigidly at position_v in v (origin at
// the rear axle centre), its own installation, slip and sensor errors.
struct WheelImuSpec {
  std::string name;                // one of kWheelNames
  int index = 0;                   // its place in kWheelNames (random stream, order)
  Vec3 position_v = Vec3::Zero();  // wheel centre in v, before steering [m]
  bool steered = false;            // turns with the route's curvature (wheel_track.h)
  WheelInstallation installation;
  double slip_gain = 0.0;          // slip = k a / g
  ImuErrorSpec errors;
  std::string sensor = "none";     // class name, for the record
};
// The wheels a vehicle may carry, in output order.
inline constexpr const char* kWheelNames[] = {"rear_left", "rear_right", "front_left",
                                              "front_right"};
inline constexpr int kWheelCount = 4;

struct SimulationConfig {
  std::string file;             // the definition file
  std::string name;
  std::uint64_t seed = 1;
  double imu_rate = 200.0;      // [Hz]
  int substeps = 2;             // quadrature sub-intervals per sample
  double truth_rate = 0.0;      // [Hz] of the truth files; 0: the IMU rate
  double start_time = 0.0;      // time of the start of the run [s]
  double gravity = kDefaultGravity;
  bool earth_rotation = true;   // sensed by the gyros
  double latitude = 0.0;        // [rad]
  RouteSpec route;
  SpeedSpec speed;
  // Vehicle and wheel.
  WheelSide wheel_side = WheelSide::kRight;
  WheelInstallation wheel;      // true installation of the Wheel-IMU
  double slip_gain = 0.0;       // slip = k a / g
  Vec3 odometer_point_v = Vec3::Zero();  // wheel centre -> odometer point, in v
  ImuErrorSpec wheel_errors;
  std::string wheel_sensor = "none";  // class name, for the record
  bool body_enabled = false;
  BodyInstallation body;
  ImuErrorSpec body_errors;
  std::string body_sensor = "none";
  // Several wheel IMUs (definition key wheel_imus): empty for the single
  // wheel above; else the route is the path of the rear axle centre (the v
  // origin), the odometer is there, wheel_side / wheel / slip_gain /
  // odometer_point_v are unused and the body lever arm ends at the v origin.
  std::vector<WheelImuSpec> wheel_imus;  // in kWheelNames order
  double track_width = 0.0;      // [m] between the wheel centres of one axle
  double wheelbase = 0.0;        // [m] rear axle -> front axle
  bool several_wheels() const { return !wheel_imus.empty(); }
  OdometerSpec odometer;
  GnssSpec gnss;                // enabled only if the definition has a gnss block
  // Settings written into the generated estimator configs.
  Vec3 wheel_speed_std = Vec3(0.035, 0.02, 0.02);  // [m/s]
  double update_interval = 0.5;  // [s]

  // Every error off: no sensor errors, no Earth rotation, no slip, no NHC
  // offsets, no odometer noise, exact GNSS fixes (the kinematics stay as
  // configured; the GNSS std written stays the class's).
  void DisableErrors();
};

// Reads a simulation definition. Relative paths are taken from its folder.
SimulationConfig LoadSimulationConfig(const std::string& path);

// A sensor class by name: "none", "mems" (ICM-20602), "tactical" (POS320).
ImuErrorSpec SensorClass(const std::string& name);

}  // namespace wheelins::simulator
