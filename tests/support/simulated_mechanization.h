// The strapdown mechanization of wheelins_core over a simulated IMU's
// samples from its exact initial state, compared with its truth at every
// sample: the end-to-end check that the simulator's rates and its truth
// agree (simulator and mechanization share conventions.h).
#pragma once

#include <algorithm>
#include <cmath>

#include "wheelins/core/mechanization.h"
#include "wheelins/simulator/simulation.h"

namespace wheelins {
namespace test {

struct DriftResult {
  double max_horizontal = 0.0;  // [m]
  double max_3d = 0.0;          // [m]
  double final_horizontal = 0.0;
  double max_heading_deg = 0.0;
};

// Mechanization from the exact initial state over samples 1..N.
inline DriftResult RunMechanization(const simulator::SimulatedImu& imu,
                                    const simulator::VehicleMotion& motion, double gravity) {
  MechanizationOptions opt;
  opt.gravity = gravity;
  Mechanization mech(opt);
  NavState state = simulator::ExactImuState(motion, imu.mount, imu.samples.front().t, gravity);
  DriftResult r;
  for (std::size_t k = 1; k < imu.samples.size(); ++k) {
    mech.Propagate(imu.samples[k], &state);
    const TruthRecord& t = imu.truth[k];
    const Vec3 e = state.p_n - t.p_imu_n;
    r.max_horizontal = std::max(r.max_horizontal, e.head<2>().norm());
    r.max_3d = std::max(r.max_3d, e.norm());
    const double dpsi = WrapPi(Heading<double>(state.C_n_b()) - Heading<double>(EulerToMatrix<double>(t.rpy_imu)));
    r.max_heading_deg = std::max(r.max_heading_deg, std::abs(dpsi) * kRadToDeg);
    r.final_horizontal = e.head<2>().norm();
  }
  return r;
}

}  // namespace test
}  // namespace wheelins
