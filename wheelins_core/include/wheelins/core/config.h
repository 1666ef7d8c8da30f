// Configuration: YAML files in the native layout (docs/config.md) or the
// original Wheel-INS layout, read into SI structs. This is the one place where
// configuration units (deg, deg/h, deg/sqrt(h), m/s/sqrt(h), mGal, ppm, h) are
// converted (constants in wheelins/core/conventions.h).
//
// Every key is read through ConfigReader, which names the file and the full
// key path in each error ("run.yaml: key imu_noise.arw: expected a number
// >= 0, got 'abc'") and rejects keys it has not been asked for (a mistyped key
// is an error, not silently ignored).
#pragma once

#include <cmath>
#include <memory>
#include <optional>
#include <set>
#include <string>
#include <vector>

#include "wheelins/core/error.h"
#include "wheelins/core/mechanization.h"
#include "wheelins/core/types.h"

namespace YAML {
class Node;
}

namespace wheelins {

// Continuous-time noise densities and Gauss-Markov parameters of an IMU, SI.
struct ImuNoise {
  double arw = 0.0;         // gyro white noise [rad/s/sqrt(Hz)] = [rad/sqrt(s)]
  double vrw = 0.0;         // accel white noise [m/s^2/sqrt(Hz)] = [m/s/sqrt(s)]
  double gb_std = 0.0;      // gyro bias GM steady-state std [rad/s]
  double ab_std = 0.0;      // accel bias GM std [m/s^2]
  double gs_std = 0.0;      // gyro scale factor GM std [-]
  double as_std = 0.0;      // accel scale factor GM std [-]
  double corr_time = 3600.0;  // GM correlation time of all four [s]
};

// Where the IMU data comes from and which part of it is used.
struct ImuSource {
  std::string path;            // absolute or relative to the config file
  std::string format = "auto"; // "wheelins_bin" (7 x float64), "text", "auto"
  double rate = 0.0;           // nominal rate [Hz]; 0 = from the timestamps
  double start_time = 0.0;     // [s]; samples before are skipped
  double end_time = -1.0;      // [s]; negative = to the end
  double time_offset = 0.0;    // [s] added to every IMU timestamp on load
  double max_gap = 0.1;        // [s]; a longer interval is a gap (prediction
                               // only across it, with a warning)
  bool increments = false;     // file holds increments (rad, m/s), not rates
  bool drop_non_finite = false;  // drop NaN/Inf records (logged) instead of
                                 // failing (imu_checks.h)
  // Where this source was configured (for messages), e.g. "run.yaml".
  std::string config_file;
};

// Initial state and its uncertainty.
struct InitialConditions {
  Vec3 position_n = Vec3::Zero();           // [m]
  Vec3 position_std = Vec3::Constant(0.1);  // [m]
  Vec3 velocity_std = Vec3::Constant(0.1);  // [m/s]
  Vec3 attitude_std = Vec3::Constant(1.0 * kDegToRad);  // roll pitch yaw [rad]
  // Initial attitude of the IMU (C_n_b as Euler ZYX) if configured.
  std::optional<Vec3> attitude_rpy;
  // Initial vehicle heading [rad] if configured (used with a static
  // alignment of roll and pitch).
  std::optional<double> vehicle_heading;
  // Length of the static period at the start used for alignment [s];
  // 0 = do not align from the data.
  double static_duration = 0.0;
};

// Everything a run needs that is common to the estimators.
struct RunConfig {
  std::string config_path;   // the file this was read from
  bool original_layout = false;  // read from an original Wheel-INS YAML
  ImuSource imu;
  std::string truth_path;     // optional
  std::string odometer_path;  // optional (ODO/INS mode)
  std::string output_dir;     // optional
  WheelInstallation installation;   // Wheel-IMU mode
  BodyInstallation body;             // ODO/INS mode (body IMU + odometer)
  ImuNoise imu_noise;
  InitialConditions initial;
  MechanizationOptions mechanization;
  Vec3 wheel_speed_std = Vec3(0.035, 0.02, 0.02);  // speed, lateral, vertical [m/s]
  double update_interval = 0.5;  // [s] between wheel-speed/NHC updates
  // [s] updates on the ticks clock_anchor + k interval (frontend/
  // window_average.h UpdateScheduler); NaN: interval after the last update.
  double update_clock_anchor = std::nan("");
  double speed_window = 0.1;     // [s] wheel speed averaged over this window
  // The gyro wheel speed uses the bias/scale-corrected gyro (true) or the raw
  // gyro (false); original key ifCompVel (factors/wheel_nhc.h).
  bool wheel_speed_gyro_compensation = true;
  // The speed row compares the wheel speed with the wheel centre's speed in
  // the wheel plane (true) or with its level-frame forward component (false,
  // the paper's); factors/wheel_nhc.h. wheelins_calibrate sets it true with a
  // reference (calibration.speed_in_wheel_plane).
  bool wheel_speed_in_wheel_plane = false;
};

// Typed, unit-aware access to one YAML mapping, with errors that name the
// file and the key path. Tracks the keys read so that unknown keys can be
// reported by CheckNoUnknownKeys().
class ConfigReader {
 public:
  // Loads a YAML file; throws InputError naming the file (and line) on a
  // missing file or a syntax error.
  static ConfigReader Load(const std::string& path);

