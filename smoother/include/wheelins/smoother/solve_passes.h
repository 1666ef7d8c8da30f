// The batch solve of one Ceres problem: passes of ceres::Solve until the IMU
// factors stop re-integrating (imu_factor.h), with the progress lines of
// BatchProgress and the SolveReport's figures. Used by the batch smoother
// (batch_smoother.h: one chain) and the several-IMU batch
// (vehicle_batch.h: the chains of one vehicle in one problem).
#pragma once

#include <functional>
#include <string>

#include "wheelins/smoother/batch_smoother.h"

namespace wheelins {
namespace smoother {

struct SolvePassHooks {
  // After every pass: throws if the solution is not usable (CheckFactors).
  std::function<void()> check;
  // The IMU factors' re-integrations so far, summed.
  std::function<int()> reintegrations;
  std::string config_path;  // names the config in the errors
};

// Solves `problem` in at most 1 + options.max_reintegrations passes (a pass
// after which no IMU factor re-integrated ends it). Fills *report (reset
// first). Throws InputError when a pass does not converge
// (smoother.max_iterations) or fails.
void SolvePasses(ceres::Problem* problem, const SmootherOptions& options,
                 const BatchProgress& progress, const SolvePassHooks& hooks, SolveReport* report);

}  // namespace smoother
}  // namespace wheelins
