// The geometry of a several-IMU vehicle (docs/vehicle.md): which wheels
// share an axle. Frames: wheelins/core/conventions.h; the vehicle frame v
// of a several-IMU run has its origin at the rear axle centre, wheel i's
// centre at p^v_i (forward-right-down, m).
#pragma once

#include <cstddef>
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

// The trajectory of the v origin from the wheels' vehicle points (each a
// wheel centre with the vehicle attitude C_n_v, estimation::VehiclePoint):
// at each epoch of the first wheel, the mean over the wheels with an epoch
// at the same time (1 us) of p_wheel - C_n_v p^v_wheel; velocity and
// attitude are the first wheel's. wheels.size() == p_v_wheel.size() >= 1.
Trajectory VehicleOrigin(const std::vector<const Trajectory*>& wheels,
                         const std::vector<Vec3>& p_v_wheel);

}  // namespace estimation
}  // namespace wheelins
