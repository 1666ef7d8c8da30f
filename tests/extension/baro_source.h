// The barometer's input stream and its registration (docs/adding_a_factor.md,
// step 2): config section `baro:` with
//   path: a text file, one record a line: "t height" (t [s] on the IMU's
//         clock, height [m] of the wheel centre above the origin of n);
//         '#' lines are comments;
//   std:  the height noise [m] (> 0), default 0.1.
// Errors name the file, the line and the key (InputError).
#pragma once

#include <string>
#include <vector>

#include "wheelins/frontend/registry.h"

namespace wheelins {
namespace extension {

struct BaroRecord {
  double t = 0.0;       // [s]
  double height = 0.0;  // [m]
};

// Reads the file (time strictly increasing, finite numbers).
std::vector<BaroRecord> ReadBaroFile(const std::string& path);

// The kind registered by baro_source.cc ("barometric height", count key
// "baro", section "baro").
const frontend::MeasurementKind& BaroKind();

}  // namespace extension
}  // namespace wheelins