  // A reader for a child mapping (key path extended). `required` false
  // returns an empty reader (Has() false for everything) when absent.
  ConfigReader Child(const std::string& key, bool required = false) const;

  bool Has(const std::string& key) const;
  // Scalars. The range check [lo, hi] is inclusive; the unit string is only
  // used in messages.
  double Number(const std::string& key, double lo, double hi) const;
  double Number(const std::string& key, double def, double lo, double hi) const;
  int Integer(const std::string& key, int def, int lo, int hi) const;
  bool Bool(const std::string& key, bool def) const;
  std::string String(const std::string& key) const;
  std::string String(const std::string& key, const std::string& def) const;
  // One of a fixed set of words.
  std::string Choice(const std::string& key, const std::string& def,
                     const std::vector<std::string>& choices) const;
  // A list of exactly 3 numbers.
  Vec3 Vector3(const std::string& key) const;
  Vec3 Vector3(const std::string& key, const Vec3& def) const;
  // Same, each element checked against [lo, hi].
  Vec3 Vector3(const std::string& key, const Vec3& def, double lo, double hi) const;
  // A list of numbers of any length (n < 0) or of exactly n.
  std::vector<double> Numbers(const std::string& key, int n = -1) const;
  // A 3x3 matrix: a list of 3 rows of 3 numbers, or 9 numbers row by row.
  Mat3 Matrix3(const std::string& key) const;
  // A list of rows of `cols` finite numbers each ([[a, b], [c, d]]); an
  // empty list gives no rows.
  std::vector<std::vector<double>> NumberRows(const std::string& key, int cols) const;
  // True if the key is present and holds a mapping (a section).
  bool IsMapping(const std::string& key) const;
  // A list of mappings (`imus: [{name: a}, ...]`): one reader per item, key
  // path "key[i]" in messages; the unknown-key check walks into each item.
  // A missing key gives no items; anything but a list of mappings is an error.
  std::vector<ConfigReader> Items(const std::string& key) const;
  // First line (1-based) of this mapping in the file; 0 if unknown/absent.
  int line() const;
  // A path, '~' expanded, relative paths taken from the config file's folder.
  std::string Path(const std::string& key) const;
  std::string Path(const std::string& key, const std::string& def) const;

  // Throws InputError naming every key of this mapping (and of the children
  // obtained through Child) that was never asked for.
  void CheckNoUnknownKeys() const;
  // Marks a key as known without reading it (documented but ignored keys).
  void Ignore(const std::string& key) const;

  const std::string& file() const;
  std::string KeyPath(const std::string& key) const;  // "imu_noise.arw"
  // Folder of the config file (relative paths are taken from it).
  const std::string& base_dir() const;
  // Keys present in this mapping (empty if absent).
  std::vector<std::string> Keys() const;
  // An InputError about `key` ("<file>: line L, key a.b: <what>").
  InputError Error(const std::string& key, const std::string& what) const;

 private:
  struct Shared;
  ConfigReader(std::shared_ptr<Shared> shared, std::shared_ptr<YAML::Node> node,
               std::string prefix);
  std::shared_ptr<Shared> shared_;
  std::shared_ptr<YAML::Node> node_;
  std::string prefix_;
};

// Reads a run configuration. The layout is detected: a file with the
// original Wheel-INS keys (imupath, imunoise, ...) is read as such, anything
// else as the native layout. Unknown keys are an error in both.
// Sections that belong to other modules (e.g. "ekf", "smoother") are left
// for them: pass their names in `module_sections`; they are not checked here.
RunConfig LoadRunConfig(const std::string& path,
                        const std::vector<std::string>& module_sections = {});
// Same from an already loaded root reader (ConfigReader::Load(path)), so that
// a program reads the file once and hands `root.Child("ekf")` etc. to the
// modules. Checks the unknown keys of everything but `module_sections`.
RunConfig LoadRunConfig(const ConfigReader& root,
                        const std::vector<std::string>& module_sections = {});
// Reads the sections a several-IMU run shares (wheelins/core/vehicle_config.h)
// as a single run reads them: `mechanization:` into cfg->mechanization and
// `updates:` into the wheel_speed_* / update_interval / speed_window fields;
// absent keys keep the values already in `cfg` (docs/config.md).
void ReadSharedRunSections(const ConfigReader& root, RunConfig* cfg);
// True if the mapping looks like an original Wheel-INS config (has imupath
// or imunoise).
bool IsOriginalWheelInsLayout(const ConfigReader& root);

// Expands a leading '~' and makes `path` absolute relative to `base_dir`.
std::string ResolvePath(const std::string& path, const std::string& base_dir);

}  // namespace wheelins
