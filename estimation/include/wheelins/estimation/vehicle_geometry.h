// The geometry of a several-IMU vehicle (docs/vehicle.md): which wheels
// share an axle. Frames: wheelins/core/conventions.h; the vehicle frame v
// of a several-IMU run has its origin at the rear axle centre, wheel i's
// centre at p^v_i (forward-right-down, m).
#pragma once

#include <cstddef>
#include <string>
#include <utility>
#include <vector>

#include "wheelins/core/types.h"

namespace wheelins {
namespace estimation {

// Wheel centres on one line across the vehicle: x and z in v equal within this.
constexpr double kAxleTolerance = 1e-3;  // [m]

// The pairs (a, b), a < b, of wheels that a rigid axle ties: both not
// steered, their centres p_v_wheel on one line across the vehicle (same x
// and z within kAxleTolerance) and apart along y (not one wheel twice).
// steered.size() == p_v_wheel.size().
std::vector<std::pair<std::size_t, std::size_t>> AxlePairs(const std::vector<Vec3>& p_v_wheel,
                                                           const std::vector<bool>& steered);
// The same for any chain type with members p_v_wheel and steered (the
// estimators' chain specs: smoother::VehicleChainSpec, ekf::VehicleEkfChain).
template <class Chain>
std::vector<std::pair<std::size_t, std::size_t>> AxlePairsOfChains(const std::vector<Chain>& chains) {
  std::vector<Vec3> p_v_wheel;
  std::vector<bool> steered;
  for (const Chain& c : chains) {
    p_v_wheel.push_back(c.p_v_wheel);
    steered.push_back(c.steered);
  }
  return AxlePairs(p_v_wheel, steered);
}

// The trajectory of the v origin from the wheels' vehicle points (each a
// wheel centre with the vehicle attitude C_n_v, estimation::VehiclePoint).
// Its epochs are those of a lead wheel: the first wheel where it has
// epochs, and where it has none (before its first, after its last, or in
// a gap: two consecutive epochs more than max_spacing apart) the first
// wheel that has them (docs/vehicle.md "Gaps and faults": a wheel whose
// IMU file has a gap or ends early leaves the v origin going on with the
// others). At each epoch the mean over the wheels with an epoch at the
// same time (1 us) of p_wheel - C_n_v p^v_wheel; velocity and attitude
// are the lead wheel's. wheels.size() == p_v_wheel.size() >= 1;
// max_spacing [s] > 0 (the outputs' largest regular spacing, e.g. the
// chains' imu.max_gap).
Trajectory VehicleOrigin(const std::vector<const Trajectory*>& wheels,
                         const std::vector<Vec3>& p_v_wheel, double max_spacing);

// When each chain of a several-IMU run has data (its first and last IMU
// sample on the vehicle clock).
struct ChainSpan {
  std::string name;
  double first = 0.0;  // [s]
  double last = 0.0;   // [s]
};
// A chain whose data end (start) more than this before (after) the others'
// is said in the summary: one default update interval (updates.interval).
constexpr double kSpanNoteTolerance = 0.5;  // [s]
// One summary line per chain that ends early or starts late against the
// latest end (earliest start) of the others:
//   "  rear_left: IMU ends at t = 1036.2 s (12.4 s before the others); the
//    run goes on with rear_right\n"
//   "  rear_left: IMU starts at t = ... s (... s after the others); the run
//    starts with rear_right\n"
// Empty when every chain spans the run (within kSpanNoteTolerance).
std::string SpanNotes(const std::vector<ChainSpan>& spans);

}  // namespace estimation
}  // namespace wheelins
