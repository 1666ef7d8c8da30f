// Portable distributions; the formulas are in random.h.
#include "wheelins/simulator/random.h"

#include <cmath>

#include "wheelins/core/conventions.h"

namespace wheelins::simulator {

namespace {
constexpr int kMantissaShift = 11;                    // 64 - 53 bits
constexpr double kTwoPowMinus53 = 1.0 / 9007199254740992.0;  // 2^-53
}  // namespace

std::uint64_t DeriveSeed(std::uint64_t seed, std::uint64_t stream) {
  // SplitMix64 (Steele, Lea, Flood 2014) applied twice to mix both inputs.
  auto mix = [](std::uint64_t z) {
    z += 0x9E3779B97F4A7C15ULL;
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ULL;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBULL;
    return z ^ (z >> 31);
  };
  return mix(mix(seed) ^ stream);
}

double Rng::Uniform01() {
  const std::uint64_t x = engine_();
  return (static_cast<double>(x >> kMantissaShift) + 0.5) * kTwoPowMinus53;
}

double Rng::Uniform(double lo, double hi) { return lo + (hi - lo) * Uniform01(); }

double Rng::Gaussian() {
  if (have_spare_) {
    have_spare_ = false;
    return spare_;
  }
  const double u1 = Uniform01();
  const double u2 = Uniform01();
  const double radius = std::sqrt(-2.0 * std::log(u1));
  const double angle = 2.0 * kPi * u2;
  spare_ = radius * std::sin(angle);
  have_spare_ = true;
  return radius * std::cos(angle);
}

Vec3 GaussianVec3(Rng* rng, double std) {
  const double x = rng->Gaussian(std);
  const double y = rng->Gaussian(std);
  const double z = rng->Gaussian(std);
  return Vec3(x, y, z);
}

void AdvanceGaussMarkov(Vec3* x, double std, double tau, double dt, Rng* rng) {
  if (std <= 0.0) return;
  const double phi = std::exp(-dt / tau);
  const double q = std * std::sqrt(1.0 - phi * phi);
  for (int i = 0; i < 3; ++i) (*x)[i] = phi * (*x)[i] + rng->Gaussian(q);
}

}  // namespace wheelins::simulator
