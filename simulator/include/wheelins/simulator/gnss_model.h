// Simulated GNSS receiver: an antenna on the vehicle, its position fixes with
// the errors of a receiver class, outages, outliers and multipath runs.
// Keys: docs/datasets.md ("gnss"); frames and signs: wheelins/core/conventions.h.
//
// Epochs: t_j = j / rate for every integer j with t_begin <= t_j <= t_end
// (a grid on the IMU clock, e.g. whole seconds at 1 Hz).
// True antenna position (v origin = the wheel centre of the wheel IMU; the
// vehicle attitude C_n_v is the true one, hills and roughness included):
//   p_ant_n = p_v_n + C_n_v l_v,  l_v = lever_arm.
// Measured position, per NED axis a (h = horizontal for north and east, v =
// vertical for down):
//   p_meas = p_ant + w + x + d,
//   w_j ~ N(0, white_a^2) white,
//   x_j first-order Gauss-Markov of steady-state std gm_a and correlation
//       time tau: x_j = e^{-dt/tau} x_{j-1} + gm_a sqrt(1 - e^{-2 dt/tau}) n_j,
//       dt = 1 / rate, x_0 ~ N(0, gm_a^2) (random.h),
//   d the displacement of an outlier or multipath epoch (below), else 0.
// The std written with each epoch is the class's total per axis,
//   std_a = sqrt(white_a^2 + gm_a^2)   (also for outlier epochs).
// The noise runs through the receiver's outages (it is a property of the
// signals, not of the output): the epochs inside an outage are drawn and
// then not written.
// Displacements (each from its own random stream, so that switching one on
// changes nothing else):
//   outliers: round(fraction * n) of the n written epochs, chosen uniformly
//       without replacement, each moved by d = s u, s ~ U[min, max],
//       u a uniform direction (horizontal: in the N-E plane; 3d: on the
//       unit sphere);
//   multipath: during each run of a schedule (outage_schedule.h syntax:
//       {length, period, first[, count]} or [start, end] pairs) one d = s u
//       (drawn per run) held on every epoch of the run;
//   after outages: each epoch in [end, end + window) of an outage of a given
//       schedule (the evaluation protocol's, which the run withholds; the
//       receiver does not lose those epochs) is an outlier with probability
//       fraction (d = s u as above).
// Displacements of several kinds on one epoch add up.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "wheelins/core/config.h"
#include "wheelins/core/geodesy.h"
#include "wheelins/core/outage_schedule.h"
#include "wheelins/core/types.h"
#include "wheelins/simulator/motion.h"

namespace wheelins::simulator {

// White and Gauss-Markov parts of a receiver class, per axis [m].
struct GnssNoiseSpec {
  double white_horizontal = 0.0;  // std of north and of east
  double white_vertical = 0.0;
  double gm_horizontal = 0.0;     // steady-state std of north and of east
  double gm_vertical = 0.0;
  double gm_time = 1.0;           // correlation time [s]

  // The class's total std per NED axis (the std written with the epochs).
  Vec3 TotalStd() const;
  // "rtk_fixed", "rtk_float", "single" (values in gnss_model.cc and
  // docs/datasets.md); throws std::invalid_argument for another name.
  static GnssNoiseSpec Class(const std::string& name);
};

enum class DisplacementDirection { kHorizontal, k3d };

// A displacement d = s u, s ~ U[min, max] m, u a random direction.
struct DisplacementSpec {
  double min = 0.0;  // [m]
  double max = 0.0;  // [m]
  DisplacementDirection direction = DisplacementDirection::kHorizontal;
};

struct GnssOutlierSpec {
  double fraction = 0.0;            // of the written epochs
  DisplacementSpec size;
  OutageSchedule multipath_runs;    // empty: none
  DisplacementSpec multipath_size;
  OutageSchedule after_outages;     // the protocol's schedule; empty: none
  double after_window = 5.0;        // [s]
  double after_fraction = 1.0;      // of the epochs inside the windows
  DisplacementSpec after_size;
};

struct GnssSpec {
  bool enabled = false;             // the definition has a gnss block
  double rate = 1.0;                // [Hz]
  Vec3 lever_arm_v = Vec3::Zero();  // wheel centre -> antenna, in v [m]
  Geodetic origin;                  // of the n frame [rad, rad, m]
  std::string class_name = "rtk_fixed";
  GnssNoiseSpec noise;
  OutageSchedule outages;           // the receiver gives nothing inside
  GnssOutlierSpec outliers;
  bool errors = true;               // false: exact fixes (the std stays the class's)
};

// Kinds of displaced epochs (bits of GnssEpoch::flags).
enum GnssEpochFlag : int {
  kGnssOutlier = 1,
  kGnssMultipath = 2,
  kGnssAfterOutage = 4,
};

struct GnssEpoch {
  double t = 0.0;
  Vec3 p_true_n = Vec3::Zero();          // antenna [m]
  Vec3 p_meas_n = Vec3::Zero();          // fix [m]
  Vec3 displacement_n = Vec3::Zero();    // d of the header [m]
  Vec3 std_ned = Vec3::Zero();           // written std [m]
  int flags = 0;                         // GnssEpochFlag bits
};

// Reads the `gnss` block of a definition (docs/datasets.md); `latitude` [rad]
// is the definition's, the default latitude of the origin. Unknown keys are
// reported by the caller's root.CheckNoUnknownKeys().
GnssSpec ReadGnssSpec(const ConfigReader& gnss, double latitude);

// The written epochs (outages removed) over [t_begin, t_end].
std::vector<GnssEpoch> SimulateGnss(const GnssSpec& spec, const VehicleMotion& motion,
                                    double t_begin, double t_end, std::uint64_t seed);

// Files (docs/formats.md, "GNSS"):
//   gnss.txt, the KF-GINS / OB_GINS text format, one epoch a line:
//     time lat[deg] lon[deg] height[m] std_north std_east std_down [m]
//   gnss_truth.txt, one line per written epoch:
//     time lat[deg] lon[deg] height[m] north east down [m]
//         d_north d_east d_down [m] flags
//     (the true antenna, geodetic and in n; the displacement d; flags the
//     GnssEpochFlag bits, 0 for a clean epoch).
// gnss.txt has no comment line (as KF-GINS writes and reads it); the header
// of gnss_truth.txt ('#' lines) names the definition and the class values.
// Time with 6 decimals, latitude and longitude with 11 (< 1e-6 m), heights
// and metres with 5.
void WriteGnssFiles(const GnssSpec& spec, const std::vector<GnssEpoch>& epochs,
                    const std::string& gnss_path, const std::string& truth_path,
                    const std::string& header);

}  // namespace wheelins::simulator
