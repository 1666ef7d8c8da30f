// Metrics of an (aligned) association, SI inside: errors in m, angles in rad,
// drift rates as fractions (0.01 = 1 %). Conversion to %, deg and
// deg/100 m happens only where they are printed (score.h).
//
// Notation: e_i = |H (p_est,i - p_ref,i)| the horizontal (north-east)
// position error of associated epoch i, d_i its reference travelled distance
// since the first associated epoch, D = d_last the scored distance,
// dpsi_i = WrapPi(psi_est,i - psi_ref,i) the vehicle heading error.
#pragma once

#include <vector>

#include "wheelins/evaluation/association.h"

namespace wheelins {
namespace evaluation {

// e_i of one associated epoch [m].
double HorizontalError(const AssociatedEpoch& epoch);

// The paper's drift rate (Wheel-INS, Sec. IV; conventions.md "Evaluation as
// in the paper"): with increment l, for k = 1..K,
//   r_k = max{ e_i : d_i <= k l } / (k l),
// with K = floor(D / l) full increments. A final partial increment (D - K l)
// is not scored, as in the paper (its epochs still enter the later metrics).
//   MEAN = 1/K sum r_k,   STD = sqrt(1/K sum (r_k - MEAN)^2)  (population,
// 1 sigma of the K values). K = 0 (run shorter than l): not valid.
// A relative tolerance kDistanceTolerance on d_i <= k l and on K absorbs
// rounding of accumulated distances.
constexpr double kDistanceTolerance = 1e-9;

struct DriftRate {
  double increment = 0.0;     // l [m]
  std::vector<double> rates;  // r_1..r_K [-]
  double mean = 0.0;          // [-]
  double std = 0.0;           // [-]
  bool valid() const { return !rates.empty(); }
  int K() const { return static_cast<int>(rates.size()); }
};
DriftRate PaperDriftRate(const Association& association, double increment);

// Horizontal position errors:
//   rms = sqrt(1/N sum e_i^2), max = max e_i, final = e_last,
//   final_fraction = e_last / D (0 when D = 0).
struct HorizontalErrors {
  double rms = 0.0;             // [m]
  double max = 0.0;             // [m]
  double final = 0.0;           // [m]
  double final_fraction = 0.0;  // [-]
  double distance = 0.0;        // D [m]
  double vertical_rms = 0.0;    // sqrt(1/N sum (p_est,i - p_ref,i)_D^2) [m]
};
HorizontalErrors HorizontalPositionErrors(const Association& association);

// Vehicle heading errors: rms = sqrt(1/N sum dpsi_i^2), max = max |dpsi_i|.
struct HeadingErrors {
  double rms = 0.0;  // [rad]
  double max = 0.0;  // [rad]
};
HeadingErrors VehicleHeadingErrors(const Association& association);

// KITTI-style segment drift (Geiger et al. 2012, the odometry devkit), on
// poses T_i = (Rz(psi_i), p_i) built from the vehicle heading and the
// position (the estimate's roll and pitch are not scored: a Wheel-IMU gives
// no vehicle roll/pitch of its own). For each start epoch f and length L:
// the end epoch is the first j with d_j > d_f + L (as the devkit); with
// relative poses dT = T_f^-1 T_j of both, the error E = dT_ref^-1 dT_est has
//   translation  |E_t| / L = |Rz(-psi_est,f)(p_est,j - p_est,f)
//                             - Rz(-psi_ref,f)(p_ref,j - p_ref,f)| / L,
//   rotation     |WrapPi((psi_est,j - psi_est,f) - (psi_ref,j - psi_ref,f))| / L.
// Start epochs: the devkit takes every 10th frame (at 10 Hz); to be
// independent of the rate, start epochs here are by distance: the first
// epoch at or past each multiple of step_distance (default 10 m, about the
// devkit's 10 frames of a car at 10 m/s), or every step_frames-th epoch when
// step_frames > 0. Segments that do not fit are skipped. Each figure is the
// mean over all segments (per length, and over all lengths as the devkit).
struct KittiOptions {
  std::vector<double> lengths = {100, 200, 300, 400, 500, 600, 700, 800};  // [m]
  double step_distance = 10.0;  // [m]
  int step_frames = 0;          // > 0: every step_frames-th epoch instead
};

struct KittiLengthError {
  double length = 0.0;          // L [m]
  int segments = 0;
  double translation = 0.0;     // mean |E_t| / L [-]
  double rotation = 0.0;        // mean angle / L [rad/m]
};

struct KittiDrift {
  std::vector<KittiLengthError> per_length;
  int segments = 0;
  double translation = 0.0;  // mean over all segments [-]
  double rotation = 0.0;     // [rad/m]
  bool valid() const { return segments > 0; }
};
KittiDrift KittiSegmentDrift(const Association& association, const KittiOptions& options = {});

}  // namespace evaluation
}  // namespace wheelins
